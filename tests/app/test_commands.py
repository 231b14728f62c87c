"""The command modules (app/commands_simulate.py, commands_study.py, commands_rig.py): every
command they define is the CLI's command of that name, and their functions, called directly
(``command.callback``), print what the toolkit's own functions compute."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ehfls_tune.app import commands_rig, commands_simulate, commands_study
from ehfls_tune.cli import main
from ehfls_tune.codegen.law import step_function
from ehfls_tune.codegen.source import law_hash
from ehfls_tune.control.pi import PI

RESULTS = Path(__file__).resolve().parents[1] / "data" / "results"


def test_every_command_of_the_modules_is_the_clis():
    commands = commands_simulate.COMMANDS + commands_study.COMMANDS + commands_rig.COMMANDS
    names = [c.name for c in commands]
    assert len(set(names)) == len(names)
    for c in commands:
        assert main.commands[c.name] is c
    assert {"simulate", "gains", "calibrate", "run", "show", "export", "check", "codegen", "replay"} <= set(
        names
    )


def test_gains_prints_the_controller_gain_space(capsys):
    commands_simulate.gains_cmd.callback("pi", True)
    records = json.loads(capsys.readouterr().out)
    assert [(r["name"], r["unit"], r["low"], r["high"]) for r in records] == [
        (g.name, g.unit, g.low, g.high) for g in PI.gains
    ]
    assert {r["name"]: r["paper"] for r in records} == dict(PI.presets["paper"])


def test_show_prints_the_best_trials_of_the_committed_results(capsys):
    commands_study.show.callback(str(RESULTS / "tiny_step"), 3, True)
    out = json.loads(capsys.readouterr().out)
    assert (out["n_trials"], out["n_feasible"], out["chosen_trial"]) == (30, 16, 28)
    assert len(out["trials"]) == 3 and out["trials"][0]["number"] == 28
    values = [t["objectives"]["rmse_mean"] for t in out["trials"]]
    assert values == sorted(values)


def test_codegen_writes_the_law_and_reports_its_hash(capsys, tmp_path):
    commands_rig.codegen.callback("pi", (), str(tmp_path), False, True)
    out = json.loads(capsys.readouterr().out)
    assert out["law_hash"] == law_hash("pi") and out["controller"] == "pi"
    assert out["n_instructions"] == step_function("pi").n_instructions()
    assert sorted(Path(p).name for p in out["files"]) == ["ehfls_pi.c", "ehfls_pi.h"]
    assert all(Path(p).is_file() for p in out["files"])


def test_check_of_the_committed_best_yaml_reproduces_but_misses_the_margins(capsys):
    """tiny_step was tuned with ``margins: none``: its best.yaml re-simulates to the recorded
    metrics (no drift) but misses the default margin requirements — exit status 1."""
    with pytest.raises(SystemExit) as exit_:
        commands_rig.check.callback(
            str(RESULTS / "tiny_step/best.yaml"), None, None, None, (), (), True, None, None
        )
    rep = json.loads(capsys.readouterr().out)
    assert exit_.value.code == 1 and rep["ok"] is False
    assert rep["schema_ok"] and rep["checksum_ok"] and rep["reproduces"] and rep["drift"] == []
    assert any("gain margin" in p and "< 6" in p for p in rep["margin_problems"])
    assert rep["gain_margin_dB"] < rep["requirements"]["gain_margin_dB"]
