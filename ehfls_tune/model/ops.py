"""Scalar primitives the model equations are written with (exact, non-smooth forms).

Every equation function in :mod:`ehfls_tune.model.plant` and :mod:`ehfls_tune.control`
is a plain Python function of scalars that calls only arithmetic and the primitives
below.  The batched engine compiles them with numba (:func:`model_function`); the
CasADi path (:mod:`ehfls_tune.model.symbolic`) re-binds the *same* Python code to
smooth surrogates of these primitives.  One model definition serves every backend.
"""

from __future__ import annotations

import math

from numba import njit

from . import numba_cache  # noqa: F401  (registers the toolkit's cache locator before any njit)

#: Registry of every equation function, by qualified name, as plain Python.
MODEL_FUNCTIONS: dict[str, object] = {}


def model_function(func):
    """Compile an equation function for the engine and register its Python source.

    The returned numba dispatcher is callable from Python (floats) and from other
    compiled code; ``dispatcher.py_func`` is the original function.
    """
    MODEL_FUNCTIONS[f"{func.__module__}.{func.__name__}"] = func
    return njit(cache=True, error_model="numpy", inline="always")(func)


@model_function
def sgn(x):
    """Sign with sgn(0) = 0 (paper eq. 26)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@model_function
def clip(x, lo, hi):
    """Saturation of x to [lo, hi]."""
    return min(max(x, lo), hi)


@model_function
def sqrt_pos(x):
    """sqrt(max(x, 0))."""
    return math.sqrt(max(x, 0.0))


@model_function
def sqrt_floor(x, floor):
    """sqrt(max(x, floor)) with floor > 0."""
    return math.sqrt(max(x, floor))


@model_function
def switch(x, width):
    """sgn(x) for width = 0, else the boundary-layer saturation sat(x / width)."""
    if width > 0.0:
        return min(max(x / width, -1.0), 1.0)
    return sgn(x)


@model_function
def absval(x):
    return abs(x)
