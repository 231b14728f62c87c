"""Batched sampled-data certificate: every gain set × plant × operating force in one pass.

The per-gain path of :mod:`ehfls_tune.stability.certificate` (CasADi Jacobians, one
point at a time) is the reference; this module computes the same quantities for a whole
batch of points:

* **map and Jacobian** — :mod:`~ehfls_tune.stability.batch_map`: one numba kernel
  (a serial ``nogil`` loop over points, spread over threads), Φ from the engine's own functions, A by complex steps;
* **equilibrium** — the reference's Newton iteration (same initial guess, same
  projections of residual rows and step columns, same convergence test) on stacked
  arrays, at most ``max_iter`` iterations, only on the points not yet converged;
* **minimal part** and **spectral radii** — :mod:`~ehfls_tune.stability.batch_minimal`
  (subspaces as orthogonal projectors, Jacobi SVD in numba, stacked eigvals).

This module holds the equilibrium search (and the starting points, shared with the
per-gain path) and re-exports the other two.

Bounded work: a point whose scaled Jacobian is non-finite or has an entry above
:data:`A_LIMIT` never reaches LAPACK (no endless SVD on 1e300 entries); it is reported as
not converged with ρ = inf.  The reference path applies the same rule.
"""

from __future__ import annotations

import numpy as np

from ..control import get_controller
from ..model.parameters import TH1, TH3, TH5, TH6
from ..sim.point_threads import stacked
from .batch_map import A_LIMIT, N_PLANT, STEP, jacobian_in_range, map_and_jacobian
from .batch_minimal import minimal_radii, newton_subspaces, rank_of  # noqa: F401

__all__ = [
    "A_LIMIT",
    "STEP",
    "map_and_jacobian",
    "initial_guess",
    "linearise_points",
    "minimal_radii",
    "jacobian_in_range",
]


def initial_guess(
    controller, f0: np.ndarray, true: np.ndarray, nominal: np.ndarray, gains: np.ndarray
) -> np.ndarray:
    """Newton's starting points (P, n): the rest point F = F0, ẋ_p = 0, P_L = F0·θ3/θ1 of
    the true plant and the memory that supplies the true plant's leakage flow at rest
    (``Controller.rest_memory``; PI: Σe = u*/K_I; ABC: θ̂5 from the leakage balance when
    γ5 > 0, θ̂2, θ̂4 nominal; RASMC: Υ̂ along (εiκi) with Σκi Υ̂i holding P_L; none: the
    initial memory).  Used by the per-gain path too."""
    spec = get_controller(controller)
    t, nm = np.atleast_2d(true), np.asarray(nominal, dtype=float)
    f0 = np.asarray(f0, dtype=float)
    zero = np.zeros_like(f0)
    with np.errstate(all="ignore"):
        # the rest pressure as F0·θ3/θ1, not initial_plant_state's F0/θ1·θ3: a start one ulp
        # away moves Newton's verdict for extreme gains (results/ reproduce bit for bit)
        x3 = f0 * t[:, TH3] / t[:, TH1]
        q_leak = t[:, TH5] * x3 / t[:, TH6]  # true leakage flow at rest
        if spec.rest_memory is not None:
            mem = spec.rest_memory(f0, x3, q_leak, t, nm, spec.gain_columns(gains))
        else:
            mem = [zero + v for v in spec.initial_memory.py_func(nm)[: spec.n_memory]]
    return np.column_stack([f0, zero, x3] + list(mem))


def _pinv_of_product(jm: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Stacked pinv(J·C) of Newton's projected step (rcond 1e-12, the reference's)."""
    return np.linalg.pinv(jm @ cols, rcond=1e-12)


def _norm2(m: np.ndarray) -> np.ndarray:
    """‖·‖₂ of stacked matrices (LAPACK; only for the few points that need it)."""
    return np.linalg.svd(m, compute_uv=False)[:, 0]


def linearise_points(
    controller,
    gains: np.ndarray,
    nominal: np.ndarray,
    true: np.ndarray,
    f0: np.ndarray,
    scale: np.ndarray,
    n_sub: int,
    tol: float = 1e-9,
    max_iter: int = 30,
    split: bool = False,
) -> dict[str, np.ndarray]:
    """Operating points and Jacobians of P points (the per-gain ``linearise``, stacked).

    ``gains`` (P, n_engine) with the relays dropped.  Returns arrays ``state`` (P, n),
    ``A`` (P, n, n, SI units), ``residual``, ``converged``, ``in_range`` (scaled A finite
    and ≤ A_LIMIT), ``iterations``.  At most ``max_iter`` Newton steps per point.
    ``split``: also ``B_u`` (P, 3) and ``K`` (P, n) at the returned state
    (:func:`~.batch_map.map_and_jacobian`'s split, kept from the pass that gave A: the
    u-direction column it needs is computed anyway; NaN where A is out of range).
    """
    n_pts, n = scale.shape
    m = n - N_PLANT
    xi = initial_guess(controller, f0, true, nominal, gains)
    A = np.full((n_pts, n, n), np.nan)
    residual = np.full(n_pts, np.inf)
    converged = np.zeros(n_pts, dtype=bool)
    in_range = np.zeros(n_pts, dtype=bool)
    iterations = np.zeros(n_pts, dtype=int)
    active = np.arange(n_pts)
    eye = np.eye(n)
    pn_last, pc_last = np.full((n_pts, m, m), np.nan), np.full((n_pts, m, m), np.nan)
    have = np.zeros(n_pts, dtype=bool)  # projectors of the returned A known
    bu, du = np.full((n_pts, N_PLANT), np.nan), np.full((n_pts, n), np.nan)
    for _ in range(max_iter):
        if active.size == 0:
            break
        sc = scale[active]
        nxt, a, _, *bu_du = map_and_jacobian(
            controller, xi[active], f0[active], gains[active], nominal, true[active], n_sub, sc, split=split
        )
        A[active] = a
        if split:
            bu[active], du[active] = bu_du
        iterations[active] += 1
        with np.errstate(all="ignore"):
            at = a / sc[:, :, None] * sc[:, None, :]
            r = (nxt - xi[active]) / sc
        ok = jacobian_in_range(at)
        in_range[active] = ok
        go = active[ok]  # the others stop: residual inf, not converged
        at, r, sc = at[ok], r[ok], sc[ok]
        jm = at - eye
        cols = np.broadcast_to(eye, at.shape).copy()
        pn, pc = np.empty((len(at), m, m)), np.empty((len(at), m, m))
        fro = np.empty(len(at))
        newton_subspaces(np.ascontiguousarray(at), tol, pn, pc, fro)
        pn_last[go], pc_last[go], have[go] = pn, pc, True
        if m:
            r[:, N_PLANT:] -= np.einsum("pij,pj->pi", pn, r[:, N_PLANT:])
            jm[:, N_PLANT:] -= pn @ jm[:, N_PLANT:]
            cols[:, N_PLANT:, N_PLANT:] = pc
        with np.errstate(invalid="ignore"):
            res = np.where(np.all(np.isfinite(r), axis=1), np.max(np.abs(r), axis=1), np.inf)
        residual[go] = res
        # residual ≤ 1e-10·max(1, ‖Ã‖₂); ‖Ã‖₂ ≤ ‖Ã‖_F decides most points without an SVD
        done = res <= 1e-10
        unsure = np.flatnonzero(~done & (res <= 1e-10 * fro))
        if unsure.size:
            done[unsure] = res[unsure] <= 1e-10 * _norm2(at[unsure])
        converged[go[done]] = True
        step_rows = ~done & np.isfinite(res)
        if np.any(step_rows):
            j = np.flatnonzero(step_rows)
            step = -np.einsum("pij,pj->pi", stacked(_pinv_of_product, jm[j], cols[j]), r[j])
            xi[go[j]] += sc[j] * step
        active = go[step_rows]
    if active.size:  # iteration cap reached: A at the last iterate
        sc = scale[active]
        _, a, _, *bu_du = map_and_jacobian(
            controller, xi[active], f0[active], gains[active], nominal, true[active], n_sub, sc, split=split
        )
        A[active] = a
        if split:
            bu[active], du[active] = bu_du
        have[active] = False
        with np.errstate(all="ignore"):
            in_range[active] = jacobian_in_range(a / sc[:, :, None] * sc[:, None, :])
    return dict(
        state=xi,
        A=A,
        residual=residual,
        converged=converged,
        in_range=in_range,
        iterations=iterations,
        unobservable=pn_last,
        controllable=pc_last,
        have=have,
        B_u=bu,
        K=du,
    )
