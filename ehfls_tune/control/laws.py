"""Controller laws of docs/model.md §3 as scalar equation functions.

Compiled for the engine by :func:`~ehfls_tune.model.ops.model_function` and re-bound
to CasADi symbols by the gradient path.  Arguments are the *measured* signals, the
reference and its derivatives at the sample instant, the controller memory, the gains
and the controller's nominal parameters (never the true plant's).

Measured signals: x1 = F [N], x2 = ẋ_p [m/s], x3 = P_L [Pa], vd = ẋ_d [m/s],
ad = ẍ_d [m/s²]; reference fr, dfr, ddfr, dddfr = F_r and its first three time
derivatives [N, N/s, N/s², N/s³].
"""

from __future__ import annotations

from ..model.ops import absval, model_function, switch

# ---------------------------------------------------------------- PI (docs/model.md §3.1)


@model_function
def pi_law(x1, fr, integral, kp, ki):
    """u_k = K_p e_k + K_I Σ_{j≤k} e_j with e = F_r − F; returns (u [V], new Σe [N])."""
    e = fr - x1
    integral = integral + e
    return kp * e + ki * integral, integral


# ------------------------------------------------- forward-mode Taylor jets
# A jet (v, v', v'') carries a signal and its first two time derivatives; the ABC
# derivatives α̇1, α̈1, α̇2 are obtained by evaluating α1 and α2 on jets (automatic
# differentiation along the model's vector field), not from hand-written formulas.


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


@model_function
def abc_virtual_controls(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, th2h, th2h_dot,
                         k1, k2, s2, c12, kf, th1, th3):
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
def abc_law(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, th2h, th4h, th5h,
            k1, k2, k3, g2, g4, g5, f1, f2, f3, paper_scaling, delta,
            kf, th1, th3, th6, ts):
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
    z1, z2, A1, A2 = abc_virtual_controls(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, th2h, 0.0,
                                          k1, k2, s2, c12, kf, th1, th3)
    z3 = s3 * (x3 - A2[0])
    d_alpha2_d_x2 = (th2h - k1 - k2) / th1                      # ∂α2/∂x2
    th2h_dot = -g2 * x2 * (s2 * z2 - s3 * d_alpha2_d_x2 * z3)    # V̇ θ̃2-terms cancel
    th4h_dot = -g4 * s3 * x2 * z3
    th5h_dot = -g5 * s3 * x3 * z3
    z1, z2, A1, A2 = abc_virtual_controls(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, th2h, th2h_dot,
                                          k1, k2, s2, c12, kf, th1, th3)
    robust = f3 * switch(z3, 0.0) + (f1 * absval(z1) + f2 * absval(z2)) * z3 / (z3 * z3 + delta * delta)
    ql = (th4h * x2 + th5h * x3 + A2[1] + (-k3 * z3 - c23 * z2) / s3 - robust / s3) / th6
    return (ql, th2h + ts * th2h_dot, th4h + ts * th4h_dot, th5h + ts * th5h_dot, z1, z2, z3)


# ------------------------------------------------------------ RASMC (docs/model.md §3.3)


@model_function
def rasmc_surface(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, c1, c2, k1b, k2b,
                  kf, th1, th2, th3, th4, th5, th6):
    """Sliding variable σ and the terms of σ' = κ0 Q_L + f + Σκi Υi (eq. 43–45).

    Returns (σ [N/s²], f [N/s³], κ0, κ1, κ2, κ3).
    """
    a = th1 * x3 - th2 * x2 - th3 * x1                 # model piston acceleration
    e1 = x1 - fr
    e1d = kf * (x2 + vd) - dfr
    e1dd = kf * (a + ad) - ddfr
    a1 = c1 + c2 + k2b
    a0 = k1b + k2b * c1 + c1 * c2
    sigma = e1dd + a1 * e1d + a0 * e1                   # eq. 43
    kappa0 = kf * th1 * th6
    f = kf * (th1 * (-th4 * x2 - th5 * x3) - th2 * a - th3 * kf * (x2 + vd)) - dddfr + a1 * e1dd + a0 * e1d
    return sigma, f, kappa0, a0 - kf * th3, kf * (a1 - th2), kf * th1


@model_function
def rasmc_law(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, y1, y2, y3,
              h, beta, c1, c2, k1b, k2b, eps1, eps2, eps3, phi,
              kf, th1, th2, th3, th4, th5, th6, ts):
    """RASMC (eq. 55–58, κ-consistent).  Returns (Q_L [m³/s], Υ̂1, Υ̂2, Υ̂3 after one
    forward-Euler step, σ)."""
    sigma, f, k0, kap1, kap2, kap3 = rasmc_surface(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr,
                                                   c1, c2, k1b, k2b, kf, th1, th2, th3, th4, th5, th6)
    ql = (-h * (sigma + beta * switch(sigma, phi)) - f - (kap1 * y1 + kap2 * y2 + kap3 * y3)) / k0
    return (ql, y1 + ts * eps1 * kap1 * sigma, y2 + ts * eps2 * kap2 * sigma,
            y3 + ts * eps3 * kap3 * sigma, sigma)
