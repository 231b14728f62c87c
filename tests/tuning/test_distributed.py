"""Scale-out on the real local PostgreSQL server: workers, kill -9, SIGINT.

The budget is exact: workers claim slots before they ask trials (tuning/store/budget.py), so two
workers started together leave exactly ``n_trials`` trial records, all COMPLETE; only a
killed worker's RUNNING trials end FAIL, and the others re-run their slots.  Every
PostgreSQL study a test creates is deleted at its end (fixture ``pg_name``).

The ``postgres`` tests skip with a reason when no server answers, except under CI
(``CI=true`` or ``EHFLS_REQUIRE_POSTGRES=1``), where that is a failure (tests/conftest.py).
"""

import os
import signal
import subprocess
import sys
import threading
import time
import uuid

import optuna
import pytest
import yaml
from click.testing import CliRunner

import studies
from ehfls_tune.cli import main
from ehfls_tune.tuning.store.budget import claim_trials
from ehfls_tune.tuning.store.storage import make_storage

PG_URL = os.environ.get("EHFLS_TEST_PG", "postgresql://postgres@127.0.0.1:5432/test")


def study_doc(name, n_trials, batch, plants=1, duration=0.3):
    sc = {"disturbance": "step"}
    if plants > 1:
        sc["uncertainty"] = {"n_plants": plants, "seed": 1}
    return studies.study_doc(
        name,
        k1_bar=9e4,
        scenarios=[sc],
        duration_s=duration,
        optimizer={"sampler": "random", "n_trials": n_trials, "batch_size": batch, "seed": 0},
    )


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


@pytest.fixture
def pg_name(request):
    """A fresh PostgreSQL study name; the study (if any was created) is deleted afterwards."""
    name = f"{request.node.name[:20]}_{uuid.uuid4().hex[:8]}".replace("[", "_").replace("]", "")
    yield name
    try:
        optuna.delete_study(study_name=name, storage=make_storage(PG_URL))
    except KeyError:  # never created
        pass


@pytest.mark.postgres
def test_a_second_claim_waits_for_the_first_and_takes_only_the_free_slots(pg_name):
    """Worker B claims while worker A is between two asks of its batch: B must wait for A's
    claim and then ask only what is left (without the claim: 2 + 2 records for a budget of 3)."""
    storage = make_storage(PG_URL)
    study_a = optuna.create_study(study_name=pg_name, storage=storage)
    study_b = optuna.load_study(study_name=pg_name, storage=make_storage(PG_URL))
    asked_a, asked_b, errors = [], [], []

    def worker_b():
        try:
            claim_trials(study_b, 3, 2, asked_b, study_b.ask)
        except Exception as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    b = threading.Thread(target=worker_b)

    def ask_a():
        trial = study_a.ask()
        if not b.is_alive() and not asked_b:
            b.start()  # B claims now, while A holds a RUNNING trial and asks another
            b.join(timeout=2.0)  # B is blocked by A's claim: it cannot finish in the meantime
        return trial

    assert claim_trials(study_a, 3, 2, asked_a, ask_a) == 0
    b.join(timeout=60)
    assert not errors and not b.is_alive()
    assert (len(asked_a), len(asked_b)) == (2, 1)
    trials = optuna.load_study(study_name=pg_name, storage=make_storage(PG_URL)).get_trials()
    assert sorted(t.number for t in trials) == [0, 1, 2]
    # the budget full of RUNNING trials: a third claim asks nothing
    more = []
    assert claim_trials(study_b, 3, 2, more, study_b.ask) == 0 and more == []
    for t in asked_a + asked_b:
        study_a.tell(t, 1.0)
    assert claim_trials(study_b, 3, 2, more, study_b.ask) == 3 and more == []


@pytest.mark.slow
@pytest.mark.postgres
@pytest.mark.parametrize("sampler", ["tpe", "random"])
def test_two_workers_started_together_leave_exactly_the_budget(tmp_path, pg_name, sampler):
    """The QA case: two workers of one study started together, n_trials 120 (it left 120
    COMPLETE + 4..8 FAIL "surplus" records before the budget was claimed before asking)."""
    doc = study_doc(pg_name, n_trials=120, batch=16)
    doc["optimizer"]["sampler"] = sampler
    p = write(tmp_path, doc)
    procs = [subprocess.Popen(worker_cmd(p, PG_URL, pg_name, r)) for r in (0, 1)]
    assert [q.wait(timeout=300) for q in procs] == [0, 0]
    trials = states(PG_URL, pg_name)
    assert len(trials) == 120  # exactly n_trials records
    assert sorted(t.number for t in trials) == list(range(120))  # numbers unique
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in trials)
    assert not [t for t in trials if "surplus" in t.user_attrs]
    assert len({tuple(sorted(t.params.items())) for t in trials}) == 120


@pytest.mark.postgres
def test_a_trial_whose_worker_died_before_its_first_heartbeat_is_failed_not_waited_for(pg_name):
    """A worker killed between ``study.ask`` and its first heartbeat leaves a RUNNING trial
    that Optuna's heartbeat never fails (it has no heartbeat).  Without the orphan rule it
    held a budget slot for ever and the surviving worker waited (CI: a 180 s timeout)."""
    storage = make_storage(PG_URL)
    study = optuna.create_study(study_name=pg_name, storage=storage)
    orphan = optuna.load_study(study_name=pg_name, storage=PG_URL).ask()  # no heartbeat, ever
    asked = []
    assert claim_trials(study, 2, 2, asked, study.ask) == 0
    assert len(asked) == 2  # the orphan's slot is free again
    trials = {t.number: t for t in study.get_trials()}
    assert trials[orphan.number].state == optuna.trial.TrialState.FAIL
    assert "first heartbeat" in trials[orphan.number].system_attrs["ehfls_error"]
    # the trials asked by the claim got their first beat inside it: a second claim keeps them
    again = []
    assert claim_trials(study, 2, 2, again, study.ask) == 0 and again == []
    assert all(study.get_trials()[t.number].state == optuna.trial.TrialState.RUNNING for t in asked)


@pytest.mark.slow
@pytest.mark.postgres
def test_kill_9_worker_other_finishes_and_restarted_worker_carries_on(tmp_path, pg_name):
    name = pg_name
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
    failed = [t for t in ts if t.state == optuna.trial.TrialState.FAIL]
    assert failed, "the killed worker's running trials must end FAIL"
    assert not [t for t in ts if t.state == optuna.trial.TrialState.RUNNING]
    # the FAIL records are the killed worker's only: they do not count, the survivor re-ran them
    assert len(ts) == 96 + len(failed) and not [t for t in ts if "surplus" in t.user_attrs]
    assert sorted(t.number for t in ts) == list(range(len(ts)))
    # a restarted worker carries on to a larger total
    c = subprocess.run(worker_cmd(p, PG_URL, name, 2, n_trials=112), env=FAST_HEARTBEAT, timeout=120)
    assert c.returncode == 0
    ts = states(PG_URL, name)
    assert sum(t.state == optuna.trial.TrialState.COMPLETE for t in ts) == 112
    assert len(ts) == 112 + len(failed)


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
def test_run_with_local_workers_on_postgres(tmp_path, pg_name):
    name = pg_name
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
    trials = states(PG_URL, name)
    assert len(trials) == 12 and all(t.state == optuna.trial.TrialState.COMPLETE for t in trials)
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
