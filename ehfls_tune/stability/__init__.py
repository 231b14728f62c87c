"""Stability certificates for the RASMC controller (MODEL.md §5.4).

See :mod:`ehfls_tune.stability.q_matrix` for the Lyapunov weight matrix ``Q``
and its positive-definiteness margin.
"""
