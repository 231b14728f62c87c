"""Stacked LAPACK calls (``numpy.linalg`` on (P, n, n) stacks) cut in parts over threads.

numpy releases the GIL in its linalg loops and factors every matrix of a stack on its
own, so a stack cut in parts that run on threads gives the same values bit for bit as one
call; the parts run while numba's kernels are idle (the certificate's LAPACK steps sit
between them).  Parts: numba's thread count (``numba.get_num_threads()``, so
``NUMBA_NUM_THREADS=1`` keeps every call serial), at least :data:`MIN_PER_PART`
matrices each.  The pool is started on first use (never at import) and again in a forked
child.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from itertools import pairwise

import numpy as np

__all__ = ["stacked", "MIN_PER_PART"]

#: smallest part worth a thread (a 6 × 6 eig costs ≈ 10 µs; a hand-over ≈ 50 µs)
MIN_PER_PART = 64
_POOL: dict[tuple[int, int], ThreadPoolExecutor] = {}  # (pid, threads) → pool


def _pool(n: int) -> ThreadPoolExecutor:
    """The pool of ``n`` threads of this process (a parent's, after fork, has no threads)."""
    key = (os.getpid(), n)
    if key not in _POOL:
        for old in _POOL.values():
            old.shutdown(wait=False)
        _POOL.clear()
        _POOL[key] = ThreadPoolExecutor(n, thread_name_prefix="ehfls_tune-lapack")
    return _POOL[key]


def stacked(fn: Callable, *arrays: np.ndarray):
    """``fn(*arrays)`` for arrays sharing a leading (stack) axis; ``fn`` returns an array or
    a tuple of arrays with that leading axis.  Large stacks are cut in parts computed on
    threads (numpy's floating-point error state of the caller holds in every part)."""
    from numba import get_num_threads

    size = arrays[0].shape[0]
    parts = min(get_num_threads(), size // MIN_PER_PART)
    if parts < 2:
        return fn(*arrays)
    cuts = np.linspace(0, size, parts + 1).astype(int)
    err = np.geterr()

    def part(lo: int, hi: int):
        with np.errstate(**err):
            return fn(*(a[lo:hi] for a in arrays))

    futures = [_pool(parts).submit(part, lo, hi) for lo, hi in pairwise(cuts)]
    results = [f.result() for f in futures]
    if isinstance(results[0], tuple):
        return tuple(np.concatenate(r) for r in zip(*results))
    return np.concatenate(results)
