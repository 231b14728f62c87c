"""Human-readable names with units for objective and metric columns.

An objective's column in trials.csv is its label (``rmse_mean``, ``peak_error_worst``,
``chattering_energy_cvar0.9``); every table and figure shows it as e.g.
``RMSE, mean over scenarios [N]``.
"""

from __future__ import annotations

import re
from typing import NamedTuple

__all__ = [
    "Metric",
    "METRICS",
    "FREQUENCY_METRICS",
    "METRIC_FIELDS",
    "FIELDS",
    "unit_of",
    "objective_title",
    "metric_title",
    "with_unit",
]


class Metric(NamedTuple):
    """A metric a study can name: its simulator field, name and unit."""

    field: str
    name: str
    unit: str


#: the metrics of study files (objectives, metric constraints): metric → field, name, unit
METRICS: dict[str, Metric] = {
    "rmse": Metric("rmse_N", "RMSE", "N"),
    "peak_error": Metric("peak_error_N", "peak error", "N"),
    "chattering_energy": Metric("chattering_energy_V2", "chattering energy", "V²"),
    "saturation_fraction": Metric("saturation_fraction", "saturation fraction", "share of samples"),
}
#: metrics of the linearised loop's frequency response at the nominal plant and operating
#: force (docs/model.md §6, :func:`~ehfls_tune.stability.frequency.frequency_metrics`):
#: maximised — an objective's column holds the negative (``neg_bandwidth_Hz``) — and
#: constraints ``{type: bandwidth_Hz, min: X}``
FREQUENCY_METRICS: dict[str, Metric] = {
    "bandwidth_Hz": Metric("bandwidth_Hz", "force-tracking bandwidth (−3 dB), nominal plant", "Hz"),
    "double_ten_Hz": Metric("double_ten_Hz", "double-ten frequency (10 %, 10°), nominal plant", "Hz"),
}
#: metric → simulator metric field (:class:`~ehfls_tune.sim.simulate.SimulationResult`)
METRIC_FIELDS = {m: v.field for m, v in METRICS.items()}
#: simulator metric field → metric
FIELDS = {v.field: m for m, v in METRICS.items()}

_LABEL = re.compile(r"^(?P<metric>" + "|".join(METRICS) + r")_(?P<agg>mean|worst|cvar(?P<alpha>[0-9.]+))$")


def unit_of(column: str) -> str:
    """Unit of an objective label or metric field ('' if unknown)."""
    if column.removeprefix("neg_") in FREQUENCY_METRICS:
        return FREQUENCY_METRICS[column.removeprefix("neg_")].unit
    m = _LABEL.match(column)
    metric = m.group("metric") if m else FIELDS.get(column.split("@")[0])
    return METRICS[metric].unit if metric else ""


def objective_title(label: str) -> str:
    """``rmse_mean`` → ``RMSE, mean over scenarios [N]``; unknown labels are returned as is."""
    if label.removeprefix("neg_") in FREQUENCY_METRICS:
        _, name, unit = FREQUENCY_METRICS[label.removeprefix("neg_")]
        return f"−{name} [{unit}] (maximised)"
    m = _LABEL.match(label)
    if not m:
        return label
    _, name, unit = METRICS[m.group("metric")]
    agg = m.group("agg")
    how = (
        "mean over scenarios"
        if agg == "mean"
        else "worst scenario"
        if agg == "worst"
        else f"CVaR{m.group('alpha')} over scenarios (mean of the worst {1 - float(m.group('alpha')):.0%})"
    )
    return f"{name}, {how} [{unit}]"


def metric_title(field: str) -> str:
    """``rmse_N`` → ``RMSE [N]`` (a per-scenario metric field)."""
    metric = FIELDS.get(field)
    if metric is None:
        return field
    _, name, unit = METRICS[metric]
    return f"{name} [{unit}]"


def with_unit(column: str) -> str:
    """A short column header: ``rmse_mean [N]``."""
    u = unit_of(column)
    return f"{column} [{u}]" if u else column
