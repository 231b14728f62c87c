"""The first run's compile on two cores: the certificate's controller-independent kernels.

:meth:`~ehfls_tune.tuning.problem.tuning_problem.TuningProblem.compile_ahead` starts
:func:`compile_minimal_part_kernels` in a child process
(:func:`~ehfls_tune.model.numba_cache.compile_in_background`), then compiles
:func:`compile_margins_kernel` and the engine and one-sample map of its controller itself:
about 37 s of CPU on each side instead of 75 s in a row (the minimal part waits for the
child, :func:`~ehfls_tune.model.numba_cache.wait_for_background_compile`).  The calls
below use the argument types of the real calls, so the machine code they leave in the
cache is the code the certificate loads.
"""

from __future__ import annotations

import numpy as np

from .batch_map import N_PLANT
from .batch_minimal import minimal_radii, newton_subspaces
from .margins import point_margins

__all__ = ["compile_minimal_part_kernels", "compile_margins_kernel"]

#: a small stable loop: 2 points, 3 plant + 2 memory states
_N_PTS, _N = 2, N_PLANT + 2


def _loop() -> np.ndarray:
    rng = np.random.default_rng(0)
    return 0.5 * np.eye(_N) + 0.05 * rng.standard_normal((_N_PTS, _N, _N))


def compile_minimal_part_kernels() -> None:
    """Run the minimal part's kernels (Newton subspaces, minimal radii) once."""
    a, m = _loop(), _N - N_PLANT
    pn, pc, fro = np.empty((_N_PTS, m, m)), np.empty((_N_PTS, m, m)), np.empty(_N_PTS)
    newton_subspaces(a, 1e-9, pn, pc, fro)
    minimal_radii(a, 1e-9, known=dict(unobservable=pn, controllable=pc, have=np.ones(_N_PTS, dtype=bool)))
    minimal_radii(a)


def compile_margins_kernel() -> None:
    """Run the margins' kernel once (no delay and one sample)."""
    a = _loop()
    rng = np.random.default_rng(1)
    b, c = rng.standard_normal((_N_PTS, _N)), rng.standard_normal((_N_PTS, _N))
    for delay in (0, 1):
        point_margins(a, b, c, delay_samples=delay)
