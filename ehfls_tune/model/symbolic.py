"""CasADi versions of the registered model functions (one model definition, many backends).

Every equation function of :mod:`ehfls_tune.model.plant` and of the controller modules
(:mod:`ehfls_tune.control`) is plain Python calling arithmetic, other registered model
functions and the primitives of :mod:`ehfls_tune.model.ops`.  :func:`symbolic` re-creates such a function from its
*own code object* (``types.FunctionType(f.__code__, new_globals)``) with a copy of its
globals in which

* every primitive (``sgn``, ``clip``, ``sqrt_pos``, ``sqrt_floor``, ``switch``,
  ``absval``) is replaced by a CasADi-compatible version (below),
* every other registered model function it calls is replaced by its own re-bound
  version (recursively, memoised),
* the builtins ``min``/``max``/``abs`` and the module ``math`` are shadowed by
  ``casadi.fmin``/``fmax``/``fabs`` and a namespace of CasADi elementary functions.

The result is callable with CasADi ``SX``/``MX`` symbols *and* with floats (CasADi's
elementary functions accept floats), so the numba engine, this symbolic path and the
tests all run the same equations.

Primitives
----------
Exact (``smooth_width`` absent for the calling function):

* ``sgn(x)`` → ``casadi.sign(x)``: the value of the local branch, derivative 0
  (CasADi's rule).  A Jacobian evaluated at a point therefore *is* the piecewise-smooth
  linearisation on the branch the point lies on.
* ``switch(x, width)``: ``width`` a Python number → resolved now (``sat(x/width)`` or
  ``sgn(x)``); symbolic ``width`` → ``if_else(width > 0, sat(x/width), sgn(x))`` with a
  division guarded against ``width = 0``.
* ``clip``, ``sqrt_pos``, ``sqrt_floor``, ``absval`` → ``fmin``/``fmax``/``sqrt``/``fabs``
  (CasADi differentiates ``fmax(a, b)`` at a tie as ½·(da + db), ``fabs`` at 0 as 0).

Smoothed (``smooth_width = w`` for the calling function), for gradient-based tuning:

* ``sgn(x)`` → ``tanh(x / w)``, ``absval(x)`` → ``x · tanh(x / w)``,
  ``sqrt_pos(x)`` → ``sqrt(max(x, 0) + 1e-12)`` (finite derivative at 0); ``switch(x, 0)``
  uses the smoothed ``sgn``; the boundary layer ``sat(x/width)`` and the ``fmin``/``fmax``
  of ``clip``/``sqrt_pos``/``sqrt_floor`` stay exact (they are Lipschitz).

``w`` carries the unit of the primitive's argument, which differs between call sites
(valve voltage [V] in ``valve_flow``, flow [m³/s] in ``flow_to_voltage``, σ [N/s²] in
``rasmc_law``, z3 [N/s²] in ``abc_law``).  Hence ``smooth_width`` may be a mapping from
the *calling* function's name (short, e.g. ``"valve_flow"``, or qualified) to its width;
the key ``"*"`` sets a default; functions not named are exact.

Limitations: Python ``if`` on a symbolic value cannot be re-bound.  The laws branch only
on options and gains that are numbers in practice (``abc_law``'s ``paper_scaling``;
``switch``'s ``width`` is handled above), so pass those as floats.  ``min``/``max`` are
supported with two arguments.
"""

from __future__ import annotations

import builtins
import types
from collections.abc import Callable, Mapping

import casadi

from . import ops

__all__ = ["SmoothWidth", "symbolic", "registered_name"]

SmoothWidth = float | Mapping[str, float] | None

#: offset of the smoothed √max(x, 0) (argument units: the dimensionless pressure ratio)
SQRT_EPS = 1e-6

_PRIMITIVES = ("sgn", "clip", "sqrt_pos", "sqrt_floor", "switch", "absval")


def _is_number(x: object) -> bool:
    return isinstance(x, (int, float))


def py_func(func: object) -> types.FunctionType:
    """The plain Python function behind a numba dispatcher (or the function itself)."""
    f = getattr(func, "py_func", func)
    if not isinstance(f, types.FunctionType):
        raise TypeError(f"{func!r} is not a Python function or numba dispatcher")
    return f


def registered_name(func: object) -> str | None:
    """Qualified registry name of a model function (``ops.MODEL_FUNCTIONS`` key), or None."""
    try:
        f = py_func(func)
    except TypeError:
        return None
    for name, g in ops.MODEL_FUNCTIONS.items():
        if g is f:
            return name
    return None


def _width_for(qualname: str, smooth_width: SmoothWidth) -> float | None:
    if smooth_width is None:
        return None
    if _is_number(smooth_width):
        w = float(smooth_width)
    else:
        short = qualname.rsplit(".", 1)[-1]
        w = smooth_width.get(qualname, smooth_width.get(short, smooth_width.get("*")))
        if w is None:
            return None
        w = float(w)
    if not w > 0.0:
        raise ValueError(f"smooth width for {qualname} must be > 0; got {w!r}")
    return w


# --------------------------------------------------------------- primitives


def _sat(x):
    return casadi.fmin(casadi.fmax(x, -1.0), 1.0)


def _primitive_table(width: float | None) -> dict[str, Callable]:
    """CasADi versions of the ops primitives for one calling function."""
    if width is None:

        def sgn(x):
            return casadi.sign(x)

        def absval(x):
            return casadi.fabs(x)
    else:

        def sgn(x):
            return casadi.tanh(x / width)

        def absval(x):
            return x * casadi.tanh(x / width)

    def clip(x, lo, hi):
        return casadi.fmin(casadi.fmax(x, lo), hi)

    if width is None:

        def sqrt_pos(x):
            return casadi.sqrt(casadi.fmax(x, 0.0))
    else:

        def sqrt_pos(x):
            # safe form: finite derivative where the argument reaches 0 (the exact form's
            # 1/(2√0)·0 is NaN); the offset changes the value by at most 1e-6
            return casadi.sqrt(casadi.fmax(x, 0.0) + SQRT_EPS**2)

    def sqrt_floor(x, floor):
        return casadi.sqrt(casadi.fmax(x, floor))

    def switch(x, w):
        if _is_number(w):
            return _sat(x / w) if w > 0.0 else sgn(x)
        safe = casadi.if_else(w > 0.0, w, 1.0)
        return casadi.if_else(w > 0.0, _sat(x / safe), sgn(x))

    return {
        "sgn": sgn,
        "clip": clip,
        "sqrt_pos": sqrt_pos,
        "sqrt_floor": sqrt_floor,
        "switch": switch,
        "absval": absval,
    }


def _min(a, b, *rest):
    if rest:
        raise TypeError("symbolic min supports two arguments")
    return casadi.fmin(a, b)


def _max(a, b, *rest):
    if rest:
        raise TypeError("symbolic max supports two arguments")
    return casadi.fmax(a, b)


_MATH = types.SimpleNamespace(
    sqrt=casadi.sqrt,
    exp=casadi.exp,
    log=casadi.log,
    tanh=casadi.tanh,
    sin=casadi.sin,
    cos=casadi.cos,
    fabs=casadi.fabs,
    floor=casadi.floor,
    pi=3.141592653589793,
)

_BUILTINS = {"min": _min, "max": _max, "abs": casadi.fabs, "math": _MATH}


# --------------------------------------------------------------- re-binding

_CACHE: dict[tuple, types.FunctionType] = {}
_PRIMITIVE_FUNCS = {id(py_func(getattr(ops, n))): n for n in _PRIMITIVES}


def code_names(code: types.CodeType) -> set[str]:
    out = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            out |= code_names(c)
    return out


def _width_key(smooth_width: SmoothWidth) -> object:
    if smooth_width is None or _is_number(smooth_width):
        return smooth_width
    return tuple(sorted((str(k), float(v)) for k, v in smooth_width.items()))


def symbolic(func: object, smooth_width: SmoothWidth = None) -> types.FunctionType:
    """CasADi-callable version of a registered model function.

    Parameters
    ----------
    func : numba dispatcher, plain function or qualified name
        A function registered with :func:`ehfls_tune.model.ops.model_function`
        (e.g. ``plant.rk4_substep``, ``rasmc.rasmc_law`` or ``"ehfls_tune.control.pi.pi_law"``).
    smooth_width : float, mapping or None
        None: exact primitives (piecewise-smooth).  A float: tanh surrogates of
        ``sgn``/``absval`` with that width in every function.  A mapping: width per
        calling function name (short or qualified, ``"*"`` = default).

    Returns
    -------
    function
        Same signature and return structure (tuples stay tuples) as ``func``; accepts
        CasADi symbols and floats.
    """
    if isinstance(func, str):
        try:
            func = ops.MODEL_FUNCTIONS[func]
        except KeyError:
            raise KeyError(
                f"{func!r} is not a registered model function; known: "
                f"{', '.join(sorted(ops.MODEL_FUNCTIONS))}"
            ) from None
    f = py_func(func)
    qualname = registered_name(f)
    if qualname is None:
        raise ValueError(
            f"{f.__module__}.{f.__name__} is not a registered model function "
            "(decorate it with ehfls_tune.model.ops.model_function)"
        )
    key = (qualname, _width_key(smooth_width))
    cached = _CACHE.get(key)
    if cached is not None:
        return cached
    if id(f) in _PRIMITIVE_FUNCS:  # a primitive asked for directly
        out = _primitive_table(_width_for(qualname, smooth_width))[_PRIMITIVE_FUNCS[id(f)]]
        _CACHE[key] = out
        return out
    prims = _primitive_table(_width_for(qualname, smooth_width))
    new_globals = dict(f.__globals__)
    for name in code_names(f.__code__):
        value = f.__globals__.get(name, getattr(builtins, name, None))
        if value is None:
            continue
        if (name in _BUILTINS and value is getattr(builtins, name, object())) or (
            name == "math" and isinstance(value, types.ModuleType)
        ):
            new_globals[name] = _BUILTINS[name]
            continue
        try:
            inner = py_func(value)
        except TypeError:
            continue
        if id(inner) in _PRIMITIVE_FUNCS:
            new_globals[name] = prims[_PRIMITIVE_FUNCS[id(inner)]]
        elif registered_name(inner) is not None:
            new_globals[name] = symbolic(inner, smooth_width)
    out = types.FunctionType(f.__code__, new_globals, f.__name__, f.__defaults__, f.__closure__)
    out.__doc__ = f.__doc__
    out.__qualname__ = f.__qualname__
    out.__module__ = f.__module__
    _CACHE[key] = out
    return out
