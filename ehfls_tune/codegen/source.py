"""The law source of a controller and its hash (stamped into generated code and gain files).

The hash covers exactly what the rig controller executes: the Python source of the
per-sample dispatch (:func:`ehfls_tune.control.command.valve_command` and the controller's
uniform law adapter), of the controller's law and of every registered model function it
calls (transitively:
primitives, the valve inversion of eq. 67, the saturation), the engine gain-vector layout
(gain names, option codes, numeric options) and the C interface
(:func:`.interface.interface_description`).  An edit of any of these changes the hash; an
edit elsewhere (the plant's RK4, the scenarios, the tuners) does not.
"""

from __future__ import annotations

import hashlib
import inspect
import types
from collections.abc import Iterator, Mapping

from ..control import CONTROLLERS, command, get_controller
from ..model import ops, plant
from ..model.symbolic import _names  # the global names a function's code reads (as complex_step.py)
from .interface import interface_description


class _LawFunctions(Mapping):
    """Controller name → its law (the uniform adapter) for every registered controller."""

    def __getitem__(self, name: str):
        return get_controller(name).law

    def __iter__(self) -> Iterator[str]:
        return iter(CONTROLLERS)

    def __len__(self) -> int:
        return len(CONTROLLERS)


#: the law function of each controller (``Controller.law``)
LAW_FUNCTIONS: Mapping = _LawFunctions()


def step_functions(controller) -> tuple:
    """Registered functions a controller's step calls besides its law: the valve inversion
    (flow controllers) and the saturation."""
    return (plant.flow_to_voltage, ops.clip) if controller.inverts_valve else (ops.clip,)


def _py(func) -> types.FunctionType:
    return getattr(func, "py_func", func)


def _callees(f: types.FunctionType, registered: set[int]) -> list[types.FunctionType]:
    out = []
    for n in sorted(_names(f.__code__)):
        g = _py(f.__globals__.get(n))
        if isinstance(g, types.FunctionType) and id(g) in registered:
            out.append(g)
    return out


def law_functions(controller: str) -> list[types.FunctionType]:
    """Every registered model function the controller's step executes, callers first
    (the law adapter itself is part of the dispatch, :func:`law_source`)."""
    registered = {id(f) for f in ops.MODEL_FUNCTIONS.values()}
    spec = get_controller(controller)
    todo = _callees(_py(spec.law), registered) + [_py(f) for f in step_functions(spec)]
    seen: list[types.FunctionType] = []
    while todo:
        f = todo.pop(0)
        if f in seen:
            continue
        seen.append(f)
        todo += [g for g in _callees(f, registered) if g not in seen]
    return seen


def law_source(controller: str) -> str:
    """The text the law hash is taken over (sources, gain layout, C interface)."""
    spec = get_controller(controller)
    parts = [f"ehfls_tune law source, controller {spec.name}",
             inspect.getsource(command.valve_command), inspect.getsource(_py(spec.law))]
    parts += [f"# {f.__module__}.{f.__name__}\n{inspect.getsource(f)}" for f in law_functions(spec.name)]
    parts.append("gains: " + ", ".join(spec.gain_names))
    parts.append("options: " + "; ".join(f"{o.name}={dict(o.choices)!r}" for o in spec.options))
    parts.append(f"numeric options: {dict(spec.numeric_options)!r}")
    parts.append(interface_description(spec.name))
    return "\n".join(parts)


def law_hash(controller: str) -> str:
    """``sha256:<hex>`` of :func:`law_source`."""
    return "sha256:" + hashlib.sha256(law_source(controller).encode()).hexdigest()


def law_hash32(full_hash: str) -> int:
    """The first 32 bits of a law hash (the ``#error`` cross-check between C headers)."""
    return int(full_hash.split(":", 1)[1][:8], 16)
