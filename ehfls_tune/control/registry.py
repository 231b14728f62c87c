"""The controller registry: ``register(controller)``, ``get_controller(name)``, ``CONTROLLERS``.

The built-in controllers (PI, ABC, RASMC) are registered by :mod:`ehfls_tune.control`;
a controller defined elsewhere becomes usable by every backend (engine, certificate,
rollout, export, check, study files) once registered (docs/adding-a-controller.md).
"""

from __future__ import annotations

from ..registry import add_named
from .controller import Controller
from .gains import GainError

__all__ = ["CONTROLLERS", "register", "unregister", "get_controller", "controller_names"]

#: every registered controller by name
CONTROLLERS: dict[str, Controller] = {}


def register(controller: Controller, *, replace: bool = False) -> Controller:
    """Add ``controller`` to the registry (returns it); a name already taken is an error
    unless ``replace``."""
    if not isinstance(controller, Controller):
        raise GainError(f"register: expected a Controller, got {type(controller).__name__}")
    if controller.law is None or controller.initial_memory is None:
        raise GainError(f"controller {controller.name!r}: law and initial_memory are required")
    return add_named(CONTROLLERS, controller.name, controller, "controller", GainError, replace)


def unregister(name: str) -> None:
    """Remove a controller from the registry (tests)."""
    CONTROLLERS.pop(name, None)


def get_controller(name: str | Controller) -> Controller:
    """The controller by name (a controller object is returned as is), or a
    :class:`GainError` listing the allowed names."""
    if isinstance(name, Controller):
        return name
    try:
        return CONTROLLERS[name]
    except (KeyError, TypeError):
        raise GainError(f"unknown controller {name!r}; allowed: {', '.join(CONTROLLERS)}") from None


def controller_names() -> tuple[str, ...]:
    return tuple(CONTROLLERS)
