"""Batched work cut by its leading (point / stack) axis and run on numba's thread count.

Two kinds of work use it, both with independent points, so a cut batch gives the same
values bit for bit as one call:

* serial ``nogil`` numba kernels (:func:`over_points`).  numba's ``parallel=True``
  (``prange``) doubles what LLVM spends compiling a kernel: the batched certificate's two
  minimal-part kernels took 81 s of CPU on the first run as ``prange`` loops and 41 s as
  serial loops, so those kernels are compiled serially and spread here;
* stacked LAPACK calls, ``numpy.linalg`` on (P, n, n) stacks (:func:`stacked`): numpy
  releases the GIL in its linalg loops and factors every matrix of a stack on its own.

Parts: ``numba.get_num_threads()`` (``NUMBA_NUM_THREADS=1`` keeps everything serial),
each at least a minimum size.  The pool starts on first use (never at import) and again
in a forked child (a parent's pool has no threads there).  Its threads are daemons: a
``ThreadPoolExecutor``'s are joined at exit, so a Ctrl-C during the first run's
compilation (which a pool thread may be doing) waited for the compile to end (7 s).
"""

from __future__ import annotations

import os
import queue
import threading
from collections.abc import Callable
from concurrent.futures import Future
from itertools import pairwise

import numpy as np

__all__ = ["MIN_CHUNK", "MIN_PER_PART", "over_points", "stacked"]

#: fewest points per thread of a numba kernel (below it the hand-off costs more)
MIN_CHUNK = 8
#: smallest stack part worth a thread (a 6 × 6 eig costs ≈ 10 µs; a hand-over ≈ 50 µs)
MIN_PER_PART = 64


class _DaemonPool:
    """``n`` daemon threads running submitted calls (never joined at exit)."""

    def __init__(self, n: int):
        self._tasks: queue.SimpleQueue = queue.SimpleQueue()
        for i in range(n):
            threading.Thread(target=self._work, name=f"ehfls_tune-points-{i}", daemon=True).start()

    def _work(self) -> None:
        while True:
            fn, args, future = self._tasks.get()
            if future.set_running_or_notify_cancel():
                try:
                    future.set_result(fn(*args))
                except BaseException as exc:  # re-raised by future.result() in the caller
                    future.set_exception(exc)

    def submit(self, fn: Callable, *args) -> Future:
        future: Future = Future()
        self._tasks.put((fn, args, future))
        return future


_POOL: dict[tuple[int, int], _DaemonPool] = {}  # (pid, threads) → pool


def _pool(n: int) -> _DaemonPool:
    """The pool of ``n`` threads of this process (made on first use; after a fork, anew)."""
    key = (os.getpid(), n)
    if key not in _POOL:
        for old in [k for k in _POOL if k[0] != key[0]]:  # a parent's, after fork: no threads here
            del _POOL[old]
        _POOL[key] = _DaemonPool(n)
    return _POOL[key]


def _parts(size: int, minimum: int) -> list[tuple[int, int]]:
    """Contiguous (lo, hi) parts of ``range(size)``: as many as numba's threads, each ≥ ``minimum``."""
    from numba import get_num_threads

    n = max(1, min(get_num_threads(), size // minimum))
    return list(pairwise(size * i // n for i in range(n + 1)))


def over_points(run: Callable[[slice], None], n: int) -> None:
    """Call ``run(slice)`` on contiguous slices covering ``range(n)``, one per thread (each
    ≥ :data:`MIN_CHUNK` points), and wait for all; an exception of any slice is re-raised."""
    parts = _parts(n, MIN_CHUNK)
    if len(parts) == 1:
        run(slice(0, n))
        return
    futures = [_pool(len(parts)).submit(run, slice(lo, hi)) for lo, hi in parts]
    for future in futures:
        future.result()


def stacked(fn: Callable, *arrays: np.ndarray):
    """``fn(*arrays)`` for arrays sharing a leading (stack) axis; ``fn`` returns an array or
    a tuple of arrays with that leading axis.  Large stacks (parts ≥ :data:`MIN_PER_PART`)
    are cut and computed on threads (the caller's numpy floating-point error state holds
    in every part)."""
    parts = _parts(arrays[0].shape[0], MIN_PER_PART)
    if len(parts) == 1:
        return fn(*arrays)
    err = np.geterr()

    def part(lo: int, hi: int):
        with np.errstate(**err):
            return fn(*(a[lo:hi] for a in arrays))

    futures = [_pool(len(parts)).submit(part, lo, hi) for lo, hi in parts]
    results = [f.result() for f in futures]
    if isinstance(results[0], tuple):
        return tuple(np.concatenate(r) for r in zip(*results, strict=True))
    return np.concatenate(results)
