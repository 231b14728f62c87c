"""Controllers: one module each (:mod:`.pi`, :mod:`.abc`, :mod:`.rasmc`), the controller
object (:mod:`.controller`), gain spaces (:mod:`.gains`) and the registry (:mod:`.registry`).

docs/model.md ("Controllers") describes the laws and gains; docs/adding-a-controller.md
how to add one.
"""

from __future__ import annotations

from .abc import ABC
from .controller import N_MEMORY, Controller, MemoryState, Relay
from .gains import ControllerSpec, GainError, GainSpec, OptionSpec
from .pi import PI
from .rasmc import RASMC, rasmc_kappa_squared
from .registry import CONTROLLERS, get_controller, register, unregister

for _c in (PI, ABC, RASMC):
    register(_c)

__all__ = [
    "ABC",
    "CONTROLLERS",
    "Controller",
    "ControllerSpec",
    "GainError",
    "GainSpec",
    "MemoryState",
    "N_MEMORY",
    "OptionSpec",
    "PI",
    "RASMC",
    "Relay",
    "get_controller",
    "rasmc_kappa_squared",
    "register",
    "unregister",
]
