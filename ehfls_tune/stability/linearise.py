"""Operating points of the one-sample map and the loop linearised there (docs/model.md §5).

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
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..control import ControllerSpec, get_controller
from ..model.parameters import PAPER_PARAMETERS, UMAX, PlantParameters
from .batch import initial_guess
from .batch_map import jacobian_in_range
from .minimal import controllable_memory, unobservable_memory
from .sample_map import N_PLANT, OneSampleMap, jacobian_fn, resolved_gains

__all__ = ["Linearisation", "linearise", "linearisation_gains", "state_scales", "MAX_NEWTON"]


#: hard cap on Newton iterations per operating point (bounded work for any gains)
MAX_NEWTON = 30


def linearisation_gains(controller: str | ControllerSpec, gains: Mapping[str, float]) -> dict[str, float]:
    """Gains with the controller's relay terms dropped (``Controller.relays``; module
    docstring): e.g. RASMC β = 0 when φ = 0, ABC F3 = 0.  They change neither A nor (away
    from the switching surface) the map."""
    spec = get_controller(controller)
    return spec.without_relays(resolved_gains(spec, gains))


def state_scales(
    controller: str | ControllerSpec,
    gains: Mapping[str, float],
    nominal: PlantParameters = PAPER_PARAMETERS,
    force_scale_N: float = 1e4,
) -> np.ndarray:
    """Typical magnitudes of ξ (diagonal state scaling).

    F: ``force_scale_N``; P_L: F/A_p; ẋ_p: Q_r/A_p (no-load valve velocity); the memory
    states: the controller's ``memory_scales`` (PI Σe: u_max/K_I; ABC θ̂i: their nominal
    values; RASMC Υ̂i: κ0·Q_r/|κi|, a full-scale valve flow in σ' units).
    """
    spec = get_controller(controller)
    g = resolved_gains(spec, gains)
    ap = nominal.piston_area_m2
    s = [force_scale_N, nominal.rated_flow_m3_per_s / ap, force_scale_N / ap]
    s += spec.scales(g, nominal, force_scale_N)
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
    return initial_guess(
        spec,
        np.array([float(f0)]),
        np.asarray(m.true)[None, :],
        np.asarray(m.nominal),
        np.asarray(m.gains)[None, :],
    )[0]


def linearise(
    m: OneSampleMap,
    force_N: float,
    scale: np.ndarray | None = None,
    *,
    tol: float = 1e-9,
    max_iter: int = MAX_NEWTON,
) -> Linearisation:
    """Operating point (fixed point of the map, module docstring) and A at it.

    ``m`` should be built with :func:`linearisation_gains` (relays dropped); the valve
    command is evaluated with ``m``'s gains.  ``scale`` defaults to :func:`state_scales`.
    """
    spec = get_controller(m.controller)
    if scale is None:
        ng = len(spec.gains)
        scale = state_scales(
            spec, dict(zip(spec.gain_names, m.gains[:ng])), m.nominal_params, max(abs(force_N), 1e3)
        )
    scale = np.asarray(scale, dtype=float)
    jac = jacobian_fn(m)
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
            break  # non-finite or > A_LIMIT: no LAPACK on it
        jm = at - np.eye(n)
        cols = np.eye(n)
        if m_mem:
            # rows: drop the unobservable memory drift (never reaches the plant)
            unobs = unobservable_memory(at, tol)
            proj = np.eye(n)
            proj[N_PLANT:, N_PLANT:] -= unobs @ unobs.T
            r, jm = proj @ r, proj @ jm
            # columns: memory moves only within its controllable subspace (the rest keeps
            # the value it has — the engine's initial value or the reachable one)
            ctrb = controllable_memory(at, tol)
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
    return Linearisation(
        A=a,
        state=xi,
        scale=scale,
        force_N=float(force_N),
        u_cmd_V=ucmd,
        saturated=bool(not math.isfinite(ucmd) or abs(ucmd) >= umax),
        residual=residual,
        converged=converged,
        state_names=m.state_names,
    )
