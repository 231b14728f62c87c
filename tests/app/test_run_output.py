"""What `run` prints: the one-line summary with units, `--json` (one strict JSON object on
stdout, matching trials.csv), `-v`, and the progress bar's total and compile notice."""

import hashlib
import json
import math
import os
import signal
import threading

import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.cli import main
from ehfls_tune.tuning.search.progress import SearchProgress, run_interruptibly
from studies import TINY


def _run(tmp_path, *extra):
    p = tmp_path / "study.yaml"
    p.write_text(yaml.safe_dump(TINY))
    return CliRunner().invoke(
        main, ["run", str(p), "--results-dir", str(tmp_path / "res"), "--quiet", *extra]
    )


def test_summary_line_names_the_best_trial_with_units_and_the_feasible_count(tmp_path):
    res = _run(tmp_path)
    assert res.exit_code == 0, res.output
    trials = pd.read_csv(tmp_path / "res" / "tiny" / "trials.csv")
    feas = trials[trials.feasible]
    best = feas.loc[feas.rmse_mean.idxmin()]
    line = next(ln for ln in res.output.splitlines() if "best trial" in ln)
    assert f"best trial {int(best.number)}: rmse_mean {best.rmse_mean:.4g} N (feasible, " in line
    assert f"{len(feas)} of {len(trials)} feasible)" in line
    assert "{" not in line  # no Python dict


def test_json_is_one_strict_object_that_agrees_with_the_results_folder(tmp_path):
    res = _run(tmp_path, "--json")
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.stdout.splitlines() if ln.strip()]
    assert len(lines) == 1
    out = json.loads(lines[0], parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    trials = pd.read_csv(tmp_path / "res" / "tiny" / "trials.csv")
    assert out["n_complete"] == len(trials) == TINY["optimizer"]["n_trials"]
    assert out["n_feasible"] == int(trials.feasible.sum())
    assert out["objectives"] == {"rmse_mean": "N"}
    best = trials[trials.number == out["best_trial"]].iloc[0]
    assert math.isclose(out["best"]["rmse_mean"], best.rmse_mean, rel_tol=1e-12)
    assert {"trials.csv", "best.yaml", "summary.md"} <= set(out["files"])
    assert out["up_to_date"] is False and out["interrupted"] is False
    again = _run(tmp_path, "--json")  # resumed: nothing new, the same best
    out2 = json.loads(again.stdout)
    assert out2["up_to_date"] is True and out2["n_new"] == 0 and out2["best_trial"] == out["best_trial"]


def test_verbose_names_the_storage_and_the_files(tmp_path):
    res = _run(tmp_path, "-v")
    assert res.exit_code == 0, res.output
    assert "storage: sqlite:///" in res.output and "files: " in res.output and "trials.csv" in res.output


def test_progress_bar_has_a_total_and_shows_the_compile_notice_until_the_first_trials(capsys):
    bar = SearchProgress(10, "demo", compiling=True)
    assert bar.bar.total == 10
    assert "compiling (first run only)" in bar.bar.postfix
    bar.update(4, "best rmse_mean=3.2")
    assert bar._thread is None and bar.bar.n == 4 and "compiling" not in bar.bar.postfix
    bar.update(100)  # never beyond the total
    assert bar.bar.n == 10
    bar.close()
    quiet = SearchProgress(10, "demo", compiling=True, enabled=False)
    quiet.update(3)
    quiet.close()
    assert quiet.bar is None


def test_ctrl_c_while_compiling_reaches_the_caller_while_the_work_still_runs():
    """The compile runs in a daemon thread; the caller's thread waits in slices, so a
    SIGINT is raised in the caller although the work has not returned: here one long C call
    that never looks at signals (as an LLVM pass), which in the caller's own thread would
    delay the KeyboardInterrupt until it returned.  The work's own errors are re-raised."""
    finished = threading.Event()

    def work():
        hashlib.pbkdf2_hmac("sha256", b"pass", b"salt", 2_000_000)  # about a second, uninterruptible
        finished.set()

    threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT)).start()
    with pytest.raises(KeyboardInterrupt):
        run_interruptibly(work)
    assert not finished.is_set()
    assert finished.wait(120)

    def broken():
        raise ValueError("bad kernel")

    with pytest.raises(ValueError, match="bad kernel"):
        run_interruptibly(broken)


def test_show_flags_a_gain_at_a_bound_and_json_matches_the_table(tmp_path):
    """The default search (CMA-ES in the unit box, then its box-face probes) pushes k1_bar to
    its high bound 1e6 (seed 1, 64 trials): the chosen trial has it within 1 % of the search
    box of that bound (and not c1)."""
    doc = {**TINY, "optimizer": {"n_trials": 64, "batch_size": 8, "seed": 1}}
    p = tmp_path / "study.yaml"
    p.write_text(yaml.safe_dump(doc))
    ran = CliRunner().invoke(main, ["run", str(p), "--results-dir", str(tmp_path / "res"), "--quiet"])
    assert ran.exit_code == 0, ran.output
    assert "note: " in ran.output and "k1_bar at its high bound" in ran.output  # the run's summary
    assert (
        "Note: k1_bar = 1e+06 1/s^2 is at the high bound 1e+06 of the search box"
        in (tmp_path / "res" / "tiny" / "summary.md").read_text()
    )
    folder = str(tmp_path / "res" / "tiny")
    res = CliRunner().invoke(main, ["show", folder, "--top", "3"])
    assert res.exit_code == 0, res.output
    assert "h [1/s]" in res.output and "k1_bar [1/s^2]" in res.output  # gain columns carry units
    js = CliRunner().invoke(main, ["show", folder, "--top", "3", "--json"])
    out = json.loads(js.stdout)
    trials = pd.read_csv(tmp_path / "res" / "tiny" / "trials.csv")
    chosen = trials[trials.number == out["chosen_trial"]].iloc[0]
    assert out["at_bound"]["k1_bar"] == "high" and "c1" not in out["at_bound"]
    assert (
        f"has k1_bar = {chosen.k1_bar:.6g} 1/s^2 at the high bound 1e+06 of the search box "
        "(within 1 % of its range, in decades)" in res.output
    )
    assert out["n_trials"] == len(trials) and out["n_feasible"] == int(trials.feasible.sum())
    first = trials[trials.feasible].sort_values("rmse_mean").iloc[0]
    assert out["trials"][0]["number"] == int(first.number)
    assert out["trials"][0]["gains"]["c1"] == float(first.c1)
    assert out["gain_units"]["k1_bar"] == "1/s^2"


def test_the_study_names_its_objectives_for_the_dashboard(tmp_path):
    import optuna

    assert _run(tmp_path).exit_code == 0
    url = f"sqlite:///{tmp_path / 'res' / 'tiny' / 'study.db'}"
    assert optuna.load_study(study_name="tiny", storage=url).metric_names == ["rmse_mean"]


def test_export_and_codegen_json(tmp_path):
    """One JSON object each, naming what was written; the export's checksum is the file's."""
    from ehfls_tune.codegen.source import law_hash
    from ehfls_tune.rig.gainfile import load_gain_file

    assert _run(tmp_path).exit_code == 0
    out = tmp_path / "g.yaml"
    res = CliRunner().invoke(
        main, ["export", str(tmp_path / "res" / "tiny"), "-o", str(out), "--json", "--force"]
    )
    assert res.exit_code == 0, res.output
    js = json.loads(res.stdout)
    assert js["file"] == str(out) and js["format"] == "yaml"
    loaded = load_gain_file(out).doc
    assert js["checksum"] == loaded.checksum and js["violations"] == loaded.certificates.violations
    # a study without the q_margin constraint: Q > 0 is recorded, not required, not a violation
    assert loaded.certificates.q_margin_lmi["required"] is False
    assert not [v for v in loaded.certificates.violations if "Q not positive definite" in v]
    res = CliRunner().invoke(main, ["codegen", "--controller", "pi", "-o", str(tmp_path / "c"), "--json"])
    assert res.exit_code == 0, res.output
    js = json.loads(res.stdout)
    assert [p.rsplit("/", 1)[-1] for p in js["files"]] == ["ehfls_pi.h", "ehfls_pi.c"]
    assert js["law_hash"] == law_hash("pi") and all(
        (tmp_path / "c" / f).is_file() for f in ("ehfls_pi.h", "ehfls_pi.c")
    )


def test_at_bound_is_measured_in_the_search_box():
    """1 % of the range (of its decades for a log gain), not 1 % of the bound's value: a wide
    linear range, a narrow one and a log range."""
    from ehfls_tune.tuning.results.show import gains_at_bound
    from ehfls_tune.tuning.spec.study_file import StudySpec

    doc = {
        **TINY,
        "tune": {
            "h": {"low": 200.0, "high": 201.0, "log": False},  # 0.5 % wide: most values inside
            "c1": {"low": 10.0, "high": 1000.0, "log": False},  # 1 % of 990 from 10: up to 19.9
            "k1_bar": {"low": 1e-3, "high": 1e3, "log": True},  # six decades
        },
    }
    spec = StudySpec.model_validate(doc)
    assert gains_at_bound(spec, {"h": 200.5, "c1": 500.0, "k1_bar": 1.0}) == {}
    assert gains_at_bound(spec, {"h": 200.995, "c1": 15.0, "k1_bar": 1.1e-3}) == {
        "h": "high",
        "c1": "low",
        "k1_bar": "low",
    }
    assert gains_at_bound(spec, {"h": 200.02, "c1": 995.0, "k1_bar": 0.9e3}) == {
        "c1": "high",
        "k1_bar": "high",
    }
