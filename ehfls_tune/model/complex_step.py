"""The registered equation functions compiled for complex arguments (complex-step derivatives).

Complex step: for a real-analytic f, Im f(x + i·h) / h = f'(x) + O(h²) with no
subtractive cancellation, so h can be tiny (here 1e-120 of the variable's scale) and the
derivative is exact to round-off.  This is the batched certificate's Jacobian
(:mod:`ehfls_tune.stability.batch_map`): the *same* Python equation functions as the engine,
re-bound like :mod:`ehfls_tune.model.symbolic` does for CasADi, with the primitives of
:mod:`ehfls_tune.model.ops` replaced by versions that branch on the real part:

* ``sgn``, ``switch`` (relay), the clip limits, ``sqrt_floor``'s floor: the value of the
  local branch, derivative 0 (CasADi's rule for ``sign``, ``fmin``/``fmax`` off a tie);
* ``sqrt_pos``, ``sqrt_floor`` above the floor: ``cmath.sqrt``;
* ``absval``: ±x on the local branch, 0 (derivative 0) at x = 0 (CasADi's ``fabs``).

Ties (x exactly on a kink) take one branch, where CasADi averages; they have measure zero.
The re-bound functions are compiled with numba and accept floats and complex numbers.
"""

from __future__ import annotations

import cmath
import math
import types

from numba import njit

from . import ops
from .ops import stable_dispatcher
from .symbolic import code_names, py_func, registered_name

__all__ = ["complex_version"]


def _stable(name: str):
    """njit with a uuid from the name (kernels closing over these functions stay cacheable)."""

    def wrap(func):
        return stable_dispatcher(njit(error_model="numpy")(func), f"ehfls_tune.model.complex_step.{name}")

    return wrap


@_stable("_sgn")
def _sgn(x):
    r = x.real
    if r > 0.0:
        return 1.0
    if r < 0.0:
        return -1.0
    return 0.0


@_stable("_clip")
def _clip(x, lo, hi):
    if x.real < lo:
        return lo + 0.0 * x.imag
    if x.real > hi:
        return hi + 0.0 * x.imag
    return x


@_stable("_sqrt_pos")
def _sqrt_pos(x):
    if x.real > 0.0:
        return cmath.sqrt(x)
    return 0.0 * x


@_stable("_sqrt_floor")
def _sqrt_floor(x, floor):
    if x.real > floor:
        return cmath.sqrt(x)
    return math.sqrt(floor) + 0.0 * x.imag


@_stable("_switch")
def _switch(x, width):
    if width > 0.0:
        return _clip(x / width, -1.0, 1.0)
    return _sgn(x) + 0.0 * x.imag


@_stable("_absval")
def _absval(x):
    if x.real > 0.0:
        return x
    if x.real < 0.0:
        return -x
    return 0.0 * x.imag


_PRIMITIVES = {
    "sgn": _sgn,
    "clip": _clip,
    "sqrt_pos": _sqrt_pos,
    "sqrt_floor": _sqrt_floor,
    "switch": _switch,
    "absval": _absval,
}
_PRIMITIVE_IDS = {id(py_func(getattr(ops, n))): n for n in _PRIMITIVES}
#: builtins that would silently take the modulus or fail on complex numbers
_UNSAFE = {"min", "max", "abs", "math"}
_CACHE: dict[str, object] = {}


def complex_version(func: object):
    """numba-compiled version of a registered model function for complex arguments.

    Other registered functions it calls are re-bound recursively; a direct use of
    ``min``/``max``/``abs``/``math`` (outside the primitives) is refused, because it
    would not carry the imaginary part correctly.
    """
    f = py_func(func)
    qualname = registered_name(f)
    if qualname is None:
        raise ValueError(f"{f.__module__}.{f.__name__} is not a registered model function")
    if qualname in _CACHE:
        return _CACHE[qualname]
    if id(f) in _PRIMITIVE_IDS:
        out = _PRIMITIVES[_PRIMITIVE_IDS[id(f)]]
        _CACHE[qualname] = out
        return out
    new_globals = dict(f.__globals__)
    for name in code_names(f.__code__):
        if (name in _UNSAFE and name not in f.__globals__) or (
            name == "math" and isinstance(f.__globals__.get(name), types.ModuleType)
        ):
            raise ValueError(
                f"{qualname} uses {name!r} directly; write it with the primitives "
                "of ehfls_tune.model.ops so that every backend can re-bind it"
            )
        value = f.__globals__.get(name)
        if value is None:
            continue
        try:
            inner = py_func(value)
        except TypeError:
            continue
        if id(inner) in _PRIMITIVE_IDS:
            new_globals[name] = _PRIMITIVES[_PRIMITIVE_IDS[id(inner)]]
        elif registered_name(inner) is not None:
            new_globals[name] = complex_version(inner)
    g = types.FunctionType(f.__code__, new_globals, f.__name__, f.__defaults__, f.__closure__)
    out = stable_dispatcher(njit(error_model="numpy")(g), f"complex:{qualname}")
    _CACHE[qualname] = out
    return out
