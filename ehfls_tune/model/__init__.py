"""Plant parameters, plant and valve equations, scenarios (MODEL.md §1–3)."""
