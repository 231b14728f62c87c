"""Open-loop replay of a recorded valve input through the plant (docs/model.md §1).

A rig log records the valve input that was applied on [t_k, t_{k+1}); replaying it
through the plant equations of :mod:`ehfls_tune.model.plant` with the same fixed-step RK4
(``n_sub`` substeps per sample, input held) gives the simulated force, velocity and load
pressure at the logged instants — whatever controller produced the input.  Many parameter
sets are replayed in one compiled, parallel call (the finite-difference Jacobian of the
fit needs n_params + 1 of them per iteration).  A long log is replayed in chunks of
:data:`CHUNK_SAMPLES` samples, the plant state carried from one chunk to the next (the
result is bit-identical to one call over all samples), so that a progress callback can
report each chunk — a 2.5 M-sample replay takes seconds per plant.

Disturbance input: the disturbance-cylinder velocity ẋ_d enters the force equation.  With
a logged position ẋ_d is the derivative of the cubic Hermite curve through the positions
(:func:`hermite_velocity`: the force sees exactly the logged displacement between samples);
with a logged velocity only, that velocity linear between samples (:func:`rk4_plant_substep`,
the plant vector field with ẋ_d given); without either ẋ_d = 0 and the engine's own
:func:`~ehfls_tune.model.plant.rk4_substep` is used with the actuator at rest, so a replay
of a disturbance-free simulation is bit-identical to the engine.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..model.parameters import DPR, KF, N_PARAMS, OMEGA_D, PS, QR, TH1, TH2, TH3, TH4, TH5, TH6, UMAX
from ..model.plant import plant_rhs, rk4_substep

__all__ = ["CHANNELS", "CHUNK_SAMPLES", "rk4_plant_substep", "hermite_velocity", "replay"]

#: channels of a replay, in this order
CHANNELS = ("force_N", "piston_velocity_m_s", "load_pressure_Pa")
#: samples per compiled call of a long replay (one progress step); shorter logs: one call
CHUNK_SAMPLES = 1 << 16


@njit(cache=True, error_model="numpy", inline="always")
def rk4_plant_substep(x1, x2, x3, u, vd0, vdm, vd1, dt, kf, th1, th2, th3, th4, th5, th6, qr, umax, ps, dpr):
    """One RK4 step of length dt [s] of the plant alone, ẋ_d given: vd0 at the start, vdm
    at the middle, vd1 at the end of the step; u held."""
    h = 0.5 * dt
    a1, b1, c1 = plant_rhs(x1, x2, x3, vd0, u, kf, th1, th2, th3, th4, th5, th6, qr, umax, ps, dpr)
    a2, b2, c2 = plant_rhs(
        x1 + h * a1, x2 + h * b1, x3 + h * c1, vdm, u, kf, th1, th2, th3, th4, th5, th6, qr, umax, ps, dpr
    )
    a3, b3, c3 = plant_rhs(
        x1 + h * a2, x2 + h * b2, x3 + h * c2, vdm, u, kf, th1, th2, th3, th4, th5, th6, qr, umax, ps, dpr
    )
    a4, b4, c4 = plant_rhs(
        x1 + dt * a3, x2 + dt * b3, x3 + dt * c3, vd1, u, kf, th1, th2, th3, th4, th5, th6, qr, umax, ps, dpr
    )
    s = dt / 6.0
    return (
        x1 + s * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        x2 + s * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
        x3 + s * (c1 + 2.0 * c2 + 2.0 * c3 + c4),
    )


@njit(cache=True, error_model="numpy", inline="always")
def hermite_velocity(x0, x1, m0, m1, ts, s):
    """ẋ_d [m/s] at the fraction s of a sample of ts [s] on the cubic Hermite curve through
    the positions x0, x1 [m] with the slopes m0, m1 [m/s] at its ends: its integral over
    the sample is x1 − x0 exactly (RK4 integrates this quadratic exactly)."""
    return (
        (6.0 * s * s - 6.0 * s) * (x0 - x1) / ts
        + (3.0 * s * s - 4.0 * s + 1.0) * m0
        + (3.0 * s * s - 2.0 * s) * m1
    )


@njit(parallel=True, cache=True, error_model="numpy")
def _replay_kernel(params, u, vd, xd, mode, x, dt_sample, n_sub, out, k0, k1):
    """params (n, N_PARAMS), u (N,) applied valve input [V], vd (N,) disturbance velocity
    [m/s], xd (N,) disturbance position [m] (``mode`` 0: ẋ_d = 0, 1: vd linear between
    samples, 2: the Hermite curve through xd with slopes vd), x (n, 3) state at t_k0 → out (n, 3, N): F, ẋ_p, P_L at t_k for k0 <= k < k1;
    x is left at the state at t_k1 (unchanged past the last sample)."""
    n, N = params.shape[0], u.shape[0]
    for r in prange(n):
        p = params[r]
        kf, th1, th2, th3, th4, th5, th6 = p[KF], p[TH1], p[TH2], p[TH3], p[TH4], p[TH5], p[TH6]
        qr, umax, ps, dpr, om = p[QR], p[UMAX], p[PS], p[DPR], p[OMEGA_D]
        x1, x2, x3 = x[r, 0], x[r, 1], x[r, 2]
        dt = dt_sample / n_sub
        for k in range(k0, k1):
            out[r, 0, k] = x1
            out[r, 1, k] = x2
            out[r, 2, k] = x3
            if k == N - 1:
                break
            uk = min(max(u[k], -umax), umax)
            if mode == 2:
                p0, p1, v0, v1 = xd[k], xd[k + 1], vd[k], vd[k + 1]
                for s in range(n_sub):
                    a = hermite_velocity(p0, p1, v0, v1, dt_sample, s / n_sub)
                    m = hermite_velocity(p0, p1, v0, v1, dt_sample, (s + 0.5) / n_sub)
                    b = hermite_velocity(p0, p1, v0, v1, dt_sample, (s + 1) / n_sub)
                    x1, x2, x3 = rk4_plant_substep(
                        x1, x2, x3, uk, a, m, b, dt, kf, th1, th2, th3, th4, th5, th6, qr, umax, ps, dpr
                    )
            elif mode == 1:
                v0, v1 = vd[k], vd[k + 1]
                for s in range(n_sub):
                    a = v0 + (v1 - v0) * (s / n_sub)
                    b = v0 + (v1 - v0) * ((s + 1) / n_sub)
                    x1, x2, x3 = rk4_plant_substep(
                        x1,
                        x2,
                        x3,
                        uk,
                        a,
                        0.5 * (a + b),
                        b,
                        dt,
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
            else:
                for _ in range(n_sub):
                    x1, x2, x3, _, _ = rk4_substep(
                        x1,
                        x2,
                        x3,
                        0.0,
                        0.0,
                        uk,
                        0.0,
                        dt,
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
                        om,
                    )
        x[r, 0] = x1
        x[r, 1] = x2
        x[r, 2] = x3


def replay(
    param_vectors: np.ndarray,
    u: np.ndarray,
    x0: np.ndarray,
    sample_period_s: float,
    vd: np.ndarray | None = None,
    n_sub: int = 10,
    progress=None,
    chunk: int | None = None,
    xd: np.ndarray | None = None,
) -> np.ndarray:
    """Replay the valve input ``u`` [V] through every plant of ``param_vectors``
    (n, N_PARAMS) from the initial states ``x0`` (n, 3) → array (n, 3, N) of
    (F [N], ẋ_p [m/s], P_L [Pa]) at the sample instants.  Non-finite results are left
    as they come (the caller scores them).  ``progress(k)``, if given, is called after each
    chunk of ``k`` samples (``chunk``, default :data:`CHUNK_SAMPLES`).  ``vd`` [m/s]: the
    disturbance velocity at the samples, linear in between; with ``xd`` [m] as well, ẋ_d
    follows the cubic Hermite curve through the positions ``xd`` with the slopes ``vd``, so
    that the force sees exactly the logged displacement between samples."""
    P = np.ascontiguousarray(np.atleast_2d(param_vectors), dtype=float)
    if P.shape[1] != N_PARAMS:
        raise ValueError(f"parameter vectors need {N_PARAMS} entries, got {P.shape[1]}")
    X0 = np.ascontiguousarray(np.broadcast_to(np.atleast_2d(x0), (P.shape[0], 3)), dtype=float)
    uu = np.ascontiguousarray(u, dtype=float)
    mode = 0 if vd is None else 1 if xd is None else 2
    vv = np.ascontiguousarray(vd if mode else np.zeros(1), dtype=float)
    xx = np.ascontiguousarray(xd if mode == 2 else np.zeros(1), dtype=float)
    out = np.empty((P.shape[0], 3, uu.size))
    X = X0.copy()  # the state carried from chunk to chunk
    step = max(int(chunk or CHUNK_SAMPLES), 1)
    for k0 in range(0, uu.size, step):
        k1 = min(k0 + step, uu.size)
        _replay_kernel(P, uu, vv, xx, mode, X, float(sample_period_s), int(n_sub), out, k0, k1)
        if progress is not None:
            progress(k1 - k0)
    return out
