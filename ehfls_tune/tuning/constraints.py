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

from .labels import FREQUENCY_METRICS, METRIC_FIELDS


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
            from ..stability.frequency import frequency_metrics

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
        from ..control import get_controller
        from ..stability.q_matrix import q_margin

        ctrl = get_controller(batch.controller)  # its Q-matrix gains (h, c1, c2, k̄1, k̄2)
        g = {k: np.array([d[k] for d in batch.gains]) for k in ctrl.q_margin_gains}
        return self.minimum - q_margin(*ctrl.q_gains(g))


class SampledData(Constraint):
    """The sampled-data certificate (linearised 1 kHz loop stable over the uncertainty box)."""

    name = "sampled_data"
    description = "sampled-data certificate: spectral radius < 1"

    def evaluate(self, batch: Batch) -> np.ndarray:
        from ..stability.batch_certificate import certificate_constraint

        return certificate_constraint(batch.controller, batch.gains, batch.options, batch.nominal)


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


def constraint_of(c) -> Constraint:
    """The constraint object of one study-file entry (:class:`~.spec.ConstraintSpec`)."""
    if c.type == "q_margin":
        return QMargin(c.min)
    if c.type == "sampled_data":
        return SampledData()
    if c.type in FREQUENCY_METRICS:
        return FrequencyBound(c.type, c.min)
    return MetricBound(c.type, c.max)


def study_constraints(spec) -> list[Constraint]:
    """``diverged``, then the study file's constraints in their order."""
    return [Diverged()] + [constraint_of(c) for c in spec.constraints]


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
