"""Calibration on logs the calibrator did not make (issue 22): the rig of tests/rig_logs.py
(finer integration, the disturbance actuator moving between samples, noise on every
channel, 16-bit force ADC, computation delay), the HAC intervals and the whiteness test."""

import numpy as np
import pytest
from click.testing import CliRunner
from rig_logs import NOISE, rig_run, true_plant, write_log

from ehfls_tune.calibration.fit import DEFAULT_PARAMETERS, calibrate
from ehfls_tune.calibration.intervals import bandwidth, hac_covariance, ljung_box
from ehfls_tune.calibration.log import load_log, position_noise_std
from ehfls_tune.calibration.replay import replay
from ehfls_tune.cli import main
from ehfls_tune.model.parameters import PAPER_PARAMETERS

#: issue 15's mismatched plant
TRUE = PAPER_PARAMETERS.scaled(
    viscous_damping_Ns_per_m=2.0, leakage_m3_per_s_Pa=5.0, bulk_modulus_Pa=0.7, moving_mass_kg=1.1
)
QUIET = dict.fromkeys(NOISE, 0.0)  # the ADC stays


def _log(tmp_path, name, **kw):
    run = rig_run(TRUE, **kw)
    write_log(run, tmp_path / f"{name}.csv")
    return run, load_log(tmp_path / f"{name}.csv")


def _errors(r):
    return {n: r.estimates[n] / getattr(TRUE, n) - 1 for n in DEFAULT_PARAMETERS}


def test_replay_follows_the_logged_disturbance_position(tmp_path):
    """The true plant replayed on a noise-free rig log with a step disturbance gives the
    rig's force (64 RK4 steps per sample, x_d moving between samples) to a fraction of a
    newton; the Savitzky–Golay velocity linear between samples (the replay before issue 22)
    is off by tens of newtons at the steps."""
    run, log = _log(tmp_path, "step", controller="rasmc", disturbance="step", duration_s=1.0, noise=QUIET)
    vd, xd, source = log.disturbance_input()
    assert "Hermite" in source
    x0 = np.array([run.true_force_N[0], 0.0, run.true_force_N[0] / TRUE.piston_area_m2])
    hermite = replay(TRUE.vector(), log.valve_input_V, x0, 1e-3, vd, xd=xd)[0, 0]
    linear = replay(TRUE.vector(), log.valve_input_V, x0, 1e-3, vd)[0, 0]
    assert np.max(np.abs(hermite - run.true_force_N)) < 0.5
    assert np.max(np.abs(linear - run.true_force_N)) > 10.0


def test_no_bias_on_a_finer_integrated_log(tmp_path):
    """Noise-free rig log, step disturbance: the estimates are the truth (the replay before
    issue 22: damping −0.63 %, mass +0.49 %)."""
    _, log = _log(tmp_path, "quiet", controller="rasmc", disturbance="step", duration_s=3.0, noise=QUIET)
    r = calibrate(log, n_starts=1, progress=False)
    for name, e in _errors(r).items():
        assert abs(e) < 2e-4, (name, e)


@pytest.mark.parametrize(
    "controller, disturbance", [("rasmc_chattering", "random"), ("abc", "step"), ("pi", "random")]
)
def test_estimates_within_their_intervals_on_rig_logs(tmp_path, controller, disturbance):
    """Rig logs with noise on every channel (a chattering pure-sgn RASMC whose valve input
    saturates, ABC, PI): each estimate's 95 % interval holds the truth, the residuals pass
    the whiteness test, and the HAC interval is about the white-noise one."""
    _, log = _log(tmp_path, "rig", controller=controller, disturbance=disturbance, duration_s=3.0, seed=3)
    r = calibrate(log, n_starts=1, progress=False)
    assert r.unidentifiable == []
    for name in DEFAULT_PARAMETERS:
        lo, hi = r.ci95[name]
        assert lo <= getattr(TRUE, name) <= hi, (name, r.estimates[name], r.ci95[name])
    assert r.coloured_channels() == [] and r.whiteness_warning() is None
    assert set(r.residual_whiteness) == set(r.channels)
    assert all(0.8 < w < 1.5 for w in r.interval_widening.values()), r.interval_widening


def test_coloured_residuals_warn_and_widen(tmp_path):
    """A force sensor with slow coloured noise (AR(1), ρ = 0.99, 30 N): the whiteness test
    fails on the force, the CLI says so in one line, and every interval is widened well
    beyond the white-noise one (which the slow noise makes several times too narrow)."""
    run = rig_run(TRUE, "rasmc", "step", 3.0, seed=5)
    rng = np.random.default_rng(0)
    e = np.zeros(len(run.log))
    w = rng.standard_normal(len(run.log)) * 30.0 * np.sqrt(1 - 0.99**2)
    for k in range(1, e.size):
        e[k] = 0.99 * e[k - 1] + w[k]
    run.log["force_N"] += e
    write_log(run, tmp_path / "coloured.csv")
    r = calibrate(load_log(tmp_path / "coloured.csv"), n_starts=1, progress=False)
    assert r.coloured_channels() == ["force_N"]
    assert min(r.interval_widening.values()) > 2.0, r.interval_widening
    assert "HAC" in r.whiteness_warning()
    out = CliRunner().invoke(main, ["calibrate", str(tmp_path / "coloured.csv")])
    assert out.exit_code == 0, out.output
    warnings = [ln for ln in out.output.splitlines() if ln.startswith("warning: residuals are coloured")]
    assert len(warnings) == 1 and "force_N Ljung-Box p =" in warnings[0]


def test_hac_covariance_matches_monte_carlo():
    """Least squares y = Xb + AR(1) noise (ρ = 0.8, smooth regressors): the sandwich HAC
    variance agrees with the spread of the estimates over 300 noise draws; the classical
    s²(XᵀX)⁻¹ is several times too small."""
    n, rho = 2000, 0.8
    t = np.arange(n) / n
    X = np.stack([np.sin(2 * np.pi * 3 * t), np.cos(2 * np.pi * 5 * t)], axis=1)
    rng = np.random.default_rng(1)
    est, hac, classical = [], [], []
    for _ in range(300):
        w = rng.standard_normal(n)
        e = np.empty(n)
        e[0] = w[0] / np.sqrt(1 - rho**2)
        for k in range(1, n):
            e[k] = rho * e[k - 1] + w[k]
        b, *_ = np.linalg.lstsq(X, e, rcond=None)
        cov, _, cl = hac_covariance(X, X @ b - e, 1)
        est.append(b)
        hac.append(np.diag(cov))
        classical.append(np.diag(cl))
    mc = np.var(est, axis=0)
    assert np.all(np.abs(np.mean(hac, axis=0) / mc - 1) < 0.25), (np.mean(hac, axis=0), mc)
    assert np.all(np.mean(classical, axis=0) < mc / 3)


def test_bandwidth_ignores_bursty_scores_of_white_residuals():
    """White residuals times a sensitivity that comes in a burst (the initial state's, a
    step's: most of it in the first few hundred samples) have no autocorrelation, so the HAC
    bandwidth is 1 and the interval the white-noise one; the iid noise band ±2·√(log10 N / N)
    read the burst's noisier sample autocorrelations as correlation (L = 48–132 on four of
    these five draws: a noisy B, which narrowed intervals of the coverage benchmark to ×0.81
    on white residuals).  Coloured residuals still get a long bandwidth."""
    rng = np.random.default_rng(0)
    n = 10_000
    t = np.arange(n)
    burst = np.exp(-t / 300.0) * np.sin(t / 40.0)
    smooth = np.sin(2 * np.pi * t / 2000.0)
    for _ in range(5):
        g = np.stack([burst * rng.standard_normal(n), smooth * rng.standard_normal(n)], axis=1)
        assert bandwidth(g) == 1
    w = rng.standard_normal(n)
    e = np.zeros(n)
    for k in range(1, n):
        e[k] = 0.9 * e[k - 1] + w[k]
    assert bandwidth(np.stack([burst * w, smooth * e], axis=1)) > 30


def test_ljung_box_size_and_power():
    rng = np.random.default_rng(2)
    p_white = [ljung_box(rng.standard_normal(2000)) for _ in range(200)]
    assert 0.02 <= np.mean(np.array(p_white) < 0.05) <= 0.09  # the test's size
    x = rng.standard_normal(2000)
    assert ljung_box(x[1:] + 0.5 * x[:-1]) < 1e-6  # MA(1): coloured


def test_replay_refines_its_substeps_where_the_valve_flow_has_a_kink(tmp_path):
    """A chattering RASMC with the random disturbance drives the load pressure past the
    supply pressure: the valve's √(P_s − sgn(u)·P_L) kink makes 10 RK4 substeps first-order
    accurate (leakage +1.06 % ± 0.39 % on the 10 s log of benchmarks/calibration_coverage.py
    log 35), so the calibrator doubles them until the replay has converged, and the truth is
    inside every interval again."""
    plant = true_plant(np.random.default_rng(35))
    run = rig_run(plant, "rasmc_chattering", "random", 3.0, seed=35)
    assert np.max(np.abs(run.log["load_pressure_Pa"])) > plant.supply_pressure_Pa
    write_log(run, tmp_path / "kink.csv")
    r = calibrate(load_log(tmp_path / "kink.csv"), n_starts=1, progress=False)
    assert r.n_sub >= 20
    for name in DEFAULT_PARAMETERS:
        lo, hi = r.ci95[name]
        assert lo <= getattr(plant, name) <= hi, (name, r.estimates[name], r.ci95[name])


def test_position_noise_std_is_robust_to_the_disturbance_motion():
    """The σ of white noise on a logged position is recovered under a smooth 2 Hz motion and
    under a step of the disturbance cylinder (its corner samples do not move the median)."""
    rng = np.random.default_rng(4)
    t = np.arange(5000) * 1e-3
    step = np.where(t > 2.0, 1e-3 * (1 - np.exp(-100 * (t - 2.0)) * (1 + 100 * (t - 2.0))), 0.0)
    for motion in (1e-3 * np.sin(2 * np.pi * 2 * t), step):
        s = position_noise_std(motion + 2e-7 * rng.standard_normal(t.size))
        assert abs(s / 2e-7 - 1) < 0.1, s
    assert position_noise_std(np.zeros(100)) == 0.0


def test_a_position_of_sensor_noise_only_is_no_disturbance_input(tmp_path):
    """A rig run without disturbance logs the position sensor's noise (0.1 µm): replayed as an
    input it feeds k_f·noise (1.9 N RMS) into the force — errors in variables, which biased
    damping by ~+1 σ and bulk modulus by ~+0.5 σ on such logs.  It is recognised as noise
    only and not replayed; a step disturbance is still followed."""
    _, still = _log(tmp_path, "still", controller="pi", disturbance="none", duration_s=2.0)
    vd, xd, source = still.disturbance_input()
    assert vd is None and xd is None and "sensor noise only" in source, source
    _, step = _log(tmp_path, "step", controller="pi", disturbance="step", duration_s=2.0)
    assert step.disturbance_input()[1] is not None


def _coverage_benchmark():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "calibration_coverage.py"
    spec = importlib.util.spec_from_file_location("bench_calibration_coverage", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_coverage_benchmark_tells_a_bias_from_the_scatter():
    """The benchmark's interval statistics (issue 22): z = log error / σ has mean 0 and
    spread 1 for correct intervals whatever their widths, while the plain mean error is
    dominated by the widest; a bias of one σ shows in z_mean and in the weighted bias; the
    coverage's binomial tail is the chance of covering that few at a true 95 %."""
    from scipy.stats import binom

    bench = _coverage_benchmark()
    rng = np.random.default_rng(3)
    sig = np.exp(rng.uniform(np.log(1e-4), np.log(0.08), 400))  # σ from 0.01 % to 8 %

    def rows(shift):
        err = sig * (rng.standard_normal(sig.size) + shift)
        return [
            {
                "true": 1.0,
                "estimate": float(np.exp(e)),
                "ci95": [float(np.exp(e - 1.96 * s)), float(np.exp(e + 1.96 * s))],
                "covered": bool(abs(e) <= 1.96 * s),
            }
            for e, s in zip(err, sig)
        ]

    fair, biased = bench.interval_statistics(rows(0.0)), bench.interval_statistics(rows(1.0))
    assert abs(fair["z_mean"]) < 3 * fair["z_mean_se"] and 0.9 < fair["z_std"] < 1.1, fair
    assert abs(fair["bias_weighted"]) < 3 * fair["bias_weighted_se"] < 1e-4, (
        fair
    )  # as precise as the best logs
    assert biased["z_mean"] > 0.8 and biased["bias_weighted"] > 5 * biased["bias_weighted_se"], biased
    lo, hi = fair["coverage_interval"]
    assert lo < 0.95 < hi and hi - lo < 0.06, fair
    few = [dict(r, covered=i >= 5) for i, r in enumerate(rows(0.0)[:40])]  # 35 of 40 covered
    st = bench.interval_statistics(few)
    assert st["coverage_p"] == pytest.approx(binom.cdf(35, 40, 0.95)) and 0.03 < st["coverage_p"] < 0.07


def test_estimate_errors_are_the_noise_draw_not_a_bias(tmp_path):
    """On a closed-loop rig log without a disturbance (damping least informed: the benchmark's
    largest errors, issue 22) the first-order noise term at the truth (the benchmark's
    ``oracle``) has mean 0 and spread 1 over noise seeds — the replay, the noise model and
    the interval agree; no bias of the method — and the calibrator's error on a log is
    that log's noise term."""
    bench = _coverage_benchmark()
    z = []
    for k in range(16):
        run = rig_run(TRUE, "abc", "none", 3.0, seed=4, noise_seed=500 + k)
        write_log(run, tmp_path / f"n{k}.csv")
        z.append(list(bench.oracle(run, load_log(tmp_path / f"n{k}.csv"), 10).values()))
    z = np.array(z)
    assert np.all(np.abs(z.mean(axis=0)) < 3.0 / np.sqrt(len(z)) * 1.3), z.mean(axis=0)
    assert np.all((0.5 < z.std(axis=0, ddof=1)) & (z.std(axis=0, ddof=1) < 1.6)), z.std(axis=0, ddof=1)
    r = calibrate(load_log(tmp_path / "n0.csv"), progress=False)
    for i, name in enumerate(DEFAULT_PARAMETERS):
        sigma = np.log(r.ci95[name][1] / r.ci95[name][0]) / (2 * 1.959963984540054)
        fitted = np.log(r.estimates[name] / getattr(TRUE, name)) / sigma
        assert abs(fitted - z[0, i]) < 0.3, (name, fitted, z[0, i])
