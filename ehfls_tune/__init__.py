"""ehfls_tune — gain tuning and optimisation for electro-hydraulic force loading systems.

The public API is small; see ``docs/api.md``.
"""

__all__ = []

__version__ = "0.1.0"
