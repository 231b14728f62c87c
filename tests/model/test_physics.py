"""Plant physics: equilibrium, valve law, RK4 against solve_ivp, step halving."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ehfls_tune.model.parameters import PAPER_PARAMETERS as P
from ehfls_tune.model.plant import flow_to_voltage, plant_rhs, rk4_substep, valve_flow
from ehfls_tune.model.scenarios import Scenario
from ehfls_tune.sim.simulate import simulate

TH = P.theta
ARGS = (
    P.sensor_stiffness_N_per_m,
    *TH,
    P.rated_flow_m3_per_s,
    P.valve_max_input_V,
    P.supply_pressure_Pa,
    P.rated_pressure_drop_Pa,
)


def model_md_rhs(t, x, u_of_t):
    """docs/model.md §1 written out independently of the package (disturbance at rest)."""
    F, v, pl = x
    u = np.clip(u_of_t(t), -10, 10)
    ql = (
        P.rated_flow_m3_per_s
        / 10
        * u
        * np.sqrt(max(P.supply_pressure_Pa - np.sign(u) * pl, 0) / P.rated_pressure_drop_Pa)
    )
    m, A, b, V = P.moving_mass_kg, P.piston_area_m2, P.bulk_modulus_Pa, P.total_volume_m3
    return [
        P.sensor_stiffness_N_per_m * v,
        (A * pl - P.viscous_damping_Ns_per_m * v - F) / m,
        4 * b / V * (-A * v - P.leakage_m3_per_s_Pa * pl + ql),
    ]


def test_zero_state_zero_input_is_an_equilibrium():
    out = rk4_substep(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e-4, *ARGS, 100.0)
    assert out == (0.0, 0.0, 0.0, 0.0, 0.0)


def test_loaded_rest_state_is_an_equilibrium_with_leakage_flow():
    F0 = 5e3
    x3 = F0 / P.piston_area_m2
    u = flow_to_voltage(TH[4] * x3 / TH[5], x3, P.rated_flow_m3_per_s, 10.0, 9e6, 7e6)
    d = plant_rhs(F0, 0.0, x3, 0.0, u, *ARGS)
    assert d[0] == 0.0
    assert abs(d[1]) < 1e-9 and abs(d[2]) < 1e-3 * TH[4] * 1e-9 + 1e-3


def test_valve_law_rated_flow_and_inverse():
    # full input at zero load with ΔP = P_s: Q = Q_r sqrt(P_s/ΔP_r)
    q = valve_flow(10.0, 0.0, P.rated_flow_m3_per_s, 10.0, 9e6, 7e6)
    assert q == pytest.approx(P.rated_flow_m3_per_s * np.sqrt(9 / 7), rel=1e-14)
    for ql, pl in [(1e-4, 2e6), (-2e-4, -3e6), (3e-4, -1e6)]:
        u = flow_to_voltage(ql, pl, P.rated_flow_m3_per_s, 10.0, 9e6, 7e6)
        assert valve_flow(u, pl, P.rated_flow_m3_per_s, 10.0, 9e6, 7e6) == pytest.approx(ql, rel=1e-12)


def test_open_loop_rk4_matches_solve_ivp():
    def u_of_t(t):
        return 0.3 * np.sin(2 * np.pi * 3 * np.floor(t / 1e-3) * 1e-3) - 0.05

    F0 = 5e3
    x = [F0, 0.0, F0 / P.piston_area_m2]
    ts, n_sub = 1e-3, 10
    states = [x]
    for k in range(300):
        u = float(np.clip(u_of_t(k * ts), -10, 10))
        s = (*x, 0.0, 0.0)
        for _ in range(n_sub):
            s = rk4_substep(*s, u, 0.0, ts / n_sub, *ARGS, 100.0)
        x = list(s[:3])
        states.append(x)
    ours = np.array(states)
    ref = [np.array([F0, 0.0, F0 / P.piston_area_m2])]
    for k in range(300):
        u = float(u_of_t(k * ts))
        sol = solve_ivp(
            model_md_rhs,
            (k * ts, (k + 1) * ts),
            ref[-1],
            args=(lambda t, u=u: u,),
            method="DOP853",
            rtol=1e-11,
            atol=[1e-6, 1e-12, 1e-3],
        )
        ref.append(sol.y[:, -1])
    ref = np.array(ref)
    assert np.max(np.abs(ours[:, 0] - ref[:, 0])) < 1e-3 * np.max(np.abs(ref[:, 0] - F0))
    assert np.max(np.abs(ours[:, 2] - ref[:, 2])) < 1e-6 * np.ptp(ref[:, 2])


@pytest.mark.parametrize("controller", ["pi", "abc", "rasmc"])
def test_doubling_substeps_changes_rmse_below_0p1_percent(controller, stable_gains):
    scenarios = [
        Scenario(reference=r, disturbance=d)
        for r in ("sine", "multisine")
        for d in ("none", "step", "random")
    ]
    a = simulate(controller, stable_gains[controller], scenarios, n_sub=10).rmse_N
    b = simulate(controller, stable_gains[controller], scenarios, n_sub=20).rmse_N
    assert np.all(np.abs(a - b) / b < 1e-3), (a, b)
