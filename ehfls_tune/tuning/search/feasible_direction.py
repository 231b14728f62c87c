"""A batched local step that follows active constraints: finite-difference gradients of
the objective and of every constraint, then a feasible-direction and a linearised step
from them, all judged on the exact simulator and certificate.

Why: near the best gains of the rig-loop studies a stability margin or the certificate is
active, and the objective keeps falling along the constraint's boundary.  Nelder–Mead and
CMA-ES crawl along such a boundary (a simplex that steps across it sees only infeasible
points); a step that knows the constraints' gradients walks along it.  Measured with
`ehfls-tune run studies/rasmc_random.yaml` (2000 trials; its 10 000-evaluation reference,
benchmarks/out/tuning_quality: 48.70 N): the default search ends at 48.86 N with this walk
in its polish, at 55.21 N with Nelder–Mead alone.

One iteration (two simulator calls, every point of a call in one batch):

1. **Gradients.**  The central-difference stencil ``x ± δ e_i`` (clipped to the box, so a
   coordinate at a bound gets a one-sided difference): ∇f and the Jacobian J of the
   constraint values g (g ≤ 0 feasible); a non-finite pair gives a zero entry.
2. **Steps.**  (a) Zoutendijk's feasible direction: the s (‖s‖∞ ≤ 1, into the box) that
   minimises t subject to ∇f̂·s ≤ t and Ĵ_j·s ≤ t for every constraint within reach of the
   trust radius Δ (rows normalised), i.e. the direction that descends and leaves the near
   constraints as fast as it can; tried at lengths Δ·2^k, k = −4 … 3.  (b) The linear
   programme min ∇f·s, g + J s ≤ 0, ‖s‖∞ ≤ r, in the box, for r = Δ·(¼, ½, 1, 2, 4).
3. **Accept** the best feasible point of both calls (stencil points included) when it
   lowers f; a step from (2) sets Δ to twice its length, none divides Δ by 4.  The walk ends
   when Δ < :data:`STEP_MIN`.

The walk is a generator of point batches (unit-box coordinates) sent back their objective
values and constraint rows, so the search can run it in lockstep with its simplices and
replay it from stored trials (it is a function of the values it is sent).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from ..problem.constraints import violation

__all__ = [
    "STEP0",
    "STEP_MIN",
    "FD_MAX",
    "FD_MIN",
    "DIRECTION_POWERS",
    "LP_RADII",
    "RTOL",
    "STALL_ITERATIONS",
    "STALL_RTOL",
    "gradients",
    "steps",
    "walk",
]

#: first trust radius [share of the unit box], smallest before the walk ends
STEP0 = 0.05
STEP_MIN = 1e-4
#: finite-difference step: half the trust radius, within these bounds [unit box]
FD_MAX = 0.02
FD_MIN = 2e-3
#: direction lengths Δ·2^k and LP radii Δ·r tried in one call
DIRECTION_POWERS = np.arange(-4, 4)
LP_RADII = (0.25, 0.5, 1.0, 2.0, 4.0)
#: a point improves the walk when it lowers f by more than this (relative); the walk ends
#: when its last STALL_ITERATIONS iterations lowered f by less than STALL_RTOL together
RTOL = 1e-6
STALL_ITERATIONS = 4
STALL_RTOL = 1e-3


def _stencil(x: np.ndarray, delta: float) -> np.ndarray:
    """Rows x + δ e_i, x − δ e_i for each i, clipped to the unit box."""
    d = len(x)
    P = np.repeat(x[None, :], 2 * d, axis=0)
    for i in range(d):
        P[2 * i, i] = min(x[i] + delta, 1.0)
        P[2 * i + 1, i] = max(x[i] - delta, 0.0)
    return P


def gradients(P: np.ndarray, F: np.ndarray, G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """∇f (d,) and J (m, d) from the stencil's values; a non-finite pair → 0."""
    d = P.shape[1]
    gf, J = np.zeros(d), np.zeros((G.shape[1], d))
    with np.errstate(invalid="ignore", over="ignore"):
        for i in range(d):
            a, b = 2 * i, 2 * i + 1
            dx = P[a, i] - P[b, i]
            if dx <= 0:
                continue
            if np.isfinite(F[a]) and np.isfinite(F[b]):
                gf[i] = (F[a] - F[b]) / dx
            col = (G[a] - G[b]) / dx
            J[:, i] = np.where(np.isfinite(col), col, 0.0)
    return gf, J


def steps(x: np.ndarray, g: np.ndarray, gf: np.ndarray, J: np.ndarray, trust: float) -> np.ndarray:
    """The candidate points of one iteration (rows; unit box): the feasible direction at
    its lengths, then the linearised steps at their radii (those the LPs found)."""
    d = len(x)
    out = []
    nf = float(np.linalg.norm(gf))
    nJ = np.linalg.norm(J, axis=1)
    near = (nJ > 0) & np.isfinite(g) & (g >= -2.0 * trust * nJ)
    if nf > 0:
        A = np.vstack([gf / nf, J[near] / nJ[near, None]])
        A = np.hstack([A, -np.ones((len(A), 1))])
        lo = np.where(x <= 0.0, 0.0, -1.0)
        hi = np.where(x >= 1.0, 0.0, 1.0)
        res = linprog(
            np.r_[np.zeros(d), 1.0],
            A_ub=A,
            b_ub=np.zeros(len(A)),
            bounds=[*zip(lo, hi), (None, None)],
            method="highs",
        )
        if res.status == 0 and res.x[-1] < -1e-9:
            s = res.x[:d] / np.max(np.abs(res.x[:d]))
            out += [np.clip(x + trust * 2.0**k * s, 0.0, 1.0) for k in DIRECTION_POWERS]
    rows = np.isfinite(g) & np.all(np.isfinite(J), axis=1)
    for r in LP_RADII:
        bounds = list(zip(np.maximum(-r * trust, -x), np.minimum(r * trust, 1.0 - x)))
        res = linprog(gf, A_ub=J[rows], b_ub=-g[rows], bounds=bounds, method="highs")
        if res.status == 0:
            out.append(np.clip(x + res.x, 0.0, 1.0))
    return np.array(out).reshape(-1, d)


def walk(x: np.ndarray, f: float, g: np.ndarray, trust: float = STEP0):
    """The feasible-direction walk from a feasible point ``x`` (objective ``f``, constraint
    row ``g``) as a generator: yields point batches, is sent ``(F, G)`` for each; returns
    when the trust radius falls below :data:`STEP_MIN` or the walk stalls (its last
    :data:`STALL_ITERATIONS` iterations lowered f by less than :data:`STALL_RTOL`)."""
    x, g = np.asarray(x, float).copy(), np.asarray(g, float)
    history = [f]
    while trust >= STEP_MIN:
        if len(history) > STALL_ITERATIONS and history[-1 - STALL_ITERATIONS] - f < STALL_RTOL * abs(f):
            return
        P = _stencil(x, min(max(trust / 2.0, FD_MIN), FD_MAX))
        F, G = yield P
        gf, J = gradients(P, np.asarray(F, float), np.asarray(G, float))
        C = steps(x, g, gf, J, trust)
        Fc, Gc = (yield C) if len(C) else (np.empty(0), np.empty((0, len(g))))
        U = np.vstack([P, C])
        Fa = np.r_[np.asarray(F, float), np.asarray(Fc, float)]
        Ga = np.vstack([np.asarray(G, float), np.asarray(Gc, float).reshape(-1, len(g))])
        feasible = (violation(Ga) == 0) & np.isfinite(Fa)
        k = int(np.argmin(np.where(feasible, Fa, np.inf)))
        if feasible[k] and Fa[k] < f - RTOL * abs(f):
            if k >= len(P):  # a step, not a stencil point: the trust radius follows it
                trust = max(2.0 * float(np.max(np.abs(U[k] - x))), 10 * STEP_MIN)
            x, f, g = U[k].copy(), float(Fa[k]), Ga[k].copy()
        else:
            trust /= 4.0
        history.append(f)
