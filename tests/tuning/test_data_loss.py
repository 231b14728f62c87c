"""Regression tests of issue #11's data-loss and study-breaking cases, and of #14 item 3
(committed results are never silently replaced)."""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import optuna
import pytest
import yaml
from click.testing import CliRunner
from optuna.trial import TrialState

from ehfls_tune.cli import main
from ehfls_tune.tuning.search.samplers import make_sampler, sampler_seed
from ehfls_tune.tuning.spec.names import FolderError, check_study_name, results_path
from ehfls_tune.tuning.spec.study_file import load_study
from ehfls_tune.tuning.store.storage import StorageLost, make_storage, with_retries

REPO = Path(__file__).resolve().parents[2]


def study_doc(name="dl", n_trials=4, batch=2, **over):
    d = {
        "name": name,
        "controller": "pi",
        "tune": ["kp", "ki"],
        "scenarios": [{"reference": "sine"}],
        "duration_s": 0.05,
        "objectives": [{"metric": "rmse"}],
        "optimizer": {"sampler": "random", "n_trials": n_trials, "batch_size": batch, "seed": 0},
    }
    d.update(over)
    return d


def write(folder: Path, d: dict, fname: str | None = None) -> Path:
    p = folder / (fname or f"{d['name']}.yaml")
    p.write_text(yaml.safe_dump(d))
    return p


def snapshot(folder: Path, skip=("study.db",)) -> dict:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and not p.name.startswith(skip)
    }


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def trials_of(url, name):
    return optuna.load_study(study_name=name, storage=make_storage(url)).get_trials(deepcopy=False)


# ----------------------------------------------------------------- 1. study names stay inside


@pytest.mark.parametrize(
    "name", ["..", ".", "../../x", "a/b", "/abs", "", "a\x00b", "-rf", ".hidden", "x" * 129, "a\nb", "ü"]
)
def test_unsafe_study_names_are_refused(name):
    with pytest.raises(FolderError):
        check_study_name(name)


def test_results_path_stays_inside_the_root(tmp_path):
    assert results_path(tmp_path, "ok_name-1.2") == tmp_path / "ok_name-1.2"
    with pytest.raises(FolderError):
        results_path(tmp_path, "..")


def test_study_named_dotdot_writes_nothing_above(tmp_path):
    (tmp_path / "res").mkdir()
    p = write(tmp_path, study_doc())
    r = run("run", p, "--results-dir", tmp_path / "res", "--study-name", "..", "--quiet")
    assert r.exit_code == 2
    assert sorted(x.name for x in tmp_path.iterdir()) == ["dl.yaml", "res"]
    assert not any((tmp_path / "res").iterdir())


# ----------------------------------------------------------------- 2 & #14.3: results folders are protected


@pytest.fixture
def committed(tmp_path):
    """A results folder as committed: every file but its storage."""
    p = write(tmp_path, study_doc())
    r = run("run", p, "--results-dir", tmp_path / "res", "--quiet")
    assert r.exit_code == 0, r.output
    folder = tmp_path / "res" / "dl"
    for f in folder.glob("study.db*"):
        f.unlink()
    return p, folder


def test_committed_results_without_storage_are_resumed_not_replaced(committed):
    p, folder = committed
    before = snapshot(folder)
    r = run("run", p, "--results-dir", folder.parent, "--quiet")
    assert r.exit_code == 0, r.output
    assert "up to date" in r.output and "0 new trials" in r.output
    assert snapshot(folder) == before  # byte-identical: git status stays clean
    t = trials_of(f"sqlite:///{folder / 'study.db'}", "dl")
    assert [x.state for x in t] == [TrialState.COMPLETE] * 4
    old = __import__("pandas").read_csv(folder / "trials.csv")
    assert [x.params["kp"] for x in t] == list(old.kp)  # the rebuilt storage is the committed history
    # and it continues: two more trials extend (not replace) the committed ones
    r = run("run", p, "--results-dir", folder.parent, "--quiet", "--n-trials", 6)
    assert r.exit_code == 0 and "2 new trials" in r.output, r.output
    new = __import__("pandas").read_csv(folder / "trials.csv")
    assert len(new) == 6 and list(new.kp[:4]) == list(old.kp)


def test_another_problem_in_the_same_folder_is_refused_with_a_way_out(committed, tmp_path):
    _p, folder = committed
    before = snapshot(folder)
    other = write(tmp_path, study_doc(duration_s=0.06), "other.yaml")
    r = run("run", other, "--results-dir", folder.parent, "--quiet")
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1
    assert "--results-dir" in r.output and "--overwrite" in r.output
    assert snapshot(folder) == before
    r = run("run", other, "--results-dir", folder.parent, "--quiet", "--overwrite")
    assert r.exit_code == 0, r.output
    assert snapshot(folder) != before


def test_a_storage_holding_another_history_is_refused(committed, tmp_path):
    p, folder = committed
    before = snapshot(folder)
    url = f"sqlite:///{tmp_path / 'elsewhere.db'}"
    d = study_doc()
    d["optimizer"]["seed"] = 5  # same problem, another history
    r = run(
        "run",
        write(tmp_path, d, "seed5.yaml"),
        "--results-dir",
        tmp_path / "scratch",
        "--storage",
        url,
        "--quiet",
        "--n-trials",
        2,
    )
    assert r.exit_code == 0, r.output
    r = run("run", p, "--results-dir", folder.parent, "--storage", url, "--quiet")
    assert r.exit_code == 2 and "does not hold" in r.output, r.output
    assert snapshot(folder) == before


@pytest.mark.slow
def test_readme_commands_leave_committed_results_untouched(tmp_path):
    """`run studies/rasmc_pareto.yaml` and `run studies/quickstart.yaml` on a fresh copy."""
    for name in ("quickstart", "rasmc_pareto"):
        shutil.copytree(
            REPO / "results" / name,
            tmp_path / "results" / name,
            ignore=shutil.ignore_patterns("study.db*", "report.html"),
        )
    shutil.copytree(REPO / "studies", tmp_path / "studies")
    before = snapshot(tmp_path / "results")
    for name in ("rasmc_pareto", "quickstart"):
        r = subprocess.run(
            [sys.executable, "-m", "ehfls_tune.cli", "run", f"studies/{name}.yaml", "--quiet"],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=900,
        )
        assert r.returncode == 0, r.stderr
        assert "up to date" in r.stdout and "0 new trials" in r.stdout
    assert snapshot(tmp_path / "results") == before


# ----------------------------------------------------------------- 3. recorded signal contents are hashed


def test_resume_after_the_recorded_signal_changed_is_refused(tmp_path):
    t = np.arange(0, 0.2, 1e-3)
    csv = tmp_path / "ref.csv"
    csv.write_text("t,F_ref\n" + "".join(f"{a:.4f},{5000 * np.sin(2 * np.pi * 5 * a):.3f}\n" for a in t))
    p = write(tmp_path, study_doc(name="dlf", scenarios=[{"reference": "file", "reference_file": "ref.csv"}]))
    h0 = load_study(p)[0].problem_hash()
    assert run("run", p, "--results-dir", tmp_path / "res", "--quiet").exit_code == 0
    folder = tmp_path / "res" / "dlf"
    before = snapshot(folder)
    lines = csv.read_text().splitlines()
    lines[51] = "0.0500,1.0"
    csv.write_text("\n".join(lines) + "\n")
    assert load_study(p)[0].problem_hash() != h0  # the contents are in the hash
    r = run("run", p, "--results-dir", tmp_path / "res", "--quiet")
    assert r.exit_code == 2 and "reference_file 'ref.csv'" in r.output and len(r.output.splitlines()) == 1
    for f in folder.glob("study.db*"):  # also without the storage
        f.unlink()
    r = run("run", p, "--results-dir", tmp_path / "res", "--quiet")
    assert r.exit_code == 2 and "ref.csv" in r.output
    assert snapshot(folder) == before


def test_hash_of_studies_without_files_is_unchanged():
    """Existing studies keep their identity (committed study.db / PostgreSQL studies resume)."""
    import json

    meta = json.loads((REPO / "results" / "quickstart" / "study.json").read_text())
    summary = (REPO / "results" / "quickstart" / "summary.md").read_text()
    spec, _ = load_study(REPO / "studies" / "quickstart.yaml")
    assert f"problem hash `{spec.problem_hash()}`" in summary
    assert meta["spec"]["name"] == "quickstart"


# ----------------------------------------------------------------- 4. sampler seeds fit in 32 bits


@pytest.mark.parametrize(
    "seed,rank,n",
    [
        (4294967000, 0, 1),
        (4294967295, 1_000_000, 41_012),
        (0, 0, 41_012),
        (0, 1_000_000, 0),
        (2**32 - 1, 0, 0),
    ],
)
def test_sampler_seeds_always_fit(seed, rank, n):
    s = sampler_seed(seed, rank, n)
    assert 0 <= s < 2**32
    d = study_doc()
    for sampler in ("tpe", "random", "nsga2"):
        d["optimizer"] = {"sampler": sampler, "seed": seed}
        from ehfls_tune.tuning.spec.study_file import StudySpec

        make_sampler(StudySpec.model_validate(d), rank, n)  # numpy would raise for >= 2**32
    assert sampler_seed(seed, rank, n) == s  # reproducible
    assert sampler_seed(seed, rank, n + 1) != s


def test_resume_with_the_largest_seed_and_a_huge_rank(tmp_path):
    d = study_doc(name="dls")
    d["optimizer"]["seed"] = 4294967000
    p = write(tmp_path, d)
    res = tmp_path / "res"
    assert run("run", p, "--results-dir", res, "--quiet", "--n-trials", 2).exit_code == 0
    r = run("run", p, "--results-dir", res, "--quiet", "--n-trials", 4)  # the resume used to fail
    assert r.exit_code == 0 and "2 new trials" in r.output, r.output
    url = f"sqlite:///{res / 'dls' / 'study.db'}"
    r = run("worker", p, "--storage", url, "--rank", 1_000_000, "--n-trials", 6, "--quiet")
    assert r.exit_code == 0, r.output
    assert sum(t.state == TrialState.COMPLETE for t in trials_of(url, "dls")) == 6


# ----------------------------------------------------------------- 5. no RUNNING trial left behind


def test_an_exception_in_the_batch_leaves_no_running_trial(tmp_path, monkeypatch):
    from ehfls_tune.tuning.problem import tuning_problem as problem_mod

    def boom(self, X):
        raise RuntimeError("simulated crash")

    monkeypatch.setattr(problem_mod.TuningProblem, "evaluate", boom)
    p = write(tmp_path, study_doc(name="dlr"))
    url = f"sqlite:///{tmp_path / 'r.db'}"
    from ehfls_tune.tuning.search.runner import run_worker

    with pytest.raises(RuntimeError):
        run_worker(p, storage=url, progress=False)
    states = [t.state for t in trials_of(url, "dlr")]
    assert states and all(s == TrialState.FAIL for s in states)


def test_an_exception_while_asking_leaves_no_running_trial(tmp_path, monkeypatch):
    p = write(tmp_path, study_doc(name="dla", batch=4))
    url = f"sqlite:///{tmp_path / 'a.db'}"
    real_ask = optuna.Study.ask
    calls = {"n": 0}

    def flaky(self, *a, **k):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real_ask(self, *a, **k)

    monkeypatch.setattr(optuna.Study, "ask", flaky)
    from ehfls_tune.tuning.search.runner import run_worker

    with pytest.raises(KeyboardInterrupt):
        run_worker(p, storage=url, progress=False)
    states = [t.state for t in trials_of(url, "dla")]
    assert len(states) == 2 and all(s == TrialState.FAIL for s in states)


# ----------------------------------------------------------------- interrupts


def _wait_running(url, name, n=1, timeout=120):
    """Poll the storage until ``n`` trials are RUNNING (a batch asked, its evaluation next);
    ``timeout`` is only the hang guard."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if sum(t.state == TrialState.RUNNING for t in trials_of(url, name)) >= n:
                return
        except Exception:  # noqa: BLE001 - not created yet
            pass
        time.sleep(0.1)
    raise AssertionError(f"no batch of {n} trials started within {timeout} s")


def test_second_ctrl_c_abandons_the_batch_at_once(tmp_path):
    # one batch of 128 × 2 × 600 s (several seconds of engine time even on an idle machine,
    # so both signals arrive inside it): finished, its trials would be COMPLETE
    d = study_doc(
        name="dlc",
        n_trials=128,
        batch=128,
        duration_s=600.0,
        scenarios=[{"reference": "sine"}, {"reference": "sine", "disturbance": "step"}],
    )
    p = write(tmp_path, d)
    res = tmp_path / "res"
    url = f"sqlite:///{res / 'dlc' / 'study.db'}"
    proc = subprocess.Popen(
        [sys.executable, "-m", "ehfls_tune.cli", "run", str(p), "--results-dir", str(res), "--quiet"],
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_running(url, "dlc", n=128)  # the whole batch asked: its evaluation is under way
    proc.send_signal(signal.SIGINT)
    # two signals, not one: Python runs a handler once for signals that arrive before it ran
    # (the waiting main thread looks every 50 ms), so the second one comes a little later
    time.sleep(0.3)
    proc.send_signal(signal.SIGINT)
    rc = proc.wait(timeout=300)  # hang guard only
    err = proc.stderr.read()
    assert rc == 130 and "interrupted" in err and "Traceback" not in err, err
    # abandoned, not finished: every trial of the batch told FAIL, none COMPLETE
    states = [t.state for t in trials_of(url, "dlc")]
    assert len(states) == 128 and all(s == TrialState.FAIL for s in states), sorted(map(str, set(states)))


# ----------------------------------------------------------------- storage errors


def test_retries_only_what_can_recover():
    from sqlalchemy.exc import OperationalError

    calls = {"n": 0}

    def permanent():
        calls["n"] += 1
        raise OperationalError("INSERT", {}, Exception("attempt to write a readonly database"))

    t0 = time.perf_counter()
    with pytest.raises(StorageLost, match=r"readonly database.*not retried"):
        with_retries(permanent, "tell", retries=5, first_wait_s=0.01)
    assert calls["n"] == 1 and time.perf_counter() - t0 < 1

    def locked():
        calls["n"] += 1
        raise OperationalError("INSERT", {}, Exception("database is locked"))

    calls["n"] = 0
    with pytest.raises(StorageLost, match="gave up after 3 retries"):
        with_retries(locked, "tell", retries=3, first_wait_s=0.001)
    assert calls["n"] == 4


def test_corrupt_study_db_is_named_at_once(tmp_path):
    p = write(tmp_path, study_doc(name="dlk"))
    folder = tmp_path / "res" / "dlk"
    folder.mkdir(parents=True)
    (folder / "study.db").write_bytes(os.urandom(8192))
    before = (folder / "study.db").read_bytes()
    t0 = time.perf_counter()
    r = run("run", p, "--results-dir", tmp_path / "res", "--quiet")
    assert r.exit_code == 2 and "not a database" in r.output and len(r.output.splitlines()) == 1, r.output
    assert time.perf_counter() - t0 < 10
    assert (folder / "study.db").read_bytes() == before


@pytest.fixture
def silent_server():
    """A loopback TCP server that accepts connections and never answers."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(16)
    srv.settimeout(0.2)
    stop, conns = threading.Event(), []

    def serve():
        while not stop.is_set():
            try:
                conns.append(srv.accept()[0])
            except OSError:
                pass

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    yield srv.getsockname()[1]
    stop.set()
    th.join()
    for c in conns:
        c.close()
    srv.close()


@pytest.mark.parametrize("command", ["run", "worker"])
def test_a_postgres_server_that_never_answers_ends_in_a_storage_error(
    tmp_path, silent_server, monkeypatch, command
):
    monkeypatch.setenv("EHFLS_DB_CONNECT_TIMEOUT_S", "1")
    p = write(tmp_path, study_doc(name="dlp"))
    url = f"postgresql://u@127.0.0.1:{silent_server}/db"
    args = ["run", p, "--results-dir", tmp_path / "res"] if command == "run" else ["worker", p]
    t0 = time.perf_counter()
    r = run(*args, "--storage", url, "--quiet")
    assert r.exit_code == 2 and "timeout" in r.output and len(r.output.splitlines()) == 1, r.output
    assert time.perf_counter() - t0 < 30


def test_postgres_engine_gets_both_timeouts(monkeypatch):
    from ehfls_tune.tuning.store.storage import engine_kwargs

    monkeypatch.setenv("EHFLS_DB_STATEMENT_TIMEOUT_S", "7")
    kw = engine_kwargs("postgresql://u@h/db")
    assert kw["connect_args"]["connect_timeout"] == 10
    assert kw["connect_args"]["options"] == "-c statement_timeout=7000"
    assert engine_kwargs("sqlite:///x.db") == {}


# ----------------------------------------------------------------- concurrent runs count their own trials


@pytest.mark.slow
def test_two_concurrent_runs_report_the_trials_each_made(tmp_path):
    p = write(tmp_path, study_doc(name="dlcc", n_trials=40, batch=4))
    cmd = [
        sys.executable,
        "-m",
        "ehfls_tune.cli",
        "run",
        str(p),
        "--results-dir",
        str(tmp_path / "res"),
        "--quiet",
    ]
    (tmp_path / "res" / "dlcc").mkdir(parents=True)
    procs = [
        subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)
    ]
    outs = [q.communicate(timeout=300) for q in procs]
    # one writer per study: the second is refused while the first runs (or, if it came
    # after, finds the study complete); the trials reported are the trials stored
    codes = sorted(q.returncode for q in procs)
    assert codes in ([0, 0], [0, 2]), outs
    refused = [e for (_, e), q in zip(outs, procs) if q.returncode == 2]
    assert all(
        "is being written by another process" in e and len(e.strip().splitlines()) == 1 for e in refused
    )
    made = [
        int(re.search(r"(\d+) new trials", o).group(1)) for (o, _), q in zip(outs, procs) if q.returncode == 0
    ]
    url = f"sqlite:///{tmp_path / 'res' / 'dlcc' / 'study.db'}"
    assert sum(made) == sum(t.state == TrialState.COMPLETE for t in trials_of(url, "dlcc")) == 40
    with make_storage(url).engine.connect() as c:  # SQL: Optuna's reader folds rows sharing a number
        numbers = [r[0] for r in c.exec_driver_sql("SELECT number FROM trials")]
    assert sorted(numbers) == list(range(40))


@pytest.mark.postgres
def test_postgres_sessions_run_under_the_statement_timeout(monkeypatch):
    from sqlalchemy import text

    monkeypatch.setenv("EHFLS_DB_STATEMENT_TIMEOUT_S", "3")
    url = os.environ.get("EHFLS_TEST_PG", "postgresql://postgres@127.0.0.1:5432/test")
    with make_storage(url).engine.connect() as c:
        assert c.execute(text("SHOW statement_timeout")).scalar() == "3s"
