"""The first run's second process: compile the controller-independent certificate kernels.

:meth:`~ehfls_tune.tuning.problem.TuningProblem.compile_ahead` starts this in a child
process (:func:`~ehfls_tune.model.numba_cache.compile_in_background`) while it compiles the
engine and the one-sample map of its controller: the minimal part's and the margins'
kernels (about 60 % of the first run's compile time) then cost no wall time of their own on
2 cores.  The calls below use the argument types of the real calls, so the machine code
they leave in the cache is the code the certificate loads.
"""

from __future__ import annotations

import numpy as np

from .batch_map import N_PLANT
from .batch_minimal import minimal_radii, newton_subspaces
from .margins import point_margins


def compile_certificate_kernels() -> None:
    """Run the minimal-part and margins kernels once on a small stable loop (2 points,
    3 plant + 2 memory states), compiling them into the cache."""
    n_pts, n = 2, N_PLANT + 2
    rng = np.random.default_rng(0)
    a = 0.5 * np.eye(n) + 0.05 * rng.standard_normal((n_pts, n, n))
    m = n - N_PLANT
    pn, pc, fro = np.empty((n_pts, m, m)), np.empty((n_pts, m, m)), np.empty(n_pts)
    newton_subspaces(a, 1e-9, pn, pc, fro)
    minimal_radii(a, 1e-9, known=dict(unobservable=pn, controllable=pc, have=np.ones(n_pts, dtype=bool)))
    minimal_radii(a)
    b, c = rng.standard_normal((n_pts, n)), rng.standard_normal((n_pts, n))
    for delay in (0, 1):
        point_margins(a, b, c, delay_samples=delay)
