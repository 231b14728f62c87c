"""`ehfls-tune check --controller …`: JSON contract, verdict as exit status, bad input."""

import json

from click.testing import CliRunner

from ehfls_tune.cli import main

KEYS = {"q_margin", "q_margin_lmi", "q_positive_definite", "sampled_data_certified", "spectral_radius_max"}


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


def test_certified_abc_gains_exit_0_and_table():
    args = ["--controller", "abc"] + [
        f"--gain={k}={v}"
        for k, v in dict(k1=300, k2=300, k3=300, gamma2=0, gamma4=0, gamma5=0, F1=0, F2=0, F3=0).items()
    ]
    r = run(*args)
    assert r.exit_code == 0, r.output
    assert "certified" in r.output and "NOT" not in r.output
    data = json.loads(run(*args, "--json").output)
    assert data["q_margin"] is None and data["sampled_data_certified"] is True


def test_bad_input_one_line_exit_2():
    for args in (
        ["--controller", "rasmc", "--preset", "paper", "--gain", "zz=1"],
        ["--controller", "lqr"],
        [],
        ["--controller", "rasmc", "--gain", "h=1"],
    ):
        r = run(*args)
        assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1, (args, r.output)
