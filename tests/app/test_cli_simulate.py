"""`ehfls-tune simulate`: the JSON contract and every bad-input case (exit 2, one line)."""

import json

import pytest
from click.testing import CliRunner

from ehfls_tune.cli import main

KEYS = {"rmse_N", "peak_error_N", "chattering_energy_V2", "saturation_fraction", "diverged"}


def run(*args):
    return CliRunner().invoke(main, ["simulate", *args])


def test_json_contract_and_values_match_api():
    r = run(
        "--controller",
        "rasmc",
        "--preset",
        "paper",
        "--gain",
        "eps1=0",
        "--gain",
        "eps2=0",
        "--gain",
        "eps3=0",
        "--disturbance",
        "step",
        "--json",
    )
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert KEYS <= set(data)
    assert isinstance(data["diverged"], bool)
    from ehfls_tune.control import get_controller
    from ehfls_tune.model.scenarios import Scenario
    from ehfls_tune.sim.simulate import simulate

    g = get_controller("rasmc").resolve("paper", dict(eps1=0, eps2=0, eps3=0))
    api = simulate("rasmc", g, Scenario(disturbance="step")).run_summary()
    assert data["rmse_N"] == api["rmse_N"]


def test_table_plot_and_trace(tmp_path):
    png, csv = tmp_path / "f.png", tmp_path / "t.csv"
    r = run(
        "--controller",
        "pi",
        "--gain",
        "kp=1e-4",
        "--gain",
        "ki=1e-5",
        "--duration",
        "0.5",
        "--plot",
        str(png),
        "--trace",
        str(csv),
    )
    assert r.exit_code == 0, r.output
    assert "RMSE" in r.output and png.stat().st_size > 1000
    import pandas as pd

    df = pd.read_csv(csv, comment="#")  # the first line: the toolkit's marker
    assert len(df) == 500 and {"t_s", "force_N", "reference_N", "valve_V"} <= set(df.columns)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--controller", "pid"], "allowed: pi, abc, rasmc"),
        (["--controller", "rasmc", "--preset", "paper", "--gain", "hh=1"], "unknown gain 'hh'"),
        (["--controller", "rasmc", "--gain", "h=1"], "missing gain 'beta'"),
        (["--controller", "rasmc", "--preset", "paper", "--gain", "h=inf"], "h="),
        (["--controller", "rasmc", "--preset", "paper", "--gain", "h=nan"], "h="),
        (["--controller", "rasmc", "--preset", "paper", "--gain", "h=-3"], "allowed: finite values >= 0"),
        (["--controller", "rasmc", "--preset", "paper", "--gain", "h=abc"], "not a number"),
        (["--controller", "rasmc", "--preset", "nope"], "unknown preset 'nope'"),
        (["--controller", "rasmc", "--preset", "paper", "--reference", "square"], "reference='square'"),
        (["--controller", "rasmc", "--preset", "paper", "--disturbance", "big"], "allowed: none, step"),
        (["--controller", "rasmc", "--preset", "paper", "--sensors", "lab"], "allowed: ideal, rig"),
        (["--controller", "rasmc", "--preset", "paper", "--duration", "-1"], "--duration"),
        (["--controller", "rasmc", "--preset", "paper", "--n-sub", "0"], "--n-sub"),
        (["--controller", "rasmc", "--preset", "paper", "--n-sub", "2.5"], "--n-sub"),
        (["--controller", "abc", "--preset", "paper", "--option", "scaling=huge"], "allowed: scaled, paper"),
        (["--controller", "rasmc", "--preset", "paper", "--gain", "h"], "expected NAME=VALUE"),
    ],
)
def test_bad_input_is_one_line_exit_2(args, needle):
    r = run(*args)
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert len(lines) == 1, r.output
    assert needle in lines[0]
    assert "Traceback" not in r.output


def test_click_usage_errors_are_one_line_too():
    import subprocess
    import sys

    for args in (["simulate", "--controler", "pi"], ["run"], ["export", "results/x"], ["nosuchcommand"]):
        r = subprocess.run([sys.executable, "-m", "ehfls_tune.cli", *args], capture_output=True, text=True)
        assert r.returncode == 2, args
        assert len(r.stderr.strip().splitlines()) == 1 and "error" in r.stderr, (args, r.stderr)
        assert "Traceback" not in r.stderr
