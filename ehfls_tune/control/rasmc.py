"""Robust adaptive sliding-mode controller, RASMC (paper §III.B, docs/model.md §3.3)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..model.ops import model_function, switch
from ..model.parameters import KF, TH1, TH2, TH3, TH4, TH5, TH6, TS
from .controller import Controller, MemoryState, Relay
from .gains import ADAPTATION_LEGACY_UNITS as _ADAPT_OLD
from .gains import GainSpec

__all__ = [
    "rasmc_surface",
    "rasmc_law",
    "rasmc_control",
    "rasmc_initial_memory",
    "rasmc_kappa_squared",
    "rasmc_rest_memory",
    "rasmc_memory_scales",
    "RASMC",
]


@model_function
def rasmc_surface(
    x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, c1, c2, k1b, k2b, kf, th1, th2, th3, th4, th5, th6
):
    """Sliding variable σ and the terms of σ' = κ0 Q_L + f + Σκi Υi (eq. 43–45).

    Returns (σ [N/s²], f [N/s³], κ0, κ1, κ2, κ3).
    """
    a = th1 * x3 - th2 * x2 - th3 * x1  # model piston acceleration
    e1 = x1 - fr
    e1d = kf * (x2 + vd) - dfr
    e1dd = kf * (a + ad) - ddfr
    a1 = c1 + c2 + k2b
    a0 = k1b + k2b * c1 + c1 * c2
    sigma = e1dd + a1 * e1d + a0 * e1  # eq. 43
    kappa0 = kf * th1 * th6
    f = kf * (th1 * (-th4 * x2 - th5 * x3) - th2 * a - th3 * kf * (x2 + vd)) - dddfr + a1 * e1dd + a0 * e1d
    return sigma, f, kappa0, a0 - kf * th3, kf * (a1 - th2), kf * th1


@model_function
def rasmc_law(
    x1,
    x2,
    x3,
    vd,
    ad,
    fr,
    dfr,
    ddfr,
    dddfr,
    y1,
    y2,
    y3,
    h,
    beta,
    c1,
    c2,
    k1b,
    k2b,
    eps1,
    eps2,
    eps3,
    phi,
    kf,
    th1,
    th2,
    th3,
    th4,
    th5,
    th6,
    ts,
):
    """RASMC (eq. 55–58, κ-consistent).  Returns (Q_L [m³/s], Υ̂1, Υ̂2, Υ̂3 after one
    forward-Euler step, σ)."""
    sigma, f, k0, kap1, kap2, kap3 = rasmc_surface(
        x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, c1, c2, k1b, k2b, kf, th1, th2, th3, th4, th5, th6
    )
    ql = (-h * (sigma + beta * switch(sigma, phi)) - f - (kap1 * y1 + kap2 * y2 + kap3 * y3)) / k0
    return (
        ql,
        y1 + ts * eps1 * kap1 * sigma,
        y2 + ts * eps2 * kap2 * sigma,
        y3 + ts * eps3 * kap3 * sigma,
        sigma,
    )


@model_function
def rasmc_control(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, m0, m1, m2, g, nom):
    """The uniform law (:mod:`.controller`): (Q_L [m³/s], Υ̂1, Υ̂2, Υ̂3, aux = σ).
    ``g``: h, β, c1, c2, k̄1, k̄2, ε1, ε2, ε3, φ."""
    return rasmc_law(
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
        nom[KF],
        nom[TH1],
        nom[TH2],
        nom[TH3],
        nom[TH4],
        nom[TH5],
        nom[TH6],
        nom[TS],
    )


@model_function
def rasmc_initial_memory(nom):
    """Υ̂ = 0 at the start of a run."""
    return 0.0, 0.0, 0.0


def rasmc_kappa_squared(gains: Mapping[str, float], nominal=None) -> dict[str, float]:
    """κi² of the RASMC adaptation channels (σ' = … + Σ κi Υi) for the nominal plant:
    κ1 = a0 − k_f θ3 [1/s²], κ2 = k_f (a1 − θ2) [N/(m·s)], κ3 = k_f θ1 [m²/s²].

    ε_i·κ_i² [1/s²] is the normalised rate ``eps<i>_n``: with the law's cancellation the
    linear part of the adaptive loop is σ̈ + h σ̇ + (Σ ε_i κ_i²) σ = 0.
    """
    from ..model.parameters import PAPER_PARAMETERS

    p = PAPER_PARAMETERS if nominal is None else nominal
    th1, th2, th3, th4, th5, th6 = p.theta
    _, _, _, k1, k2, k3 = rasmc_surface.py_func(
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        float(gains["c1"]),
        float(gains["c2"]),
        float(gains["k1_bar"]),
        float(gains["k2_bar"]),
        p.sensor_stiffness_N_per_m,
        th1,
        th2,
        th3,
        th4,
        th5,
        th6,
    )
    return {"eps1": k1 * k1, "eps2": k2 * k2, "eps3": k3 * k3}


def rasmc_rest_memory(f0, x3, q_leak, true, nominal, gains):
    """Υ̂ along (εiκi) with Σκi Υ̂i holding P_L (the point the adaptation reaches from Υ̂ = 0)."""
    nm = nominal
    zero = np.zeros_like(f0)
    sigma, f, k0, k1, k2, k3 = rasmc_surface.py_func(
        f0,
        zero,
        x3,
        zero,
        zero,
        f0,
        zero,
        zero,
        zero,
        gains["c1"],
        gains["c2"],
        gains["k1_bar"],
        gains["k2_bar"],
        nm[KF],
        nm[TH1],
        nm[TH2],
        nm[TH3],
        nm[TH4],
        nm[TH5],
        nm[TH6],
    )
    w = -f - k0 * q_leak - gains["h"] * sigma  # Σ κi Υ̂i that holds P_L
    b = [gains["eps1"] * k1, gains["eps2"] * k2, gains["eps3"] * k3]
    kb = (k1 * b[0] + k2 * b[1]) + k3 * b[2]
    return [np.where(kb != 0.0, bi * (w / kb), 0.0) for bi in b]


def rasmc_memory_scales(gains, nominal, force_scale_N):
    """Υ̂i: κ0·Q_r/|κi| (a full-scale valve flow in σ' units)."""
    th = nominal.theta
    kf = nominal.sensor_stiffness_N_per_m
    c1, c2, k1b, k2b = gains["c1"], gains["c2"], gains["k1_bar"], gains["k2_bar"]
    a1 = c1 + c2 + k2b
    a0 = k1b + k2b * c1 + c1 * c2
    kap = np.abs([a0 - kf * th[2], kf * (a1 - th[1]), kf * th[0]])
    kap = np.where(kap > 1e-12 * kap.max(), kap, kap.max())
    k0 = kf * th[0] * th[5]
    return list(k0 * nominal.rated_flow_m3_per_s / kap)


def _eps_n(i: int, what: str) -> GainSpec:
    return GainSpec(
        f"eps{i}_n",
        "1/s^2",
        1e-4,
        1e6,
        normalises=f"eps{i}",
        description=f"normalised adaptation rate of Υ̂{i} ({what}): eps{i}·κ{i}², the squared "
        f"natural frequency its adaptive loop adds (1 = 1 rad/s); docs/model.md",
        zero=f"Υ̂{i} stays 0 (adaptation off)",
    )


RASMC = Controller(
    name="rasmc",
    title="robust adaptive sliding mode (paper §III.B)",
    gains=(
        GainSpec(
            "h",
            "1/s",
            1.0,
            1e4,
            description="reaching-law rate: σ' = −h (σ + β sgn σ)",
            zero="no reaching action (σ is not driven to 0)",
        ),
        GainSpec(
            "beta",
            "N/s^2",
            1e-2,
            1e7,
            description="switching amplitude of the reaching law (σ units)",
            zero="linear reaching law, no switching term",
        ),
        GainSpec(
            "c1",
            "1/s",
            1.0,
            1e5,
            description="first surface corner: ē2 = ē1' + c1 ē1",
            zero="ē2 = ē1' (no force-error term)",
        ),
        GainSpec(
            "c2", "1/s", 1.0, 1e5, description="second surface corner: ē3 = ē2' + c2 ē2", zero="ē3 = ē2'"
        ),
        GainSpec(
            "k1_bar",
            "1/s^2",
            1.0,
            1e8,
            description="weight of ē1 in σ = k̄1 ē1 + k̄2 ē2 + ē3",
            zero="σ has no direct ē1 term",
        ),
        GainSpec(
            "k2_bar",
            "1/s",
            1.0,
            1e5,
            description="weight of ē2 in σ = k̄1 ē1 + k̄2 ē2 + ē3",
            zero="σ has no ē2 term",
        ),
        GainSpec(
            "eps1",
            "s^2",
            1e-24,
            1e-8,
            legacy_units=_ADAPT_OLD,
            description="adaptation rate of Υ̂1 (force-rate uncertainty, N/s): Υ̂1' = ε1 κ1 σ",
            zero="Υ̂1 stays 0 (adaptation off)",
        ),
        GainSpec(
            "eps2",
            "m^2/N^2",
            1e-30,
            1e-14,
            legacy_units=_ADAPT_OLD,
            description="adaptation rate of Υ̂2 (acceleration uncertainty, m/s²): Υ̂2' = ε2 κ2 σ",
            zero="Υ̂2 stays 0 (adaptation off)",
        ),
        GainSpec(
            "eps3",
            "s^2/m^4",
            1e-10,
            1e4,
            legacy_units=_ADAPT_OLD,
            description="adaptation rate of Υ̂3 (pressure-rate uncertainty, Pa/s): Υ̂3' = ε3 κ3 σ",
            zero="Υ̂3 stays 0 (adaptation off)",
        ),
        GainSpec(
            "phi",
            "N/s^2",
            1e-2,
            1e7,
            optional_default=0.0,
            description="boundary layer: sgn σ replaced by sat(σ/φ)",
            zero="pure sgn σ (default)",
        ),
    ),
    presets={
        "paper": {
            "h": 450.0,
            "beta": 500.0,
            "c1": 8000.0,
            "c2": 10000.0,
            "k1_bar": 1000.0,
            "k2_bar": 1500.0,
            "eps1": 500.0,
            "eps2": 300.0,
            "eps3": 700.0,
        }
    },
    normalised=(_eps_n(1, "force rate"), _eps_n(2, "acceleration"), _eps_n(3, "pressure rate")),
    normal_scales=rasmc_kappa_squared,
    law=rasmc_control,
    output="flow",
    memory=(
        MemoryState("upsilon1_hat", "N/s", "upsilon1_hat_N_s", "upsilon1_hat", "estimate of Upsilon1"),
        MemoryState("upsilon2_hat", "m/s^2", "upsilon2_hat_m_s2", "upsilon2_hat", "estimate of Upsilon2"),
        MemoryState("upsilon3_hat", "Pa/s", "upsilon3_hat_Pa_s", "upsilon3_hat", "estimate of Upsilon3"),
    ),
    initial_memory=rasmc_initial_memory,
    aux="sigma_N_s2",
    relays=(
        Relay(
            "beta",
            boundary_layer="phi",
            note="relay h*beta*sgn(sigma) (beta={value:g}) dropped at sigma=0 "
            "(zero derivative off the surface); its chattering is not covered",
        ),
    ),
    memory_scales=rasmc_memory_scales,
    rest_memory=rasmc_rest_memory,
    q_margin_gains=("h", "c1", "c2", "k1_bar", "k2_bar"),
    smoothing={"rasmc_law": 1e3},  # σ [N/s²]
)
