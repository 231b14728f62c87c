"""``run --cluster``: a study's batches evaluated on Dask distributed workers (tuning/problem/cluster.py).

The study here has 2 scenarios × 4 plants (8 instances: 2 candidates fill a lane block of
16), so an ipop-cmaes generation of 7 candidates is cut into chunks [0, 4) and [4, 7) on
2 workers.  Every test compares against the same study run in this process: the trials
(every column but the wall times ``duration_s`` and ``datetime_complete``) must be equal.
The LocalClusters are real worker processes (``processes=True``, 1 thread each).
"""

from __future__ import annotations

import itertools
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time

import distributed
import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

import ehfls_tune
from ehfls_tune.app.run import run_study
from ehfls_tune.cli import main
from ehfls_tune.sim.lanes import LANES
from ehfls_tune.tuning.problem.cluster import ClusterError, check_cluster_address, chunk_bounds
from studies import TINY

STUDY = {  # test_tuning's tiny study on 2 × 4 sampled plants, with the default search
    **TINY,
    "name": "clu",
    "scenarios": [
        {"disturbance": "step", "uncertainty": {"n_plants": 4, "seed": 1}},
        {"disturbance": "random", "reference": "multisine", "uncertainty": {"n_plants": 4, "seed": 2}},
    ],
    "duration_s": 2.0,
    "n_sub": 50,  # chunks of ~0.5 s: a worker killed while it computes one
    "objectives": [{"metric": "rmse", "aggregate": "cvar", "alpha": 0.9}],
    "optimizer": {"n_trials": 16, "seed": 3},  # the default search, ipop-cmaes
}
WALL_COLUMNS = ["duration_s", "datetime_complete"]
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ENV = {**os.environ, "PYTHONPATH": REPO + os.pathsep + os.environ.get("PYTHONPATH", "")}


def trials(folder) -> pd.DataFrame:
    return pd.read_csv(folder / "clu" / "trials.csv").drop(columns=WALL_COLUMNS)


def n_stored(folder) -> int:
    """COMPLETE trials in the study's SQLite storage (0 while its tables are being created)."""
    try:
        with sqlite3.connect(folder / "clu" / "study.db") as db:
            return db.execute("select count(*) from trials where state = 'COMPLETE'").fetchone()[0]
    except sqlite3.OperationalError:
        return 0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("clu") / "clu.yaml"
    p.write_text(yaml.safe_dump(STUDY))
    return p


@pytest.fixture(scope="module")
def reference(study_file, tmp_path_factory):
    """The study run in this process: its trials."""
    root = tmp_path_factory.mktemp("ref")
    run_study(study_file, results_root=root, progress=False)
    return trials(root)


@pytest.fixture(scope="module")
def dask_cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", env=ENV
    ) as cluster:
        yield cluster


def test_chunks_are_whole_lane_blocks_in_order():
    for n_inst in (1, 2, 8, 12, 64):
        per_block = LANES // np.gcd(LANES, n_inst)
        for n in (1, 2, 7, 16, 33, 100):
            for slots in (1, 2, 5, 128):
                b = chunk_bounds(n, n_inst, slots)
                assert b[0][0] == 0 and b[-1][1] == n and len(b) <= slots
                assert all(x[1] == y[0] for x, y in itertools.pairwise(b))
                assert all((stop - start) % per_block == 0 for start, stop in b[:-1])
    assert chunk_bounds(7, 8, 2) == [(0, 4), (4, 7)]


def test_a_result_pushed_twice_or_late_is_taken_once():
    """A chunk run again after its worker died pushes its result a second time; a chunk of
    a call already assembled pushes late: neither replaces nor adds a result."""
    from ehfls_tune.tuning.problem.cluster import Cluster

    c = Cluster("local:1", quiet=True)  # not connected
    c._pushed["a"], c._complete["a"], c._n_chunks["a"] = {}, threading.Event(), 2
    c._on_result((0.0, [["a", 1], b"first"]))
    c._on_result((0.0, [["a", 1], b"again"]))
    c._on_result((0.0, [["done", 0], b"late"]))
    assert c._pushed == {"a": {1: b"first"}} and not c._complete["a"].is_set()
    c._on_result((0.0, [["a", 0], b"zero"]))
    assert c._complete["a"].is_set() and c._pushed["a"] == {0: b"zero", 1: b"first"}


def test_cluster_addresses_accepted_and_refused():
    assert check_cluster_address("local:2") == 2
    assert check_cluster_address("tcp://10.0.0.5:8786") is None
    for bad in ("local:0", "local:257", "10.0.0.5:8786", "tcp://host", "http://h:1", "tcp://h:70000", ""):
        with pytest.raises(ClusterError, match="expected a Dask scheduler address"):
            check_cluster_address(bad)


def test_bad_cluster_flags_are_one_line_exit_2(study_file, tmp_path):
    r = CliRunner().invoke(main, ["run", str(study_file), "--results-dir", str(tmp_path), "--cluster", "foo"])
    assert r.exit_code == 2 and "--cluster 'foo': expected" in r.output and "Traceback" not in r.output
    r = CliRunner().invoke(
        main,
        ["run", str(study_file), "--results-dir", str(tmp_path), "--cluster", "local:2", "--workers", "2"],
    )
    assert r.exit_code == 2 and "--cluster and --workers exclude each other" in r.output
    assert not (tmp_path / "clu").exists()


@pytest.mark.slow
def test_local_cluster_gives_the_same_trials(study_file, reference, tmp_path):
    r = CliRunner().invoke(
        main, ["run", str(study_file), "--results-dir", str(tmp_path), "--cluster", "local:2"]
    )
    assert r.exit_code == 0, r.output
    assert "cluster local:2: 2 workers, 2 threads" in r.output
    assert "kernels from the numba cache" in r.output or "compiled the kernels" in r.output
    pd.testing.assert_frame_equal(trials(tmp_path), reference)


@pytest.mark.slow
def test_api_cluster_evaluates_every_batch_size_bit_identically(study_file, dask_cluster):
    from ehfls_tune.api import cluster
    from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
    from ehfls_tune.tuning.spec.study_file import load_study_file

    problem = TuningProblem(*load_study_file(study_file))
    X = problem.space.from_unit(np.random.default_rng(5).random((9, problem.space.d)))
    here = [problem.evaluate(X[:n]) for n in (1, 3, 9)]
    with cluster(dask_cluster.scheduler_address, problem) as session:
        there = [problem.evaluate(X[:n]) for n in (1, 3, 9)]
        # results no longer pushed to the driver (not subscribed): fetched by Dask's gather
        session.client.unsubscribe_topic(session._topic)
        there.append(problem.evaluate(X))
    here.append(here[-1])
    assert problem.spread is None  # detached at the end of the block
    assert [len(c.compute_s) for c in session.calls] == [1, 2, 2, 2]  # 2 candidates fill a lane block
    assert [c.pushed for c in session.calls] == [True, True, True, False]
    for a, b in zip(here, there):
        for x, y in [(a.F, b.F), (a.G, b.G)] + [(a.scored[k], b.scored[k]) for k in a.scored]:
            assert np.array_equal(x, y, equal_nan=True)
        assert np.array_equal(a.result.diverged, b.result.diverged)
        assert a.per_scenario(0) == b.per_scenario(0)


def chunk_runs(watcher) -> list[str]:
    """The chunk keys of every transition to 'processing' the scheduler has logged."""
    story = watcher.run_on_scheduler(
        lambda dask_scheduler: [e[0] for e in dask_scheduler.transition_log if e[2] == "processing"]
    )
    return [str(k) for k in story if "ehfls-chunk" in str(k)]


@pytest.mark.slow
def test_a_worker_killed_mid_batch_loses_nothing(study_file, reference, dask_cluster, tmp_path):
    """SIGKILL to a worker process while it computes a chunk: Dask runs the chunk again (the
    nanny restarts the worker); the trials are those of one process, none lost or doubled.

    A kill can land after the chunk pushed its result (the driver then releases the task and
    nothing runs again), so the killer tries again on a later chunk, up to 5 kills, until the
    scheduler has sent some chunk to a worker twice."""
    watcher = distributed.Client(dask_cluster)
    killed: list[int] = []
    stop = threading.Event()

    def rerun_seen() -> bool:
        runs = chunk_runs(watcher)
        return len(runs) > len(set(runs))

    def kill_busy_workers():
        while not stop.is_set() and len(killed) < 5 and not (killed and rerun_seen()):
            pids = watcher.run(os.getpid)
            busy = [
                w for w, keys in watcher.processing().items() if any("ehfls-chunk" in str(k) for k in keys)
            ]
            if busy and busy[0] in pids:
                os.kill(pids[busy[0]], signal.SIGKILL)
                killed.append(pids[busy[0]])
                deadline = time.monotonic() + 10  # wait for the nanny's new worker
                while not stop.is_set() and time.monotonic() < deadline:
                    if (
                        len(watcher.scheduler_info()["workers"]) == 2
                        and pids[busy[0]] not in watcher.run(os.getpid).values()
                    ):
                        break
                    time.sleep(0.05)
            time.sleep(0.005)

    killer = threading.Thread(target=kill_busy_workers)
    killer.start()
    try:
        run_study(study_file, results_root=tmp_path, progress=False, cluster=dask_cluster.scheduler_address)
    finally:
        stop.set()
        killer.join()
    assert killed, "no chunk was seen running"
    assert rerun_seen(), f"no chunk ran twice in {len(killed)} kills: every kill missed its chunk"
    watcher.close()
    pd.testing.assert_frame_equal(trials(tmp_path), reference)
    assert len(trials(tmp_path)) == STUDY["optimizer"]["n_trials"]


@pytest.mark.slow
def test_workers_of_another_version_are_refused_before_any_trial(study_file, dask_cluster, tmp_path):
    watcher = distributed.Client(dask_cluster)
    real = ehfls_tune.__version__
    watcher.run(lambda: setattr(ehfls_tune, "__version__", "0.0.0+other"))
    try:
        with pytest.raises(ClusterError) as exc:
            run_study(
                study_file, results_root=tmp_path, progress=False, cluster=dask_cluster.scheduler_address
            )
    finally:
        watcher.run(lambda: setattr(ehfls_tune, "__version__", real))
        watcher.close()
    msg = str(exc.value)
    assert "2 of 2 workers run another ehfls_tune" in msg and f"version 0.0.0+other (driver: {real})" in msg
    assert "refused before any trial" in msg and "\n" not in msg
    assert not (tmp_path / "clu" / "study.db").exists()


@pytest.mark.slow
def test_unreachable_scheduler_is_one_line_exit_2_and_keeps_the_trials(study_file, tmp_path):
    r = CliRunner().invoke(main, ["run", str(study_file), "--results-dir", str(tmp_path), "--n-trials", "7"])
    assert r.exit_code == 0, r.output
    before = (tmp_path / "clu" / "trials.csv").read_bytes()
    cmd = [sys.executable, "-m", "ehfls_tune", "run", str(study_file), "--results-dir", str(tmp_path)]
    cmd += ["--n-trials", "16", "--cluster", f"tcp://127.0.0.1:{free_port()}"]
    p = subprocess.run(
        cmd, capture_output=True, text=True, env={**ENV, "EHFLS_CLUSTER_CONNECT_TIMEOUT_S": "2"}, timeout=300
    )
    assert p.returncode == 2, p.stderr
    assert p.stderr.count("\n") == 1 and "cannot reach the Dask scheduler within 2 s" in p.stderr
    assert (tmp_path / "clu" / "trials.csv").read_bytes() == before and n_stored(tmp_path) == 7


@pytest.mark.slow
def test_scheduler_killed_mid_run_is_one_line_exit_2_and_a_rerun_continues(study_file, reference, tmp_path):
    """The scheduler dies (SIGKILL) while the study runs on it: one line, exit 2, the stored
    trials complete and intact; a plain rerun continues to exactly the one-process trials."""
    port = free_port()
    sched = subprocess.Popen(  # Dask's own `dask scheduler` / `dask worker`
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--port", str(port), "--no-dashboard"],
        env=ENV,
        stderr=subprocess.DEVNULL,
    )
    worker = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1"]
        + ["--no-dashboard", "--death-timeout", "10"],
        env=ENV,
        stderr=subprocess.DEVNULL,
    )
    try:
        cmd = [sys.executable, "-m", "ehfls_tune", "run", str(study_file), "--results-dir", str(tmp_path)]
        run = subprocess.Popen(
            [*cmd, "--quiet", "--cluster", f"tcp://127.0.0.1:{port}"],
            env={**ENV, "EHFLS_CLUSTER_CONNECT_TIMEOUT_S": "20"},
            stderr=subprocess.PIPE,
            text=True,
        )
        db = tmp_path / "clu" / "study.db"
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and run.poll() is None:
            if db.is_file() and n_stored(tmp_path) >= 7:  # the first generation is stored
                break
            time.sleep(0.05)
        sched.kill()
        _, err = run.communicate(timeout=120)
    finally:
        for p in (sched, worker):
            p.kill()
            p.wait()
    assert run.returncode == 2, err
    said, error = err.splitlines()  # what the workers did (also with --quiet), then the error
    assert said.startswith(f"cluster tcp://127.0.0.1:{port}: 1 worker, 1 thread,") and "kernels" in said
    assert "lost the Dask scheduler" in error and "stored trials are intact" in error
    kept = n_stored(tmp_path)
    assert 7 <= kept < STUDY["optimizer"]["n_trials"]
    r = CliRunner().invoke(main, ["run", str(study_file), "--results-dir", str(tmp_path), "--quiet"])
    assert r.exit_code == 0, r.output
    assert f"{STUDY['optimizer']['n_trials'] - kept} new trials" in r.output
    pd.testing.assert_frame_equal(trials(tmp_path), reference)
    shutil.rmtree(tmp_path / "clu")
