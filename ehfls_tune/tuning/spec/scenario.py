"""The scenarios of a study file: reference, disturbance, sensors, loop timing, signal files
and the sampled plant uncertainty (see ``docs/study-files.md``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator

from ...model.scenarios import (
    DEFAULT_UNCERTAINTY,
    DISTURBANCES,
    MAX_DELAY_SAMPLES,
    REFERENCES,
    SENSORS,
    Scenario,
    Uncertainty,
)
from .checks import StrictModel as _Strict

__all__ = ["UNCERTAIN_PARAMETERS", "UncertaintySpec", "ScenarioSpec"]

#: parameters a range may name: the four uncertain ones and the valve's rated flow
UNCERTAIN_PARAMETERS = tuple(DEFAULT_UNCERTAINTY) + ("rated_flow_m3_per_s",)


class UncertaintySpec(_Strict):
    n_plants: int = Field(32, ge=1, le=4096)
    seed: int = Field(0, ge=0, le=2**31 - 1)
    include_nominal: bool = False
    ranges: dict[str, tuple[float, float]] | None = None
    from_plant: bool = Field(False, description="ranges from the study's plant file (95 % intervals)")

    @field_validator("ranges")
    @classmethod
    def _known(cls, v):
        if v is None:
            return v
        for name, (lo, hi) in v.items():
            if name not in UNCERTAIN_PARAMETERS:
                raise ValueError(f"unknown parameter {name!r}; allowed: {', '.join(UNCERTAIN_PARAMETERS)}")
            if not (0 < lo <= hi and math.isfinite(hi)):
                raise ValueError(f"range of {name} must satisfy 0 < low <= high, got [{lo}, {hi}]")
        return v


class ScenarioSpec(_Strict):
    name: str | None = None
    reference: Literal[REFERENCES] = "sine"  # type: ignore[valid-type]
    disturbance: Literal[DISTURBANCES] = "none"  # type: ignore[valid-type]
    sensors: Literal[SENSORS] = "ideal"  # type: ignore[valid-type]
    delay_samples: int | None = Field(
        None,
        ge=0,
        le=MAX_DELAY_SAMPLES,
        description="samples of computation delay (default: 1 for sensors rig, 0 for ideal)",
    )
    seed: int = Field(0, ge=0, le=2**31 - 1)
    reference_file: str | None = None
    disturbance_file: str | None = None
    uncertainty: UncertaintySpec | None = None

    def build(self, duration_s: float, base: Path, plant_ranges: tuple | None = None) -> Scenario:
        """The scenario; ``plant_ranges`` (name, low, high factors) serve ``from_plant``."""
        unc = None
        if self.uncertainty is not None:
            u = self.uncertainty
            if u.from_plant and plant_ranges is None:
                raise ValueError("uncertainty.from_plant needs the study's plant: PLANT.yaml")
            if u.from_plant and not any(hi > lo for _, lo, hi in plant_ranges):
                raise ValueError(
                    "uncertainty.from_plant: the plant file has no estimates with 95 % intervals; "
                    "give uncertainty.ranges instead"
                )
            ranges = (
                {k: (a, b) for k, a, b in plant_ranges}
                if u.from_plant
                else u.ranges
                if u.ranges is not None
                else DEFAULT_UNCERTAINTY
            )
            unc = Uncertainty(
                n_plants=u.n_plants,
                seed=u.seed,
                include_nominal=u.include_nominal,
                ranges=tuple((k, float(a), float(b)) for k, (a, b) in ranges.items()),
            )

        def resolve(p):
            return None if p is None else str((base / p).resolve())

        return Scenario(
            reference=self.reference,
            disturbance=self.disturbance,
            sensors=self.sensors,
            delay_samples=self.delay_samples,
            duration_s=duration_s,
            seed=self.seed,
            reference_file=resolve(self.reference_file),
            disturbance_file=resolve(self.disturbance_file),
            uncertainty=unc,
            name=self.name,
        )
