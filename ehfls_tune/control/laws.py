"""Controller laws of docs/model.md §3 (re-exports; each law lives in its controller's module).

:mod:`.pi`, :mod:`.abc` and :mod:`.rasmc` hold the laws, :mod:`.jets` the Taylor-jet
helpers they share.  Arguments of the laws are the *measured* signals, the reference and
its derivatives at the sample instant, the controller memory, the gains and the
controller's nominal parameters (never the true plant's).
"""

from __future__ import annotations

from .abc import abc_control, abc_law, abc_virtual_controls
from .jets import jet_lin, jet_mul, jet_shift
from .pi import pi_control, pi_law
from .rasmc import rasmc_control, rasmc_law, rasmc_surface

__all__ = [
    "abc_control",
    "abc_law",
    "abc_virtual_controls",
    "jet_lin",
    "jet_mul",
    "jet_shift",
    "pi_control",
    "pi_law",
    "rasmc_control",
    "rasmc_law",
    "rasmc_surface",
]
