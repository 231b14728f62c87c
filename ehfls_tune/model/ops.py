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

from . import numba_cache  # registers the toolkit's cache locator before any njit

__all__ = [
    "MODEL_FUNCTIONS",
    "stable_dispatcher",
    "stable_njit",
    "model_function",
    "sgn",
    "clip",
    "sqrt_pos",
    "sqrt_floor",
    "switch",
    "absval",
]

#: Registry of every equation function, by qualified name, as plain Python.
MODEL_FUNCTIONS: dict[str, object] = {}


def stable_dispatcher(dispatcher, name: str):
    """Give a fresh numba dispatcher a uuid derived from ``name`` (returns it).

    A kernel built as a closure over controller functions (:func:`ehfls_tune.sim.engine.kernel_for`)
    is cached on disk under a hash of its pickled closure variables; a dispatcher pickles
    with its uuid, random per process unless set here, so without it every process would
    recompile.  ``name`` must be unique per function (qualified name, plus what a
    factory closes over).
    """
    numba_cache.set_stable_uuid(dispatcher, name)
    return numba_cache.use_toolkit_cache(dispatcher)


def stable_njit(name: str, **options):
    """Decorator: ``njit(cache=True, error_model="numpy", **options)`` with a uuid from
    ``name`` (:func:`stable_dispatcher`)."""

    def wrap(func):
        return stable_dispatcher(njit(cache=True, error_model="numpy", **options)(func), name)

    return wrap


def model_function(func):
    """Compile an equation function for the engine and register its Python source.

    The returned numba dispatcher is callable from Python (floats) and from other
    compiled code; ``dispatcher.py_func`` is the original function.
    """
    name = f"{func.__module__}.{func.__name__}"
    MODEL_FUNCTIONS[name] = func
    return stable_dispatcher(njit(cache=True, error_model="numpy", inline="always")(func), name)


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
