"""Plant parameters, plant and valve equations, scenarios (docs/model.md §1–2)."""

__all__ = []
