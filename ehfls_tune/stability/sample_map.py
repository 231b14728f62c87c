"""The engine's one-sample closed-loop map ξ_k ↦ ξ_{k+1} and its CasADi Jacobian (docs/model.md §5).

The Q-matrix argument of the paper (eq. 49–51) is continuous-time.  Here the loop is
checked as it is actually run by the engine (:mod:`ehfls_tune.sim.engine`): per sample,
measure (ideal sensors, no delay) → control law → flow-to-voltage → (non-finite → 0) →
clip → ``n_sub`` RK4 substeps with u and x_c held.  ``tests/stability/test_sampled_data.py``
checks that the map reproduces the engine's traces sample by sample.

The closed-loop state is ξ = (F [N], ẋ_p [m/s], P_L [Pa], controller memory) with
memory = Σe [N] (PI), (θ̂2, θ̂4, θ̂5) (ABC) or (Υ̂1, Υ̂2, Υ̂3) (RASMC).
:func:`one_sample_map` returns ξ_k ↦ ξ_{k+1} built from the *compiled* equation
functions (the engine's), so it is the real map.  The same code (:func:`~ehfls_tune.sim.sample.closed_loop_sample`) is
re-run with the :func:`ehfls_tune.model.symbolic.symbolic` versions of those functions on
CasADi symbols to obtain the Jacobian A = ∂ξ_{k+1}/∂ξ_k by algorithmic differentiation —
an independent method from the finite differences the tests compare it with.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..control import ControllerSpec, get_controller
from ..model.parameters import N_PARAMS, PAPER_PARAMETERS, PlantParameters
from ..model.parameters import UMAX as UMAX_INDEX
from ..sim.sample import closed_loop_sample

__all__ = ["OneSampleMap", "one_sample_map", "MEMORY_NAMES", "PLANT_NAMES", "N_PLANT"]


class _MemoryNames(Mapping):
    """Controller name → names of its memory states (from the controller objects)."""

    def __getitem__(self, name):
        return get_controller(name).memory_names

    def __iter__(self):
        from ..control import CONTROLLERS

        return iter(CONTROLLERS)

    def __len__(self):
        from ..control import CONTROLLERS

        return len(CONTROLLERS)


#: names of the memory states per controller (``Controller.memory``)
MEMORY_NAMES: Mapping[str, tuple[str, ...]] = _MemoryNames()
PLANT_NAMES = ("force_N", "piston_velocity_m_s", "load_pressure_Pa")
N_PLANT = 3


def _numba(func):
    """The compiled backend: the registered functions as they are."""
    return func


def resolved_gains(spec: ControllerSpec, gains: Mapping[str, float]) -> Mapping[str, float]:
    """``gains`` if already a resolved dict of this spec (its names in order, finite floats
    ≥ 0), else ``spec.resolve`` (validation) — batches resolve each gain set once."""
    if (
        type(gains) is dict
        and tuple(gains) == spec.gain_names
        and all(type(v) is float and 0.0 <= v < math.inf for v in gains.values())
    ):
        return gains
    return spec.resolve(None, gains)


@dataclass(frozen=True)
class OneSampleMap:
    """ξ_k ↦ ξ_{k+1} of the engine's closed loop for one gain set and one true plant.

    Call ``m(xi, fr, dfr=0, ddfr=0, dddfr=0, xd=0, vd=0, xc=0)`` with ξ = (F, ẋ_p, P_L,
    memory...) [SI]; reference F_r and derivatives and the disturbance actuator state/command
    at t_k.  Returns ξ_{k+1} (the disturbance actuator is integrated but not returned).
    Runs the compiled (numba) equation functions.
    """

    controller: str
    gains: tuple[float, ...]  # engine gain vector (gains, option codes, numeric options)
    nominal_params: PlantParameters  # the controller's parameters
    plant: PlantParameters  # the true plant
    n_sub: int = 10
    nominal: tuple[float, ...] = field(init=False, repr=False)  # parameter vectors
    true: tuple[float, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "nominal", tuple(map(float, self.nominal_params.vector())))
        object.__setattr__(self, "true", tuple(map(float, self.plant.vector())))

    @property
    def state_names(self) -> tuple[str, ...]:
        return PLANT_NAMES + get_controller(self.controller).memory_names

    @property
    def n_states(self) -> int:
        return N_PLANT + get_controller(self.controller).n_memory

    def step(
        self,
        xi: Sequence[float],
        fr: float,
        dfr: float = 0.0,
        ddfr: float = 0.0,
        dddfr: float = 0.0,
        xd: float = 0.0,
        vd: float = 0.0,
        xc: float = 0.0,
    ) -> tuple[np.ndarray, float]:
        """(ξ_{k+1}, u_cmd [V] before the clip)."""
        xi = [float(v) for v in xi]
        if len(xi) != self.n_states:
            raise ValueError(
                f"state has {len(xi)} entries; {self.controller} needs "
                f"{self.n_states}: {', '.join(self.state_names)}"
            )
        out, ucmd = closed_loop_sample(
            get_controller(self.controller),
            _numba,
            xi,
            (float(fr), float(dfr), float(ddfr), float(dddfr)),
            self.gains,
            self.nominal,
            self.true,
            self.n_sub,
            (float(xd), float(vd), float(xc)),
        )
        return np.array([float(v) for v in out]), float(ucmd)

    def __call__(
        self,
        xi: Sequence[float],
        fr: float,
        dfr: float = 0.0,
        ddfr: float = 0.0,
        dddfr: float = 0.0,
        xd: float = 0.0,
        vd: float = 0.0,
        xc: float = 0.0,
    ) -> np.ndarray:
        return self.step(xi, fr, dfr, ddfr, dddfr, xd, vd, xc)[0]

    def command(self, xi: Sequence[float], fr: float, **kw: float) -> float:
        """Valve command u_cmd [V] at t_k (before saturation)."""
        return self.step(xi, fr, **kw)[1]


def one_sample_map(
    controller: str | ControllerSpec,
    gains: Mapping[str, float],
    options: Mapping[str, str] | None = None,
    plant: PlantParameters = PAPER_PARAMETERS,
    nominal: PlantParameters = PAPER_PARAMETERS,
    n_sub: int = 10,
) -> OneSampleMap:
    """The engine's one-sample closed-loop map for ``gains`` on the true ``plant``.

    Parameters
    ----------
    controller : ``pi``, ``abc``, ``rasmc`` or a spec.
    gains : complete gain dict (validated by the spec; optional gains may be absent).
    options : controller options (e.g. ``{"scaling": "paper"}`` for ABC).
    plant : the true plant; nominal : the controller's parameters.
    n_sub : RK4 substeps per sample (the engine's default 10).
    """
    spec = get_controller(controller)
    gvec = spec.vector(spec.resolve(None, gains), options)
    if int(n_sub) < 1:
        raise ValueError(f"n_sub={n_sub}; allowed: integers >= 1")
    return OneSampleMap(spec.name, tuple(map(float, gvec)), nominal, plant, int(n_sub))


class SymbolicSample(NamedTuple):
    """CasADi symbols of one sample's inputs and their per-entry lists, as
    :func:`~ehfls_tune.sim.sample.closed_loop_sample` takes them: state ξ, reference (F_r and
    3 derivatives), tuned gains (+ the numeric option ``tail``), nominal and true parameters."""

    xi: object
    ref: object
    gains: object
    nom: object
    true: object
    xi_l: list
    ref_l: list
    g_l: list
    nom_l: list
    true_l: list


def symbolic_sample_inputs(spec, n_gains: int, tail: tuple[float, ...]) -> SymbolicSample:
    """The symbols of :class:`SymbolicSample` for controller ``spec`` (gains symbolic, option
    values ``tail`` numbers)."""
    import casadi as ca

    n = N_PLANT + spec.n_memory
    xi, ref = ca.SX.sym("xi", n), ca.SX.sym("ref", 4)
    gs, nom, true = ca.SX.sym("g", n_gains), ca.SX.sym("nom", N_PARAMS), ca.SX.sym("true", N_PARAMS)
    return SymbolicSample(
        xi,
        ref,
        gs,
        nom,
        true,
        [xi[i] for i in range(n)],
        [ref[i] for i in range(4)],
        [gs[i] for i in range(n_gains)] + list(tail),
        [nom[i] for i in range(N_PARAMS)],
        [true[i] for i in range(N_PARAMS)],
    )


@functools.cache
def _casadi_map(controller: str, n_gains: int, tail: tuple[float, ...], n_sub: int):
    """CasADi Function (ξ, ref[4], gains[n_gains], nominal[N_PARAMS], true[N_PARAMS]) → (ξ⁺, ∂ξ⁺/∂ξ, u_cmd).

    Gains and parameters are symbolic inputs (one Function per controller, option values
    ``tail`` and ``n_sub``); option codes stay numbers (the laws branch on them)."""
    import casadi as ca

    from ..model.symbolic import symbolic

    spec = get_controller(controller)
    sy = symbolic_sample_inputs(spec, n_gains, tail)
    out, ucmd = closed_loop_sample(
        spec, symbolic, sy.xi_l, sy.ref_l, sy.g_l, sy.nom_l, sy.true_l, n_sub, numeric=False
    )
    nxt = ca.vertcat(*out)
    return ca.Function(
        "one_sample_map",
        [sy.xi, sy.ref, sy.gains, sy.nom, sy.true],
        [nxt, ca.jacobian(nxt, sy.xi), ucmd],
        ["xi", "ref", "gains", "nominal", "true"],
        ["xi_next", "A", "u_cmd"],
    )


def jacobian_fn(m: OneSampleMap) -> Callable[[np.ndarray, float], tuple[np.ndarray, np.ndarray]]:
    spec = get_controller(m.controller)
    ng = len(spec.gains)
    fn = _casadi_map(m.controller, ng, tuple(m.gains[ng:]), m.n_sub)
    g = np.asarray(m.gains[:ng])
    nom, true = np.asarray(m.nominal), np.asarray(m.true)

    def jac(xi: np.ndarray, fr: float) -> tuple[np.ndarray, np.ndarray]:
        nxt, a, _ = fn(xi, [fr, 0.0, 0.0, 0.0], g, nom, true)
        return np.asarray(nxt).ravel(), np.asarray(a)

    return jac


@functools.cache
def _casadi_split(controller: str, n_gains: int, tail: tuple[float, ...], n_sub: int):
    """CasADi Function (ξ, ref[4], gains, nominal, true, u) → (B_u, K): the loop broken at
    the valve — B_u = ∂(F, ẋ_p, P_L)⁺/∂u of the plant integrated with u [V] held, K = ∂u/∂ξ
    of the applied (clipped) command (:mod:`~ehfls_tune.stability.delay`)."""
    import casadi as ca

    from ..model.ops import clip
    from ..model.parameters import TS
    from ..model.symbolic import symbolic
    from ..sim.sample import plant_substeps

    spec = get_controller(controller)
    sy = symbolic_sample_inputs(spec, n_gains, tail)
    xi, nom_l, true_l = sy.xi, sy.nom_l, sy.true_l
    u = ca.SX.sym("u")
    _, ucmd = closed_loop_sample(
        spec, symbolic, sy.xi_l, sy.ref_l, sy.g_l, nom_l, true_l, n_sub, numeric=False
    )
    umax = nom_l[UMAX_INDEX]
    applied = symbolic(clip)(ucmd, -umax, umax)
    x1, x2, x3, _, _ = symbolic(plant_substeps)(
        xi[0], xi[1], xi[2], 0.0, 0.0, u, 0.0, n_sub, nom_l[TS] / n_sub, true_l
    )
    plant_next = ca.vertcat(x1, x2, x3)
    return ca.Function(
        "valve_split",
        [sy.xi, sy.ref, sy.gains, sy.nom, sy.true, u],
        [ca.jacobian(plant_next, u), ca.jacobian(applied, xi)],
        ["xi", "ref", "gains", "nominal", "true", "u"],
        ["B_u", "K"],
    )


def split_fn(m: OneSampleMap) -> Callable[[np.ndarray, float], tuple[np.ndarray, np.ndarray]]:
    """(ξ, F0) ↦ (B_u (3,), K (n,)) of ``m`` at ξ (CasADi; the per-gain reference of the
    batched kernel's ``split``)."""
    spec = get_controller(m.controller)
    ng = len(spec.gains)
    fn = _casadi_split(m.controller, ng, tuple(m.gains[ng:]), m.n_sub)
    g = np.asarray(m.gains[:ng])
    nom, true = np.asarray(m.nominal), np.asarray(m.true)

    def split(xi: np.ndarray, fr: float) -> tuple[np.ndarray, np.ndarray]:
        u = m.step(xi, fr)[1]
        u = min(max(u, -nom[UMAX_INDEX]), nom[UMAX_INDEX])
        bu, k = fn(xi, [fr, 0.0, 0.0, 0.0], g, nom, true, u)
        return np.asarray(bu).ravel(), np.asarray(k).ravel()

    return split
