"""Complex-step versions of the model functions (model/complex_step.py): Im f(x + ih)/h is the
analytic derivative, the primitives take the local branch, unsafe builtins are refused."""

from __future__ import annotations

import math

import pytest

from ehfls_tune.model import ops
from ehfls_tune.model.complex_step import complex_version
from ehfls_tune.model.parameters import PAPER_PARAMETERS as P
from ehfls_tune.model.plant import valve_flow

VALVE = (P.rated_flow_m3_per_s, P.valve_max_input_V, P.supply_pressure_Pa, P.rated_pressure_drop_Pa)
H = 1e-30


def test_valve_flow_complex_step_is_the_analytic_derivative():
    """Q = (q_r/u_max) u √((p_s − sgn(u) P_L)/Δp_r): ∂Q/∂u and ∂Q/∂P_L on both valve sides."""
    qr, umax, ps, dpr = VALVE
    f = complex_version(valve_flow)
    for u, pl in ((3.0, 2e6), (-4.0, 1e6)):
        s = 1.0 if u > 0 else -1.0
        root = math.sqrt((ps - s * pl) / dpr)
        assert f(u, pl, *VALVE).real == pytest.approx((qr / umax) * u * root, rel=1e-14)
        d_du = f(u + 1j * H, pl, *VALVE).imag / H
        assert d_du == pytest.approx((qr / umax) * root, rel=1e-12)
        d_dpl = f(u, pl + 1j * H * 1e6, *VALVE).imag / (H * 1e6)
        assert d_dpl == pytest.approx((qr / umax) * u * (-s / dpr) / (2 * root), rel=1e-12)


def test_primitives_take_the_local_branch():
    clip = complex_version(ops.clip)
    assert clip(0.5 + 1j, 0.0, 1.0) == 0.5 + 1j  # inside: derivative 1
    assert clip(2.0 + 1j, 0.0, 1.0) == 1.0  # at the limit: derivative 0
    assert complex_version(ops.sgn)(-3.0 + 1j) == -1.0
    assert complex_version(ops.absval)(-2.0 + 1j) == 2.0 - 1j


def test_unregistered_or_unsafe_functions_are_refused(monkeypatch):
    def uses_abs(x):
        return abs(x)

    with pytest.raises(ValueError, match=r"uses_abs is not a registered model function"):
        complex_version(uses_abs)
    monkeypatch.setitem(ops.MODEL_FUNCTIONS, "tests.uses_abs", uses_abs)
    with pytest.raises(
        ValueError, match=r"tests\.uses_abs uses 'abs' directly; write it with the primitives"
    ):
        complex_version(uses_abs)
