"""Figures and reports."""

__all__ = []
