"""A study's constraints as small objects (``evaluate(batch) -> g``, g ≤ 0 feasible), the
violation that ranks candidates and the penalty that stands in for constraints where an
engine takes none.

Every study has ``diverged`` first, then one constraint per ``constraints`` entry of the
study file, in its order; a constraint's :attr:`~Constraint.name` is the study file's
``type`` (the ``g_<name>`` column of trials.csv, Optuna's constraint list in that order).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..spec.labels import FREQUENCY_METRICS, METRIC_FIELDS

__all__ = [
    "Batch",
    "Constraint",
    "Diverged",
    "QMargin",
    "DEFAULT_MARGINS",
    "MARGIN_UNITS",
    "MARGIN_UNDEFINED",
    "study_delay_samples",
    "LoopCheck",
    "SampledData",
    "Margin",
    "FrequencyBound",
    "MetricBound",
    "constraint_of",
    "study_constraints",
    "study_requirements",
    "constraint_unit",
    "constraint_names",
    "violation",
    "penalised",
]


@dataclass(frozen=True)
class Batch:
    """What a constraint sees of one evaluated batch of candidates.

    ``gains``: complete gain sets (n); ``diverged``: (n, n_inst) flags; ``scored``: metric
    field → (n, n_inst) values (diverged runs at their worst-case bound); the controller,
    its options and the nominal plant the batch ran with; ``delay_samples`` the study's
    loop timing (largest computation delay of its scenarios).
    """

    gains: list[dict[str, float]]
    diverged: np.ndarray
    scored: dict[str, np.ndarray]
    controller: str
    options: dict[str, str]
    nominal: object
    delay_samples: int = 0
    _frequency: dict = field(default_factory=dict, repr=False)

    def frequency_metrics(self) -> dict[str, np.ndarray]:
        """``bandwidth_Hz``, ``double_ten_Hz`` (n,) of the gain sets at the nominal plant
        (computed once per batch, ≈ 20 ms per gain set)."""
        if not self._frequency:
            from ...stability.frequency import frequency_metrics

            self._frequency.update(
                frequency_metrics(
                    self.controller, self.gains, self.options, self.nominal, delay_samples=self.delay_samples
                )
            )
        return self._frequency


class Constraint:
    """One constraint: :meth:`evaluate` gives g (n,), g ≤ 0 feasible."""

    name: str = ""
    description: str = ""

    def evaluate(self, batch: Batch) -> np.ndarray:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.description})"


class Diverged(Constraint):
    """Every scenario instance ran to the end: g = −0.5 if none diverged, +0.5 if one did."""

    name = "diverged"
    description = "no scenario instance diverged"

    def evaluate(self, batch: Batch) -> np.ndarray:
        return batch.diverged.any(axis=1).astype(float) - 0.5


class QMargin(Constraint):
    """λ_min(Q) ≥ ``minimum`` (the controller's Q matrix, ``Controller.q_margin_gains``; RASMC):
    g = minimum − λ_min(Q)."""

    name = "q_margin"

    def __init__(self, minimum: float):
        self.minimum = minimum
        self.description = f"lambda_min(Q) >= {minimum:g}"

    def evaluate(self, batch: Batch) -> np.ndarray:
        from ...control import get_controller
        from ...stability.q_matrix import q_margin

        ctrl = get_controller(batch.controller)  # its Q-matrix gains (h, c1, c2, k̄1, k̄2)
        g = {k: np.array([d[k] for d in batch.gains]) for k in ctrl.q_margin_gains}
        return self.minimum - q_margin(*ctrl.q_gains(g))


def _defaults() -> dict[str, float]:
    from ...stability.margins import DEFAULT_REQUIREMENTS as R

    return {
        "gain_margin": R["gain_margin_dB"],
        "phase_margin": R["phase_margin_deg"],
        "delay_margin": R["delay_margin_samples"],
        "sampled_data": R["spectral_radius_max"],
    }


#: the default margin requirements of a study that does not name them, by constraint type
#: (docs/model.md §5; stability.margins.DEFAULT_REQUIREMENTS)
DEFAULT_MARGINS = _defaults()
#: the margin constraints and their units
MARGIN_UNITS = {"gain_margin": "dB", "phase_margin": "deg", "delay_margin": "samples"}
#: g of a margin constraint whose margins are not defined (saturated, no equilibrium,
#: not linearisable, closed loop not stable), in the constraint's own unit
MARGIN_UNDEFINED = 100.0
#: g is clipped below here (an unlimited margin, e.g. no phase crossover)
_G_FLOOR = -1e3


def study_delay_samples(spec) -> int:
    """The study's loop timing [samples]: the largest ``delay_samples`` of its scenarios (the
    slowest loop its gains must hold on; a scenario without the key: its sensors' default,
    1 for ``sensors: rig``, else 0)."""
    from ...model.scenarios import default_delay_samples

    return max(
        (sc.delay_samples if sc.delay_samples is not None else default_delay_samples(sc.sensors))
        for sc in spec.scenarios
    )


class LoopCheck:
    """The linearised loop of one study, computed once per batch for every margin and
    certificate constraint that reads it (the batch object is the key)."""

    def __init__(self, delay_samples: int = 0):
        self.delay_samples = int(delay_samples)
        self.wants_margins = False  # a margin constraint reads this loop (set by Margin)
        self._batch = None
        self._margins = None
        self._radius = None

    def _fresh(self, batch) -> None:
        """Forget the previous batch's results when ``batch`` is another one."""
        if self._batch is not batch:
            self._batch, self._margins, self._radius = batch, None, None

    def margins(self, batch: Batch) -> dict:
        """:func:`~ehfls_tune.stability.margins.loop_margins` of the batch."""
        from ...stability.margins import loop_margins

        self._fresh(batch)
        if self._margins is None:
            self._margins = loop_margins(
                batch.controller, batch.gains, batch.options, batch.nominal, delay_samples=self.delay_samples
            )
        return self._margins

    def radius_constraint(self, batch: Batch) -> np.ndarray:
        """The certificate's g = ρ_max − 1 + 1e-9 (+1 where not certifiable)."""
        from ...stability.batch_certificate import certificate_constraint, radius_constraint

        self._fresh(batch)
        if self._radius is None:
            if self._margins is None and self.wants_margins:  # one linearisation for both
                self.margins(batch)
            if self._margins is not None:  # the same certificate points (bit-identical g)
                self._radius = radius_constraint(batch.controller, batch.gains, self._margins["certificate"])
            else:
                self._radius = certificate_constraint(
                    batch.controller,
                    batch.gains,
                    batch.options,
                    batch.nominal,
                    delay_samples=self.delay_samples,
                )
        return self._radius


class SampledData(Constraint):
    """The sampled-data certificate (linearised 1 kHz loop stable over the uncertainty box,
    with the study's delay): ρ_max < 1, or ρ_max ≤ ``max_radius``."""

    name = "sampled_data"

    def __init__(self, max_radius: float | None = None, loop: LoopCheck | None = None):
        self.max_radius = max_radius
        self.loop = loop or LoopCheck()
        k = self.loop.delay_samples
        bound = "< 1" if max_radius is None else f"<= {max_radius:g}"
        self.description = f"sampled-data certificate: spectral radius {bound}" + (
            f" ({k} sample(s) delay)" if k else ""
        )

    def evaluate(self, batch: Batch) -> np.ndarray:
        g = self.loop.radius_constraint(batch)
        if self.max_radius is None:
            return g
        return np.where(g >= 1.0, g, g + (1.0 - 1e-9) - self.max_radius)


class Margin(Constraint):
    """A stability margin of the loop broken at the valve ≥ ``minimum`` (docs/model.md §5):
    g = minimum − margin; :data:`MARGIN_UNDEFINED` where the margins are not defined."""

    def __init__(self, name: str, minimum: float, loop: LoopCheck):
        self.name = name
        self.minimum = float(minimum)
        self.loop = loop
        loop.wants_margins = True
        k = loop.delay_samples
        self.description = f"{name} >= {minimum:g} {MARGIN_UNITS[name]}" + (
            f" ({k} sample(s) delay)" if k else ""
        )

    def value(self, r: dict) -> np.ndarray:
        """The margin per gain set (gain margin: the smaller of the upper and the lower)."""
        if self.name == "gain_margin":
            from ...stability.margins import gain_margin_both_dB

            return gain_margin_both_dB(r["gain_margin_dB"], r["gain_margin_low_dB"])
        return r["phase_margin_deg" if self.name == "phase_margin" else "delay_margin_samples"]

    def evaluate(self, batch: Batch) -> np.ndarray:
        r = self.loop.margins(batch)
        with np.errstate(invalid="ignore"):
            g = np.maximum(self.minimum - self.value(r), _G_FLOOR)
        return np.where(r["valid"] & ~np.isnan(g), g, MARGIN_UNDEFINED)


class FrequencyBound(Constraint):
    """A frequency-response metric of the nominal loop ≥ ``minimum`` [Hz]
    (``bandwidth_Hz``, ``double_ten_Hz``): g = minimum − value."""

    def __init__(self, metric: str, minimum: float):
        self.name = metric
        self.minimum = minimum
        self.description = f"{metric} >= {minimum:g} Hz (nominal plant)"

    def evaluate(self, batch: Batch) -> np.ndarray:
        return self.minimum - batch.frequency_metrics()[self.name]


class MetricBound(Constraint):
    """A metric's worst case over the scenario instances ≤ ``maximum``."""

    def __init__(self, metric: str, maximum: float):
        self.name = metric
        self.field = METRIC_FIELDS[metric]
        self.maximum = maximum
        self.description = f"worst-case {metric} <= {maximum:g}"

    def evaluate(self, batch: Batch) -> np.ndarray:
        return batch.scored[self.field].max(axis=1) - self.maximum


def constraint_of(c, loop: LoopCheck | None = None) -> Constraint:
    """The constraint object of one study-file entry (:class:`~.spec.ConstraintSpec`);
    ``loop`` the study's shared :class:`LoopCheck` (its timing)."""
    loop = loop or LoopCheck()
    if c.type == "q_margin":
        return QMargin(c.min)
    if c.type == "sampled_data":
        return SampledData(c.max_radius, loop)
    if c.type in MARGIN_UNITS:
        key = {"gain_margin": "min_dB", "phase_margin": "min_deg", "delay_margin": "min_samples"}[c.type]
        v = getattr(c, key)
        return Margin(c.type, DEFAULT_MARGINS[c.type] if v is None else v, loop)
    if c.type in FREQUENCY_METRICS:
        return FrequencyBound(c.type, c.min)
    return MetricBound(c.type, c.max)


def study_constraints(spec) -> list[Constraint]:
    """``diverged``, then the study file's constraints in their order, then the default
    margin requirements (:data:`DEFAULT_MARGINS`) the file does not name, unless it says
    ``margins: none``; all on the study's timing (:func:`study_delay_samples`)."""
    loop = LoopCheck(study_delay_samples(spec))
    out = [Diverged()] + [constraint_of(c, loop) for c in spec.constraints]
    if getattr(spec, "margins", "default") != "none":
        named = {c.type for c in spec.constraints}
        for name, bound in DEFAULT_MARGINS.items():
            if name not in named:
                out.append(SampledData(bound, loop) if name == "sampled_data" else Margin(name, bound, loop))
    return out


def study_requirements(constraints: list[Constraint]) -> dict[str, float]:
    """The margin requirements of a study's constraint objects, keyed like
    :data:`~ehfls_tune.stability.margins.DEFAULT_REQUIREMENTS` (what a gain file records)."""
    keys = {
        "gain_margin": "gain_margin_dB",
        "phase_margin": "phase_margin_deg",
        "delay_margin": "delay_margin_samples",
    }
    out: dict[str, float] = {}
    for c in constraints:
        if isinstance(c, Margin):
            out[keys[c.name]] = c.minimum
        elif isinstance(c, SampledData):
            out["spectral_radius_max"] = 1.0 if c.max_radius is None else c.max_radius
    return out


def constraint_unit(name: str) -> str:
    """The unit of a constraint's g (its trials.csv column ``g_<name>``; docs/glossary.md):
    a margin's (dB, deg, samples; g = requirement − margin), a metric bound's (N, V², share
    of samples), a frequency bound's (Hz); ``1`` for the dimensionless ones (``diverged`` ±0.5,
    ``sampled_data`` spectral radius − bound, ``q_margin`` λ_min of Q, whose entries mix units)."""
    from ..spec.labels import METRICS

    if name in MARGIN_UNITS:
        return MARGIN_UNITS[name]
    if name in FREQUENCY_METRICS:
        return FREQUENCY_METRICS[name].unit
    if name in METRICS:
        return METRICS[name].unit
    return "1"


def constraint_names(spec) -> list[str]:
    """Names of a study's constraint list (what trials store, in that order)."""
    return [c.name for c in study_constraints(spec)]


def violation(G: np.ndarray, nan: float = np.inf) -> np.ndarray:
    """Σ max(g, 0) per row (0 ⇔ feasible); a NaN constraint counts as ``nan`` (violated)."""
    G = np.atleast_2d(np.asarray(G, float))
    return np.where(np.isnan(G), nan, np.maximum(G, 0.0)).sum(axis=1)


def penalised(f: np.ndarray, G: np.ndarray, penalty: float) -> np.ndarray:
    """``f + penalty · Σ max(g, 0) · (1 + |f|)`` per row: the objective an engine without
    constraints minimises (SciPy, Optuna's CMA-ES); NaN constraints give NaN."""
    return f + penalty * violation(G, nan=np.nan) * (1 + np.abs(f))
