"""Batched one-sample map and its complex-step Jacobian (numba, every point in one pass).

One numba kernel (``prange`` over points) runs the engine's
sample (law → flow-to-voltage → non-finite → 0 → clip → ``n_sub`` RK4 substeps).  Φ(ξ)
comes from the engine's own compiled functions (bit-identical to the per-gain map); A
from the same orchestration bound to the
:func:`~ehfls_tune.model.complex_step.complex_version` of those functions: column j is
Im Φ(ξ + i·h·e_j)/h (complex step, exact to round-off), with the law run in every
direction, the RK4 substeps in the three plant directions (x and u moving together)
and once in u alone for the memory columns (chain rule through the held u).

Bounded work: a point whose scaled Jacobian is non-finite or has an entry above
:data:`A_LIMIT` never reaches LAPACK (no endless SVD on 1e300 entries); it is reported as
not converged with ρ = inf.  The reference path applies the same rule.
"""

from __future__ import annotations

import math
import types

import numpy as np
from numba import njit, prange

from ..control import laws
from ..model import ops, plant as plant_eqs
from ..model.complex_step import complex_version
from ..model.parameters import (DPR, KF, OMEGA_D, PS, QR, TH1, TH2, TH3, TH4, TH5, TH6, TS,
                                UMAX)

__all__ = ["A_LIMIT", "STEP", "map_and_jacobian", "jacobian_in_range"]


N_PLANT = 3
#: largest |entry| of a scaled Jacobian handed to LAPACK; beyond it (or non-finite) the
#: point is not linearisable (the loop amplifies a full-scale state by > 1e100 per sample)
A_LIMIT = 1e100
#: complex-step size relative to the state scale
STEP = 1e-120

_pi_law = complex_version(laws.pi_law)
_abc_law = complex_version(laws.abc_law)
_rasmc_law = complex_version(laws.rasmc_law)
_flow_to_voltage = complex_version(plant_eqs.flow_to_voltage)
_rk4_substep = complex_version(plant_eqs.rk4_substep)
_clip = complex_version(ops.clip)


def _law(kind, x1, x2, x3, m0, m1, m2, fr, g, nom):
    """The controller's part of one engine sample at rest (ideal sensors, x_d = ẋ_d =
    ẍ_d = 0, reference held at fr): the dispatch of
    :func:`ehfls_tune.control.command.valve_command`, non-finite command → 0, clip.
    Returns (applied u, memory 0..2 after the sample, u_cmd before the clip)."""
    zero = 0.0 * x1
    if kind == 0:
        ucmd, m0 = _pi_law(x1, fr, m0, g[0], g[1])
    else:
        if kind == 1:
            ql, m0, m1, m2, _, _, _ = _abc_law(
                x1, x2, x3, zero, zero, fr, 0.0, 0.0, 0.0, m0, m1, m2, g[0], g[1], g[2], g[3],
                g[4], g[5], g[6], g[7], g[8], g[9], g[10], nom[KF], nom[TH1], nom[TH3],
                nom[TH6], nom[TS])
        else:
            ql, m0, m1, m2, _ = _rasmc_law(
                x1, x2, x3, zero, zero, fr, 0.0, 0.0, 0.0, m0, m1, m2, g[0], g[1], g[2], g[3],
                g[4], g[5], g[6], g[7], g[8], g[9], nom[KF], nom[TH1], nom[TH2], nom[TH3],
                nom[TH4], nom[TH5], nom[TH6], nom[TS])
        ucmd = _flow_to_voltage(ql, x3, nom[QR], nom[UMAX], nom[PS], nom[DPR])
    if not (math.isfinite(ucmd.real) and math.isfinite(ucmd.imag)):
        ucmd = zero
    return _clip(ucmd, -nom[UMAX], nom[UMAX]), m0, m1, m2, ucmd


def _substeps(x1, x2, x3, u, true, n_sub, dt):
    """The plant's part: ``n_sub`` RK4 substeps with u held, disturbance actuator at rest."""
    xd = 0.0 * x1
    vd = 0.0 * x1
    for _ in range(n_sub):
        x1, x2, x3, xd, vd = _rk4_substep(
            x1, x2, x3, xd, vd, u, 0.0, dt, true[KF], true[TH1], true[TH2], true[TH3],
            true[TH4], true[TH5], true[TH6], true[QR], true[UMAX], true[PS], true[DPR],
            true[OMEGA_D])
    return x1, x2, x3


def _bind(func, **table):
    """``func`` compiled with its globals re-bound to ``table`` (one orchestration of the
    sample, two backends: the engine's real functions and their complex versions)."""
    g = dict(func.__globals__, **table)
    return njit(error_model="numpy")(types.FunctionType(func.__code__, g, func.__name__))


_REAL = dict(_pi_law=laws.pi_law, _abc_law=laws.abc_law, _rasmc_law=laws.rasmc_law,
             _flow_to_voltage=plant_eqs.flow_to_voltage, _clip=ops.clip,
             _rk4_substep=plant_eqs.rk4_substep)
_law_real, _substeps_real = _bind(_law, **_REAL), _bind(_substeps, **_REAL)
_law_cx, _substeps_cx = _bind(_law), _bind(_substeps)


@njit(parallel=True, cache=True, error_model="numpy")
def _map_jacobian_kernel(kind, xi, fr, g, nom, true, n_sub, h, want_jac, nxt, A, ucmd):
    """Φ(ξ) and (want_jac) A by complex steps: the law in every direction, the substeps
    in the plant directions (x and u moving together) and once in u alone, whose
    column, times ∂u/∂memory, gives the plant rows of the memory columns."""
    n_pts, n = xi.shape
    dt = nom[TS] / n_sub
    for p in prange(n_pts):
        x = np.zeros(6)
        x[:n] = xi[p]
        # Φ(ξ) with the engine's own (real) functions: bit-identical to the real map
        u0, m0, m1, m2, uc = _law_real(kind, x[0], x[1], x[2], x[3], x[4], x[5], fr[p], g[p], nom)
        mem = (m0, m1, m2)
        ucmd[p] = uc
        for i in range(N_PLANT, n):
            nxt[p, i] = mem[i - N_PLANT]
        nxt[p, 0], nxt[p, 1], nxt[p, 2] = _substeps_real(x[0], x[1], x[2], u0, true[p], n_sub, dt)
        if not want_jac[p]:
            continue
        z = np.zeros(6, dtype=np.complex128)
        du = np.zeros(6)
        for j in range(n):
            z[:] = x
            z[j] += 1j * h[p, j]
            u, m0, m1, m2, uc = _law_cx(kind, z[0], z[1], z[2], z[3], z[4], z[5], fr[p], g[p], nom)
            mem_c = (m0, m1, m2)
            du[j] = u.imag / h[p, j]
            for i in range(N_PLANT, n):
                A[p, i, j] = mem_c[i - N_PLANT].imag / h[p, j]
            if j < N_PLANT:
                x1, x2, x3 = _substeps_cx(z[0], z[1], z[2], u, true[p], n_sub, dt)
                A[p, 0, j] = x1.imag / h[p, j]
                A[p, 1, j] = x2.imag / h[p, j]
                A[p, 2, j] = x3.imag / h[p, j]
        if n > N_PLANT:
            hu = STEP * nom[UMAX]
            x1, x2, x3 = _substeps_cx(x[0] + 0j, x[1] + 0j, x[2] + 0j, u0 + 1j * hu,
                                      true[p], n_sub, dt)
            for j in range(N_PLANT, n):
                A[p, 0, j] = x1.imag / hu * du[j]
                A[p, 1, j] = x2.imag / hu * du[j]
                A[p, 2, j] = x3.imag / hu * du[j]


def map_and_jacobian(kind: int, xi: np.ndarray, fr: np.ndarray, gains: np.ndarray,
                     nominal: np.ndarray, true: np.ndarray, n_sub: int, scale: np.ndarray,
                     want_jac: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Φ(ξ), A = ∂Φ/∂ξ (SI units) and u_cmd [V] at P points.

    ``xi`` (P, n) states, ``fr`` (P,) held reference [N], ``gains`` (P, n_engine) engine
    gain vectors, ``nominal`` (N_PARAMS,) the controller's parameters, ``true``
    (P, N_PARAMS) the true plants, ``scale`` (P, n) state scales (complex-step size
    ``STEP·scale``).  ``want_jac`` (P,) bool: skip A where False (left NaN).
    """
    xi = np.ascontiguousarray(xi, dtype=float)
    n_pts, n = xi.shape
    want = np.ones(n_pts, dtype=np.bool_) if want_jac is None else np.asarray(want_jac, np.bool_)
    nxt = np.empty((n_pts, n))
    A = np.full((n_pts, n, n), np.nan)
    ucmd = np.empty(n_pts)
    _map_jacobian_kernel(int(kind), xi, np.ascontiguousarray(fr, dtype=float),
                         np.ascontiguousarray(gains, dtype=float),
                         np.ascontiguousarray(nominal, dtype=float),
                         np.ascontiguousarray(true, dtype=float), int(n_sub),
                         np.ascontiguousarray(STEP * scale, dtype=float), want, nxt, A, ucmd)
    return nxt, A, ucmd


def jacobian_in_range(at: np.ndarray) -> np.ndarray:
    """(…) bool: every entry of the scaled Jacobian(s) finite and ≤ :data:`A_LIMIT`."""
    with np.errstate(invalid="ignore"):
        return np.all(np.abs(at) <= A_LIMIT, axis=(-2, -1))

