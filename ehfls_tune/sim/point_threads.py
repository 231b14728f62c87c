"""Spread a serial ``nogil`` numba kernel over threads, by chunks of its leading (point) axis.

numba's ``parallel=True`` (``prange``) doubles what LLVM spends compiling a kernel: the
batched certificate's two minimal-part kernels took 81 s of CPU on the first run as
``prange`` loops and 41 s as serial loops.  A kernel whose iterations are independent is
therefore compiled serially with ``nogil=True`` and run here on numba's thread count
(:func:`numba.get_num_threads`), each thread on a contiguous slice of the points: the same
code per point, so the same results bit for bit, on the same number of cores.
"""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numba

#: fewest points per thread (below it the thread hand-off costs more than the work)
MIN_CHUNK = 8

_POOL: ThreadPoolExecutor | None = None
_POOL_LOCK = threading.Lock()


def _pool() -> ThreadPoolExecutor:
    global _POOL
    with _POOL_LOCK:
        if _POOL is None:  # made on first use: importing starts no threads
            _POOL = ThreadPoolExecutor(
                max_workers=numba.config.NUMBA_NUM_THREADS, thread_name_prefix="ehfls-points"
            )
        return _POOL


def over_points(run: Callable[[slice], None], n: int) -> None:
    """Call ``run(slice)`` on contiguous slices covering ``range(n)``, one per thread (at
    most :func:`numba.get_num_threads`, each ≥ :data:`MIN_CHUNK` points), and wait for all;
    an exception of any slice is re-raised."""
    threads = max(1, min(numba.get_num_threads(), n // MIN_CHUNK))
    if threads == 1:
        run(slice(0, n))
        return
    bounds = [n * i // threads for i in range(threads + 1)]
    futures = [_pool().submit(run, slice(a, b)) for a, b in itertools.pairwise(bounds)]
    for future in futures:
        future.result()
