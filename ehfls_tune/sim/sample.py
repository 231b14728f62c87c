"""The closed-loop sample and the initial state, written once for every backend.

One 1 kHz sample (docs/model.md §2): measure → controller law → valve inversion (flow
controllers) → non-finite command → 0 → clip to ±u_max → hold (a computation
delay of k = 0…4 samples) → ``n_sub`` RK4 substeps of plant + disturbance actuator with u and x_c
held.  The scalar pieces below are registered model functions, so the engine compiles them
into its lane loops, :mod:`ehfls_tune.model.symbolic` re-binds them to CasADi (certificate
Jacobian, gradient rollout, C code) and :mod:`ehfls_tune.model.complex_step` to complex
numbers (batched certificate).  :func:`closed_loop_sample` composes them for the Python
backends; the engine composes the same functions in its vectorised lane loops.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from ..control.command import valve_command
from ..model.ops import clip, model_function
from ..model.parameters import DPR, KF, OMEGA_D, PS, QR, TH1, TH2, TH3, TH4, TH5, TH6, TS, UMAX
from ..model.plant import disturbance_accel, rk4_substep

__all__ = ["initial_plant_state", "finite_command", "delay_line", "plant_substeps", "closed_loop_sample"]


@model_function
def initial_plant_state(f0, th1, th3):
    """(F, ẋ_p, P_L, x_d, ẋ_d) at the start of a run: force f0 [N] at rest, with the load
    pressure that balances it, P_L = f0/θ1·θ3 [Pa] (true plant's θ1, θ3)."""
    return f0, 0.0, f0 / th1 * th3, 0.0, 0.0


@model_function
def finite_command(ucmd):
    """(u_cmd, False) for a finite command, (0, True) otherwise (x − x == 0 only for finite x)."""
    bad = not (ucmd - ucmd == 0.0)
    return (0.0 if bad else ucmd), bad


@model_function
def delay_line(u, p0, p1, p2, p3, k):
    """(valve input applied now [V], new pending commands p0…p3) of a ``k``-sample computation
    delay, k = 0…4 (MAX_DELAY_SAMPLES): p_j holds the command computed j + 1 samples ago, so
    the command computed at t_{n−k} is applied at t_n; the line shifts every sample."""
    applied = u if k == 0 else p0 if k == 1 else p1 if k == 2 else p2 if k == 3 else p3
    return applied, u, p0, p1, p2


@model_function
def plant_substeps(x1, x2, x3, xd, vd, u, xc, n_sub, dt, p):
    """``n_sub`` RK4 substeps of dt [s] of plant + disturbance actuator with u [V] and x_c [m]
    held (zero-order hold); ``p`` the true parameter vector."""
    for _ in range(n_sub):
        x1, x2, x3, xd, vd = rk4_substep(
            x1,
            x2,
            x3,
            xd,
            vd,
            u,
            xc,
            dt,
            p[KF],
            p[TH1],
            p[TH2],
            p[TH3],
            p[TH4],
            p[TH5],
            p[TH6],
            p[QR],
            p[UMAX],
            p[PS],
            p[DPR],
            p[OMEGA_D],
        )
    return x1, x2, x3, xd, vd


def closed_loop_sample(
    controller,
    bind: Callable,
    xi: Sequence,
    ref: Sequence,
    g: Sequence,
    nom: Sequence,
    true: Sequence,
    n_sub: int,
    dist=(0.0, 0.0, 0.0),
    numeric: bool = True,
):
    """One sample with ideal sensors and no delay on backend ``bind`` (a function mapping a
    registered model function to its backend version: identity for numba, ``symbolic``
    for CasADi).  ``xi`` = (F, ẋ_p, P_L, memory...), ``ref`` = (F_r, Ḟ_r, F̈_r, F_r'''),
    ``dist`` = (x_d, ẋ_d, x_c) of the disturbance actuator.  ``numeric``: apply the
    non-finite guard (not on symbols).  Returns (ξ_{k+1} as a tuple, u_cmd [V])."""
    x1, x2, x3 = xi[0], xi[1], xi[2]
    xd, vd, xc = dist
    umax, ts = nom[UMAX], nom[TS]
    adm = bind(disturbance_accel)(xd, vd, xc, true[OMEGA_D])
    ucmd, mem = valve_command(controller, bind, x1, x2, x3, vd, adm, ref, tuple(xi[3:]), g, nom)
    if numeric:
        ucmd = bind(finite_command)(ucmd)[0]
    u = bind(clip)(ucmd, -umax, umax)
    x1, x2, x3, _, _ = bind(plant_substeps)(x1, x2, x3, xd, vd, u, xc, n_sub, ts / n_sub, true)
    return (x1, x2, x3) + tuple(mem), ucmd
