"""Stability certificates for the RASMC controller (docs/model.md §5).

See :mod:`ehfls_tune.stability.q_matrix` for the Lyapunov weight matrix ``Q``
and its positive-definiteness margin.
"""

__all__ = []
