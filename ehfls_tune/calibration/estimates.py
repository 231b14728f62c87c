"""What a calibration estimates and what it returns: the parameter table (names, units,
physical bounds) and the result with its intervals (docs/calibration.md).  The fit itself is :mod:`.fit`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..errors import BadInput
from ..model.parameters import PAPER_PARAMETERS, PlantParameters
from ..model.scenarios import DEFAULT_UNCERTAINTY

__all__ = [
    "CalibrationParameter",
    "PARAMETERS",
    "FORCE_OFFSET",
    "DEFAULT_PARAMETERS",
    "CalibrationError",
    "parse_parameter_names",
    "nominal_value",
    "apply_estimates",
    "CalibrationResult",
]


@dataclass(frozen=True)
class CalibrationParameter:
    """A parameter the calibration can estimate: SI unit, physical bounds, scaling."""

    name: str
    unit: str
    low: float
    high: float
    log: bool = True
    scale: float = 1.0  # linear parameters: fitted as value / scale
    plant_field: bool = True  # a PlantParameters field (else a sensor parameter)


#: The estimable parameters, by the toolkit's plant parameter names (PlantParameters fields)
#: plus the force-sensor offset (measured force = F + offset).  Bounds: physically possible
#: values for servo-hydraulic rigs, wide on purpose.
PARAMETERS: dict[str, CalibrationParameter] = {
    p.name: p
    for p in (
        CalibrationParameter("viscous_damping_Ns_per_m", "N*s/m", 1.0, 1e7),
        CalibrationParameter("leakage_m3_per_s_Pa", "m^3/(s*Pa)", 1e-17, 1e-9),
        CalibrationParameter("bulk_modulus_Pa", "Pa", 1e7, 1e11),
        CalibrationParameter("moving_mass_kg", "kg", 0.1, 1e6),
        CalibrationParameter("rated_flow_m3_per_s", "m^3/s", 1e-7, 1e-1),
        CalibrationParameter("force_offset_N", "N", -1e5, 1e5, log=False, scale=100.0, plant_field=False),
    )
}
FORCE_OFFSET = "force_offset_N"
#: default: the four uncertain parameters of docs/model.md §2.4
DEFAULT_PARAMETERS = tuple(DEFAULT_UNCERTAINTY)


class CalibrationError(BadInput):
    """A calibration request that cannot be served (one line)."""


def parse_parameter_names(text: str | None) -> tuple[str, ...]:
    """``--params NAME,…`` → names (default: the four uncertain ones); unknown → error."""
    if text is None:
        return DEFAULT_PARAMETERS
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise CalibrationError(f"--params {text!r}: no parameter; allowed: {', '.join(PARAMETERS)}")
    for n in names:
        if n not in PARAMETERS:
            raise CalibrationError(f"--params: unknown parameter {n!r}; allowed: {', '.join(PARAMETERS)}")
    if len(set(names)) != len(names):
        raise CalibrationError(f"--params {text!r}: a parameter is listed twice")
    return names


def nominal_value(nominal: PlantParameters, name: str) -> float:
    return 0.0 if name == FORCE_OFFSET else float(getattr(nominal, name))


def apply_estimates(nominal: PlantParameters, values: dict[str, float]) -> PlantParameters:
    """The nominal plant with the estimated plant parameters substituted (the sensor
    offset is not a plant parameter and is left out)."""
    return dataclasses.replace(
        nominal, **{k: float(v) for k, v in values.items() if PARAMETERS[k].plant_field}
    )


@dataclass
class CalibrationResult:
    """Estimates, intervals and fit quality of one calibration."""

    names: tuple[str, ...]
    estimates: dict[str, float]
    ci95: dict[str, list[float] | None]
    std_scaled: dict[str, float]  # σ of log(value) or of value/scale
    correlation: dict[str, dict[str, float]]
    unidentifiable: list[str]
    fit_percent: dict[str, float]
    residual_std: dict[str, float]
    initial_state: dict[str, float]
    plant: PlantParameters
    force_offset_N: float
    channels: tuple[str, ...]
    simulated: dict[str, np.ndarray]  # fitted model's channels (offset included)
    disturbance_source: str
    n_starts: int
    cost: float
    wall_s: float
    nominal: PlantParameters = PAPER_PARAMETERS
    validation: dict | None = None
    method: str = "simulation-error least squares (scipy trf), log-scaled, finite-difference Jacobian"
    n_sub: int = 10
    starts: list[dict] = field(default_factory=list)
    ci95_method: str = ""
    residual_whiteness: dict[str, float] = field(default_factory=dict)  # Ljung–Box p per channel
    interval_widening: dict[str, float] = field(default_factory=dict)  # HAC σ / white-noise σ

    def coloured_channels(self) -> list[str]:
        """Channels whose residuals fail the whiteness test (Ljung–Box p < WHITENESS_ALPHA)."""
        from .intervals import WHITENESS_ALPHA

        return [c for c, p in self.residual_whiteness.items() if p < WHITENESS_ALPHA]

    def whiteness_warning(self) -> str | None:
        """One line when residuals are coloured (the intervals are then HAC-widened), else None."""
        from .intervals import LB_LAGS, WHITENESS_ALPHA

        bad = self.coloured_channels()
        if not bad:
            return None
        widest = max(self.interval_widening.values(), default=1.0)
        return (
            "warning: residuals are coloured ("
            + ", ".join(f"{c} Ljung-Box p = {self.residual_whiteness[c]:.2g}" for c in bad)
            + f" < {WHITENESS_ALPHA:g}, {LB_LAGS} lags): unmodelled dynamics or coloured sensor noise; "
            f"the intervals allow for it (HAC, up to x{widest:.2f} the white-noise width)"
        )

    def to_json(self) -> dict:
        out = {
            "estimates": self.estimates,
            "ci95": self.ci95,
            "correlation": self.correlation,
            "unidentifiable": self.unidentifiable,
            "fit_percent": self.fit_percent,
            "parameters": list(self.names),
            "units": {n: PARAMETERS[n].unit for n in self.names},
            "nominal": {n: nominal_value(self.nominal, n) for n in self.names},
            "std_log": {n: v for n, v in self.std_scaled.items() if PARAMETERS[n].log},
            "channels": list(self.channels),
            "residual_std": self.residual_std,
            "initial_state": self.initial_state,
            "disturbance_input": self.disturbance_source,
            "method": self.method,
            "ci95_method": self.ci95_method,
            "residual_whiteness": self.residual_whiteness,
            "interval_widening": self.interval_widening,
            "n_sub": self.n_sub,
            "n_starts": self.n_starts,
            "cost": self.cost,
            "wall_s": self.wall_s,
        }
        if self.validation is not None:
            out["validation"] = self.validation
        return out
