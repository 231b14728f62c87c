"""The one private use of the ``cmaes`` package's state (issue 25: third-party internals
behind adapters): the search's stall test needs the step size and the covariance, which
``cmaes.CMA`` keeps as ``_sigma`` and ``_C`` with no public accessor.
``tests/project/test_third_party_adapters.py`` checks :data:`PRIVATE_API` against the installed
cmaes."""

from __future__ import annotations

import math

import numpy as np
from cmaes import CMA

__all__ = ["PRIVATE_API", "spread"]

#: (object, attribute) of cmaes this module reads
PRIVATE_API = (("cmaes.CMA", "_sigma"), ("cmaes.CMA", "_C"))


def spread(cma: CMA) -> float:
    """The largest standard deviation of ``cma``'s sampling distribution, σ·√max diag(C)
    [unit-box coordinates]."""
    return cma._sigma * math.sqrt(float(np.max(np.diag(cma._C))))
