"""Tuning: study files, the batched problem (objectives, constraints), searches, results."""

__all__ = []
