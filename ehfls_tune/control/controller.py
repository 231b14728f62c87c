"""The controller object: gain space plus everything the backends need to run its law.

A :class:`Controller` is a :class:`~ehfls_tune.control.gains.ControllerSpec` (gains with
units and bounds, options, presets, normalised forms) that also owns its law and how the
rest of the toolkit treats it: the memory states (names, units, trace and C names) and
their initial value, the trace ``aux`` channel, the relay terms a linearisation drops,
the memory state scales of the certificate, whether the law outputs a valve voltage or
a load flow, and its Q-matrix constraint if any.  docs/adding-a-controller.md lists the
fields and what each backend does with them.

The law is one uniform, registered equation function (:func:`~ehfls_tune.model.ops.model_function`)::

    law(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, m0, m1, m2, g, nom) -> (out, m0, m1, m2, aux)

x1..ad the measured F [N], ẋ_p [m/s], P_L [Pa], ẋ_d [m/s], ẍ_d [m/s²]; fr..dddfr F_r and
its first three derivatives; m0..m2 the memory (always three slots, :data:`N_MEMORY`; a
controller with fewer passes the others through); ``g`` the engine gain vector (indexable,
at least :meth:`~ehfls_tune.control.gains.ControllerSpec.vector`'s entries; the law reads
its own by position); ``nom`` the nominal parameter vector (indexable by
:mod:`ehfls_tune.model.parameters` indices).  ``out`` is u_cmd [V] (``output="voltage"``)
or Q_L [m³/s] (``output="flow"``, turned into a voltage by the valve inversion eq. 67);
``aux`` the value written to the trace's aux column.  The same function is compiled by
numba (engine, batched certificate), re-bound to CasADi (certificate Jacobian, gradient
rollout, C code) and to complex numbers (complex-step Jacobian).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from .gains import ControllerSpec, GainError

__all__ = ["N_MEMORY", "OUTPUTS", "MemoryState", "Relay", "Controller"]

#: memory slots of the uniform law (the engine's controller rows)
N_MEMORY = 3
#: what a law's ``out`` is
OUTPUTS = ("voltage", "flow")


@dataclass(frozen=True)
class MemoryState:
    """One controller memory state (one slot of the law's m0..m2)."""

    name: str  # state name in the sampled-data certificate (ξ = plant, memory)
    unit: str
    trace: str  # trace column of the memory the law used at t_k
    c_name: str  # member of the generated C memory struct
    description: str = ""


@dataclass(frozen=True)
class Relay:
    """A switching term with zero derivative off its surface: ``gain`` is set to 0 for the
    linearisation, unless the ``boundary_layer`` gain is > 0 (then the term is smooth)."""

    gain: str
    boundary_layer: str | None = None
    #: certificate note when the relay is dropped (``{value}``: the gain's value)
    note: str = ""

    def active(self, gains: Mapping[str, float]) -> bool:
        """True when the term is a relay at these gains (no boundary layer > 0)."""
        return self.boundary_layer is None or gains.get(self.boundary_layer, 0.0) == 0.0


@dataclass(frozen=True)
class Controller(ControllerSpec):
    """A controller: gain space (:class:`ControllerSpec`) plus its law and its treatment.

    See the module docstring for the law's signature.
    """

    #: the uniform law (a registered model function)
    law: Callable | None = None
    #: "voltage": ``out`` is u_cmd [V]; "flow": Q_L [m³/s] through the valve inversion
    output: str = "flow"
    memory: tuple[MemoryState, ...] = ()
    #: registered model function ``nom -> (m0, m1, m2)``: memory at the start of a run
    initial_memory: Callable | None = None
    #: trace column of the law's ``aux`` value (unit in the name)
    aux: str = "aux"
    relays: tuple[Relay, ...] = ()
    #: (complete gains, nominal PlantParameters, force scale [N]) → typical magnitude of
    #: each memory state (certificate scaling); None: 1 for every state
    memory_scales: Callable | None = None
    #: (f0 [N] (P,), P_L at rest [Pa] (P,), leakage flow at rest [m³/s] (P,), true (P, N_PARAMS),
    #: nominal (N_PARAMS,), gains {name: (P,)}) → memory arrays that hold the rest point
    #: (Newton's starting guess); None: :attr:`initial_memory`
    rest_memory: Callable | None = None
    #: gains (h, c1, c2, k1_bar, k2_bar) of the paper's Q matrix (eq. 49–51), in the
    #: order of :func:`ehfls_tune.stability.q_matrix.q_margin`; () = no q_margin constraint
    q_margin_gains: tuple[str, ...] = ()
    #: gradient smoothing widths per law function name (units of the switched signal)
    smoothing: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.output not in OUTPUTS:
            raise GainError(
                f"controller {self.name!r}: output={self.output!r}; allowed: {', '.join(OUTPUTS)}"
            )
        if len(self.memory) > N_MEMORY:
            raise GainError(
                f"controller {self.name!r} has {len(self.memory)} memory states; at most {N_MEMORY}"
            )

    @property
    def inverts_valve(self) -> bool:
        """True when the law outputs a flow that goes through the valve inversion (eq. 67)."""
        return self.output == "flow"

    @property
    def n_memory(self) -> int:
        return len(self.memory)

    @property
    def memory_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.memory)

    @property
    def has_q_margin(self) -> bool:
        return bool(self.q_margin_gains)

    def trace_columns(self) -> dict[str, str]:
        """Engine trace slot → column: ``aux`` and ``memory0``.. (docs/model.md, "Time traces")."""
        return {"aux": self.aux, **{f"memory{i}": m.trace for i, m in enumerate(self.memory)}}

    def without_relays(self, gains: Mapping[str, float]) -> dict[str, float]:
        """``gains`` with the relay terms set to 0 (what the linearisation uses)."""
        g = dict(gains)
        for r in self.relays:
            if r.active(g):
                g[r.gain] = 0.0
        return g

    def relay_notes(self, gains: Mapping[str, float]) -> list[str]:
        """Certificate notes for the relays that are dropped at these gains (gain > 0)."""
        return [
            r.note.format(value=gains[r.gain]) for r in self.relays if r.active(gains) and gains[r.gain] > 0
        ]

    def scales(self, gains: Mapping[str, float], nominal, force_scale_N: float) -> list[float]:
        """Typical magnitude of each memory state (:attr:`memory_scales`)."""
        if self.memory_scales is None:
            return [1.0] * self.n_memory
        return [float(v) for v in self.memory_scales(gains, nominal, force_scale_N)]

    def gain_columns(self, gains: np.ndarray) -> dict[str, np.ndarray]:
        """{gain name: column} of an (P, n_engine) engine gain matrix."""
        g = np.atleast_2d(gains)
        return {n: g[:, i] for i, n in enumerate(self.gain_names)}

    def q_gains(self, gains: Mapping[str, object]) -> tuple:
        """The Q-matrix gains of ``gains`` (a dict of numbers, arrays or symbols), in order."""
        if not self.q_margin_gains:
            raise GainError(f"controller {self.name!r} has no Q-matrix constraint (q_margin)")
        return tuple(gains[n] for n in self.q_margin_gains)
