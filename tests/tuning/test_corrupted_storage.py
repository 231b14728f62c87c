"""A storage already corrupted by the old behaviour (issue 21, class 2): before the writer
claim, two `run` of one SQLite study at once left trial rows sharing a number (and more
trials than the budget).  Optuna's reader folds such rows, so a rerun said "up to date".

The corrupted storage is built by reproducing what the two racing runs did — the same
trial rows stored twice, as two transactions counting the same earlier rows number them —
with SQL, not by racing processes.  Every command that reads the storage refuses it with
one line (exit 2) and changes nothing; ``run --overwrite`` starts the study again.
"""

from __future__ import annotations

import hashlib

import pytest
from click.testing import CliRunner
from sqlalchemy import text

from ehfls_tune.cli import main
from ehfls_tune.tuning.store.storage import make_storage
from studies import stored_numbers, study_file

#: tables holding one row per trial (copied along with the trial row)
_PER_TRIAL = (
    "trial_params",
    "trial_values",
    "trial_user_attributes",
    "trial_system_attributes",
    "trial_intermediate_values",
    "trial_heartbeats",
)


def copy_trials(url: str, name: str, renumber: bool) -> None:
    """Store every trial of ``name`` a second time: with the same numbers (what two racing
    SQLite runs left) or, ``renumber``, with the next numbers (a budget overshoot with unique
    numbers, as on PostgreSQL)."""
    engine = make_storage(url).engine
    with engine.begin() as c:
        (sid,) = c.execute(text("SELECT study_id FROM studies WHERE study_name = :n"), {"n": name}).one()
        rows = c.execute(
            text("SELECT trial_id, number FROM trials WHERE study_id = :s ORDER BY number"), {"s": sid}
        ).all()
        shift = len(rows) if renumber else 0
        for tid, number in rows:
            cols = [r[1] for r in c.execute(text("PRAGMA table_info(trials)")) if r[1] != "trial_id"]
            sel = ", ".join(":num" if col == "number" else col for col in cols)
            c.execute(
                text(f"INSERT INTO trials ({', '.join(cols)}) SELECT {sel} FROM trials WHERE trial_id = :t"),
                {"t": tid, "num": number + shift},
            )
            new = c.execute(text("SELECT MAX(trial_id) FROM trials")).scalar()
            for table in _PER_TRIAL:
                tcols = [r[1] for r in c.execute(text(f"PRAGMA table_info({table})"))]
                keep = [x for x in tcols if x not in (tcols[0], "trial_id")]  # id column first
                c.execute(
                    text(
                        f"INSERT INTO {table} (trial_id, {', '.join(keep)}) "
                        f"SELECT :new, {', '.join(keep)} FROM {table} WHERE trial_id = :t"
                    )
                    if keep
                    else text("SELECT 1"),
                    {"t": tid, "new": new},
                )


def snapshot(folder):
    """sha256 of every result file, and the storage's contents (its bytes move with WAL checkpoints)."""
    import sqlite3

    files = {
        f.name: hashlib.sha256(f.read_bytes()).hexdigest()
        for f in sorted(folder.iterdir())
        if f.is_file() and not f.name.startswith("study.db")
    }
    con = sqlite3.connect(folder / "study.db")
    try:
        files["study.db"] = "\n".join(con.iterdump())
    finally:
        con.close()
    return files


def one_line_refusal(args, *needles):
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 2, r.output
    assert len(r.output.strip().splitlines()) == 1 and "Traceback" not in r.output, r.output
    for n in needles:
        assert n in r.output, r.output
    return r.output


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished 8-trial SQLite study and its results folder (computed once)."""
    tmp = tmp_path_factory.mktemp("corrupt")
    p = study_file(tmp, "crs", n_trials=8, sampler="random")
    res = tmp / "res"
    r = CliRunner().invoke(main, ["run", str(p), "--results-dir", str(res), "--quiet"])
    assert r.exit_code == 0, r.output
    return p, res


@pytest.fixture
def study(finished, tmp_path):
    """A private copy of the finished study (study file, results folder with its study.db)."""
    import shutil

    p, res = finished
    mine = tmp_path / "res"
    shutil.copytree(res, mine)
    return p, mine, f"sqlite:///{mine / 'crs' / 'study.db'}"


@pytest.mark.parametrize("renumber", [False, True], ids=["duplicate-numbers", "over-budget"])
def test_every_command_refuses_a_corrupted_storage_and_changes_nothing(study, renumber):
    p, res, url = study
    folder = res / "crs"
    copy_trials(url, "crs", renumber)
    before, rows_before = snapshot(folder), stored_numbers(url, "crs")
    assert len(rows_before) == 16
    what = (
        "16 trial rows but only 8 trial numbers" if not renumber else "16 complete trials for a budget of 8"
    )
    run = ["run", str(p), "--results-dir", str(res), "--quiet"]
    line = one_line_refusal(run, f"storage {url}", "study 'crs'", what, "--overwrite", "nothing changed")
    assert ("e.g. 0, 1, 2" in line) != renumber
    one_line_refusal(
        ["worker", str(p), "--storage", url, "--quiet"],
        "study 'crs'",
        what,
        "run STUDY.yaml --storage URL --overwrite",
    )
    one_line_refusal(["show", str(folder)], "study.db: study 'crs'", what, "--overwrite")
    one_line_refusal(["report", str(folder), "-o", str(res / "r.html")], "study 'crs'", what)
    one_line_refusal(["export", str(folder), "--best", "-o", str(res / "g.yaml")], "study 'crs'", what)
    assert snapshot(folder) == before and stored_numbers(url, "crs") == rows_before  # nothing changed
    assert not (res / "r.html").exists() and not (res / "g.yaml").exists()
    # --overwrite deletes the corrupted study and runs it again: exactly the budget
    r = CliRunner().invoke(main, [*run, "--overwrite"])
    assert r.exit_code == 0, r.output
    assert "8 new trials" in r.output
    assert stored_numbers(url, "crs") == list(range(8))
    r = CliRunner().invoke(main, run)
    assert r.exit_code == 0 and "is up to date" in r.output, r.output


def test_a_larger_n_trials_of_an_earlier_run_is_the_budget(study):
    p, res, _ = study
    run = ["run", str(p), "--results-dir", str(res), "--quiet"]
    r = CliRunner().invoke(main, [*run, "--n-trials", "10"])
    assert r.exit_code == 0 and "2 new trials" in r.output, r.output
    # the file's n_trials is 8, but a run asked for 10: not "more than the budget"
    r = CliRunner().invoke(main, run)
    assert r.exit_code == 0 and "is up to date" in r.output, r.output
    r = CliRunner().invoke(main, ["show", str(res / "crs")])
    assert r.exit_code == 0, r.output


def test_counts_are_sql_aggregates_of_the_trials_table(study):
    from ehfls_tune.tuning.store.integrity import BUDGET_KEY, corruption, trial_counts

    _, _, url = study
    copy_trials(url, "crs", renumber=False)
    with make_storage(url).engine.connect() as c:
        (sid,) = c.execute(text("SELECT study_id FROM studies WHERE study_name = 'crs'")).one()
        counts = trial_counts(lambda sql, params: list(c.execute(text(sql), params)), sid)
        budget = c.execute(
            text("SELECT value_json FROM study_system_attributes WHERE key = :k"), {"k": BUDGET_KEY}
        ).scalar()
    assert (counts.rows, counts.numbers, counts.complete, counts.local) == (16, 8, 16, 0)
    assert counts.budget == 8 == int(budget) and counts.duplicated == (0, 1, 2)
    assert "16 trial rows but only 8 trial numbers" in corruption(counts, None)


@pytest.mark.postgres
def test_a_postgres_study_over_its_budget_is_refused_and_local_trials_do_not_count():
    import uuid

    import optuna
    from conftest import PG_URL

    from ehfls_tune.tuning.store.integrity import StudyCorrupted, check_storage_counts

    name = f"crpg_{uuid.uuid4().hex[:8]}"
    st = optuna.create_study(storage=make_storage(PG_URL), study_name=name)
    try:
        st.optimize(lambda t: t.suggest_float("x", 0, 1), n_trials=5)
        st.set_user_attr("ehfls_local_runs", [{"start_trial": 0}])  # one of them refined locally
        check_storage_counts(PG_URL, name, 4)  # 5 complete, 1 of the local phase: within 4
        with pytest.raises(
            StudyCorrupted, match=rf"study '{name}' holds 4 complete trials for a budget of 3"
        ):
            check_storage_counts(PG_URL, name, 3)
    finally:
        optuna.delete_study(study_name=name, storage=make_storage(PG_URL))
