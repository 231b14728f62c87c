"""Adaptive backstepping controller, ABC (paper §III.A, docs/model.md §3.2).

Units of the ABC gains are those of the default unit-consistent design (errors z1 [N],
z2 [N/s], z3 [N/s²]); the printed design (``scaling: paper``) measures its errors in N,
m/s and Pa, so the same names carry other units there (docs/model.md).
"""

from __future__ import annotations

import numpy as np

from ..model.ops import absval, model_function, switch
from ..model.parameters import KF, TH1, TH2, TH3, TH4, TH5, TH6, TS
from .controller import Controller, MemoryState, Relay
from .gains import ADAPTATION_LEGACY_UNITS as _ADAPT_OLD
from .gains import GainSpec, OptionSpec
from .jets import jet_lin, jet_mul, jet_shift

__all__ = [
    "abc_virtual_controls",
    "abc_law",
    "abc_control",
    "abc_initial_memory",
    "abc_rest_memory",
    "abc_memory_scales",
    "ABC",
]


@model_function
def abc_virtual_controls(
    x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, th2h, th2h_dot, k1, k2, s2, c12, kf, th1, th3
):
    """Backstepping virtual controls as jets: returns (z1, z2, α1-jet, α2-jet).

    α1 = (−k1 z1 − k_f ẋ_d + Ḟ_r)/k_f;  z2 = s2 (x2 − α1);
    α2 = (θ̂2 x2 + θ3 x1 + α̇1 + (−k2 z2 − c12 z1)/s2)/θ1.
    The time derivatives follow the nominal model with θ̂2; the unmeasured jerk of
    x_d is taken as 0.
    """
    x2_dot = th1 * x3 - th2h * x2 - th3 * x1
    X1 = (x1, kf * (x2 + vd), kf * (x2_dot + ad))
    X2 = (x2, x2_dot, 0.0)
    VD = (vd, ad, 0.0)
    FR = (fr, dfr, ddfr)
    DFR = (dfr, ddfr, dddfr)
    TH2 = (th2h, th2h_dot, 0.0)
    Z1 = jet_lin(X1, 1.0, FR, -1.0)
    A1 = jet_lin(jet_lin(Z1, -k1 / kf, VD, -1.0), 1.0, DFR, 1.0 / kf)
    Z2 = jet_lin(X2, s2, A1, -s2)
    inner = jet_lin(jet_mul(TH2, X2), 1.0, X1, th3)
    inner = jet_lin(inner, 1.0, jet_shift(A1), 1.0)
    inner = jet_lin(inner, 1.0, jet_lin(Z2, -k2 / s2, Z1, -c12 / s2), 1.0)
    A2 = jet_lin(inner, 1.0 / th1, inner, 0.0)
    return Z1[0], Z2[0], A1, A2


@model_function
def abc_law(
    x1,
    x2,
    x3,
    vd,
    ad,
    fr,
    dfr,
    ddfr,
    dddfr,
    th2h,
    th4h,
    th5h,
    k1,
    k2,
    k3,
    g2,
    g4,
    g5,
    f1,
    f2,
    f3,
    paper_scaling,
    delta,
    kf,
    th1,
    th3,
    th6,
    ts,
):
    """Adaptive backstepping (docs/model.md §3.2).  Returns (Q_L [m³/s], θ̂2, θ̂4, θ̂5 after one
    forward-Euler step of T_s, z1, z2, z3).

    ``paper_scaling`` = 1 gives the printed design (errors in N, m/s, Pa); 0 the
    unit-consistent scaled design (errors in N, N/s, N/s²).  The singular e1/e3, e2/e3
    robust terms of eq. 25 are regularised as z3/(z3² + delta²).
    """
    if paper_scaling > 0.5:
        s2, s3, c12, c23 = 1.0, 1.0, kf, th1
    else:
        s2, s3, c12, c23 = kf, kf * th1, 1.0, 1.0
    z1, z2, _a1, A2 = abc_virtual_controls(
        x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, th2h, 0.0, k1, k2, s2, c12, kf, th1, th3
    )
    z3 = s3 * (x3 - A2[0])
    d_alpha2_d_x2 = (th2h - k1 - k2) / th1  # ∂α2/∂x2
    th2h_dot = -g2 * x2 * (s2 * z2 - s3 * d_alpha2_d_x2 * z3)  # V̇ θ̃2-terms cancel
    th4h_dot = -g4 * s3 * x2 * z3
    th5h_dot = -g5 * s3 * x3 * z3
    z1, z2, _a1, A2 = abc_virtual_controls(
        x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, th2h, th2h_dot, k1, k2, s2, c12, kf, th1, th3
    )
    robust = f3 * switch(z3, 0.0) + (f1 * absval(z1) + f2 * absval(z2)) * z3 / (z3 * z3 + delta * delta)
    ql = (th4h * x2 + th5h * x3 + A2[1] + (-k3 * z3 - c23 * z2) / s3 - robust / s3) / th6
    return (ql, th2h + ts * th2h_dot, th4h + ts * th4h_dot, th5h + ts * th5h_dot, z1, z2, z3)


@model_function
def abc_control(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, m0, m1, m2, g, nom):
    """The uniform law (:mod:`.controller`): (Q_L [m³/s], θ̂2, θ̂4, θ̂5, aux = z3).
    ``g``: k1, k2, k3, γ2, γ4, γ5, F1, F2, F3, scaling code, δ."""
    ql, m0, m1, m2, _, _, z3 = abc_law(
        x1,
        x2,
        x3,
        vd,
        ad,
        fr,
        dfr,
        ddfr,
        dddfr,
        m0,
        m1,
        m2,
        g[0],
        g[1],
        g[2],
        g[3],
        g[4],
        g[5],
        g[6],
        g[7],
        g[8],
        g[9],
        g[10],
        nom[KF],
        nom[TH1],
        nom[TH3],
        nom[TH6],
        nom[TS],
    )
    return ql, m0, m1, m2, z3


@model_function
def abc_initial_memory(nom):
    """The parameter estimates start at their nominal values (θ̂2, θ̂4, θ̂5)."""
    return nom[TH2], nom[TH4], nom[TH5]


def abc_rest_memory(f0, x3, q_leak, true, nominal, gains):
    """θ̂5 from the leakage balance when γ5 > 0 (else nominal); θ̂2, θ̂4 nominal."""
    nm = nominal
    zero = np.zeros_like(f0)
    th5 = np.where((gains["gamma5"] > 0) & (x3 != 0.0), nm[TH6] * q_leak / x3, nm[TH5])
    return [zero + nm[TH2], zero + nm[TH4], th5]


def abc_memory_scales(gains, nominal, force_scale_N):
    """θ̂i: their nominal values."""
    th = nominal.theta
    return [th[1], th[3], th[4]]


ABC = Controller(
    name="abc",
    title="adaptive backstepping (paper §III.A)",
    gains=(
        GainSpec(
            "k1",
            "1/s",
            1.0,
            1e4,
            description="decay rate of the force error z1 = F − F_r",
            zero="z1 is damped only through its coupling to z2",
        ),
        GainSpec(
            "k2",
            "1/s",
            1.0,
            1e4,
            description="decay rate of the velocity-level error z2 [N/s]",
            zero="z2 is damped only through its couplings",
        ),
        GainSpec(
            "k3",
            "1/s",
            1.0,
            1e4,
            description="decay rate of the pressure-level error z3 [N/s²]",
            zero="z3 is damped only through its coupling to z2",
        ),
        GainSpec(
            "gamma2",
            "1/N^2",
            1e-30,
            1e-10,
            legacy_units=_ADAPT_OLD,
            description="adaptation rate of θ̂2 (estimate of B_p/m_p)",
            zero="θ̂2 stays at its nominal value (adaptation off)",
        ),
        GainSpec(
            "gamma4",
            "s^4/m^6",
            1e-12,
            1e2,
            legacy_units=_ADAPT_OLD,
            description="adaptation rate of θ̂4 (estimate of 4β_e A_p/V_t)",
            zero="θ̂4 stays at its nominal value (adaptation off)",
        ),
        GainSpec(
            "gamma5",
            "s^2/N^2",
            1e-36,
            1e-16,
            legacy_units=_ADAPT_OLD,
            description="adaptation rate of θ̂5 (estimate of 4β_e C_ip/V_t)",
            zero="θ̂5 stays at its nominal value (adaptation off)",
        ),
        GainSpec(
            "F1",
            "N/s^5",
            1e-2,
            1e6,
            legacy_units=("robust gain (z1-rate unit)",),
            description="robust term on |z1| (eq. 25, regularised with δ = 1 N/s²)",
            zero="no robust term on z1",
        ),
        GainSpec(
            "F2",
            "N/s^4",
            1e-2,
            1e8,
            legacy_units=("robust gain (z2-rate unit)",),
            description="robust term on |z2| (eq. 25, regularised with δ = 1 N/s²)",
            zero="no robust term on z2",
        ),
        GainSpec(
            "F3",
            "N/s^3",
            1e-2,
            1e10,
            legacy_units=("robust gain (z3-rate unit)",),
            description="switching amplitude F3·sgn z3 acting on ż3",
            zero="no switching term (no chattering from sgn z3)",
        ),
    ),
    options=(
        OptionSpec(
            "scaling",
            {"scaled": 0.0, "paper": 1.0},
            "scaled",
            "error scaling: unit-consistent (default) or as printed",
        ),
    ),
    presets={
        "paper": {
            "k1": 150.0,
            "k2": 2.5e8,
            "k3": 2.5e5,
            "gamma2": 2.5e-11,
            "gamma4": 4e4,
            "gamma5": 5e-12,
            "F1": 150.0,
            "F2": 350.0,
            "F3": 200.0,
        }
    },
    preset_options={"paper": {"scaling": "paper"}},
    numeric_options={"delta": 1.0},
    law=abc_control,
    output="flow",
    memory=(
        MemoryState("theta2_hat", "1/s", "theta2_hat_1_s", "theta2_hat", "estimate of theta2"),
        MemoryState("theta4_hat", "N/(m^3)", "theta4_hat_N_m3", "theta4_hat", "estimate of theta4"),
        MemoryState("theta5_hat", "1/s", "theta5_hat_1_s", "theta5_hat", "estimate of theta5"),
    ),
    initial_memory=abc_initial_memory,
    aux="z3",
    relays=(Relay("F3", note="relay F3*sgn(z3) (F3={value:g}) dropped at z3=0"),),
    memory_scales=abc_memory_scales,
    rest_memory=abc_rest_memory,
    smoothing={"abc_law": 1e3},  # z3 [N/s²] (scaled design)
)
