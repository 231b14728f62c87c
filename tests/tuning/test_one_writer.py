"""One writer per study (issue 21, class 2): the claim in the study's storage.

Two `run` of one study started together end with exactly ``n_trials`` trials, unique
numbers, and one of them refused with one line (exit 2); a claim left by a killed run is
taken over once its heartbeat is older than EHFLS_LOCK_EXPIRY_S; PostgreSQL workers share
the study, a plain run does not.  The subprocesses are synchronised with files: the one
that wins the claim holds it until the test has seen the other one refused.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
import uuid

import optuna
import pytest
import yaml
from conftest import PG_URL
from optuna.trial import TrialState

from ehfls_tune.tuning.store import writer_lock
from ehfls_tune.tuning.store.storage import make_storage
from ehfls_tune.tuning.store.writer_lock import EXCLUSIVE, LOCK_KEY, SHARED, StudyBusy, StudyLock
from studies import stored_numbers, study_file

#: runs the CLI; after winning the claim it writes DIR/held and waits for DIR/go
#: (or, with "kill", kill -9s itself while holding the claim); every copy first waits for DIR/start
WRAPPER = textwrap.dedent(
    """
    import os, pathlib, signal, sys, time
    sync, mode = pathlib.Path(sys.argv[1]), sys.argv[2]
    del sys.argv[1:3]
    from ehfls_tune.tuning.store import writer_lock
    _acquire = writer_lock.StudyLock.acquire
    def acquire(self):
        out = _acquire(self)
        (sync / f"held-{os.getpid()}").write_text("")
        if mode == "kill":
            os.kill(os.getpid(), signal.SIGKILL)
        while not (sync / "go").exists():
            time.sleep(0.01)
        return out
    writer_lock.StudyLock.acquire = acquire
    while not (sync / "start").exists():
        time.sleep(0.01)
    from ehfls_tune.cli import main
    sys.argv[0] = "ehfls-tune"
    main()
    """
)


def wrapped(sync, mode, args, env=None):
    return subprocess.Popen(
        [sys.executable, "-c", WRAPPER, str(sync), mode, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def wait_for(cond, what, timeout=120):
    deadline = time.time() + timeout
    while not cond():
        assert time.time() < deadline, f"timed out waiting for {what}"
        time.sleep(0.02)


def trials_of(url, name):
    return optuna.load_study(study_name=name, storage=make_storage(url)).get_trials(deepcopy=False)


def claim_row(url, name):
    return (
        make_storage(url).get_study_system_attrs(make_storage(url).get_study_id_from_name(name)).get(LOCK_KEY)
    )


def two_runs_at_once(tmp_path, args, url, name, n_trials):
    """Start two identical `run`s together; the winner holds its claim until the loser exits."""
    sync = tmp_path / "sync"
    sync.mkdir()
    procs = [wrapped(sync, "hold", args) for _ in range(2)]
    (sync / "start").write_text("")
    wait_for(lambda: any(sync.glob("held-*")) and any(p.poll() is not None for p in procs), "one refused")
    (winner_pid,) = [int(f.name.split("-")[1]) for f in sync.glob("held-*")]
    winner = next(p for p in procs if p.pid == winner_pid)
    loser = next(p for p in procs if p is not winner)
    out, err = loser.communicate(timeout=60)
    assert loser.returncode == 2, (out, err)
    assert out == "" and len(err.strip().splitlines()) == 1, err
    assert "is being written by another process" in err and "Traceback" not in err
    assert f"pid {winner_pid}" in err
    (sync / "go").write_text("")
    wout, werr = winner.communicate(timeout=300)
    assert winner.returncode == 0, (wout, werr)
    assert f"{n_trials} new trials" in wout
    trials = trials_of(url, name)
    assert stored_numbers(url, name) == list(range(n_trials))  # exactly the budget, numbers unique
    assert all(t.state == TrialState.COMPLETE for t in trials)
    assert claim_row(url, name) is None  # released at the end
    return trials


@pytest.mark.slow
def test_two_runs_of_one_sqlite_study_at_once_one_is_refused(tmp_path):
    p = study_file(tmp_path, "ow2", n_trials=40)
    res = tmp_path / "res"
    args = ["run", str(p), "--results-dir", str(res), "--quiet"]
    url = f"sqlite:///{res / 'ow2' / 'study.db'}"
    two_runs_at_once(tmp_path, args, url, "ow2", 40)
    # a rerun finds the study complete — and truly is
    r = subprocess.run([sys.executable, "-m", "ehfls_tune.cli", *args], capture_output=True, text=True)
    assert r.returncode == 0 and "is up to date" in r.stdout, r.stderr
    assert stored_numbers(url, "ow2") == list(range(40))


@pytest.mark.slow
@pytest.mark.postgres
def test_two_runs_of_one_postgres_study_at_once_one_is_refused(tmp_path):
    name = f"ow2pg_{uuid.uuid4().hex[:8]}"
    p = study_file(tmp_path, name, n_trials=40)
    args = ["run", str(p), "--storage", PG_URL, "--results-dir", str(tmp_path / "res"), "--quiet"]
    try:
        two_runs_at_once(tmp_path, args, PG_URL, name, 40)
    finally:
        optuna.delete_study(study_name=name, storage=make_storage(PG_URL))


@pytest.mark.slow
def test_a_claim_left_by_a_killed_run_is_taken_over_after_its_expiry(tmp_path):
    p = study_file(tmp_path, "owk", n_trials=24)
    res = tmp_path / "res"
    args = ["run", str(p), "--results-dir", str(res), "--quiet"]
    url = f"sqlite:///{res / 'owk' / 'study.db'}"
    sync = tmp_path / "sync"
    sync.mkdir()
    (sync / "start").write_text("")
    killed = wrapped(sync, "kill", args)
    killed.communicate(timeout=120)
    assert killed.returncode == -9
    row = claim_row(url, "owk")  # the claim outlived its process
    (beat,) = [h["beat"] for h in row["holders"].values()]
    cmd = [sys.executable, "-m", "ehfls_tune.cli", *args]
    # while the heartbeat is younger than the expiry the study stays claimed
    r = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "EHFLS_LOCK_EXPIRY_S": "3600"})
    assert r.returncode == 2 and "is being written by another process" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert trials_of(url, "owk") == []  # nothing written
    wait_for(lambda: time.time() - beat > 1.5, "the dead claim's heartbeat to age")
    r = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "EHFLS_LOCK_EXPIRY_S": "1"})
    assert r.returncode == 0, r.stderr
    assert stored_numbers(url, "owk") == list(range(24))
    assert claim_row(url, "owk") is None


# ------------------------------------------------------------------ the claim itself, in process


@pytest.fixture
def study(tmp_path):
    url = f"sqlite:///{tmp_path / 'lock.db'}"
    return optuna.create_study(storage=make_storage(url), study_name="lk")


def test_exclusive_claim_refuses_every_other_and_is_released(study):
    a = StudyLock(study, EXCLUSIVE, "run").acquire()
    for mode in (EXCLUSIVE, SHARED):
        with pytest.raises(StudyBusy, match=r"'lk' is being written by another process \(run pid \d+"):
            StudyLock(study, mode, "worker 1").acquire()
    a.release()
    assert LOCK_KEY not in study._storage.get_study_system_attrs(study._study_id)
    b = StudyLock(study, SHARED, "worker 1").acquire()
    b.release()


def test_shared_claims_join_each_other_but_not_an_exclusive_one(study):
    a = StudyLock(study, SHARED, "worker 0").acquire()
    b = StudyLock(study, SHARED, "worker 1").acquire()
    with pytest.raises(StudyBusy, match="; shared\\)") as busy:
        StudyLock(study, EXCLUSIVE, "run").acquire()
    assert "worker 0 pid" in str(busy.value) and "worker 1 pid" in str(busy.value)
    a.release()
    with pytest.raises(StudyBusy, match="worker 1"):
        StudyLock(study, EXCLUSIVE, "run").acquire()
    b.release()
    StudyLock(study, EXCLUSIVE, "run").acquire().release()


def test_a_silent_claim_is_taken_over_after_the_expiry_and_its_holder_stops(study, monkeypatch):
    monkeypatch.setenv("EHFLS_LOCK_EXPIRY_S", "30")
    a = StudyLock(study, EXCLUSIVE, "run").acquire()
    a._stop.set()  # as if the process hung: no more heartbeats
    a._thread.join()
    with pytest.raises(StudyBusy):
        StudyLock(study, EXCLUSIVE, "run").acquire()
    now = time.time()
    monkeypatch.setattr(writer_lock.time, "time", lambda: now + 31)
    b = StudyLock(study, EXCLUSIVE, "run").acquire()  # the dead claim is taken over
    a._last_ok -= 31  # the hang lasted as long on the old holder's own clock
    with pytest.raises(StudyBusy, match="lost its claim"):
        a.check()  # the old holder writes nothing more
    a.release()  # releasing a lost claim leaves the new holder's claim alone
    with pytest.raises(StudyBusy):
        StudyLock(study, SHARED, "worker 3").acquire()
    b.release()


def test_two_claims_racing_for_a_fresh_study_one_wins(study):
    # both read "no claim", then both insert: the unique row lets exactly one through
    a, b = StudyLock(study, EXCLUSIVE, "run"), StudyLock(study, EXCLUSIVE, "run")
    assert a._swap(None, '{"holders": {}, "mode": "exclusive"}')
    assert not b._swap(None, '{"holders": {}, "mode": "exclusive"}')
    assert not b._swap('{"stale": 1}', None)  # compare-and-set: a changed row is not replaced


@pytest.mark.parametrize("value", ["0", "x", "1e9"])
def test_a_bad_expiry_is_one_line(monkeypatch, value):
    from ehfls_tune.tuning.store.storage import StorageError

    monkeypatch.setenv("EHFLS_LOCK_EXPIRY_S", value)
    with pytest.raises(StorageError, match=r"EHFLS_LOCK_EXPIRY_S.*allowed: 1\.\.86400 seconds"):
        writer_lock.expiry_s()


# ------------------------------------------------------------------ run and worker meet a held claim


def held_study(url, name):
    return optuna.create_study(storage=make_storage(url), study_name=name)


def refused_in_process(args):
    from click.testing import CliRunner

    from ehfls_tune.cli import main

    r = CliRunner().invoke(main, args)
    assert r.exit_code == 2, r.output
    assert "is being written by another process" in r.output and len(r.output.strip().splitlines()) == 1
    assert "Traceback" not in r.output


@pytest.mark.parametrize("command", ["run", "worker"])
def test_run_and_worker_of_a_claimed_sqlite_study_are_refused_and_write_nothing(tmp_path, command):
    p = study_file(tmp_path, "owc", n_trials=8, sampler="random")
    res = tmp_path / "res"
    (res / "owc").mkdir(parents=True)
    url = f"sqlite:///{res / 'owc' / 'study.db'}"
    study = held_study(url, "owc")
    held = StudyLock(study, EXCLUSIVE, "run").acquire()
    try:
        if command == "run":
            refused_in_process(["run", str(p), "--results-dir", str(res), "--quiet"])
        else:
            refused_in_process(["worker", str(p), "--storage", url, "--quiet"])
    finally:
        held.release()
    assert trials_of(url, "owc") == []
    assert optuna.load_study(study_name="owc", storage=make_storage(url)).user_attrs == {}  # nothing written
    assert sorted(f.name for f in (res / "owc").iterdir() if not f.name.startswith("study.db")) == []


@pytest.mark.postgres
def test_postgres_workers_share_a_study_but_a_run_and_a_worker_exclude_each_other(tmp_path):
    name = f"owpg_{uuid.uuid4().hex[:8]}"
    p = study_file(tmp_path, name, n_trials=8, sampler="random")
    study = held_study(PG_URL, name)
    try:
        held = StudyLock(study, EXCLUSIVE, "run").acquire()
        refused_in_process(["worker", str(p), "--storage", PG_URL, "--quiet"])
        held.release()
        held = StudyLock(study, SHARED, "worker 7").acquire()
        run = ["run", str(p), "--storage", PG_URL, "--results-dir", str(tmp_path / "res"), "--quiet"]
        refused_in_process(run)
        assert trials_of(PG_URL, name) == []
        # another worker joins the shared claim and fills exactly the budget
        from click.testing import CliRunner

        from ehfls_tune.cli import main

        r = CliRunner().invoke(main, ["worker", str(p), "--storage", PG_URL, "--quiet"])
        assert r.exit_code == 0, r.output
        held.release()
        trials = trials_of(PG_URL, name)
        assert sum(t.state == TrialState.COMPLETE for t in trials) == 8
        numbers = stored_numbers(PG_URL, name)
        assert len(set(numbers)) == len(numbers) == len(trials)
        assert claim_row(PG_URL, name) is None
    finally:
        optuna.delete_study(study_name=name, storage=make_storage(PG_URL))


# ------------------------------------------------------------------ one local phase per study


def test_a_unique_shared_claim_refuses_a_second_holder_of_its_command_but_not_workers(study):
    a = StudyLock(study, SHARED, "run", unique=True).acquire()
    w = StudyLock(study, SHARED, "worker 0").acquire()  # workers still join
    with pytest.raises(
        StudyBusy, match=r"already has a `run --workers` parent \(run pid \d+.*optimizer\.local"
    ):
        StudyLock(study, SHARED, "run", unique=True).acquire()
    w.release()
    a.release()
    StudyLock(study, SHARED, "run", unique=True).acquire().release()  # once it has finished


@pytest.mark.postgres
def test_a_second_run_workers_parent_of_a_study_with_a_local_phase_is_refused(tmp_path):
    name = f"owloc_{uuid.uuid4().hex[:8]}"
    p = study_file(tmp_path, name, n_trials=8, sampler="tpe")
    doc = yaml.safe_load(p.read_text())
    doc["optimizer"].update({"type": "hybrid", "local": "nelder-mead", "local_iterations": 2})
    p.write_text(yaml.safe_dump(doc))
    study = held_study(PG_URL, name)
    try:
        parent = StudyLock(study, SHARED, "run").acquire()  # the first `run --workers` parent
        res = tmp_path / "res"
        args = ["run", str(p), "--storage", PG_URL, "--results-dir", str(res), "--workers", "2", "--quiet"]
        from click.testing import CliRunner

        from ehfls_tune.cli import main

        r = CliRunner().invoke(main, args)
        assert r.exit_code == 2, r.output
        assert len(r.output.strip().splitlines()) == 1 and "Traceback" not in r.output, r.output
        assert "already has a `run --workers` parent" in r.output and "optimizer.local" in r.output
        assert trials_of(PG_URL, name) == [] and not (res / name / "trials.csv").exists()  # nothing written
        parent.release()
    finally:
        optuna.delete_study(study_name=name, storage=make_storage(PG_URL))


@pytest.mark.slow
@pytest.mark.postgres
def test_two_run_workers_parents_with_a_local_phase_at_once_one_runs_it(tmp_path):
    name = f"owlp_{uuid.uuid4().hex[:8]}"
    p = study_file(tmp_path, name, n_trials=8, sampler="tpe")
    doc = yaml.safe_load(p.read_text())
    doc["optimizer"].update({"type": "hybrid", "local": "nelder-mead", "local_iterations": 2})
    p.write_text(yaml.safe_dump(doc))
    args = ["run", str(p), "--storage", PG_URL, "--results-dir", str(tmp_path / "res"), "--workers", "2"]
    sync = tmp_path / "sync"
    sync.mkdir()
    try:
        procs = [wrapped(sync, "hold", [*args, "--quiet"]) for _ in range(2)]
        (sync / "start").write_text("")
        wait_for(lambda: any(sync.glob("held-*")) and any(q.poll() is not None for q in procs), "one refused")
        (winner_pid,) = [int(f.name.split("-")[1]) for f in sync.glob("held-*")]
        winner = next(q for q in procs if q.pid == winner_pid)
        loser = next(q for q in procs if q is not winner)
        _, err = loser.communicate(timeout=60)
        assert loser.returncode == 2 and len(err.strip().splitlines()) == 1, err
        assert "already has a `run --workers` parent" in err and f"pid {winner_pid}" in err
        (sync / "go").write_text("")
        out, err = winner.communicate(timeout=600)
        assert winner.returncode == 0, (out, err)
        study = optuna.load_study(study_name=name, storage=make_storage(PG_URL))
        complete = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.COMPLETE]
        assert len(complete) == 8 + 1  # the budget and one local refinement, once
        assert len(study.user_attrs["ehfls_local_runs"]) == 1
        numbers = stored_numbers(PG_URL, name)
        assert len(set(numbers)) == len(numbers)
        assert claim_row(PG_URL, name) is None
    finally:
        optuna.delete_study(study_name=name, storage=make_storage(PG_URL))
