"""What a rig engineer sees (issue 14): units, the chosen trial, the report's evidence,
no secrets or machine paths in outputs, named trace columns."""

from __future__ import annotations

import json
import os
import shutil
import uuid
from pathlib import Path

import click
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune import __version__
from ehfls_tune.cli import main
from ehfls_tune.model.scenarios import Scenario
from ehfls_tune.schema import source_revision
from ehfls_tune.sim.simulate import CONTROLLER_TRACE_COLUMNS, simulate
from ehfls_tune.tuning.spec.labels import objective_title
from ehfls_tune.tuning.spec.study_file import load_study
from ehfls_tune.tuning.store.storage import safe_url

DATA = Path(__file__).resolve().parents[1] / "data"
PG_URL = os.environ.get("EHFLS_TEST_PG", "postgresql://postgres@127.0.0.1:5432/test")


def test_objective_titles_carry_units():
    assert objective_title("rmse_mean") == "RMSE, mean over scenarios [N]"
    assert objective_title("chattering_energy_worst") == "chattering energy, worst scenario [V²]"
    assert objective_title("peak_error_cvar0.9").endswith("[N]")


def test_show_marks_the_knee_and_labels_units():
    r = CliRunner().invoke(main, ["show", str(DATA / "results" / "tiny_pareto"), "--top", "2"])
    assert r.exit_code == 0, r.output
    knee = yaml.safe_load((DATA / "results" / "tiny_pareto" / "best.yaml").read_text())["provenance"]["trial"]
    assert "[N]" in r.output and "[V²]" in r.output and "knee" in r.output
    marked = [line for line in r.output.splitlines() if line.startswith("*")]
    assert len(marked) == 1 and marked[0].split()[1] == str(knee)  # listed even if not in the top 2


def test_report_names_version_revision_hash_units_and_gain_file(tmp_path):
    from ehfls_tune.app.html_report import write_report

    folder = DATA / "results" / "tiny_pareto"
    exported = tmp_path / "rig.yaml"
    r = CliRunner().invoke(main, ["export", str(folder), "--knee", "--force", "-o", str(exported)])
    assert r.exit_code == 0, r.output
    other = DATA / "results" / "tiny_step" / "best.yaml"
    html = write_report(folder, tmp_path / "r.html", gain_files=[exported, other]).read_text(encoding="utf-8")
    spec, _ = load_study(DATA / "studies" / "tiny_pareto.yaml")
    assert f"ehfls_tune {__version__}" in html
    assert source_revision().split("+")[0] in html
    assert spec.problem_hash() in html
    assert yaml.safe_load(exported.read_text())["checksum"] in html
    assert "NOT from this study" in html  # tiny_step's gain file is flagged
    assert str(tmp_path) not in html  # names only, no machine path
    assert "RMSE, mean over scenarios [N]" in html
    for o in spec.objectives:
        assert objective_title(o.label) in html


def test_trace_columns_are_named_per_controller():
    gains = {"pi": {"kp": 1e-4, "ki": 1e-5}, "rasmc": None, "abc": None}
    from ehfls_tune.control import get_controller

    for name, cols in CONTROLLER_TRACE_COLUMNS.items():
        g = gains[name] or get_controller(name).resolve("paper")
        df = simulate(name, g, Scenario(duration_s=0.05), traces=True).trace_frame()
        assert set(cols.values()) <= set(df.columns)
        assert not {"aux", "memory0", "memory1", "memory2"} & set(df.columns)
    docs = (Path(__file__).resolve().parents[2] / "docs" / "model.md").read_text()
    for cols in CONTROLLER_TRACE_COLUMNS.values():
        for c in cols.values():
            assert f"`{c}`" in docs, c


def test_storage_password_is_masked():
    assert safe_url("postgresql://u:s3cret@host/db") == "postgresql://u:***@host/db"
    assert safe_url("sqlite:///results/x/study.db") == "sqlite:///results/x/study.db"


@pytest.mark.postgres
def test_summary_and_study_json_hold_no_secret_or_machine_path(tmp_path):
    from ehfls_tune.app.run import run_study

    studies = tmp_path / "studies"
    studies.mkdir()
    shutil.copy(DATA / "studies" / "tiny_step.yaml", studies / "tiny_step.yaml")
    url = PG_URL.replace("postgres@", "postgres:hunter2@", 1)  # trust auth ignores the password
    name = f"secret_{uuid.uuid4().hex[:8]}"
    run_study(
        studies / "tiny_step.yaml",
        n_trials=3,
        storage=url,
        study_name=name,
        results_root=tmp_path / "results",
        progress=False,
    )
    out = tmp_path / "results" / name
    summary = (out / "summary.md").read_text()
    assert "hunter2" not in summary and "postgres:***@" in summary
    assert "sampled plants" not in summary and "* scenarios: 1," in summary
    meta = json.loads((out / "study.json").read_text())
    assert not Path(meta["base_dir"]).is_absolute() and str(tmp_path) not in (out / "study.json").read_text()
    # the relative base folder still resolves (scenario files are found from it)
    from ehfls_tune.rig.export import load_results

    assert load_results(out)[1] == studies.resolve()


def test_help_shows_defaults_and_full_command_summaries():
    top = CliRunner().invoke(main, ["--help"])
    assert top.exit_code == 0
    flat = " ".join(top.output.split())
    for name, cmd in main.commands.items():
        assert " ".join(cmd.get_short_help_str(10_000).split()) in flat, name  # never cut with "..."
        r = CliRunner().invoke(main, [name, "--help"])
        assert r.exit_code == 0, name
        text = " ".join(r.output.split())
        for p in cmd.params:
            if (
                not isinstance(p, click.Option)
                or p.required
                or p.is_flag
                or p.multiple
                or not isinstance(p.default, (str, int, float))
            ):
                continue  # no default to show
            assert f"[default: {p.default}" in text, (name, p.name)
    commands = top.output.split("Commands:")[1]
    assert not any(line.rstrip().endswith("...") for line in commands.splitlines())


def test_python_dash_m_runs_the_cli():
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-m", "ehfls_tune", "gains", "--controller", "pi"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0 and "kp" in r.stdout
