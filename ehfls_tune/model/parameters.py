"""Physical parameters of the EHFLS (docs/model.md §1, paper Table 1).

The compiled engine consumes parameters as one flat float vector; the index
constants below name its entries so that every backend reads the same layout.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["N_PARAMS", "PlantParameters", "PAPER_PARAMETERS"]

# Layout of the flat parameter vector used by the compiled engine and the CasADi path.
KF, TH1, TH2, TH3, TH4, TH5, TH6, QR, UMAX, PS, DPR, OMEGA_D, TS = range(13)
N_PARAMS = 13


@dataclass(frozen=True)
class PlantParameters:
    """EHFLS parameters, SI units (defaults: paper Table 1).

    Attributes
    ----------
    bulk_modulus_Pa, total_volume_m3, piston_area_m2, moving_mass_kg,
    viscous_damping_Ns_per_m, sensor_stiffness_N_per_m, valve_max_input_V,
    rated_flow_m3_per_s, rated_pressure_drop_Pa, leakage_m3_per_s_Pa,
    supply_pressure_Pa, sample_period_s, disturbance_bandwidth_rad_s
    """

    bulk_modulus_Pa: float = 1e9
    total_volume_m3: float = 3.8e-4
    piston_area_m2: float = 1.88e-3
    moving_mass_kg: float = 530.0
    viscous_damping_Ns_per_m: float = 7000.0
    sensor_stiffness_N_per_m: float = 1.9e7
    valve_max_input_V: float = 10.0
    rated_flow_m3_per_s: float = 38.0 / 60000.0
    rated_pressure_drop_Pa: float = 7e6
    leakage_m3_per_s_Pa: float = 6.9e-13
    supply_pressure_Pa: float = 9e6
    sample_period_s: float = 1e-3
    disturbance_bandwidth_rad_s: float = 100.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"plant parameter {f.name} must be a finite number > 0, got {value!r}")

    # θ of docs/model.md §1
    @property
    def theta(self) -> tuple[float, float, float, float, float, float]:
        """(θ1..θ6): A_p/m_p, B_p/m_p, 1/m_p, 4β_eA_p/V_t, 4β_eC_ip/V_t, 4β_e/V_t."""
        b, v = self.bulk_modulus_Pa, self.total_volume_m3
        return (
            self.piston_area_m2 / self.moving_mass_kg,
            self.viscous_damping_Ns_per_m / self.moving_mass_kg,
            1.0 / self.moving_mass_kg,
            4 * b * self.piston_area_m2 / v,
            4 * b * self.leakage_m3_per_s_Pa / v,
            4 * b / v,
        )

    def vector(self) -> np.ndarray:
        """Flat parameter vector in the engine layout (see the index constants)."""
        out = np.empty(N_PARAMS)
        out[KF] = self.sensor_stiffness_N_per_m
        out[TH1 : TH6 + 1] = self.theta
        out[QR] = self.rated_flow_m3_per_s
        out[UMAX] = self.valve_max_input_V
        out[PS] = self.supply_pressure_Pa
        out[DPR] = self.rated_pressure_drop_Pa
        out[OMEGA_D] = self.disturbance_bandwidth_rad_s
        out[TS] = self.sample_period_s
        return out

    def scaled(self, **factors: float) -> PlantParameters:
        """A copy with named parameters multiplied by the given factors."""
        return dataclasses.replace(self, **{k: getattr(self, k) * v for k, v in factors.items()})

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)


PAPER_PARAMETERS = PlantParameters()
