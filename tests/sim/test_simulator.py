"""Batched engine: batch ≡ loop, diverged runs flagged, design identities hold."""

import numpy as np
import pytest

from ehfls_tune.control import get_controller
from ehfls_tune.control.laws import abc_virtual_controls, rasmc_surface
from ehfls_tune.model.parameters import PAPER_PARAMETERS as P
from ehfls_tune.model.plant import plant_rhs
from ehfls_tune.model.scenarios import Scenario, reference_signal
from ehfls_tune.sim.simulate import METRIC_NAMES, memory_columns, simulate

TH = P.theta
KF = P.sensor_stiffness_N_per_m
ARGS = (KF, *TH, P.rated_flow_m3_per_s, P.valve_max_input_V, P.supply_pressure_Pa, P.rated_pressure_drop_Pa)


def random_rasmc(n, seed=1):
    rng = np.random.default_rng(seed)
    g = np.exp(
        rng.uniform(
            np.log([1, 1e-2, 30, 30, 1e3, 30, 1e-22, 1e-28, 1e-8, 1e-2]),
            np.log([300, 1e5, 3e3, 3e3, 1e6, 3e3, 1e-16, 1e-22, 1e-2, 1e5]),
            size=(n, 10),
        )
    )
    g[:, -1] *= rng.integers(0, 2, n)  # half with pure sgn
    return g


def test_batch_equals_loop_of_single_runs():
    gains = random_rasmc(16)
    scenarios = [
        Scenario(disturbance="step"),
        Scenario(reference="multisine", disturbance="random"),
        Scenario(disturbance="none", sensors="rig", seed=3),
    ]
    batch = simulate("rasmc", gains, scenarios)
    assert batch.rmse_N.shape == (16, 3)
    for i in range(16):
        for j, sc in enumerate(scenarios):
            single = simulate("rasmc", gains[i : i + 1], [sc])
            for m in METRIC_NAMES + ("diverged",):
                a, b = batch.metric(m)[i, j], single.metric(m)[0, 0]
                assert a == pytest.approx(b, rel=1e-9, abs=1e-12), (m, i, j)
    # the random sample must exercise both outcomes for the comparison to mean anything
    assert 0 < batch.diverged.sum() < batch.diverged.size or batch.rmse_N.std() > 0


def test_paper_pi_gains_reported_saturated_or_diverged():
    spec = get_controller("pi")
    res = simulate(
        spec, spec.resolve("paper"), [Scenario(disturbance="step"), Scenario(disturbance="random")]
    )
    for m in METRIC_NAMES:
        assert np.all(np.isfinite(res.metric(m)))
    assert np.all(res.diverged | (res.saturation_fraction > 0.5))


def test_divergence_is_flagged_not_raised():
    g = get_controller("rasmc").resolve(
        None, dict(h=1e4, beta=1e7, c1=1e5, c2=1e5, k1_bar=1e8, k2_bar=1e5, eps1=1e-8, eps2=1e-14, eps3=1e4)
    )
    res = simulate("rasmc", g, Scenario(disturbance="random"))
    summary = res.run_summary()
    assert all(np.isfinite(summary[m]) for m in METRIC_NAMES)
    assert summary["diverged"] or summary["saturation_fraction"] > 0.5


def _run_with_traces(controller, gains, scenario):
    res = simulate(controller, gains, scenario, traces=True)
    assert not res.diverged[0, 0]
    return res.trace_frame()


def test_rasmc_reaching_law_identity_along_trajectory(stable_gains):
    """σ̇ = −h(σ + β sgn σ) − Σκi(Υ̂i − Υi) with Υi = 0 on the nominal plant (eq. 45, 55)."""
    g = dict(stable_gains["rasmc"], eps1=1e-19, eps2=1e-25, eps3=1e-5)
    sc = Scenario(disturbance="none")
    tr = _run_with_traces("rasmc", g, sc)
    assert np.abs(tr.valve_command_V).max() < P.valve_max_input_V
    c = (g["c1"], g["c2"], g["k1_bar"], g["k2_bar"])

    def sigma_at(x, t):
        r = reference_signal(sc, np.array([t]))[:, 0]
        return rasmc_surface(x[0], x[1], x[2], 0.0, 0.0, *r, *c, KF, *TH)

    checked = 0
    for k in range(5, len(tr), 97):
        row = tr.iloc[k]
        x = np.array([row.force_N, row.velocity_m_s, row.pressure_Pa])
        t = row.t_s
        sigma, f, _k0, k1, k2, k3 = sigma_at(x, t)
        xdot = np.array(plant_rhs(*x, 0.0, row.valve_V, *ARGS))
        d = 1e-7
        sdot = (sigma_at(x + d * xdot, t + d)[0] - sigma_at(x - d * xdot, t - d)[0]) / (2 * d)
        y = np.array([row[c] for c in memory_columns("rasmc")])
        expected = -g["h"] * (sigma + g["beta"] * np.sign(sigma)) - (k1 * y[0] + k2 * y[1] + k3 * y[2])
        scale = abs(g["h"] * sigma) + g["h"] * g["beta"] + abs(f) * 1e-6 + abs(k2 * y[1]) + 1.0
        assert sdot == pytest.approx(expected, abs=2e-4 * scale), k
        checked += 1
    assert checked >= 15


def test_abc_lyapunov_derivative_obeys_eq31(stable_gains):
    """V̇ = −Σ kᵢ zᵢ² + robust terms ≤ 0 for V = ½|z|² + Σ θ̃ᵢ²/(2γᵢ) (scaled design)."""
    g = dict(stable_gains["abc"], gamma2=1e-22, gamma4=1e-6, gamma5=1e-28, F1=10.0, F2=1e3, F3=1e5)
    spec = get_controller("abc")
    delta = spec.numeric_options["delta"]
    sc = Scenario(disturbance="none")
    tr = _run_with_traces("abc", g, sc)
    s2, s3 = KF, KF * TH[0]
    th_true = np.array([TH[1], TH[3], TH[4]])
    gam = np.array([g["gamma2"], g["gamma4"], g["gamma5"]])

    def z_at(x, th_hat, t):
        r = reference_signal(sc, np.array([t]))[:, 0]
        z1, z2, _, a2 = abc_virtual_controls(
            x[0], x[1], x[2], 0.0, 0.0, *r, th_hat[0], 0.0, g["k1"], g["k2"], s2, 1.0, KF, TH[0], TH[2]
        )
        return np.array([z1, z2, s3 * (x[2] - a2[0])])

    checked = 0
    for k in range(5, len(tr) - 1, 113):
        row, nxt = tr.iloc[k], tr.iloc[k + 1]
        x = np.array([row.force_N, row.velocity_m_s, row.pressure_Pa])
        th_hat = np.array([row[c] for c in memory_columns("abc")])
        th_dot = (np.array([nxt[c] for c in memory_columns("abc")]) - th_hat) / P.sample_period_s
        xdot = np.array(plant_rhs(*x, 0.0, row.valve_V, *ARGS))
        t, d = row.t_s, 1e-7

        def V(sign):
            z = z_at(x + sign * d * xdot, th_hat + sign * d * th_dot, t + sign * d)
            return 0.5 * z @ z + np.sum((th_hat + sign * d * th_dot - th_true) ** 2 / (2 * gam))

        vdot = (V(1) - V(-1)) / (2 * d)
        z = z_at(x, th_hat, t)
        robust = g["F3"] * abs(z[2]) + (g["F1"] * abs(z[0]) + g["F2"] * abs(z[1])) * z[2] ** 2 / (
            z[2] ** 2 + delta**2
        )
        expected = -(g["k1"] * z[0] ** 2 + g["k2"] * z[1] ** 2 + g["k3"] * z[2] ** 2) - robust
        # eq. 31: V decreases along the simulated loop at least as fast as −min(kᵢ)·|z|² (the
        # robust terms only add to the decrease); measured, not the formula above
        k_min = min(g["k1"], g["k2"], g["k3"])
        assert vdot <= -k_min * (z @ z) * (1 - 1e-6), (k, vdot, -k_min * (z @ z))
        assert vdot == pytest.approx(expected, rel=1e-4, abs=1e-6 * (z @ z) * 300 + 1e-3), k
        checked += 1
    assert checked >= 10
