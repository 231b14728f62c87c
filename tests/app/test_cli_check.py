"""`ehfls-tune check --controller …`: JSON contract, verdict as exit status, bad input."""

import json

from click.testing import CliRunner

from ehfls_tune.cli import main

KEYS = {"q_margin", "q_margin_lmi", "q_positive_definite", "sampled_data_certified", "spectral_radius_max"}
#: the issue-20 keys of `check --json` (timing and margins)
MARGIN_KEYS = {"timing", "gain_margin_dB", "phase_margin_deg", "delay_margin_samples", "spectral_radius_max"}


def run(*args):
    return CliRunner().invoke(main, ["check", *args])


def test_paper_rasmc_gains_q_positive_but_sampled_loop_not_certified():
    r = run("--controller", "rasmc", "--preset", "paper", "--json")
    data = json.loads(r.output)
    assert KEYS <= set(data)
    assert data["q_positive_definite"] is True and data["q_margin"] > 0
    assert abs(data["q_margin"] - data["q_margin_lmi"]) <= 1e-6 * data["q_margin"]
    assert data["sampled_data_certified"] is False and data["spectral_radius_max"] > 1
    assert r.exit_code == 1


def test_certified_abc_gains_below_the_default_margins_exit_1_and_table():
    """Certified (ρ < 1) but a gain margin of 4.8 dB and a delay margin of 0.6 samples: below
    the default requirements (6 dB, 30°, 1 sample), so exit 1; the text names the shortfall."""
    args = ["--controller", "abc"] + [
        f"--gain={k}={v}"
        for k, v in dict(k1=300, k2=300, k3=300, gamma2=0, gamma4=0, gamma5=0, F1=0, F2=0, F3=0).items()
    ]
    r = run(*args)
    assert r.exit_code == 1, r.output
    assert "— certified" in r.output and "timing: 0 sample(s) computation delay" in r.output
    assert (
        "margin requirements" in r.output and "NOT met" in r.output and "gain margin 4.77 dB < 6" in r.output
    )
    data = json.loads(run(*args, "--json").output)
    assert data["q_margin"] is None and data["sampled_data_certified"] is True
    assert MARGIN_KEYS <= set(data) and data["timing"]["delay_samples"] == 0
    assert 4.5 < data["gain_margin_dB"] < 5 and 0.5 < data["delay_margin_samples"] < 0.7
    one = json.loads(run(*args, "--json", "--delay-samples", "1").output)  # one more sample of delay
    assert one["timing"]["delay_samples"] == 1 and one["spectral_radius_max"] > 1
    assert one["gain_margin_dB"] is None and one["sampled_data_certified"] is False


def test_gain_file_on_the_stability_boundary_does_not_meet_the_default_margins():
    """tests/data/ideal_loop_quickstart.yaml (the quickstart gains committed before issue 20,
    tuned on the ideal loop, spectral radius 1 − 5e-8): the certificate holds, the margins are
    ~0 (exit 1); it warns that the rig code's timing differs."""
    r = run("tests/data/ideal_loop_quickstart.yaml", "--json")
    assert r.exit_code == 1
    data = json.loads(r.output)
    assert MARGIN_KEYS <= set(data)
    assert data["timing"] == {
        "delay_samples": 0,
        "sample_period_s": 0.001,
        "description": "0 sample(s) computation delay",
    }
    assert (
        data["gain_margin_dB"] < 0.01
        and data["phase_margin_deg"] < 0.1
        and data["delay_margin_samples"] < 0.01
    )
    assert data["reproduces"] and data["margin_problems"] and "rig code runs with 1" in data["timing_warning"]
    text = run("tests/data/ideal_loop_quickstart.yaml")
    assert text.exit_code == 1 and "warning: certified for 0 sample(s)" in text.output
    assert "margin requirements" in text.output and "NOT met" in text.output
    one = json.loads(run("tests/data/ideal_loop_quickstart.yaml", "--json", "--delay-samples", "1").output)
    assert one["timing"]["delay_samples"] == 1 and one["spectral_radius_max"] > 1


def test_bad_input_one_line_exit_2():
    for args in (
        ["--controller", "rasmc", "--preset", "paper", "--gain", "zz=1"],
        ["--controller", "lqr"],
        [],
        ["--controller", "rasmc", "--gain", "h=1"],
    ):
        r = run(*args)
        assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1, (args, r.output)


def test_the_committed_quickstart_gains_meet_the_default_margins_on_the_rig_timing():
    """results/quickstart/best.yaml, tuned on the rig loop (issue 20): exit 0, no timing warning."""
    r = run("results/quickstart/best.yaml", "--json")
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert data["timing"]["delay_samples"] == 1 and data["timing_warning"] is None
    assert data["margin_problems"] == [] and data["spectral_radius_max"] <= 0.999
    assert (
        data["gain_margin_dB"] >= 6 - 1e-6
        and data["phase_margin_deg"] >= 30
        and data["delay_margin_samples"] >= 1 - 1e-6
    )
