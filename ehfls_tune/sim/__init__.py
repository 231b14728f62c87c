"""Batched simulation: the compiled engine, the public :func:`simulate`, metrics."""

__all__ = []
