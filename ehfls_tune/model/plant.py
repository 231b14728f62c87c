"""Plant vector field, servo-valve and disturbance actuator (docs/model.md §1).

Scalar functions, compiled by :func:`~ehfls_tune.model.ops.model_function`.  Symbols
follow the paper: x1 = sensor force F [N], x2 = piston velocity [m/s], x3 = load
pressure P_L [Pa], xd / vd = disturbance-cylinder position [m] / velocity [m/s].
"""

from __future__ import annotations

from .ops import model_function, sgn, sqrt_floor, sqrt_pos

__all__ = ["valve_flow", "flow_to_voltage", "plant_rhs", "disturbance_accel", "rk4_substep"]


@model_function
def valve_flow(u, x3, qr, umax, ps, dpr):
    """Load flow Q_L [m³/s] for a (saturated) valve input u [V] (eq. 63–64)."""
    return (qr / umax) * u * sqrt_pos((ps - sgn(u) * x3) / dpr)


@model_function
def flow_to_voltage(ql, x3, qr, umax, ps, dpr):
    """Valve voltage [V] that delivers the flow ql [m³/s] at load pressure x3 (eq. 67)."""
    return umax * ql / (qr * sqrt_floor((ps - sgn(ql) * x3) / dpr, 0.01 * ps / dpr))


@model_function
def plant_rhs(x1, x2, x3, vd, u, kf, th1, th2, th3, th4, th5, th6, qr, umax, ps, dpr):
    """Time derivatives (Ḟ [N/s], ẍ_p [m/s²], Ṗ_L [Pa/s]) of the plant (eq. 1–4)."""
    ql = valve_flow(u, x3, qr, umax, ps, dpr)
    dx1 = kf * (x2 + vd)
    dx2 = th1 * x3 - th2 * x2 - th3 * x1
    dx3 = -th4 * x2 - th5 * x3 + th6 * ql
    return dx1, dx2, dx3


@model_function
def disturbance_accel(xd, vd, xc, omega):
    """Disturbance-cylinder acceleration [m/s²]: critically damped servo to xc (docs/model.md §1)."""
    return omega * omega * (xc - xd) - 2.0 * omega * vd


@model_function
def rk4_substep(x1, x2, x3, xd, vd, u, xc, dt, kf, th1, th2, th3, th4, th5, th6, qr, umax, ps, dpr, omega):
    """One classic RK4 step of length dt [s] of plant + disturbance actuator, u and xc held."""
    a1, b1, c1 = plant_rhs(x1, x2, x3, vd, u, kf, th1, th2, th3, th4, th5, th6, qr, umax, ps, dpr)
    d1 = vd
    e1 = disturbance_accel(xd, vd, xc, omega)
    h = 0.5 * dt
    a2, b2, c2 = plant_rhs(
        x1 + h * a1,
        x2 + h * b1,
        x3 + h * c1,
        vd + h * e1,
        u,
        kf,
        th1,
        th2,
        th3,
        th4,
        th5,
        th6,
        qr,
        umax,
        ps,
        dpr,
    )
    d2 = vd + h * e1
    e2 = disturbance_accel(xd + h * d1, vd + h * e1, xc, omega)
    a3, b3, c3 = plant_rhs(
        x1 + h * a2,
        x2 + h * b2,
        x3 + h * c2,
        vd + h * e2,
        u,
        kf,
        th1,
        th2,
        th3,
        th4,
        th5,
        th6,
        qr,
        umax,
        ps,
        dpr,
    )
    d3 = vd + h * e2
    e3 = disturbance_accel(xd + h * d2, vd + h * e2, xc, omega)
    a4, b4, c4 = plant_rhs(
        x1 + dt * a3,
        x2 + dt * b3,
        x3 + dt * c3,
        vd + dt * e3,
        u,
        kf,
        th1,
        th2,
        th3,
        th4,
        th5,
        th6,
        qr,
        umax,
        ps,
        dpr,
    )
    d4 = vd + dt * e3
    e4 = disturbance_accel(xd + dt * d3, vd + dt * e3, xc, omega)
    s = dt / 6.0
    return (
        x1 + s * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        x2 + s * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
        x3 + s * (c1 + 2.0 * c2 + 2.0 * c3 + c4),
        xd + s * (d1 + 2.0 * d2 + 2.0 * d3 + d4),
        vd + s * (e1 + 2.0 * e2 + 2.0 * e3 + e4),
    )
