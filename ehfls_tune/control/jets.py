"""Forward-mode Taylor jets for the control laws (shared by every law that needs them).

A jet (v, v', v'') carries a signal and its first two time derivatives; the ABC
derivatives α̇1, α̈1, α̇2 are obtained by evaluating α1 and α2 on jets (automatic
differentiation along the model's vector field), not from hand-written formulas.
"""

from __future__ import annotations

from ..model.ops import model_function

__all__ = ["jet_lin", "jet_mul", "jet_shift"]


@model_function
def jet_lin(a, ca, b, cb):
    """ca·a + cb·b for jets a, b and scalars ca, cb."""
    return (ca * a[0] + cb * b[0], ca * a[1] + cb * b[1], ca * a[2] + cb * b[2])


@model_function
def jet_mul(a, b):
    """Product of two jets (Leibniz rule)."""
    return (a[0] * b[0], a[1] * b[0] + a[0] * b[1], a[2] * b[0] + 2.0 * a[1] * b[1] + a[0] * b[2])


@model_function
def jet_shift(a):
    """The jet of the derivative: (v', v'', 0) — order 2 is truncated."""
    return (a[1], a[2], 0.0)
