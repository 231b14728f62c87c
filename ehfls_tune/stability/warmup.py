"""First run: the certificate's controller-independent kernels compiled in parallel processes.

On a first run (empty compile cache) the batched certificate's numba kernels cost most of
the compile time, and they are compiled one after another in the process that needs them.
The kernels below do not depend on the controller (only on array ranks and dtypes), so a
fresh process can compile them on synthetic inputs of the same types and store them in the
toolkit's compile cache (model/numba_cache.py) while this process compiles the engine; the
real call then loads them.  A part that fails or is not finished costs nothing but time:
the caller compiles whatever the cache does not hold.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import numpy as np

#: the parts a background process compiles, each a separate process
PARTS = ("subspaces", "minimal", "margins")


def compile_part(part: str) -> None:
    """Compile one part on synthetic inputs with the dtypes and ranks of the real calls
    (float64 C arrays; complex eigenvalues, as every loop with an oscillatory mode has)."""
    rng = np.random.default_rng(0)
    if part == "subspaces":
        from .batch_minimal import _newton_subspaces

        n, m = 8, 5
        at = rng.standard_normal((2, n, n)) * 0.1
        _newton_subspaces(at, 1e-9, np.empty((2, m, m)), np.empty((2, m, m)), np.empty(2))
    elif part == "minimal":
        from .batch_minimal import minimal_radii

        n, m = 8, 5
        at = rng.standard_normal((2, n, n)) * 0.1
        eye = np.repeat(np.eye(m)[None], 2, axis=0)
        minimal_radii(at, 1e-9, True, dict(unobservable=0 * eye, controllable=eye, have=np.zeros(2, bool)))
    elif part == "margins":
        from .margins import point_margins

        n = 6
        a = rng.standard_normal((2, n, n)) * 0.3
        b, c = rng.standard_normal((2, n)), rng.standard_normal((2, n))
        for k in (0, 1):  # the kernel's signature does not depend on k; both for safety
            point_margins(a, b, c, k)
    else:
        raise ValueError(f"unknown part {part!r}; allowed: {', '.join(PARTS)}")


def start(parts: tuple[str, ...] = PARTS) -> list[subprocess.Popen]:
    """One background process per part (its own session: a Ctrl-C at the terminal reaches
    only this process, which stops them with :func:`stop`); [] on a single core."""
    if (os.cpu_count() or 1) < 2:
        return []
    procs = []
    for part in parts:
        try:
            procs.append(
                subprocess.Popen(
                    [sys.executable, "-m", __name__, part],
                    stdin=subprocess.DEVNULL,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                    start_new_session=True,
                )
            )
        except OSError:
            break  # cannot start a process: compile in this one
    return procs


def wait(procs: list[subprocess.Popen]) -> None:
    """Wait for the background processes (their exit status does not matter)."""
    for p in procs:
        p.wait()


def stop(procs: list[subprocess.Popen]) -> None:
    """Kill the background processes that are still running."""
    for p in procs:
        if p.poll() is None:
            p.kill()
            p.wait()


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    compile_part(sys.argv[1])
