"""A study's batches evaluated on a Dask distributed cluster (``run --cluster ADDRESS``).

The search stays in the driver process; only :meth:`TuningProblem.evaluate` is spread.
Each call's candidates are cut into contiguous chunks whose runs fill the engine's lane
blocks (``sim/lanes.py`` ``LANES`` runs: e.g. 2 candidates × 8 instances), at most one
chunk per worker thread; the chunks are submitted in one message, each worker pushes its
chunk's result back as a Dask event (Dask's gather when a chunk fails or is unpushed),
and F, G and the metrics are concatenated in order.  Runs are independent lanes and every
constraint is computed per gain set, so the result is bit-identical to one
``evaluate(X)`` in this process (checked by ``tests/tuning/test_cluster.py``).  Scenario instances are never split across workers: a
candidate's CVaR and its certificate need all of them together.

* The problem is shipped once per worker (a worker plugin: a worker that joins or is
  restarted later gets it too); each chunk carries only its rows of X.
* Before any trial the workers' toolkit version, law hash of the study's controller and
  hash of the compiled sources are compared with the driver's; a mismatch is refused.
  Every worker then compiles its kernels or loads them from its numba cache once (a
  one-point warm-up per worker), and the driver says which.
* A worker that dies mid-batch: Dask runs its chunks again on another worker (its own
  retry, ``distributed.scheduler.allowed-failures``); nothing reaches the storage before
  the whole batch is back, so no trial is lost or duplicated.  An unreachable or lost
  scheduler is a one-line :class:`ClusterError` (the CLI: exit 2); stored trials are intact.

``distributed`` is an optional extra: ``pip install 'ehfls_tune[cluster]'``.
"""

from __future__ import annotations

import functools
import math
import os
import pickle
import re
import sys
import threading
import time
import uuid
from dataclasses import dataclass, field

import numpy as np

from ...errors import ComputeFailure
from ...sim.lanes import LANES
from ...sim.simulate import METRIC_NAMES, SimulationResult
from .tuning_problem import Evaluation, TuningProblem

__all__ = [
    "CONNECT_TIMEOUT_S",
    "MAX_LOCAL_WORKERS",
    "LOCAL_WORKER_CONFIG",
    "ClusterError",
    "check_cluster_address",
    "toolkit_identity",
    "warm_up",
    "evaluate_chunk",
    "chunk_bounds",
    "CallStats",
    "Cluster",
    "assemble",
]

#: seconds to reach the scheduler before giving up (``EHFLS_CLUSTER_CONNECT_TIMEOUT_S``)
CONNECT_TIMEOUT_S = 10.0
#: most worker processes ``--cluster local:N`` starts
MAX_LOCAL_WORKERS = 256
#: Dask settings of the ``local:N`` workers (docs/distributed.md: the same for ``dask worker``):
#: no statistical profiler — it samples every thread's stack every 10 ms under the GIL: about 6 ms
#: of CPU per second per idle worker (measured: 18–20 ms/s with it, 11–14 without), taken
#: from the cores the chunks run on
LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False}
_ADDRESS = re.compile(r"^(tcp|tls|ws|wss)://[^\s/:]+:\d{1,5}$")

#: problems installed in this worker process: token → TuningProblem (ProblemPlugin)
_PROBLEMS: dict[str, TuningProblem] = {}
#: the driver's toolkit identity per token (ProblemPlugin): a worker joining later is checked too
_DRIVER: dict[str, dict[str, str]] = {}
#: tokens whose kernels this worker process compiled or loaded already
_WARM: set[str] = set()


class ClusterError(ComputeFailure):
    """The cluster cannot be used: bad address, unreachable or lost scheduler, mismatched workers."""


def check_cluster_address(address: str) -> int | None:
    """``local:N`` → N (1 … MAX_LOCAL_WORKERS); a scheduler URL ``tcp://host:port`` → None;
    anything else → one-line :class:`ClusterError` naming the allowed forms."""
    m = re.fullmatch(r"local:(\d{1,6})", address or "")
    if m and 1 <= int(m.group(1)) <= MAX_LOCAL_WORKERS:
        return int(m.group(1))
    if not m and _ADDRESS.match(address or "") and 0 < int(address.rsplit(":", 1)[1]) < 65536:
        return None
    raise ClusterError(
        f"--cluster {address!r}: expected a Dask scheduler address tcp://HOST:PORT (also tls://, ws://, "
        f"wss://; port 1…65535) or local:N (N = 1…{MAX_LOCAL_WORKERS} local worker processes)"
    )


def _connect_timeout() -> float:
    raw = os.environ.get("EHFLS_CLUSTER_CONNECT_TIMEOUT_S", "")
    try:
        value = float(raw) if raw else CONNECT_TIMEOUT_S
    except ValueError:
        value = -1.0
    if not 0.1 <= value <= 3600:
        raise ClusterError(f"EHFLS_CLUSTER_CONNECT_TIMEOUT_S={raw!r}: allowed seconds 0.1…3600")
    return value


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise ClusterError(
            "--cluster needs Dask distributed: pip install 'ehfls_tune[cluster]' (or pip install distributed)"
        ) from None
    return distributed


def toolkit_identity(controller: str) -> dict[str, str]:
    """What must agree between driver and workers: the toolkit version, the law hash of
    ``controller`` and the hash of the compiled sources (model, control, sim)."""
    from pathlib import Path

    from ... import __version__
    from ...codegen.source import law_hash
    from ...model.numba_cache import cache_dir

    return {
        "version": __version__,
        "law_hash": law_hash(controller),
        "engine_sources": Path(cache_dir()).name,
    }


class _ProblemPluginBody:
    """Dask worker plugin: installs the pickled problem in every worker, also in one that
    joins later (set up by Dask on each worker; removed with the session)."""

    def __init__(self, token: str, problem_bytes: bytes, identity: dict[str, str]):
        self.token, self.problem_bytes, self.identity = token, problem_bytes, identity

    def setup(self, worker=None):
        _PROBLEMS[self.token] = pickle.loads(self.problem_bytes)
        _DRIVER[self.token] = self.identity

    def teardown(self, worker=None):
        _PROBLEMS.pop(self.token, None)
        _DRIVER.pop(self.token, None)
        _WARM.discard(self.token)


@functools.cache
def _plugin_class() -> type:
    """``ProblemPlugin``: built on first use, so that importing this module imports no Dask."""
    from distributed.diagnostics.plugin import WorkerPlugin

    cls = type("ProblemPlugin", (_ProblemPluginBody, WorkerPlugin), {"__module__": __name__})
    cls.__qualname__ = "ProblemPlugin"
    return cls


def __getattr__(name: str):
    if name == "ProblemPlugin":  # pickled by reference: the worker builds the same class
        return _plugin_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def _problem(token: str) -> TuningProblem:
    try:
        return _PROBLEMS[token]
    except KeyError:
        raise ClusterError(f"this worker holds no problem {token} (its plugin did not run)") from None


def warm_up(token: str, identity: dict[str, str]) -> dict:
    """On a worker: refuse a toolkit that differs from the driver's, then compile the
    kernels or load them from the numba cache (one point); returns what it did."""
    import numba

    from ...sim.engine import needs_compiling

    problem = _problem(token)
    mine = toolkit_identity(problem.controller.name)
    if mine != identity:
        return {"identity": mine}
    compiling = needs_compiling(problem.controller)
    numba.set_num_threads(1)  # one Dask thread = one core
    t0 = time.perf_counter()
    problem.compile_ahead()
    _WARM.add(token)
    return {"identity": mine, "compiled": compiling, "seconds": time.perf_counter() - t0, "pid": os.getpid()}


def evaluate_chunk(token: str, X: np.ndarray, topic: str | None = None, tag: tuple | None = None) -> bytes:
    """On a worker: ``problem.evaluate(X)`` with numba on one thread; the arrays the driver
    assembles (F, G, the scored metrics, the raw metrics) and the compute seconds (the pure
    ``problem.evaluate`` time), pickled as one dict (:func:`assemble` reads it).  With a
    ``topic`` the same bytes are also pushed to the driver at once, as the Dask event
    ``[tag, bytes]`` (:meth:`Cluster.evaluate`); they remain the task's result too."""
    import logging

    import numba

    problem = _problem(token)
    numba.set_num_threads(1)
    if token not in _WARM:  # a worker that joined after the warm-up: checked, says so in its log
        from ...sim.engine import needs_compiling

        mine, driver = toolkit_identity(problem.controller.name), _DRIVER.get(token)
        if mine != driver:
            diff = ", ".join(f"{k} {mine[k]} (driver: {driver[k]})" for k in mine if mine[k] != driver[k])
            raise ClusterError(f"a worker that joined the cluster runs another ehfls_tune — {diff}; refused")

        what = (
            "compiled (first run)" if needs_compiling(problem.controller) else "loaded from the numba cache"
        )
        _WARM.add(token)
        logging.getLogger("distributed.worker").warning("ehfls_tune: kernels %s for this study", what)
    started = time.time()  # wall clock: the driver's breakdown of its overhead (CallStats, one host)
    t0 = time.perf_counter()
    ev = problem.evaluate(X)
    compute_s = time.perf_counter() - t0
    res = ev.result
    part = {
        "F": ev.F,
        "G": ev.G,
        "scored": ev.scored,
        "metrics": {m: res.metric(m) for m in (*METRIC_NAMES, "diverged", "diverged_at_s")},
        "sample_period_s": res.sample_period_s,
        "compute_s": compute_s,
        "span": (started, started + compute_s),
    }
    # one bytes object: Dask sends it as one frame (a dict of ~16 arrays is ~16 frames, each
    # with its own header, serialised and read back field by field: 0.5 ms per chunk)
    blob = pickle.dumps(part, protocol=pickle.HIGHEST_PROTOCOL)
    if topic is not None:
        from distributed import get_worker

        get_worker().log_event(topic, [list(tag), blob])
    return blob


def chunk_bounds(n_candidates: int, n_instances: int, n_slots: int) -> list[tuple[int, int]]:
    """Contiguous [start, stop) candidate ranges, at most ``n_slots``, each (but the last) a
    whole number of lane blocks: LANES / gcd(LANES, n_instances) candidates fill blocks exactly."""
    per_block = LANES // math.gcd(LANES, n_instances)
    n_blocks = math.ceil(n_candidates / per_block)
    n_chunks = max(1, min(n_slots, n_blocks))
    size = math.ceil(n_blocks / n_chunks) * per_block
    return [(a, min(a + size, n_candidates)) for a in range(0, n_candidates, size)]


@dataclass
class CallStats:
    """One spread evaluate call: candidates, wall seconds (submit to assembled F and G) and
    each chunk's compute seconds (its ``problem.evaluate`` timed in the worker)."""

    n_candidates: int
    wall_s: float
    compute_s: list[float] = field(default_factory=list)
    #: the overhead in three parts (wall clocks of driver and workers: meaningful on one host):
    #: before the last chunk to end had done its compute, less the longest compute (submit,
    #: scheduling, a worker picking its chunk up); from that chunk's end to its result in
    #: the driver (task-finished, notification, transfer); putting the chunks together
    lead_in_s: float = math.nan
    tail_s: float = math.nan
    assemble_s: float = math.nan
    #: every chunk's result came pushed by its worker (else: fetched by Dask's gather)
    pushed: bool = False

    @property
    def overhead_s(self) -> float:
        """Wall time not spent computing on the critical path: submit, transfer, gather, assemble."""
        return self.wall_s - max(self.compute_s)


class Cluster:
    """A session on a Dask scheduler (or a LocalCluster of ``local:N``) that problems are
    attached to: their :meth:`TuningProblem.evaluate` then runs on the workers."""

    def __init__(self, address: str, *, quiet: bool = False):
        self._n_local = check_cluster_address(address)
        _import_distributed()
        self.address, self.quiet = address, quiet
        self.client = self._local = None
        self._log_levels: dict[str, int] = {}
        self.calls: list[CallStats] = []
        self._attached: list[TuningProblem] = []
        self._threads: tuple[float, dict[str, int]] = (-math.inf, {})
        #: results pushed by the workers (evaluate_chunk's events): call tag → chunk → bytes
        self._topic = f"ehfls-results-{uuid.uuid4().hex}"
        self._pushed: dict[str, dict[int, bytes]] = {}
        self._complete: dict[str, threading.Event] = {}
        self._n_chunks: dict[str, int] = {}

    def connect(self) -> None:
        """Reach the scheduler (or start ``local:N``); done by the first :meth:`attach`."""
        if self.client is not None:
            return
        import logging

        import distributed

        timeout = _connect_timeout()
        # errors reach the user as one ClusterError line: Dask's own log lines (reconnect attempts,
        # restarted workers) are held back for the session (restored by close)
        names = ["distributed", "tornado"] + [
            n for n in logging.Logger.manager.loggerDict if n.startswith(("distributed.", "tornado."))
        ]
        self._log_levels = {n: logging.getLogger(n).level for n in names}
        for n in names:
            logging.getLogger(n).setLevel(logging.CRITICAL)
        try:
            if self._n_local is not None:
                import dask

                with dask.config.set(LOCAL_WORKER_CONFIG):  # each nanny keeps it, also for a restart
                    self._local = distributed.LocalCluster(
                        n_workers=self._n_local,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=":0",  # a free port: no clash with another cluster
                        scheduler_port=0,
                        silence_logs=40,  # logging.ERROR
                    )
                # a gathered result (Cluster._collect's fallback) comes from its worker directly
                # (same host): no relay by the scheduler
                self.client = distributed.Client(self._local, timeout=timeout, direct_to_workers=True)
            else:
                self.client = distributed.Client(self.address, timeout=timeout)
            self.client.subscribe_topic(self._topic, self._on_result)
        except (OSError, TimeoutError) as exc:
            self.close()
            raise ClusterError(
                f"--cluster {self.address}: cannot reach the Dask scheduler within {timeout:g} s "
                f"({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'no answer'}); "
                "start one with `dask scheduler` and workers with `dask worker ADDRESS` (docs/distributed.md)"
            ) from None

    def _on_result(self, event) -> None:
        """A chunk's result pushed by its worker (on the client's event loop): kept if its
        call is still waiting; a second copy (a chunk run again after its worker died) or a
        late one (a call already done) is dropped."""
        (call, index), blob = event[1]
        got = self._pushed.get(call)
        if got is not None and index not in got:
            got[index] = blob
            if len(got) == self._n_chunks.get(call, -1):
                self._complete[call].set()

    # -- session --------------------------------------------------------------------------
    def threads(self, max_age_s: float = 5.0) -> dict[str, int]:
        """Worker address → its threads (chunks it runs at once); asked again after ``max_age_s``."""
        t, known = self._threads
        if time.monotonic() - t > max_age_s or not known:
            known = {a: int(n) for a, n in self._call(self.client.nthreads, "ask the scheduler").items()}
            self._threads = (time.monotonic(), known)
        return known

    def close(self) -> None:
        for problem in list(self._attached):
            self.detach(problem)
        for thing in (self.client, self._local):
            if thing is not None:
                try:
                    thing.close()
                except Exception:  # noqa: BLE001 - a scheduler already gone
                    pass
        self.client = self._local = None
        import logging

        for n, level in self._log_levels.items():
            logging.getLogger(n).setLevel(level)
        self._log_levels = {}

    def __enter__(self) -> Cluster:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _call(self, fn, what: str):
        """``fn()`` on the client; a lost scheduler or connection → one-line ClusterError."""
        from distributed import TimeoutError as DaskTimeout
        from distributed.client import FutureCancelledError
        from distributed.comm import CommClosedError
        from distributed.scheduler import KilledWorker

        try:
            return fn()
        except KilledWorker as exc:
            raise ClusterError(
                f"--cluster {self.address}: a chunk of the batch ended every worker it ran on ({exc}); "
                "the stored trials are intact"
            ) from None
        except (OSError, TimeoutError, DaskTimeout, CommClosedError, FutureCancelledError) as exc:
            cause = (
                "its tasks were cancelled"
                if isinstance(exc, FutureCancelledError)
                else f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'connection closed'}"
            )
            raise ClusterError(
                f"--cluster {self.address}: lost the Dask scheduler while trying to {what} ({cause}); "
                "the stored trials are intact — rerun to continue"
            ) from None

    # -- problems -------------------------------------------------------------------------
    def attach(self, problem: TuningProblem) -> None:
        """Check the workers, ship ``problem`` to them, warm them up (compile or load the
        kernels once) and route its evaluate calls here.  Raises ClusterError before any trial."""
        self.connect()
        threads = self.threads(max_age_s=0)
        if not threads:
            raise ClusterError(f"--cluster {self.address}: the scheduler has no workers; start `dask worker`")
        mine = toolkit_identity(problem.controller.name)
        token = f"{problem.spec.name}-{uuid.uuid4().hex[:12]}"
        plugin = _plugin_class()(token, pickle.dumps(problem), mine)
        self._call(
            lambda: self.client.register_plugin(plugin, name=f"ehfls-problem-{token}"), "ship the problem"
        )
        problem._cluster_token = token
        self._attached.append(problem)
        futures = [
            self.client.submit(warm_up, token, mine, workers=[addr], allow_other_workers=False, pure=False)
            for addr in threads
        ]
        t0 = time.perf_counter()
        reports = dict(zip(threads, self._call(lambda: self.client.gather(futures), "warm up the workers")))
        bad = {a: r["identity"] for a, r in reports.items() if r["identity"] != mine}
        if bad:
            self.detach(problem)
            addr, theirs = next(iter(bad.items()))
            diff = ", ".join(f"{k} {theirs[k]} (driver: {mine[k]})" for k in mine if theirs[k] != mine[k])
            raise ClusterError(
                f"--cluster {self.address}: {len(bad)} of {len(reports)} workers run another ehfls_tune — "
                f"{addr}: {diff}; refused before any trial: install the driver's version on every worker"
            )
        problem.spread = self
        if not self.quiet:
            compiled = sum(r["compiled"] for r in reports.values())
            what = (
                f"compiled the kernels on {compiled} (first run) and loaded them from the numba cache on "
                f"{len(reports) - compiled}"
                if compiled
                else f"loaded the kernels from the numba cache on {'all ' * (len(reports) > 1)}{len(reports)}"
            )
            print(
                f"cluster {self.address}: {_count(len(threads), 'worker')}, "
                f"{_count(sum(threads.values()), 'thread')}, "
                f"ehfls_tune {mine['version']} (law {mine['law_hash'][:19]}…); {what} "
                f"in {time.perf_counter() - t0:.1f} s",
                file=sys.stderr,
            )

    def detach(self, problem: TuningProblem) -> None:
        """Evaluate ``problem`` in this process again and remove it from the workers."""
        problem.spread = None
        if problem in self._attached:
            self._attached.remove(problem)
        token = getattr(problem, "_cluster_token", None)
        if token is not None and self.client is not None:
            try:
                self.client.unregister_worker_plugin(f"ehfls-problem-{token}")
            except Exception:  # noqa: BLE001 - scheduler gone: the workers go with it
                pass

    def _collect(self, call: str, futures: list) -> tuple[list[bytes], bool]:
        """The chunks' results in order: as the workers push them (one hop: worker →
        scheduler → here, with the task-finished message), else — a chunk that failed,
        was cancelled (lost scheduler) or finished without its push — Dask's own gather,
        which also raises its errors (one line by :meth:`_call`).  A chunk whose worker
        died is neither: Dask runs it again and it pushes from there.  Also says whether
        every result came pushed."""
        done = self._complete[call]
        while not done.wait(0.05):
            if all(f.done() for f in futures):  # events come before task-finished: none is due
                break
        if done.is_set():
            got = self._pushed[call]
            return [got[i] for i in range(len(futures))], True
        return self._call(lambda: self.client.gather(futures), "gather a batch"), False

    def evaluate(self, problem: TuningProblem, X: np.ndarray | list) -> Evaluation:
        """``problem.evaluate(X)`` on the workers: chunks of whole lane blocks, put together in order."""
        if isinstance(X, list) and isinstance(X[0], dict):  # single re-evaluations: here
            return problem.evaluate_gains([problem.gains_of(x) for x in X])
        t0 = time.perf_counter()
        X = np.asarray(X, dtype=float).reshape(len(X), -1)
        slots = sum(self.threads().values()) or 1
        bounds = chunk_bounds(len(X), len(problem.instances.labels), slots)
        token, call, k = problem._cluster_token, uuid.uuid4().hex, len(bounds)
        self._pushed[call], self._complete[call], self._n_chunks[call] = {}, threading.Event(), k
        try:
            # one update-graph message for the whole batch: the client's batched stream to the
            # scheduler sends at most one message per 10 ms, so N submits started the last
            # chunk up to 10 ms after the first
            futures = self._call(
                lambda: self.client.map(
                    evaluate_chunk,
                    [token] * k,
                    [X[a:b] for a, b in bounds],
                    [self._topic] * k,
                    [(call, i) for i in range(k)],
                    key=[f"ehfls-chunk-{call}-{i}" for i in range(k)],
                    pure=False,
                ),
                "submit a batch",
            )
            blobs, pushed = self._collect(call, futures)
        finally:
            for d in (self._pushed, self._complete, self._n_chunks):
                d.pop(call, None)
        parts = [pickle.loads(b) for b in blobs]
        gathered = time.time()
        ev = assemble(problem, X, parts)
        wall_s, assembled = time.perf_counter() - t0, time.time()
        compute = [p["compute_s"] for p in parts]
        last_end = max(p["span"][1] for p in parts)
        self.calls.append(
            CallStats(
                len(X),
                wall_s,
                compute,
                lead_in_s=last_end - (assembled - wall_s) - max(compute),
                tail_s=gathered - last_end,
                assemble_s=assembled - gathered,
                pushed=pushed,
            )
        )
        return ev


def assemble(problem: TuningProblem, X: np.ndarray, parts: list[dict]) -> Evaluation:
    """The chunks' arrays in order as one :class:`Evaluation` (the result without traces)."""
    cat = lambda key: np.concatenate([p["metrics"][key] for p in parts])  # noqa: E731
    res = SimulationResult(
        controller=problem.controller.name,
        instances=problem.instances,
        **{m: cat(m) for m in (*METRIC_NAMES, "diverged", "diverged_at_s")},
        sample_period_s=parts[0]["sample_period_s"],
    )
    scored = {k: np.concatenate([p["scored"][k] for p in parts]) for k in parts[0]["scored"]}
    return Evaluation(
        F=np.concatenate([p["F"] for p in parts]),
        G=np.concatenate([p["G"] for p in parts]),
        result=res,
        gains=[problem.gains_of(x) for x in X],
        scored=scored,
    )
