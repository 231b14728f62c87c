"""Sampled-data stability certificate: the 1 kHz closed loop linearised (docs/model.md §5).

The Q-matrix argument of the paper (eq. 49–51) is continuous-time.  Here the loop is
checked as it is actually run by the engine (:mod:`ehfls_tune.sim.engine`): per sample,
measure (ideal sensors, no delay) → control law → flow-to-voltage → (non-finite → 0) →
clip → ``n_sub`` RK4 substeps with u and x_c held.  ``tests/test_sampled_data.py``
checks that the map reproduces the engine's traces sample by sample.

One-sample map
--------------
The closed-loop state is ξ = (F [N], ẋ_p [m/s], P_L [Pa], controller memory) with
memory = Σe [N] (PI), (θ̂2, θ̂4, θ̂5) (ABC) or (Υ̂1, Υ̂2, Υ̂3) (RASMC).
:func:`one_sample_map` returns ξ_k ↦ ξ_{k+1} built from the *compiled* equation
functions (the engine's), so it is the real map.  The same code (:func:`_sample`) is
re-run with the :func:`ehfls_tune.model.symbolic.symbolic` versions of those functions on
CasADi symbols to obtain the Jacobian A = ∂ξ_{k+1}/∂ξ_k by algorithmic differentiation —
an independent method from the finite differences the tests compare it with.

Operating points
----------------
Disturbance actuator at rest (x_d = ẋ_d = ẍ_d = 0, x_c = 0), reference held at F0 with
zero derivatives.  The starting guess is F = F0, ẋ_p = 0, P_L = F0/A_p with the memory
at the value that supplies the true plant's leakage flow (PI: Σe = u*/K_I; ABC: θ̂5 from
the leakage balance, θ̂2, θ̂4 nominal; RASMC: Υ̂ = c·(ε_iκ_i), the point the adaptation
reaches from Υ̂ = 0).  It is then refined by Newton's method on the real (numba) map,
Jacobian from CasADi, to a fixed point.  Two structural rules make the fixed point the
one the engine actually settles at: residuals along unobservable memory directions are
ignored (they drift without acting on the plant, e.g. Σe when K_I = 0), and memory moves
only within its controllable subspace (a memory the loop does not drive keeps its value:
the engine's initial value, e.g. Υ̂ = 0 for ε = 0, θ̂ nominal for γ = 0).  So when an
adaptation that would cancel a parameter mismatch is switched off, the operating point is
the true equilibrium with its steady-state force error, not F = F0.  Convergence: scaled
residual ≤ 1e-10·max(1, ‖Ã‖₂) (the round-off floor of a strongly amplifying map).

Non-smooth terms (piecewise-smooth linearisation): every ``sgn`` is linearised on its
local branch (CasADi: value of the branch, derivative 0); the boundary layer sat(σ/φ)
contributes its slope 1/φ inside the layer.  The *relays* — RASMC's h·β·sgn σ with φ = 0
and ABC's F3·sgn z3 — have zero derivative away from their switching surface and the
operating point lies on it (σ = 0, z3 = 0): they are dropped (β = 0, F3 = 0) for the
equilibrium and the Jacobian.  Their effect is a bounded, chattering input of amplitude
h·β (resp. F3), which a linearisation cannot certify; the simulation tests cover it.
The valve and converter ``sgn(u)``, ``sgn(Q_L)`` multiply a vanishing factor at u = 0,
so the map is differentiable there.  The saturation clip is linearised in the
unsaturated region; an operating point whose command is saturated is reported (and not
certified).

Minimal part, neutral modes
---------------------------
Adaptive memories may not take part in the loop: RASMC's Υ̂i act only through
w = Σκi Υ̂i, so two directions (ker κᵀ, driven by σ but never fed back) are
*unobservable* — eigenvalue exactly 1; with all εi = 0 also w is constant
(*uncontrollable*): three.  ABC's θ̂2, θ̂4 multiply ẋ_p (0 at rest) and are driven by
products ẋ_p·z (0 at rest): neither observable nor controllable; θ̂5 is decoupled too
when P_L = 0 (F0 = 0) or γ5 = 0.  Such modes lie in invariant subspaces and cannot be
stabilised by the loop; they are removed by a Kalman decomposition of the *memory
subsystem* (A_MM, B = A_MP, C = A_PM) in physically scaled coordinates
(:func:`state_scales`): first the unobservable subspace (largest A_MM-invariant subspace
of ker A_PM), then the uncontrollable part of the remainder (complement of the smallest
A_MM-invariant subspace containing range A_MP).  Ranks: singular values > ``tol``
(absolute, in scaled units: "a full-scale memory moves the plant by less than 1e-9 of
its scale per sample", resp. the converse) and invariance defects > tol·max(1, ‖A_MM‖₂).
Both structures are exact invariant (block-triangular) ones, so eig(A) = eig(A_min) ∪
{removed modes}; the removed eigenvalues are reported as neutral modes (count and
values).  PI's integrator is in the loop (not removed) unless K_I = 0.  An adaptation
so weak that its coupling is below ``tol`` is counted as neutral.

Certificate
-----------
Per true plant (the 2⁴ vertices of the B_p, C_ip, β_e, m_p box of
:data:`~ehfls_tune.model.scenarios.DEFAULT_UNCERTAINTY`, plus the nominal plant; the
controller always uses the nominal one) and operating force F0 ∈ {min, mid, max} of the
scenario's reference: the spectral radius of A_min.  ``certified`` ⇔ every point has an
unsaturated equilibrium and spectral radius < 1 − ``tol``.

Then, optionally, a common quadratic Lyapunov function: P with I ⪯ P ⪯ t·I (t ≤ 1e9,
minimised) and A_iᵀ P A_i ⪯ ρ² P for all points (cvxpy + Clarabel, one P per group of
points that share the same minimal memory subspace — usually one group; ABC with γ5 > 0
has two, because θ̂5 decouples at F0 = 0), with 1 − ρ bisected on a log scale from the
spectral bound.  ``rho_lmi`` is the ρ *verified* in numpy for the returned P
(max_i √λ_max(L⁻¹ A_iᵀPA_i L⁻ᵀ), P = LLᵀ), not the solver's value; ``lmi_certified`` ⇔
verified ρ < 1 for every group.  It is reported separately from ``certified`` because it
is much more conservative: it would also hold if the plant jumped between the vertices
and operating points at every sample, and lightly damped loops (a PI that leaves the
≈ 50 Hz hydraulic–mechanical resonance to the plant's own damping) are stable at every
vertex without having a common P.  The LMI is solved in the physically scaled
coordinates after an additional diagonal (Osborne) balancing of Σ|A_i|.

Batched path
------------
:func:`certificate_points` / :func:`sampled_data_certificates` / :func:`certificate_constraint`
compute the same equilibria, Jacobians (complex step instead of CasADi) and minimal parts for
many gain sets at once (:mod:`ehfls_tune.stability.batch`); this module's per-point code is
their reference.  Both paths stop at :data:`MAX_NEWTON` iterations and never hand a
non-finite or > ``A_LIMIT`` Jacobian to LAPACK, so every finite gain set gets a verdict.

Scope: local (small-signal) stability of the held-reference equilibria; A depends
nonlinearly on the plant parameters, so the vertex test is a check, not a proof, for
interior plants (pass ``plants=`` to add more).
"""

from __future__ import annotations

import functools
import itertools
import math
import time
import warnings
from dataclasses import asdict, dataclass, field
from types import SimpleNamespace
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ..control import ControllerSpec, get_controller
from ..control import laws
from ..control.command import valve_command
from ..model import ops, plant as plant_eqs
from ..model.parameters import (DPR, KF, N_PARAMS, OMEGA_D, PAPER_PARAMETERS, PS, QR, TH1, TH2,
                                TH3, TH4, TH5, TH6, TS, UMAX, PlantParameters)
from ..model.scenarios import DEFAULT_UNCERTAINTY, Scenario, reference_signal, sample_times
from .batch import A_LIMIT, initial_guess, jacobian_in_range

__all__ = [
    "OneSampleMap", "one_sample_map", "Linearisation", "linearise", "operating_forces_of",
    "uncertainty_vertices", "MinimalPart", "minimal_part", "OperatingPointResult",
    "SampledDataCertificate", "sampled_data_certificate", "sampled_data_certificates",
    "certificate_points", "certificate_constraint",
    "state_scales", "linearisation_gains",
]

#: names of the memory states per controller kind
MEMORY_NAMES = {0: ("sum_e_N",), 1: ("theta2_hat", "theta4_hat", "theta5_hat"),
                2: ("upsilon1_hat", "upsilon2_hat", "upsilon3_hat")}
PLANT_NAMES = ("force_N", "piston_velocity_m_s", "load_pressure_Pa")
#: hard cap on Newton iterations per operating point (bounded work for any gains)
MAX_NEWTON = 30
N_PLANT = 3

#: short labels of the uncertain parameters (vertex labels)
_SHORT = {"viscous_damping_Ns_per_m": "B_p", "leakage_m3_per_s_Pa": "C_ip",
          "bulk_modulus_Pa": "beta_e", "moving_mass_kg": "m_p"}

_NUMBA = SimpleNamespace(pi_law=laws.pi_law, abc_law=laws.abc_law, rasmc_law=laws.rasmc_law,
                         flow_to_voltage=plant_eqs.flow_to_voltage, clip=ops.clip,
                         rk4_substep=plant_eqs.rk4_substep,
                         disturbance_accel=plant_eqs.disturbance_accel)


@functools.cache
def _symbolic_table() -> SimpleNamespace:
    from ..model.symbolic import symbolic
    return SimpleNamespace(**{k: symbolic(v) for k, v in vars(_NUMBA).items()})


# ------------------------------------------------------------------ the map


def _sample(kind: int, fns: SimpleNamespace, xi, ref, g, nom, true, n_sub: int,
            dist=(0.0, 0.0, 0.0), numeric: bool = True):
    """One engine sample (ideal sensors, no delay) on backend ``fns``.

    Mirrors the engine's per-sample sequence: measure → law → flow_to_voltage →
    (non-finite command → 0) → clip → ``n_sub`` RK4 substeps with u and x_c held.
    Returns (ξ_{k+1} as a tuple, u_cmd).
    """
    x1, x2, x3 = xi[0], xi[1], xi[2]
    xd, vd, xc = dist
    umax, ts = nom[UMAX], nom[TS]
    adm = fns.disturbance_accel(xd, vd, xc, true[OMEGA_D])
    ucmd, mem = valve_command(kind, fns, x1, x2, x3, vd, adm, ref, tuple(xi[3:]), g, nom)
    if numeric and not math.isfinite(ucmd):
        ucmd = 0.0
    u = fns.clip(ucmd, -umax, umax)
    dt = ts / n_sub
    for _ in range(n_sub):
        x1, x2, x3, xd, vd = fns.rk4_substep(
            x1, x2, x3, xd, vd, u, xc, dt, true[KF], true[TH1], true[TH2], true[TH3],
            true[TH4], true[TH5], true[TH6], true[QR], true[UMAX], true[PS], true[DPR],
            true[OMEGA_D])
    return (x1, x2, x3) + tuple(mem), ucmd


def _spec(controller: str | ControllerSpec) -> ControllerSpec:
    return get_controller(controller) if isinstance(controller, str) else controller


@dataclass(frozen=True)
class OneSampleMap:
    """ξ_k ↦ ξ_{k+1} of the engine's closed loop for one gain set and one true plant.

    Call ``m(xi, fr, dfr=0, ddfr=0, dddfr=0, xd=0, vd=0, xc=0)`` with ξ = (F, ẋ_p, P_L,
    memory...) [SI]; reference F_r and derivatives and the disturbance actuator state/command
    at t_k.  Returns ξ_{k+1} (the disturbance actuator is integrated but not returned).
    Runs the compiled (numba) equation functions.
    """

    controller: str
    kind: int
    gains: tuple[float, ...]          # engine gain vector (gains, option codes, numeric options)
    nominal_params: PlantParameters   # the controller's parameters
    plant: PlantParameters            # the true plant
    n_sub: int = 10
    nominal: tuple[float, ...] = field(init=False, repr=False)   # parameter vectors
    true: tuple[float, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "nominal", tuple(map(float, self.nominal_params.vector())))
        object.__setattr__(self, "true", tuple(map(float, self.plant.vector())))

    @property
    def state_names(self) -> tuple[str, ...]:
        return PLANT_NAMES + MEMORY_NAMES[self.kind]

    @property
    def n_states(self) -> int:
        return N_PLANT + len(MEMORY_NAMES[self.kind])

    def step(self, xi: Sequence[float], fr: float, dfr: float = 0.0, ddfr: float = 0.0,
             dddfr: float = 0.0, xd: float = 0.0, vd: float = 0.0, xc: float = 0.0
             ) -> tuple[np.ndarray, float]:
        """(ξ_{k+1}, u_cmd [V] before the clip)."""
        xi = [float(v) for v in xi]
        if len(xi) != self.n_states:
            raise ValueError(f"state has {len(xi)} entries; {self.controller} needs "
                             f"{self.n_states}: {', '.join(self.state_names)}")
        out, ucmd = _sample(self.kind, _NUMBA, xi, (float(fr), float(dfr), float(ddfr), float(dddfr)),
                            self.gains, self.nominal, self.true, self.n_sub,
                            (float(xd), float(vd), float(xc)))
        return np.array([float(v) for v in out]), float(ucmd)

    def __call__(self, xi: Sequence[float], fr: float, dfr: float = 0.0, ddfr: float = 0.0,
                 dddfr: float = 0.0, xd: float = 0.0, vd: float = 0.0, xc: float = 0.0
                 ) -> np.ndarray:
        return self.step(xi, fr, dfr, ddfr, dddfr, xd, vd, xc)[0]

    def command(self, xi: Sequence[float], fr: float, **kw: float) -> float:
        """Valve command u_cmd [V] at t_k (before saturation)."""
        return self.step(xi, fr, **kw)[1]


def one_sample_map(controller: str | ControllerSpec, gains: Mapping[str, float],
                   options: Mapping[str, str] | None = None,
                   plant: PlantParameters = PAPER_PARAMETERS,
                   nominal: PlantParameters = PAPER_PARAMETERS, n_sub: int = 10) -> OneSampleMap:
    """The engine's one-sample closed-loop map for ``gains`` on the true ``plant``.

    Parameters
    ----------
    controller : ``pi``, ``abc``, ``rasmc`` or a spec.
    gains : complete gain dict (validated by the spec; optional gains may be absent).
    options : controller options (e.g. ``{"scaling": "paper"}`` for ABC).
    plant : the true plant; nominal : the controller's parameters.
    n_sub : RK4 substeps per sample (the engine's default 10).
    """
    spec = _spec(controller)
    gvec = spec.vector(spec.resolve(None, gains), options)
    if int(n_sub) < 1:
        raise ValueError(f"n_sub={n_sub}; allowed: integers >= 1")
    return OneSampleMap(spec.name, spec.kind, tuple(map(float, gvec)), nominal, plant, int(n_sub))


# ------------------------------------------------------------ linearisation


def _resolved(spec: ControllerSpec, gains: Mapping[str, float]) -> Mapping[str, float]:
    """``gains`` if already a resolved dict of this spec (its names in order, finite floats
    ≥ 0), else ``spec.resolve`` (validation) — batches resolve each gain set once."""
    if (type(gains) is dict and tuple(gains) == spec.gain_names
            and all(type(v) is float and 0.0 <= v < math.inf for v in gains.values())):
        return gains
    return spec.resolve(None, gains)


def linearisation_gains(controller: str | ControllerSpec, gains: Mapping[str, float]
                        ) -> dict[str, float]:
    """Gains with the relay terms dropped (module docstring): RASMC β = 0 when φ = 0,
    ABC F3 = 0.  They change neither A nor (away from the switching surface) the map."""
    spec = _spec(controller)
    g = dict(_resolved(spec, gains))
    if spec.name == "rasmc" and g.get("phi", 0.0) == 0.0:
        g["beta"] = 0.0
    if spec.name == "abc":
        g["F3"] = 0.0
    return g


@functools.cache
def _casadi_map(kind: int, n_gains: int, tail: tuple[float, ...], n_sub: int):
    """CasADi Function (ξ, ref[4], gains[n_gains], nominal[N_PARAMS], true[N_PARAMS]) → (ξ⁺, ∂ξ⁺/∂ξ, u_cmd).

    Gains and parameters are symbolic inputs (one Function per controller, option values
    ``tail`` and ``n_sub``); option codes stay numbers (the laws branch on them)."""
    import casadi as ca

    n = N_PLANT + len(MEMORY_NAMES[kind])
    xi = ca.SX.sym("xi", n)
    ref = ca.SX.sym("ref", 4)
    gs = ca.SX.sym("g", n_gains)
    nom = ca.SX.sym("nom", N_PARAMS)
    true = ca.SX.sym("true", N_PARAMS)
    g = [gs[i] for i in range(n_gains)] + list(tail)
    out, ucmd = _sample(kind, _symbolic_table(), [xi[i] for i in range(n)],
                        [ref[i] for i in range(4)], g, [nom[i] for i in range(N_PARAMS)],
                        [true[i] for i in range(N_PARAMS)], n_sub, numeric=False)
    nxt = ca.vertcat(*out)
    return ca.Function("one_sample_map", [xi, ref, gs, nom, true],
                       [nxt, ca.jacobian(nxt, xi), ucmd],
                       ["xi", "ref", "gains", "nominal", "true"], ["xi_next", "A", "u_cmd"])


def _jacobian_fn(m: OneSampleMap) -> Callable[[np.ndarray, float], tuple[np.ndarray, np.ndarray]]:
    spec = _spec(m.controller)
    ng = len(spec.gains)
    fn = _casadi_map(m.kind, ng, tuple(m.gains[ng:]), m.n_sub)
    g = np.asarray(m.gains[:ng])
    nom, true = np.asarray(m.nominal), np.asarray(m.true)

    def jac(xi: np.ndarray, fr: float) -> tuple[np.ndarray, np.ndarray]:
        nxt, a, _ = fn(xi, [fr, 0.0, 0.0, 0.0], g, nom, true)
        return np.asarray(nxt).ravel(), np.asarray(a)
    return jac


def state_scales(controller: str | ControllerSpec, gains: Mapping[str, float],
                 nominal: PlantParameters = PAPER_PARAMETERS, force_scale_N: float = 1e4
                 ) -> np.ndarray:
    """Typical magnitudes of ξ (diagonal state scaling).

    F: ``force_scale_N``; P_L: F/A_p; ẋ_p: Q_r/A_p (no-load valve velocity);
    Σe: u_max/K_I (the sum that gives full-scale voltage; F if K_I = 0);
    θ̂i: their nominal values; Υ̂i: κ0·Q_r/|κi| (a full-scale valve flow in σ' units).
    """
    spec = _spec(controller)
    g = _resolved(spec, gains)
    ap = nominal.piston_area_m2
    s = [force_scale_N, nominal.rated_flow_m3_per_s / ap, force_scale_N / ap]
    th = nominal.theta
    if spec.kind == 0:
        s.append(nominal.valve_max_input_V / g["ki"] if g["ki"] > 0 else force_scale_N)
    elif spec.kind == 1:
        s += [th[1], th[3], th[4]]
    else:
        kf = nominal.sensor_stiffness_N_per_m
        c1, c2, k1b, k2b = g["c1"], g["c2"], g["k1_bar"], g["k2_bar"]
        a1 = c1 + c2 + k2b
        a0 = k1b + k2b * c1 + c1 * c2
        kap = np.abs([a0 - kf * th[2], kf * (a1 - th[1]), kf * th[0]])
        kap = np.where(kap > 1e-12 * kap.max(), kap, kap.max())
        k0 = kf * th[0] * th[5]
        s += list(k0 * nominal.rated_flow_m3_per_s / kap)
    return np.asarray(s, dtype=float)


@dataclass(frozen=True)
class Linearisation:
    """The loop linearised at one operating point (all arrays in SI state units).

    ``A`` = ∂ξ_{k+1}/∂ξ_k; ``state`` the operating point ξ*; ``scale`` the diagonal state
    scaling; ``u_cmd_V`` the valve command at ξ* (real map, actual gains);
    ``residual`` max |Φ(ξ*) − ξ*|/scale over the loop-relevant directions;
    ``converged`` whether the fixed-point iteration met its tolerance.
    """

    A: np.ndarray
    state: np.ndarray
    scale: np.ndarray
    force_N: float
    u_cmd_V: float
    saturated: bool
    residual: float
    converged: bool
    state_names: tuple[str, ...]

    @property
    def scaled_A(self) -> np.ndarray:
        with np.errstate(all="ignore"):
            return self.A * (1.0 / self.scale)[:, None] * self.scale[None, :]


def _initial_guess(m: OneSampleMap, spec: ControllerSpec, f0: float) -> np.ndarray:
    """F = F0, ẋ_p = 0, P_L = F0/A_p, memory supplying the true plant's leakage flow
    (:func:`ehfls_tune.stability.batch.initial_guess`, one point)."""
    return initial_guess(spec.kind, np.array([float(f0)]), np.asarray(m.true)[None, :],
                         np.asarray(m.nominal), np.asarray(m.gains)[None, :])[0]


def _orth(mat: np.ndarray, thr: float) -> tuple[np.ndarray, np.ndarray]:
    """(range basis, complement basis) of ``mat`` (orthonormal), singular values > thr."""
    u, s, _ = np.linalg.svd(mat)
    rank = int(np.sum(s > thr))
    return u[:, :rank], u[:, rank:]


def _unobservable_memory(at: np.ndarray, tol: float) -> np.ndarray:
    """Orthonormal basis (scaled memory coordinates) of the unobservable memory subspace.

    The largest A_MM-invariant subspace inside ker A_PM: N0 = ker A_PM (singular values
    > ``tol``, absolute, in scaled units), N_{j+1} = {v ∈ N_j : A_MM v ∈ N_j} (component of
    A_MM N_j outside N_j below tol·max(1, ‖A_MM‖₂)).
    """
    apm, amm = at[:N_PLANT, N_PLANT:], at[N_PLANT:, N_PLANT:]
    m = amm.shape[0]
    n = _orth(apm.T, tol)[1]                      # ker A_PM = complement of range(A_PMᵀ)
    thr = tol * max(1.0, float(np.linalg.norm(amm, 2)))
    for _ in range(m):
        if n.shape[1] == 0:
            break
        leak = (np.eye(m) - n @ n.T) @ amm @ n    # part of A_MM N leaving span N
        _, s, vt = np.linalg.svd(leak)
        keep = int(np.sum(s > thr))
        if keep == 0:
            break
        n = n @ vt[keep:].T
    return n


def _controllable_memory(at: np.ndarray, tol: float) -> np.ndarray:
    """Orthonormal basis of the controllable memory subspace: the smallest A_MM-invariant
    subspace containing range A_MP (tolerances as in :func:`_unobservable_memory`)."""
    amp, amm = at[N_PLANT:, :N_PLANT], at[N_PLANT:, N_PLANT:]
    m = amm.shape[0]
    r = _orth(amp, tol)[0]
    thr = tol * max(1.0, float(np.linalg.norm(amm, 2)))
    for _ in range(m):
        if r.shape[1] in (0, m):
            break
        new = (np.eye(m) - r @ r.T) @ amm @ r
        extra = _orth(new, thr)[0]
        if extra.shape[1] == 0:
            break
        r = _orth(np.hstack([r, extra]), 0.5)[0]
    return r


def linearise(m: OneSampleMap, force_N: float, scale: np.ndarray | None = None, *,
              tol: float = 1e-9, max_iter: int = MAX_NEWTON) -> Linearisation:
    """Operating point (fixed point of the map, module docstring) and A at it.

    ``m`` should be built with :func:`linearisation_gains` (relays dropped); the valve
    command is evaluated with ``m``'s gains.  ``scale`` defaults to :func:`state_scales`.
    """
    spec = _spec(m.controller)
    if scale is None:
        ng = len(spec.gains)
        scale = state_scales(spec, dict(zip(spec.gain_names, m.gains[:ng])), m.nominal_params,
                             max(abs(force_N), 1e3))
    scale = np.asarray(scale, dtype=float)
    jac = _jacobian_fn(m)
    xi = _initial_guess(m, spec, force_N)
    n = xi.size
    converged = False
    residual = math.inf
    m_mem = n - N_PLANT
    for _ in range(max_iter):
        nxt = m(xi, force_N)
        _, a = jac(xi, force_N)
        at = a / scale[:, None] * scale[None, :]
        r = (nxt - xi) / scale
        if not jacobian_in_range(at):
            break                         # non-finite or > A_LIMIT: no LAPACK on it
        jm = at - np.eye(n)
        cols = np.eye(n)
        if m_mem:
            # rows: drop the unobservable memory drift (never reaches the plant)
            unobs = _unobservable_memory(at, tol)
            proj = np.eye(n)
            proj[N_PLANT:, N_PLANT:] -= unobs @ unobs.T
            r, jm = proj @ r, proj @ jm
            # columns: memory moves only within its controllable subspace (the rest keeps
            # the value it has — the engine's initial value or the reachable one)
            ctrb = _controllable_memory(at, tol)
            cols = np.zeros((n, N_PLANT + ctrb.shape[1]))
            cols[:N_PLANT, :N_PLANT] = np.eye(N_PLANT)
            cols[N_PLANT:, N_PLANT:] = ctrb
        residual = float(np.max(np.abs(r))) if np.all(np.isfinite(r)) else math.inf
        # roundoff floor: an O(eps) state error shows up amplified by ‖Ã‖
        if residual <= 1e-10 * max(1.0, float(np.linalg.norm(at, 2))):
            converged = True
            break
        if not math.isfinite(residual):
            break
        step = cols @ np.linalg.lstsq(jm @ cols, -r, rcond=1e-12)[0]
        xi = xi + scale * step
    if not converged:
        _, a = jac(xi, force_N)
    ucmd = m.command(xi, force_N)
    umax = m.nominal[UMAX]
    return Linearisation(A=a, state=xi, scale=scale, force_N=float(force_N), u_cmd_V=ucmd,
                         saturated=bool(not math.isfinite(ucmd) or abs(ucmd) >= umax),
                         residual=residual, converged=converged, state_names=m.state_names)


# ------------------------------------------------------------ minimal part


@dataclass(frozen=True)
class MinimalPart:
    """Kalman decomposition of the memory subsystem of one scaled A (module docstring).

    ``A_min`` acts on (scaled plant states, Qᵀ·scaled memory); ``Q`` (m × m_min,
    orthonormal) spans the kept memory directions; ``neutral`` are the eigenvalues of the
    removed (unobservable or uncontrollable) memory modes.
    """

    A_min: np.ndarray
    Q: np.ndarray
    neutral: np.ndarray

    @property
    def projector(self) -> np.ndarray:
        return self.Q @ self.Q.T


def _reduce(at: np.ndarray, q: np.ndarray) -> np.ndarray:
    p = N_PLANT
    return np.block([[at[:p, :p], at[:p, p:] @ q], [q.T @ at[p:, :p], q.T @ at[p:, p:] @ q]])


def minimal_part(at: np.ndarray, tol: float = 1e-9) -> MinimalPart:
    """Remove the memory modes that are unobservable from, or uncontrollable by, the plant.

    ``at`` is A in scaled coordinates (plant states first).  Step 1: the unobservable
    memory subspace N1 (:func:`_unobservable_memory`) is A-invariant with A_PM N1 = 0, so
    in coordinates (plant, N1⊥, N1) A is block lower triangular; keep N1⊥.  Step 2: on
    the remainder, the controllable memory subspace R (:func:`_controllable_memory`) is
    invariant and contains the range of A_MP, so in (plant, R, R⊥) A is block upper
    triangular; keep R.  The removed blocks' eigenvalues are the neutral modes.
    """
    p = N_PLANT
    m = at.shape[0] - p
    if m == 0:
        return MinimalPart(at.copy(), np.zeros((0, 0)), np.zeros(0, dtype=complex))
    neutral: list[complex] = []
    n1 = _unobservable_memory(at, tol)
    if n1.shape[1]:
        neutral += list(np.linalg.eigvals(n1.T @ at[p:, p:] @ n1))
        q1 = _orth(np.eye(m) - n1 @ n1.T, 0.5)[0]
    else:
        q1 = np.eye(m)
    a1 = _reduce(at, q1)
    q = q1
    if q1.shape[1]:
        r = _controllable_memory(a1, tol)
        if r.shape[1] < q1.shape[1]:
            n2 = _orth(np.eye(q1.shape[1]) - r @ r.T, 0.5)[0]
            neutral += list(np.linalg.eigvals(n2.T @ a1[p:, p:] @ n2))
        q = q1 @ r
    return MinimalPart(_reduce(at, q), q, np.asarray(neutral, dtype=complex))


# ------------------------------------------------------------ certificate


def operating_forces_of(scenario: Scenario = Scenario(),
                        nominal: PlantParameters = PAPER_PARAMETERS) -> tuple[float, float, float]:
    """(min, mid, max) of the scenario's sampled reference force [N], rounded to 1 mN."""
    fr = reference_signal(scenario, sample_times(scenario.duration_s, nominal.sample_period_s))[0]
    lo, hi = float(fr.min()), float(fr.max())
    return tuple(round(v, 3) + 0.0 for v in (lo, 0.5 * (lo + hi), hi))


def uncertainty_vertices(nominal: PlantParameters = PAPER_PARAMETERS,
                         uncertainty: Mapping[str, tuple[float, float]] = DEFAULT_UNCERTAINTY,
                         include_nominal: bool = True) -> list[tuple[str, PlantParameters]]:
    """(label, true plant) for the 2^k corners of the multiplicative box (+ nominal)."""
    out = [("nominal", nominal)] if include_nominal else []
    names = list(uncertainty)
    for corner in itertools.product(*(uncertainty[n] for n in names)):
        label = ",".join(f"{_SHORT.get(n, n)}*{f:g}" for n, f in zip(names, corner))
        out.append((label, nominal.scaled(**dict(zip(names, corner)))))
    return out


@dataclass(frozen=True)
class OperatingPointResult:
    """One (true plant, operating force) point of the certificate."""

    vertex: str
    force_N: float
    spectral_radius: float            # of the minimal part
    spectral_radius_full: float       # of the whole A (neutral modes included)
    neutral_modes: tuple[tuple[float, float], ...]   # removed eigenvalues (re, im)
    minimal_order: int
    u_cmd_V: float
    saturated: bool
    equilibrium_residual: float
    converged: bool
    group: int                        # LMI group (shared minimal memory subspace)
    jacobian_in_range: bool = True    # scaled A finite and <= A_LIMIT (else not linearisable)


@dataclass(frozen=True)
class SampledDataCertificate:
    """Sampled-data certificate of one gain set (module docstring).

    ``certified``: every point converged to an unsaturated equilibrium and every minimal
    spectral radius is < 1 − tol — local exponential stability of the sampled loop for
    each of these (fixed) plants at each operating force.  ``lmi_certified``: in
    addition one common quadratic Lyapunov function per group (verified ρ < 1): the
    stronger statement that also holds while the plant/operating point changes
    arbitrarily among the points (None: not requested or skipped).  Lightly damped loops
    (e.g. a PI that leaves the hydraulic–mechanical resonance to the plant's own
    damping) are typically stable at every vertex yet have no common P: the LMI is
    conservative, so it is reported separately.

    ``spectral_radii`` lists (vertex label, F0 [N], ρ); ``worst`` the (vertex, F0) of the
    largest ρ; ``rho_lmi`` the verified contraction rate of the common P (max over groups;
    None if not solved or infeasible); ``neutral_modes`` the largest number of removed
    modes at a point; ``solve_time_s`` the LMI wall time (all solves).
    """

    certified: bool
    spectral_radius_max: float
    spectral_radii: tuple[tuple[str, float, float], ...]
    worst: tuple[str, float]
    rho_lmi: float | None
    neutral_modes: int
    lmi_status: str
    solve_time_s: float
    notes: str
    lmi_certified: bool | None = None
    points: tuple[OperatingPointResult, ...] = field(default=(), repr=False)
    #: why not certified, the most basic failure first (non-finite Jacobian, no
    #: equilibrium, saturated command, spectral radius); "" when certified
    reason: str = ""

    def to_dict(self) -> dict:
        d = asdict(self)
        d["spectral_radii"] = [{"vertex": v, "force_N": f, "rho": r} for v, f, r in self.spectral_radii]
        d["worst"] = {"vertex": self.worst[0], "force_N": self.worst[1]}
        d["points"] = [asdict(p) for p in self.points]
        return d


def _solve_common_lyapunov(mats: list[np.ndarray], rho_lo: float, rho: float | None,
                           cond_max: float = 1e9, max_solves: int = 10
                           ) -> tuple[float | None, str, float, int]:
    """Common P for ``mats`` (already balanced).  Returns (verified ρ or None, status,
    time [s], solves).  ``rho`` given: one test at that ρ; else bisection of 1 − ρ
    (log scale) between the spectral bound ``rho_lo`` and 1."""
    import cvxpy as cp

    n = mats[0].shape[0]
    P = cp.Variable((n, n), symmetric=True)
    t = cp.Variable()
    r2 = cp.Parameter(nonneg=True)
    cons = [P >> np.eye(n), t * np.eye(n) - P >> 0, t <= cond_max]
    for a in mats:
        m = r2 * P - a.T @ P @ a
        cons.append(0.5 * (m + m.T) >> 0)
    prob = cp.Problem(cp.Minimize(t), cons)
    elapsed, solves = 0.0, 0
    best: float | None = None
    last = "unsolved"

    def attempt(r: float) -> float | None:
        nonlocal elapsed, solves, last
        r2.value = r * r
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                prob.solve(solver=cp.CLARABEL)
            last = str(prob.status)
        except (cp.error.SolverError, ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
            last = f"solver_error: {type(exc).__name__}"
        elapsed += time.perf_counter() - t0
        solves += 1
        if P.value is None or last not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            return None
        return _verified_rho(0.5 * (P.value + P.value.T), mats)

    if rho is not None:
        best = attempt(rho)
        return best, last, elapsed, solves
    gap_hi = 1.0 - rho_lo                     # ρ = rho_lo: the most one can hope for
    gap_fail = gap_hi * 1.0000001             # smallest gap known infeasible (none yet)
    gap = 0.5 * gap_hi
    gap_ok = None
    while solves < max_solves:
        got = attempt(1.0 - gap)
        if got is not None and got < 1.0:
            best = got if best is None else min(best, got)
            gap_ok = max(gap, 1.0 - got)
            if gap_fail / gap_ok < 1.05:
                break
            gap = math.sqrt(gap_ok * gap_fail)
        else:
            gap_fail = gap
            if gap_ok is None:
                gap = gap * 0.05
                if gap < 1e-9 * gap_hi:
                    break
            else:
                gap = math.sqrt(gap_ok * gap_fail)
                if gap_fail / gap_ok < 1.05:
                    break
    status = "optimal" if best is not None else last
    return best, status, elapsed, solves


def _verified_rho(P: np.ndarray, mats: list[np.ndarray]) -> float | None:
    """max_i √λ_max(L⁻¹ A_iᵀ P A_i L⁻ᵀ), P = L Lᵀ — exact contraction rate of V = ξᵀPξ."""
    try:
        L = np.linalg.cholesky(P)
    except np.linalg.LinAlgError:
        return None
    Li = np.linalg.inv(L)
    worst = 0.0
    for a in mats:
        m = Li @ a.T @ P @ a @ Li.T
        worst = max(worst, float(np.linalg.eigvalsh(0.5 * (m + m.T))[-1]))
    return math.sqrt(max(worst, 0.0))


def _balance(mats: list[np.ndarray]) -> list[np.ndarray]:
    from scipy.linalg import matrix_balance

    _, (s, _) = matrix_balance(sum(np.abs(a) for a in mats), permute=False, separate=True)
    return [a / s[:, None] * s[None, :] for a in mats]


def sampled_data_certificate(controller: str | ControllerSpec, gains: Mapping[str, float],
                             options: Mapping[str, str] | None = None,
                             nominal: PlantParameters = PAPER_PARAMETERS, *,
                             scenario: Scenario = Scenario(),
                             operating_forces: Sequence[float] | None = None,
                             uncertainty: Mapping[str, tuple[float, float]] = DEFAULT_UNCERTAINTY,
                             include_nominal: bool = True,
                             plants: Sequence[tuple[str, PlantParameters]] | None = None,
                             n_sub: int = 10, lmi: bool = True, rho: float | None = None,
                             tol: float = 1e-9) -> SampledDataCertificate:
    """Sampled-data certificate of one gain set over vertices × operating forces.

    Parameters
    ----------
    controller, gains, options, nominal : as for :func:`one_sample_map`.
    scenario : its reference gives the default operating forces (min, mid, max).
    operating_forces : F0 values [N] (overrides ``scenario``).
    uncertainty, include_nominal : the parameter box (factor bounds) whose vertices are
        the true plants, plus the nominal plant.
    plants : explicit (label, true plant) list instead of the box.
    n_sub : RK4 substeps per sample.
    lmi : also search a common quadratic Lyapunov function.
    rho : test the LMI at this ρ only (e.g. 0.999) instead of bisecting for the smallest.
    tol : rank tolerance of the minimal-part decomposition and margin on ρ < 1.

    Cost: spectral part ≈ 1 ms per point (17 × 3 points ≈ 50 ms; the first call per
    controller/option builds the CasADi map, ≈ 0.5–1 s, and numba compiles the Python
    entry points once per machine); the LMI ≈ 0.1–0.5 s more.
    """
    spec, full, forces, vertices, scale = _certificate_setup(
        controller, gains, nominal, scenario, operating_forces, uncertainty, include_nominal, plants)
    lin_gains = linearisation_gains(spec, full)
    results: list[tuple[str, float, Linearisation, MinimalPart, float]] = []
    with np.errstate(all="ignore"):
        for label, true_plant in vertices:
            m_lin = one_sample_map(spec, lin_gains, options, true_plant, nominal, n_sub)
            m_real = one_sample_map(spec, full, options, true_plant, nominal, n_sub)
            for f0 in forces:
                lin = linearise(m_lin, f0, scale, tol=tol)
                ucmd = m_real.command(lin.state, f0)
                lin = Linearisation(lin.A, lin.state, lin.scale, lin.force_N, ucmd,
                                    bool(not math.isfinite(ucmd) or abs(ucmd) >= nominal.valve_max_input_V),
                                    lin.residual, lin.converged, lin.state_names)
                results.append((label, f0, lin) + _minimal(lin.scaled_A, tol))
    return _assemble(spec, full, vertices, forces, results, lmi=lmi, rho=rho, tol=tol)


#: gains above this multiple of their default search bound are outside the numerically
#: meaningful range: products such as γ4·ẋ_p·z3 turn the round-off of the equilibrium
#: (ẋ_p, z3 ≈ 1e-16 of their scale) into O(1) Jacobian entries, so two exact methods disagree
GAIN_RANGE_FACTOR = 1e12


def gains_beyond_numeric_range(controller: str | ControllerSpec, gains: Mapping[str, float]) -> str:
    """'' or the reason why a gain set is not certifiable on numerical grounds (a gain
    above ``GAIN_RANGE_FACTOR`` × its default search bound)."""
    spec = _spec(controller)
    for gs in spec.gains:
        v = float(gains.get(gs.name, 0.0) or 0.0)
        if v > GAIN_RANGE_FACTOR * gs.high:
            return (f"gain {gs.name}={v:g} beyond the numerically meaningful range "
                    f"(> {GAIN_RANGE_FACTOR:g} x its search bound {gs.high:g})")
    return ""


def _certificate_setup(controller, gains, nominal, scenario, operating_forces, uncertainty,
                       include_nominal, plants):
    """(spec, resolved gains, operating forces, (label, plant) list, state scales)."""
    spec = _spec(controller)
    full = spec.resolve(None, gains)
    forces = (tuple(float(f) for f in operating_forces) if operating_forces is not None
              else operating_forces_of(scenario, nominal))
    if not forces:
        raise ValueError("operating_forces is empty")
    vertices = list(plants) if plants is not None else uncertainty_vertices(nominal, uncertainty,
                                                                            include_nominal)
    scale = state_scales(spec, full, nominal, max(1e3, max(abs(f) for f in forces)))
    return spec, full, forces, vertices, scale


def _minimal(at: np.ndarray, tol: float) -> tuple[MinimalPart, float]:
    """Minimal part and full spectral radius of one scaled A; a Jacobian that is
    non-finite or beyond ``A_LIMIT`` never reaches LAPACK (ρ = inf)."""
    if not jacobian_in_range(at):
        return MinimalPart(at, np.eye(at.shape[0] - N_PLANT), np.zeros(0, dtype=complex)), math.inf
    return minimal_part(at, tol), float(np.max(np.abs(np.linalg.eigvals(at))))


def _assemble(spec: ControllerSpec, full: Mapping[str, float], vertices, forces,
              results: list[tuple[str, float, Linearisation, MinimalPart, float]], *,
              lmi: bool, rho: float | None, tol: float) -> SampledDataCertificate:
    """The certificate of one gain set from its linearised points (groups, notes, LMI)."""
    notes: list[str] = []
    if spec.name == "rasmc" and full.get("phi", 0.0) == 0.0 and full["beta"] > 0:
        notes.append(f"relay h*beta*sgn(sigma) (beta={full['beta']:g}) dropped at sigma=0 "
                     "(zero derivative off the surface); its chattering is not covered")
    if spec.name == "abc" and full["F3"] > 0:
        notes.append(f"relay F3*sgn(z3) (F3={full['F3']:g}) dropped at z3=0")

    # groups: points sharing the minimal memory subspace get one common P
    groups: list[tuple[np.ndarray, list[int]]] = []
    gid = []
    for i, (_, _, _, mp, _) in enumerate(results):
        for k, (proj, members) in enumerate(groups):
            if proj.shape == mp.projector.shape and np.allclose(proj, mp.projector, atol=1e-6):
                members.append(i)
                gid.append(k)
                break
        else:
            groups.append((mp.projector, [i]))
            gid.append(len(groups) - 1)

    points = []
    for i, (label, f0, lin, mp, rho_full) in enumerate(results):
        ev = np.linalg.eigvals(mp.A_min) if jacobian_in_range(mp.A_min) else np.array([np.inf])
        rho_min = float(np.max(np.abs(ev))) if ev.size else 0.0
        points.append(OperatingPointResult(
            vertex=label, force_N=f0, spectral_radius=rho_min, spectral_radius_full=rho_full,
            neutral_modes=tuple((float(z.real), float(z.imag)) for z in mp.neutral),
            minimal_order=int(mp.A_min.shape[0]), u_cmd_V=lin.u_cmd_V, saturated=lin.saturated,
            equilibrium_residual=lin.residual, converged=lin.converged, group=gid[i],
            jacobian_in_range=bool(jacobian_in_range(lin.scaled_A))))
    radii = tuple((p.vertex, p.force_N, p.spectral_radius) for p in points)
    iworst = int(np.argmax([p.spectral_radius for p in points]))
    rho_max = points[iworst].spectral_radius
    worst = (points[iworst].vertex, points[iworst].force_N)
    certified = rho_max < 1.0 - tol
    if rho_max >= 1.0 - tol:
        notes.append(f"spectral radius {rho_max:.6g} >= 1 at vertex {worst[0]}, F0={worst[1]:g} N")
    sat = [p for p in points if p.saturated]
    if sat:
        certified = False
        notes.append(f"command saturated at {len(sat)} operating point(s), e.g. {sat[0].vertex}, "
                     f"F0={sat[0].force_N:g} N (u_cmd={sat[0].u_cmd_V:.4g} V): not linearisable")
    wild = [p for p in points if not p.jacobian_in_range]
    if wild:
        certified = False
        notes.append(f"non-finite or out-of-range Jacobian (scaled entry > {A_LIMIT:g} or not a "
                     f"number) at {len(wild)} point(s), e.g. {wild[0].vertex}, F0={wild[0].force_N:g} N")
    bad = [p for p in points if not p.converged and p.jacobian_in_range]
    if bad:
        certified = False
        notes.append(f"no equilibrium found in {MAX_NEWTON} Newton iterations at {len(bad)} "
                     f"point(s), e.g. {bad[0].vertex}, "
                     f"F0={bad[0].force_N:g} N (scaled residual {bad[0].equilibrium_residual:.3g})")
    n_pts = len(points)
    huge = gains_beyond_numeric_range(spec, full)
    if huge:
        certified = False
        notes.append(huge)
    reason = ("" if certified else
              huge if huge else
              f"non-finite Jacobian (or scaled entry > {A_LIMIT:g}) at {len(wild)} of {n_pts} "
              "points" if wild else
              f"equilibrium not found in {MAX_NEWTON} Newton iterations at {len(bad)} of {n_pts} "
              "points" if bad else
              f"command saturated at {len(sat)} of {n_pts} points" if sat else
              f"spectral radius {rho_max:.6g} >= 1 at {worst[0]}, F0={worst[1]:g} N")
    off = max(abs(p.u_cmd_V) for p in points)
    neutral = max(len(p.neutral_modes) for p in points)
    if neutral:
        vals = sorted({(round(re, 12), round(im, 12)) for p in points for re, im in p.neutral_modes})
        notes.append(f"removed {neutral} neutral memory mode(s) (max per point); eigenvalues "
                     + ", ".join(f"{re:.12g}" + (f"{im:+.3g}j" if im else "") for re, im in vals[:6]))
    if len(groups) > 1:
        notes.append(f"{len(groups)} LMI groups (minimal memory subspace differs between points, "
                     "e.g. a parameter estimate decoupled at P_L = 0): one common P per group")

    rho_lmi: float | None = None
    lmi_ok: bool | None = None
    status = "not requested"
    solve_time = 0.0
    if lmi and rho_max < 1.0 - tol and np.isfinite(rho_max):
        verified, statuses = [], []
        for _, members in groups:
            mats = _balance([results[i][3].A_min for i in members])
            lo = max(points[i].spectral_radius for i in members)
            r, st, dt, _ = _solve_common_lyapunov(mats, lo, rho)
            solve_time += dt
            statuses.append(st)
            verified.append(r)
        if all(r is not None and r < 1.0 - tol for r in verified):
            rho_lmi = max(verified)                       # type: ignore[arg-type]
            status = "optimal"
            lmi_ok = bool(certified)
            if rho is not None and rho_lmi > rho * (1 + 1e-6):
                notes.append(f"LMI at rho={rho:g}: verified rate {rho_lmi:.6g}")
        else:
            status = next((s for r, s in zip(verified, statuses) if r is None or r >= 1.0 - tol),
                          "infeasible")
            if status == "optimal":
                status = "infeasible"
            lmi_ok = False
            notes.append("no common quadratic Lyapunov function found"
                         + (f" at rho={rho:g}" if rho is not None else " for any rho < 1"))
    elif lmi:
        status = "skipped: spectral radius >= 1"
        lmi_ok = False
    if not lmi:
        notes.append("LMI not requested: spectral-radius test only")
    notes.append(f"{len(vertices)} plants x {len(forces)} operating forces "
                 f"({', '.join(f'{f:g}' for f in forces)} N); max |u_cmd| at rest {off:.3g} V")
    return SampledDataCertificate(
        certified=bool(certified), spectral_radius_max=float(rho_max), spectral_radii=radii,
        worst=worst, rho_lmi=rho_lmi, neutral_modes=int(neutral), lmi_status=status,
        solve_time_s=float(solve_time), notes="; ".join(notes), lmi_certified=lmi_ok,
        points=tuple(points), reason=reason)


def certificate_points(controller: str | ControllerSpec, gains: Sequence[Mapping[str, float]],
                       options: Mapping[str, str] | None = None,
                       nominal: PlantParameters = PAPER_PARAMETERS, *, full_radius: bool = True,
                       scenario: Scenario = Scenario(),
                       operating_forces: Sequence[float] | None = None,
                       uncertainty: Mapping[str, tuple[float, float]] = DEFAULT_UNCERTAINTY,
                       include_nominal: bool = True,
                       plants: Sequence[tuple[str, PlantParameters]] | None = None,
                       n_sub: int = 10, tol: float = 1e-9) -> dict:
    """Every gain set × true plant × operating force linearised in one batched pass
    (:mod:`ehfls_tune.stability.batch`).

    Returns a dict: ``vertices`` (labels), ``forces`` [N]; arrays of shape (S, V, F):
    ``rho`` (minimal part), ``rho_full`` (whole A; NaN unless ``full_radius``), ``neutral`` (removed modes), ``u_cmd`` [V] (real
    gains), ``saturated``, ``converged``, ``in_range`` (Jacobian finite and ≤ A_LIMIT),
    ``residual``, ``iterations``; (S, V, F, n): ``state``, ``scale``; (S, V, F, n, n):
    ``A`` (SI units).
    """
    from .batch import linearise_points, map_and_jacobian, minimal_radii

    if isinstance(gains, Mapping):
        gains = [gains]
    spec = _spec(controller)
    if int(n_sub) < 1:
        raise ValueError(f"n_sub={n_sub}; allowed: integers >= 1")
    if not gains:
        raise ValueError("no gain sets")
    _, _, forces, vertices, _ = _certificate_setup(spec, gains[0], nominal, scenario,
                                                   operating_forces, uncertainty, include_nominal,
                                                   plants)
    resolved = [spec.resolve(None, g) for g in gains]
    f_scale = max(1e3, max(abs(f) for f in forces))
    S, V, F = len(resolved), len(vertices), len(forces)
    n = N_PLANT + len(MEMORY_NAMES[spec.kind])
    lin_sets = [linearisation_gains(spec, g) for g in resolved]
    full = spec.matrix(np.array([list(g.values()) for g in resolved]), options)
    lin = spec.matrix(np.array([list(g.values()) for g in lin_sets]), options)
    true = np.stack([p.vector() for _, p in vertices])
    g_full, g_lin = np.repeat(full, V * F, axis=0), np.repeat(lin, V * F, axis=0)
    scale = np.repeat(np.stack([state_scales(spec, g, nominal, f_scale) for g in resolved]),
                      V * F, axis=0)
    t = np.tile(np.repeat(true, F, axis=0), (S, 1))
    f0 = np.tile(np.asarray(forces, dtype=float), S * V)
    nom = nominal.vector()
    with np.errstate(all="ignore"):
        pts = linearise_points(spec.kind, g_lin, nom, t, f0, scale, int(n_sub), tol, MAX_NEWTON)
        _, _, ucmd = map_and_jacobian(spec.kind, pts["state"], f0, g_full, nom, t, int(n_sub),
                                      scale, np.zeros(f0.size, dtype=bool))
        at = pts["A"] / scale[:, :, None] * scale[:, None, :]
    ok = pts["in_range"]
    m = n - N_PLANT
    rho, rho_full = np.full(f0.size, np.inf), np.full(f0.size, np.inf)
    neutral = np.zeros(f0.size, dtype=int)
    proj = np.full((f0.size, m, m), np.nan)
    mr = minimal_radii(at[ok], tol, full_radius,
                       {k: pts[k][ok] for k in ("unobservable", "controllable", "have")})
    rho[ok], rho_full[ok], neutral[ok], proj[ok] = mr["rho"], mr["rho_full"], mr["neutral"], mr["projector"]
    shape = (S, V, F)
    out = dict(vertices=[v for v, _ in vertices], forces=tuple(forces),
               rho=rho.reshape(shape), rho_full=rho_full.reshape(shape),
               neutral=neutral.reshape(shape), u_cmd=ucmd.reshape(shape),
               saturated=(~np.isfinite(ucmd) | (np.abs(ucmd) >= nominal.valve_max_input_V)).reshape(shape),
               converged=pts["converged"].reshape(shape), in_range=ok.reshape(shape),
               residual=pts["residual"].reshape(shape), iterations=pts["iterations"].reshape(shape),
               state=pts["state"].reshape(shape + (n,)), scale=scale.reshape(shape + (n,)),
               A=pts["A"].reshape(shape + (n, n)), projector=proj.reshape(shape + (m, m)))
    return out


def sampled_data_certificates(controller: str | ControllerSpec,
                              gains: Sequence[Mapping[str, float]],
                              options: Mapping[str, str] | None = None,
                              nominal: PlantParameters = PAPER_PARAMETERS, *,
                              lmi: bool = True, rho: float | None = None, tol: float = 1e-9,
                              **kwargs) -> list[SampledDataCertificate]:
    """:func:`sampled_data_certificate` of many gain sets, the equilibria and Jacobians of
    all points computed in one batched pass (:func:`certificate_points`; ``kwargs``:
    ``scenario``, ``operating_forces``, ``uncertainty``, ``include_nominal``, ``plants``,
    ``n_sub``).  The minimal parts (with their bases, for notes and the LMI) are then
    taken per point."""
    if isinstance(gains, Mapping):
        gains = [gains]
    spec = _spec(controller)
    pts = certificate_points(spec, gains, options, nominal, tol=tol, **kwargs)
    vertices = pts["vertices"]
    names = PLANT_NAMES + MEMORY_NAMES[spec.kind]
    out = []
    for s, g in enumerate(gains):
        full = spec.resolve(None, g)
        results = []
        for v, label in enumerate(vertices):
            for k, f0 in enumerate(pts["forces"]):
                lin = Linearisation(pts["A"][s, v, k], pts["state"][s, v, k], pts["scale"][s, v, k],
                                    float(f0), float(pts["u_cmd"][s, v, k]),
                                    bool(pts["saturated"][s, v, k]), float(pts["residual"][s, v, k]),
                                    bool(pts["converged"][s, v, k]), names)
                with np.errstate(all="ignore"):
                    results.append((label, float(f0), lin) + _minimal(lin.scaled_A, tol))
        out.append(_assemble(spec, full, vertices, pts["forces"], results, lmi=lmi, rho=rho, tol=tol))
    return out


def certificate_constraint(controller: str | ControllerSpec, gains: Sequence[Mapping[str, float]],
                           options: Mapping[str, str] | None = None,
                           nominal: PlantParameters = PAPER_PARAMETERS, *,
                           margin: float = 1e-9, lmi: bool = False, reference: bool = False,
                           **kwargs) -> np.ndarray:
    """Constraint values g (n,) for a list of gain sets, g ≤ 0 feasible.

    g = spectral_radius_max − 1 + ``margin`` (worst point of the certificate); g = +1 if
    an operating point is saturated, has no equilibrium or no finite Jacobian, or
    (``lmi=True``) no common Lyapunov function is found.  All gain sets × 17 plants ×
    3 forces are linearised in one batched pass (:func:`certificate_points`, ≈ 1–2 ms
    per gain set at batch 64; the LMI, if asked for, is solved per gain set);
    ``reference=True`` loops over :func:`sampled_data_certificate` instead (CasADi, ≈ 0.1 s
    per gain set).  Keyword arguments go to the certificate (operating forces, plants, …).
    """
    if isinstance(gains, Mapping):
        gains = [gains]
    if len(gains) == 0:
        return np.empty(0)
    if reference:
        return np.array([_constraint_value(_reference_or_none(controller, g, options, nominal,
                                                              lmi, kwargs), margin, lmi,
                                           bool(gains_beyond_numeric_range(controller, g)))
                         for g in gains])
    if lmi:
        certs = sampled_data_certificates(controller, gains, options, nominal, lmi=True, **kwargs)
        return np.array([_constraint_value(c, margin, lmi,
                                           bool(gains_beyond_numeric_range(controller, g)))
                         for c, g in zip(certs, gains)])
    pts = certificate_points(controller, gains, options, nominal, full_radius=False, **kwargs)
    with np.errstate(all="ignore"):
        value = np.max(pts["rho"], axis=(1, 2)) - 1.0 + margin
    bad = np.any(pts["saturated"] | ~pts["converged"] | ~pts["in_range"], axis=(1, 2))
    bad |= np.array([bool(gains_beyond_numeric_range(controller, g)) for g in gains])
    value = np.where(np.isfinite(value), value, 1.0)
    return np.where(bad, np.maximum(value, 1.0), value)


def _reference_or_none(controller, g, options, nominal, lmi, kwargs):
    try:
        with np.errstate(all="ignore"):
            return sampled_data_certificate(controller, g, options, nominal, lmi=lmi, **kwargs)
    except (np.linalg.LinAlgError, ArithmeticError, ValueError):
        return None          # not certifiable, never a crash


def _constraint_value(cert: SampledDataCertificate | None, margin: float, lmi: bool,
                      huge: bool = False) -> float:
    if cert is None:
        return 1.0
    value = cert.spectral_radius_max - 1.0 + margin
    if not math.isfinite(value):
        value = 1.0
    if any(p.saturated or not p.converged or not p.jacobian_in_range for p in cert.points):
        value = max(value, 1.0)
    if lmi and not cert.lmi_certified:
        value = max(value, 1.0)
    if huge:                              # a gain beyond the numerical range
        value = max(value, 1.0)
    return float(value)
