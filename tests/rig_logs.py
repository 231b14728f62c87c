"""Rig-like closed-loop logs made independently of the calibrator (issue 22): evidence for
the calibration tests and ``benchmarks/calibration_coverage.py``.

Nothing here is the calibrator's replay (``calibration/replay.py``) nor the engine's RK4:
the plant is written out again from docs/model.md §1 in physical parameters (m ẍ_p = A P_L −
B ẋ_p − F, (V_t/4β) Ṗ_L = −A ẋ_p − C P_L + Q_L) and integrated together with the disturbance
actuator (ẍ_d = ω²(x_c − x_d) − 2ω ẋ_d, x_c held per sample) by RK4 with
:data:`SUBSTEPS` steps per 1 ms sample (the replay: 10), so x_d moves continuously between
the samples.  The controller (any registered law: PI, ABC, RASMC) runs at 1 kHz on what the
sensors read: white noise on every measured channel (:data:`NOISE`), the force through a
16-bit ADC over ±50 kN, and one sample of computation delay (the command computed at t_k
is applied on [t_{k+1}, t_{k+2})).  The log holds what a rig logs: the applied valve
input, the measured channels and the (noisy) disturbance-cylinder position and velocity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numba import njit

from ehfls_tune.control.registry import get_controller
from ehfls_tune.model.parameters import PAPER_PARAMETERS, PlantParameters
from ehfls_tune.model.plant import flow_to_voltage
from ehfls_tune.model.scenarios import Scenario, disturbance_command, reference_signal

#: RK4 steps per sample of the rig plant (the calibrator replays with 10)
SUBSTEPS = 64
#: sensor noise σ per logged channel (SI): docs/model.md §3.3, plus the displacement sensor
NOISE = {
    "force_N": 20.0,
    "load_pressure_Pa": 2e4,
    "piston_velocity_m_s": 1e-3,
    "disturbance_position_m": 1e-7,
    "disturbance_velocity_m_s": 1e-3,
    "disturbance_accel_m_s2": 0.05,
}
FORCE_ADC_RANGE_N = 5e4
FORCE_ADC_BITS = 16

#: gain sets (tests/conftest.py STABLE_GAINS; the chattering RASMC is the pre-issue-20 quickstart's,
#: tests/data/ideal_loop_quickstart.yaml:
#: pure sgn, β ≈ 1e6 — the valve input switches every sample)
CONTROLLERS = {
    "pi": dict(kp=1e-5, ki=1e-5),
    "abc": dict(k1=300.0, k2=300.0, k3=300.0, gamma2=0.0, gamma4=0.0, gamma5=0.0, F1=0.0, F2=0.0, F3=0.0),
    "rasmc": dict(
        h=10.0, beta=1.0, c1=300.0, c2=300.0, k1_bar=9e4, k2_bar=300.0, eps1=0.0, eps2=0.0, eps3=0.0
    ),
    "rasmc_chattering": dict(
        h=550.2, beta=9.998e5, c1=494.5, c2=432.1, k1_bar=999.7, k2_bar=72.15, eps1=0.0, eps2=0.0, eps3=0.0
    ),
}


@njit(cache=True)
def _rhs(s, u, xc, p):
    """d/dt (F, ẋ_p, P_L, x_d, ẋ_d) of the rig: p = (k_f, A, m, B, β, V_t, C, Q_r, u_max,
    P_s, ΔP_r, ω_d)."""
    kf, area, m, b, beta, vt, c, qr, umax, ps, dpr, om = p
    f, v, pl, xd, vd = s
    arg = (ps - (1.0 if u > 0 else -1.0 if u < 0 else 0.0) * pl) / dpr
    q = qr / umax * u * math.sqrt(arg if arg > 0 else 0.0)
    return np.array(
        [
            kf * (v + vd),
            (area * pl - b * v - f) / m,
            4.0 * beta / vt * (-area * v - c * pl + q),
            vd,
            om * om * (xc - xd) - 2.0 * om * vd,
        ]
    )


@njit(cache=True)
def _sample(s, u, xc, p, ts, n):
    """The rig over one sample period ts [s]: n RK4 steps, u and x_c held."""
    h = ts / n
    for _ in range(n):
        k1 = _rhs(s, u, xc, p)
        k2 = _rhs(s + 0.5 * h * k1, u, xc, p)
        k3 = _rhs(s + 0.5 * h * k2, u, xc, p)
        k4 = _rhs(s + h * k3, u, xc, p)
        s = s + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return s


@dataclass
class RigRun:
    """A generated log and the truth behind it."""

    log: pd.DataFrame  # the log columns (docs/calibration.md "Log format")
    true_force_N: np.ndarray
    plant: PlantParameters


def rig_run(
    plant: PlantParameters,
    controller: str = "rasmc",
    disturbance: str = "none",
    duration_s: float = 10.0,
    seed: int = 0,
    substeps: int = SUBSTEPS,
    noise: dict | None = None,
    noise_seed: int | None = None,
) -> RigRun:
    """A closed-loop multisine run of ``controller`` (a key of :data:`CONTROLLERS`) on the
    true ``plant``, the controller on the nominal model; ``disturbance`` none/step/random.
    ``seed`` draws the reference and the disturbance, and the sensor noise unless
    ``noise_seed`` is given (then the same run with other noise)."""
    name = "rasmc" if controller.startswith("rasmc") else controller
    ctrl = get_controller(name)
    g = ctrl.vector(ctrl.resolve(None, CONTROLLERS[controller]))
    nom = PAPER_PARAMETERS.vector()
    np_ = PAPER_PARAMETERS
    sigma = dict(NOISE if noise is None else noise)
    sc = Scenario(reference="multisine", disturbance=disturbance, duration_s=duration_s, seed=seed)
    ts = plant.sample_period_s
    n = int(round(duration_s / ts))
    t = np.arange(n) * ts
    fr = reference_signal(sc, t)
    xc = disturbance_command(sc, t)
    p = np.array(
        [
            plant.sensor_stiffness_N_per_m,
            plant.piston_area_m2,
            plant.moving_mass_kg,
            plant.viscous_damping_Ns_per_m,
            plant.bulk_modulus_Pa,
            plant.total_volume_m3,
            plant.leakage_m3_per_s_Pa,
            plant.rated_flow_m3_per_s,
            plant.valve_max_input_V,
            plant.supply_pressure_Pa,
            plant.rated_pressure_drop_Pa,
            plant.disturbance_bandwidth_rad_s,
        ]
    )
    rng = np.random.default_rng(10_000 + seed if noise_seed is None else noise_seed)
    s = np.array([fr[0, 0], 0.0, fr[0, 0] / plant.piston_area_m2, 0.0, 0.0])
    m0, m1, m2 = ctrl.initial_memory(nom)
    q = 2 * FORCE_ADC_RANGE_N / 2**FORCE_ADC_BITS
    umax = plant.valve_max_input_V
    cols = {k: np.empty(n) for k in ("u", "F", "Fm", "P", "v", "xd", "vd")}
    pending = 0.0
    for k in range(n):
        f, v, pl, xd, vd = s
        a = p[11] ** 2 * (xc[k] - xd) - 2 * p[11] * vd
        e = rng.standard_normal(6)
        fm = f + sigma["force_N"] * e[0]
        fm = min(max(math.floor(fm / q + 0.5) * q, -q * 32768), q * 32767)
        pm = pl + sigma["load_pressure_Pa"] * e[1]
        vm = v + sigma["piston_velocity_m_s"] * e[2]
        vdm = vd + sigma["disturbance_velocity_m_s"] * e[3]
        am = a + sigma["disturbance_accel_m_s2"] * e[4]
        out, m0, m1, m2, _ = ctrl.law(
            fm, vm, pm, vdm, am, fr[0, k], fr[1, k], fr[2, k], fr[3, k], m0, m1, m2, g, nom
        )
        ucmd = (
            flow_to_voltage(
                out, pm, np_.rated_flow_m3_per_s, umax, np_.supply_pressure_Pa, np_.rated_pressure_drop_Pa
            )
            if ctrl.inverts_valve
            else out
        )
        ucmd = min(max(ucmd if math.isfinite(ucmd) else 0.0, -umax), umax)
        u, pending = pending, ucmd  # one sample of computation delay
        cols["u"][k], cols["F"][k], cols["Fm"][k], cols["P"][k] = u, f, fm, pm
        cols["v"][k], cols["xd"][k], cols["vd"][k] = vm, xd + sigma["disturbance_position_m"] * e[5], vdm
        s = _sample(s, u, xc[k], p, ts, substeps)
        if not np.all(np.isfinite(s)):
            raise RuntimeError(f"rig run diverged at sample {k} ({controller}, {disturbance})")
    log = pd.DataFrame(
        {
            "time_s": t,
            "valve_input_V": cols["u"],
            "force_N": cols["Fm"],
            "load_pressure_Pa": cols["P"],
            "piston_velocity_m_s": cols["v"],
            "disturbance_position_m": cols["xd"],
            "disturbance_velocity_m_s": cols["vd"],
        }
    )
    return RigRun(log, cols["F"], plant)


def write_log(run: RigRun, path, columns=None) -> None:
    """The log as the CSV ``calibrate`` reads (``columns``: a subset, default all)."""
    df = run.log if columns is None else run.log[list(columns)]
    df.to_csv(path, index=False, float_format="%.10g")


def true_plant(rng: np.random.Generator) -> PlantParameters:
    """A true plant drawn log-uniformly inside the docs/model.md §2.4 box."""
    from ehfls_tune.model.scenarios import DEFAULT_UNCERTAINTY

    return PAPER_PARAMETERS.scaled(
        **{
            k: math.exp(rng.uniform(math.log(lo), math.log(hi)))
            for k, (lo, hi) in DEFAULT_UNCERTAINTY.items()
        }
    )
