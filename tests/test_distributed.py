"""Scale-out on the real local PostgreSQL server: workers, kill -9, SIGINT.

The ``postgres`` tests skip with a reason when no server answers, except under CI
(``CI=true`` or ``EHFLS_REQUIRE_POSTGRES=1``), where that is a failure (tests/conftest.py).
"""

import os
import signal
import subprocess
import sys
import time
import uuid

import optuna
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.cli import main
from ehfls_tune.tuning.study import make_storage

PG_URL = os.environ.get("EHFLS_TEST_PG", "postgresql://postgres@127.0.0.1:5432/test")


def study_doc(name, n_trials, batch, plants=1, duration=0.3):
    sc = {"disturbance": "step"}
    if plants > 1:
        sc["uncertainty"] = {"n_plants": plants, "seed": 1}
    return {
        "name": name,
        "controller": "rasmc",
        "tune": {"h": {"low": 1, "high": 300}, "c1": {"low": 30, "high": 1000}},
        "fixed": {
            "beta": 1.0,
            "c2": 300.0,
            "k1_bar": 9e4,
            "k2_bar": 300.0,
            "eps1": 0.0,
            "eps2": 0.0,
            "eps3": 0.0,
        },
        "scenarios": [sc],
        "duration_s": duration,
        "objectives": [{"metric": "rmse"}],
        "optimizer": {"sampler": "random", "n_trials": n_trials, "batch_size": batch, "seed": 0},
    }


def write(tmp_path, doc):
    p = tmp_path / f"{doc['name']}.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def worker_cmd(path, url, name, rank, n_trials=None):
    cmd = [
        sys.executable,
        "-m",
        "ehfls_tune.cli",
        "worker",
        str(path),
        "--storage",
        url,
        "--study-name",
        name,
        "--rank",
        str(rank),
        "--quiet",
    ]
    return cmd + (["--n-trials", str(n_trials)] if n_trials else [])


FAST_HEARTBEAT = {**os.environ, "EHFLS_HEARTBEAT_S": "1", "EHFLS_GRACE_S": "3"}


def states(url, name):
    study = optuna.load_study(study_name=name, storage=make_storage(url))
    return study.get_trials(deepcopy=False)


@pytest.mark.slow
@pytest.mark.postgres
def test_two_workers_reach_exactly_the_target_without_duplicates(tmp_path):
    name = f"t2w_{uuid.uuid4().hex[:8]}"
    p = write(tmp_path, study_doc(name, n_trials=30, batch=4))
    procs = [subprocess.Popen(worker_cmd(p, PG_URL, name, r)) for r in (0, 1)]
    assert [q.wait(timeout=120) for q in procs] == [0, 0]
    trials = states(PG_URL, name)
    complete = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(complete) == 30
    params = [tuple(sorted(t.params.items())) for t in complete]
    assert len(set(params)) == 30
    assert not [t for t in trials if t.state == optuna.trial.TrialState.RUNNING]


@pytest.mark.slow
@pytest.mark.postgres
def test_kill_9_worker_other_finishes_and_restarted_worker_carries_on(tmp_path):
    name = f"tkill_{uuid.uuid4().hex[:8]}"
    p = write(tmp_path, study_doc(name, n_trials=96, batch=16, plants=96, duration=1.0))
    a = subprocess.Popen(worker_cmd(p, PG_URL, name, 0), env=FAST_HEARTBEAT)
    b = subprocess.Popen(worker_cmd(p, PG_URL, name, 1), env=FAST_HEARTBEAT)
    # wait until both hold running trials and something is complete, then kill -9 worker a
    deadline = time.time() + 60
    while time.time() < deadline:
        try:
            ts = states(PG_URL, name)
        except KeyError:
            time.sleep(0.2)
            continue
        if sum(t.state == optuna.trial.TrialState.RUNNING for t in ts) >= 17 and any(
            t.state == optuna.trial.TrialState.COMPLETE for t in ts
        ):
            break
        time.sleep(0.05)
    before = {t.number for t in states(PG_URL, name) if t.state == optuna.trial.TrialState.COMPLETE}
    a.send_signal(signal.SIGKILL)
    a.wait()
    assert b.wait(timeout=180) == 0
    ts = states(PG_URL, name)
    complete = {t.number for t in ts if t.state == optuna.trial.TrialState.COMPLETE}
    assert len(complete) == 96
    assert before <= complete  # no COMPLETE trial lost
    failed = [t for t in ts if t.state == optuna.trial.TrialState.FAIL and "surplus" not in t.user_attrs]
    assert failed, "the killed worker's running trials must end FAIL"
    assert not [t for t in ts if t.state == optuna.trial.TrialState.RUNNING]
    # a restarted worker carries on to a larger total
    c = subprocess.run(worker_cmd(p, PG_URL, name, 2, n_trials=112), env=FAST_HEARTBEAT, timeout=120)
    assert c.returncode == 0
    ts = states(PG_URL, name)
    assert sum(t.state == optuna.trial.TrialState.COMPLETE for t in ts) == 112


@pytest.mark.slow
def test_sigint_then_rerun_on_sqlite_loses_and_duplicates_nothing(tmp_path):
    name = "tsig"
    p = write(tmp_path, study_doc(name, n_trials=64, batch=16, plants=64, duration=1.0))
    res = tmp_path / "res"
    url = f"sqlite:///{res / name / 'study.db'}"
    cmd = [sys.executable, "-m", "ehfls_tune.cli", "run", str(p), "--results-dir", str(res), "--quiet"]
    proc = subprocess.Popen(cmd)
    deadline = time.time() + 60
    while time.time() < deadline:
        try:
            ts = states(url, name)
            if any(t.state == optuna.trial.TrialState.COMPLETE for t in ts):
                break
        except Exception:  # noqa: BLE001 - the database may not exist yet
            pass
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=60) == 130  # "interrupted" (issue #11)
    first = {t.number: t.params for t in states(url, name) if t.state == optuna.trial.TrialState.COMPLETE}
    assert 0 < len(first) < 64
    assert (res / name / "trials.csv").is_file()  # results written on interrupt
    assert subprocess.run(cmd, timeout=120).returncode == 0
    ts = states(url, name)
    complete = {t.number: t.params for t in ts if t.state == optuna.trial.TrialState.COMPLETE}
    assert len(complete) == 64
    assert all(complete[n] == prm for n, prm in first.items())
    assert len({tuple(sorted(v.items())) for v in complete.values()}) == 64
    assert not [t for t in ts if t.state != optuna.trial.TrialState.COMPLETE]


def test_several_workers_on_sqlite_are_refused_with_advice(tmp_path):
    p = write(tmp_path, study_doc("tsq", n_trials=4, batch=2))
    r = CliRunner().invoke(main, ["run", str(p), "--workers", "2", "--results-dir", str(tmp_path), "--quiet"])
    assert r.exit_code == 2 and "postgresql" in r.output and len(r.output.strip().splitlines()) == 1


@pytest.mark.slow
@pytest.mark.postgres
def test_run_with_local_workers_on_postgres(tmp_path):
    name = f"tlw_{uuid.uuid4().hex[:8]}"
    p = write(tmp_path, study_doc(name, n_trials=12, batch=3))
    r = CliRunner().invoke(
        main,
        [
            "run",
            str(p),
            "--workers",
            "2",
            "--storage",
            PG_URL,
            "--results-dir",
            str(tmp_path / "res"),
            "--quiet",
        ],
    )
    assert r.exit_code == 0, r.output
    assert sum(t.state == optuna.trial.TrialState.COMPLETE for t in states(PG_URL, name)) == 12
    assert (tmp_path / "res" / name / "trials.csv").is_file()


def test_lost_database_gives_a_clear_message(tmp_path):
    p = write(tmp_path, study_doc("tlost", n_trials=4, batch=2))
    env = {**os.environ, "EHFLS_DB_RETRIES": "2"}
    bad = "postgresql://postgres@127.0.0.1:1/test"  # nothing listens on port 1
    r = subprocess.run(
        [sys.executable, "-m", "ehfls_tune.cli", "worker", str(p), "--storage", bad, "--quiet"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert r.returncode == 2
    assert (
        "cannot open the study storage" in r.stderr
        and "Connection refused" in r.stderr
        and "Traceback" not in r.stderr
    )
