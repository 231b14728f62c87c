"""Rig export: the versioned gain file (YAML, MATLAB, C header) and its check."""

__all__ = []
