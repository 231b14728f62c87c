"""Frequency response of the linearised 1 kHz loop (stability/frequency.py, ``ehfls-tune frequency``).

Cross-checks by independent methods: the linear curve against simulated sine dwells
through the engine (tracking and surplus force), the loop's pieces against the certificate's
Jacobian and finite differences of the real map, the margins against the eigenvalues of
the loop with the extra gain / delay, and the delay identity G_k = G_0·e^{−jωkT}.
"""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import STABLE_GAINS

from ehfls_tune.cli import main
from ehfls_tune.stability.frequency import (
    LoopPieces,
    frequency_response,
    loop_pieces,
    sine_dwells,
    verify,
)
from ehfls_tune.stability.linearise import linearisation_gains, linearise
from ehfls_tune.stability.sample_map import one_sample_map

#: RASMC gains tuned with rig sensors (results/rasmc_robust, before issue 20): stable with
#: one sample of delay (phase margin ≈ 4°: a resonance at ≈ 110 Hz the dwells must follow)
RASMC_DELAY_OK = dict(
    h=216.84467207473273,
    beta=0.4256313118103244,
    c1=362.94628941021523,
    c2=23.505899929562347,
    k1_bar=274.37027348498896,
    k2_bar=212.0848489225786,
    eps1=8.631429573636276e-21,
    eps2=8.907236117024796e-28,
    eps3=0.9155995686871093,
    phi=3207.8199090444923,
)
CASES = {
    ("pi", 0): STABLE_GAINS["pi"],
    ("pi", 1): STABLE_GAINS["pi"],
    ("rasmc", 0): STABLE_GAINS["rasmc"],
    ("rasmc", 1): RASMC_DELAY_OK,
}
KEYS = {
    "frequencies_Hz",
    "magnitude_dB",
    "phase_deg",
    "surplus_magnitude_dB_N_per_mm",
    "surplus_phase_deg",
    "bandwidth_Hz",
    "double_ten_Hz",
    "gain_margin_dB",
    "phase_margin_deg",
    "delay_margin_samples",
    "timing",
}


@pytest.mark.parametrize("controller,k", list(CASES))
def test_linear_curve_matches_sine_dwells(controller, k):
    """≥ 5 linear dwells, each within 1 dB / 5° of the linear curve (up to ≥ 0.7·bandwidth)."""
    gains = CASES[controller, k]
    fr = frequency_response(controller, gains, delay_samples=k)
    assert fr.stable
    rep = verify(fr, controller, gains)
    linear = [d for d in rep["dwells"] if d["linear"]]
    assert rep["passed"] and len(linear) >= 5, rep
    assert max(d["frequency_Hz"] for d in linear) >= min(0.7 * fr.bandwidth_Hz, 100.0)
    for d in linear:
        assert abs(d["delta_dB"]) <= 1.0 and abs(d["delta_deg"]) <= 5.0


def test_surplus_force_matches_disturbance_dwells():
    """(F_r − F)/x_d from the linear loop = the simulated disturbance-actuator dwell."""
    fs = [1.0, 10.0, 50.0, 200.0]
    fr = frequency_response("pi", STABLE_GAINS["pi"], frequencies_Hz=fs)
    dw = sine_dwells("pi", STABLE_GAINS["pi"], frequencies_Hz=fs, surplus_mm=1e-3)
    for d, s in zip(dw, fr.surplus_N_per_mm):
        assert d["linear"], d
        assert abs(d["magnitude_dB"] - 20 * math.log10(abs(s))) <= 0.05
        assert abs((d["phase_deg"] - math.degrees(np.angle(s)) + 180) % 360 - 180) <= 0.5
    # beyond the loop's bandwidth the controller no longer acts: the passive spring k_f
    assert abs(abs(fr.surplus_N_per_mm[-1]) / 19e3 - 1) < 0.1


def test_integral_action_has_unit_dc_gain():
    """PI's integrator: F/F_r → 1 (0 dB, 0°) as ω → 0, with and without delay."""
    for k in (0, 1):
        fr = frequency_response("pi", STABLE_GAINS["pi"], delay_samples=k, frequencies_Hz=[1e-3, 1e-2])
        assert np.all(np.abs(fr.magnitude_dB) < 1e-3) and np.all(np.abs(fr.phase_deg) < 0.01)


def test_delay_rotates_the_open_loop_phase_by_exactly_omega_k_T():
    p = loop_pieces("rasmc", STABLE_GAINS["rasmc"])
    g0 = frequency_response("rasmc", {}, pieces=p).loop
    f = frequency_response("rasmc", {}, pieces=p).frequencies_Hz
    for k in (1, 2, 4):
        gk = frequency_response("rasmc", {}, pieces=p, delay_samples=k).loop
        assert np.allclose(gk, g0 * np.exp(-2j * np.pi * f * k * 1e-3), rtol=1e-12, atol=0)


def test_pieces_reproduce_the_certificate_jacobian_and_the_real_map():
    """A_x + B_u K_x is the certificate's A; B_r + B_u K_r matches central differences of the
    compiled (numba) map in the reference inputs."""
    for controller, gains in (("pi", STABLE_GAINS["pi"]), ("rasmc", RASMC_DELAY_OK)):
        p = loop_pieces(controller, gains)
        m = one_sample_map(controller, linearisation_gains(controller, gains))
        lin = linearise(m, 5e3)
        assert np.allclose(p.A_x + np.outer(p.B_u, p.K_x), lin.A, rtol=1e-12, atol=0)
        ref = np.array([5e3, 0.0, 0.0, 0.0])
        for i, h in enumerate((1e-2, 1.0, 1e2, 1e4)):
            up, dn = ref.copy(), ref.copy()
            up[i] += h
            dn[i] -= h
            fd = (m(lin.state, *up) - m(lin.state, *dn)) / (2 * h)
            ad = p.B_r[:, i] + p.B_u * p.K_r[i]
            assert np.allclose(fd, ad, rtol=1e-5, atol=1e-9 * np.abs(ad).max()), (controller, i)


def _scaled(p: LoopPieces, alpha: float) -> LoopPieces:
    kx = alpha * p.K_x
    return LoopPieces(**{**p.__dict__, "K_x": kx, "A_cl": p.A_x + np.outer(p.B_u, kx)})


@pytest.mark.parametrize("controller,k", list(CASES))
def test_margins_agree_with_the_loop_made_unstable(controller, k):
    """Gain margin: ±3 % around 10^(GM/20) on K_x crosses ρ = 1; delay margin: the next
    whole sample of delay beyond it is unstable, the one before stable; and adding one
    sample lowers the delay margin by exactly one sample."""
    gains = CASES[controller, k]
    fr = frequency_response(controller, gains, delay_samples=k)
    mg = fr.margins()
    p = fr.pieces
    alpha = 10 ** (mg["gain_margin_dB"] / 20)
    assert _scaled(p, 0.97 * alpha).closed_loop_radius(k) < 1 < _scaled(p, 1.03 * alpha).closed_loop_radius(k)
    dm = mg["delay_margin_samples"]
    assert p.closed_loop_radius(k + math.floor(dm)) < 1 < p.closed_loop_radius(k + math.floor(dm) + 1)
    if k + 1 <= 4 and dm > 1:
        more = frequency_response(controller, gains, delay_samples=k + 1, pieces=p).margins()
        assert abs(more["delay_margin_samples"] - (dm - 1)) < 1e-3


def test_unstable_loop_reports_no_bandwidth_and_no_margins():
    fr = frequency_response("rasmc", STABLE_GAINS["rasmc"], delay_samples=1)  # ρ ≈ 1.05
    assert not fr.stable and fr.bandwidth_Hz == 0 and fr.double_ten_Hz == 0
    assert all(v is None for v in fr.margins().values())


def _strict(text: str) -> dict:
    def bad(c):
        raise ValueError(f"non-finite {c} in JSON")

    return json.loads(text, parse_constant=bad)


def test_cli_json_keys_exit_status_and_verify(tmp_path):
    r = CliRunner().invoke(main, ["frequency", "results/rasmc_robust/best.yaml", "--json"])
    assert r.exit_code == 0, r.output
    data = _strict(r.output)
    assert KEYS <= set(data)
    n = len(data["frequencies_Hz"])
    assert (
        n == len(data["magnitude_dB"]) == len(data["phase_deg"]) == len(data["surplus_magnitude_dB_N_per_mm"])
    )
    assert data["frequencies_Hz"][-1] == pytest.approx(500.0)
    assert data["timing"] == {  # the gain file's own timing: tuned on the rig loop
        "delay_samples": 1,
        "sample_period_s": 0.001,
        "description": "1 sample(s) computation delay",
    }
    assert 0 < data["double_ten_Hz"] <= data["bandwidth_Hz"]
    # another true plant (the controller keeps the file's model): another response
    r = CliRunner().invoke(
        main,
        [
            "frequency",
            "results/rasmc_robust/best.yaml",
            "--plant",
            "studies/calibration/true_plant.yaml",
            "--json",
        ],
    )
    other = _strict(r.output)
    assert r.exit_code == 0 and other["plant"] == "studies/calibration/true_plant.yaml"
    assert abs(other["double_ten_Hz"] - data["double_ten_Hz"]) > 0.1  # robust gains: 18.5 vs 21.2 Hz
    gap = np.abs(
        np.array(other["surplus_magnitude_dB_N_per_mm"]) - np.array(data["surplus_magnitude_dB_N_per_mm"])
    )
    assert gap.max() > 1.0  # the true plant's stiffness shows in the surplus force (26 dB here)
    png = tmp_path / "bode.png"
    r = CliRunner().invoke(
        main,
        [
            "frequency",
            "results/rasmc_robust/best.yaml",
            "--delay-samples",
            "1",
            "--verify",
            "--plot",
            str(png),
        ],
    )
    assert r.exit_code == 0, r.output
    assert "1 sample(s) computation delay" in r.output and "verify: passed" in r.output
    assert png.stat().st_size > 10_000
    # the plot is the toolkit's own: replaced only with --force
    r = CliRunner().invoke(main, ["frequency", "results/rasmc_robust/best.yaml", "--plot", str(png)])
    assert r.exit_code == 2 and "--force" in r.output


def test_cli_unstable_loop_exits_1():
    r = CliRunner().invoke(
        main, ["frequency", "tests/data/ideal_loop_quickstart.yaml", "--delay-samples", "4", "--json"]
    )
    assert r.exit_code == 1
    data = _strict(r.output)
    assert data["stable"] is False and data["bandwidth_Hz"] == 0 and data["gain_margin_dB"] is None


@pytest.mark.parametrize(
    "args,needle",
    [
        (["nosuch.yaml"], "nosuch.yaml"),
        (["results/quickstart/best.yaml", "--delay-samples", "5"], "0..4"),
        (["results/quickstart/best.yaml", "--delay-samples", "-1"], "0..4"),
        (["results/quickstart/best.yaml", "--delay-samples", "0.5"], "0..4"),
        (["results/quickstart/best.yaml", "--delay-samples", "one"], "0..4"),
        (["results/quickstart/best.yaml", "--operating-force", "nan"], "--operating-force"),
        (["results/quickstart/best.yaml", "--plot", "bode.txt"], "bode.txt"),
        (["results/quickstart/best.yaml", "--plant", "nosuch_plant.yaml"], "nosuch_plant.yaml"),
    ],
)
def test_bad_input_one_line_exit_2(args, needle):
    r = CliRunner().invoke(main, ["frequency", *args])
    assert r.exit_code == 2, r.output
    assert len(r.output.strip().splitlines()) == 1 and needle in r.output, r.output


def test_bandwidth_and_double_ten_as_study_objective_and_constraint():
    from ehfls_tune.stability.frequency import frequency_metrics
    from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
    from ehfls_tune.tuning.spec.study_file import StudySpec

    doc = {
        "name": "bw",
        "controller": "pi",
        "tune": ["kp", "ki"],
        "scenarios": [{"reference": "sine"}],
        "duration_s": 0.2,
        "objectives": [{"metric": "rmse"}, {"metric": "bandwidth_Hz"}],
        "constraints": [{"type": "double_ten_Hz", "min": 2.0}],
        "margins": "none",  # only the frequency constraint under test
        "optimizer": {"sampler": "nsga2"},
    }
    pr = TuningProblem(StudySpec.model_validate(doc))
    assert pr.objective_names == ["rmse_mean", "neg_bandwidth_Hz"]
    assert pr.constraint_names == ["diverged", "double_ten_Hz"]
    X = np.array([[1e-5, 1e-5], [1e-4, 1e-3]])
    ev = pr.evaluate(X)
    ref = frequency_metrics("pi", ev.gains)
    assert np.array_equal(ev.F[:, 1], -ref["bandwidth_Hz"]) and ev.F[0, 1] < -10
    assert np.array_equal(ev.G[:, 1], 2.0 - ref["double_ten_Hz"])
    assert ev.G[0, 1] < 0 < ev.G[1, 1]  # the second set is unstable: 0 Hz
    for bad in (
        {"objectives": [{"metric": "bandwidth_Hz", "aggregate": "worst"}]},
        {"constraints": [{"type": "bandwidth_Hz"}]},
        {"constraints": [{"type": "bandwidth_Hz", "max": 3}]},
        {"constraints": [{"type": "double_ten_Hz", "min": -1}]},
    ):
        with pytest.raises(ValueError):
            StudySpec.model_validate({**doc, **bad})
