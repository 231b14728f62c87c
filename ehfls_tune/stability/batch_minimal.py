"""Batched minimal part and spectral radii: memory subspaces held as projectors (numba).

The Kalman decomposition of :mod:`~ehfls_tune.stability.minimal`, with subspaces held as orthogonal
projectors (m × m, m ≤ 3), computed per point in numba with a one-sided Jacobi SVD
(LAPACK's per-call overhead dominates on 3 × 3 matrices); as in the reference, the
controllable part is searched in the reduction by the kept basis Q1 and A_min is formed
in reduced coordinates [[A_PP, A_PM Q], [Qᵀ A_MP, Qᵀ A_MM Q]], zero-padded to n × n
(padding only adds zero eigenvalues).  Not the compressed n × n matrix with Π = Q Qᵀ:
when A_MP is huge (~1e26 in scaled units at gains far beyond their bounds), round-off
of Π in the removed directions times A_MP adds spurious ranks and moves ρ by ~50 %.

Spectral radii: stacked ``numpy.linalg.eigvals``.  The per-point kernels are serial
``nogil`` loops spread over threads by :func:`~ehfls_tune.sim.point_threads.over_points`
(as ``prange`` loops they cost twice the first run's compile time).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.numba_cache import wait_for_background_compile
from ..sim.point_threads import over_points
from .batch_map import N_PLANT

__all__ = ["minimal_radii", "newton_subspaces", "rank_of"]


@njit(cache=True, error_model="numpy")
def _mm(a, b):
    """Small matrix product in plain loops (BLAS calls cost more than 3 × 3 work)."""
    r, k = a.shape
    c = b.shape[1]
    out = np.zeros((r, c))
    for i in range(r):
        for j in range(c):
            acc = 0.0
            for t in range(k):
                acc += a[i, t] * b[t, j]
            out[i, j] = acc
    return out


@njit(cache=True, error_model="numpy")
def _jacobi_svd(M):
    """One-sided (Hestenes) Jacobi SVD of a small matrix M (r × c): returns W = U·diag(s)
    (r × c, orthogonal columns), s (c,) unsorted and V (c × c) with M = W Vᵀ.  Entries must
    be finite and ≤ A_LIMIT (column norms squared stay finite)."""
    r, c = M.shape
    W = M.copy()
    V = np.eye(c)
    for _ in range(60):
        rotated = False
        for i in range(c - 1):
            for j in range(i + 1, c):
                a = 0.0
                b = 0.0
                g = 0.0
                for k in range(r):
                    a += W[k, i] * W[k, i]
                    b += W[k, j] * W[k, j]
                    g += W[k, i] * W[k, j]
                if g == 0.0 or abs(g) <= 4.4e-16 * math.sqrt(a) * math.sqrt(b):
                    continue
                rotated = True
                zeta = (b - a) / (2.0 * g)
                t = (1.0 if zeta >= 0.0 else -1.0) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                cs = 1.0 / math.sqrt(1.0 + t * t)
                sn = cs * t
                for k in range(r):
                    wi, wj = W[k, i], W[k, j]
                    W[k, i] = cs * wi - sn * wj
                    W[k, j] = sn * wi + cs * wj
                for k in range(c):
                    vi, vj = V[k, i], V[k, j]
                    V[k, i] = cs * vi - sn * vj
                    V[k, j] = sn * vi + cs * vj
        if not rotated:
            break
    s = np.empty(c)
    for j in range(c):
        acc = 0.0
        for k in range(r):
            acc += W[k, j] * W[k, j]
        s[j] = math.sqrt(acc)
    return W, s, V


@njit(cache=True, error_model="numpy")
def _norm2_one(M):
    return np.max(_jacobi_svd(M)[1]) if M.size else 0.0


@njit(cache=True, error_model="numpy")
def _range_projector(M, thr):
    """Σ u uᵀ over the left singular vectors of M with σ > thr, and their number.  A wide
    M (fewer rows than columns) is decomposed as Mᵀ: min(r, c) singular values only, so
    round-off never adds a spurious one above ``thr``."""
    r = M.shape[0]
    out = np.zeros((r, r))
    k = 0
    if r < M.shape[1]:
        W, s, V = _jacobi_svd(np.ascontiguousarray(M.T))  # M = V diag(s) Uᵀ
        for j in range(s.size):
            if s[j] > thr:
                k += 1
                out += np.outer(V[:, j], V[:, j])
        return out, k
    W, s, _ = _jacobi_svd(M)
    for j in range(s.size):
        if s[j] > thr:
            k += 1
            u = W[:, j] / s[j]
            out += np.outer(u, u)
    return out, k


@njit(cache=True, error_model="numpy")
def _basis_of(proj):
    """Orthonormal basis (m × rank) of the range of an orthogonal projector."""
    W, s, _ = _jacobi_svd(proj)
    k = 0
    for j in range(s.size):
        if s[j] > 0.5:
            k += 1
    out = np.zeros((proj.shape[0], k))
    c = 0
    for j in range(s.size):
        if s[j] > 0.5:
            out[:, c] = W[:, j] / s[j]
            c += 1
    return out


@njit(cache=True, error_model="numpy")
def _unobservable_one(at, tol, nmm):
    """Projector onto the largest A_MM-invariant subspace of ker A_PM (one point)."""
    p = N_PLANT
    m = at.shape[0] - p
    apm_t = np.ascontiguousarray(at[:p, p:].T)
    rng, rank = _range_projector(apm_t, tol)
    pn = np.eye(m) - rng
    if rank == 0 or rank == m:
        return pn
    thr = tol * max(1.0, nmm)
    amm = np.ascontiguousarray(at[p:, p:])
    for _ in range(m):
        leak = _mm(_mm(np.eye(m) - pn, amm), pn)
        _, s, V = _jacobi_svd(leak)
        cut = 0
        for j in range(m):
            if s[j] > thr:
                cut += 1
                pn -= np.outer(V[:, j], V[:, j])
        if cut == 0:
            break
    return pn


@njit(cache=True, error_model="numpy")
def _controllable_one(at, tol, nmm):
    """Projector onto the smallest A_MM-invariant subspace containing range A_MP."""
    p = N_PLANT
    m = at.shape[0] - p
    pr, rank = _range_projector(np.ascontiguousarray(at[p:, :p]), tol)
    if rank == 0 or rank == m:
        return pr
    thr = tol * max(1.0, nmm)
    amm = np.ascontiguousarray(at[p:, p:])
    for _ in range(m):
        add, k = _range_projector(_mm(_mm(np.eye(m) - pr, amm), pr), thr)
        if k == 0:
            break
        # orthonormalise [basis, extra] (σ > 0.5 ⇔ eigenvalue of the sum > 0.25), as the
        # reference does: round-off never makes the projector's rank exceed m
        pr = _range_projector(pr + add, 0.25)[0]
    return pr


@njit(cache=True, error_model="numpy")
def _reduce_one(at, q):
    """[[A_PP, A_PM Q], [Qᵀ A_MP, Qᵀ A_MM Q]] for an orthonormal Q (m × k): the
    reference's reduction, (3 + k) × (3 + k)."""
    p = N_PLANT
    k = q.shape[1]
    qt = np.ascontiguousarray(q.T)
    out = np.zeros((p + k, p + k))
    out[:p, :p] = at[:p, :p]
    out[:p, p:] = _mm(np.ascontiguousarray(at[:p, p:]), q)
    out[p:, :p] = _mm(qt, np.ascontiguousarray(at[p:, :p]))
    out[p:, p:] = _mm(_mm(qt, np.ascontiguousarray(at[p:, p:])), q)
    return out


@njit(nogil=True, cache=True, error_model="numpy")
def _newton_kernel(at, tol, pn, pc, fro):
    """Per point: unobservable and controllable memory projectors, ‖A‖_F (≥ ‖A‖₂)."""
    for q in range(at.shape[0]):
        a = np.ascontiguousarray(at[q])
        fro[q] = math.sqrt(np.sum(a * a))
        if pn.shape[1]:
            nmm = _norm2_one(np.ascontiguousarray(a[N_PLANT:, N_PLANT:]))
            pn[q] = _unobservable_one(a, tol, nmm)
            pc[q] = _controllable_one(a, tol, nmm)


@njit(nogil=True, cache=True, error_model="numpy")
def _minimal_kernel(at, tol, pn_in, pc_in, have, pq, reduced):
    """Per point: kept memory projector Π = Q Qᵀ and the minimal part in the reference's
    reduced coordinates (plant, Qᵀ·memory), zero-padded to n × n (the padding only adds
    zero eigenvalues).  The controllable part is searched in the (3 + k)-dimensional
    reduction by the kept basis Q1, as the reference does: on m × m projectors, round-off
    in the removed directions times a huge A_MP would add spurious ranks and spoil ρ.
    ``have``: ``pn_in``/``pc_in`` are this A's projectors already (Newton's last step)."""
    m = pq.shape[1]
    for q in range(at.shape[0]):
        a = np.ascontiguousarray(at[q])
        if m == 0:
            reduced[q] = a
            continue
        if have[q]:
            pn1 = pn_in[q].copy()
        else:
            pn1 = _unobservable_one(a, tol, _norm2_one(np.ascontiguousarray(a[N_PLANT:, N_PLANT:])))
        if np.trace(pn1) < 0.5:  # nothing unobservable: Q1 = I
            q1 = np.eye(m)
        else:
            q1 = _basis_of(np.eye(m) - pn1)
        if have[q] and np.trace(pn1) < 0.5:  # A itself: its controllable projector
            qk = _basis_of(pc_in[q])
        elif q1.shape[1] == 0:
            qk = q1
        else:
            a1 = _reduce_one(a, q1)
            pr = _controllable_one(a1, tol, _norm2_one(np.ascontiguousarray(a1[N_PLANT:, N_PLANT:])))
            qk = _mm(q1, _basis_of(pr))
        pq[q] = _mm(qk, np.ascontiguousarray(qk.T))
        red = _reduce_one(a, qk)
        reduced[q] = 0.0
        reduced[q, : red.shape[0], : red.shape[0]] = red


def newton_subspaces(at, tol, pn, pc, fro) -> None:
    """Per point of ``at`` (P × n × n, C-contiguous): the unobservable and controllable
    memory projectors into ``pn``, ``pc`` (P × m × m) and ‖A‖_F into ``fro`` (P,)."""
    wait_for_background_compile()  # first run: the kernel may be compiling in a child process
    over_points(lambda s: _newton_kernel(at[s], tol, pn[s], pc[s], fro[s]), at.shape[0])


def rank_of(proj: np.ndarray) -> np.ndarray:
    return np.rint(np.trace(proj, axis1=1, axis2=2)).astype(int)


def minimal_radii(
    at: np.ndarray, tol: float = 1e-9, full: bool = True, known: dict | None = None, radius: bool = True
) -> dict[str, np.ndarray]:
    """Spectral radii of the minimal part and (``full``) of the whole scaled A (P points,
    all in range), the number of removed neutral modes and the kept memory projector.
    ``known``: ``unobservable``, ``controllable`` projectors and ``have`` flags of these
    A from :func:`linearise_points` (reused where ``have``).  ``radius`` False: the
    minimal part's ρ is not computed (NaN; a caller that needs the delayed loop's)."""
    wait_for_background_compile()
    n_pts, n, _ = at.shape
    m = n - N_PLANT
    at = np.ascontiguousarray(at)
    rho_full = np.max(np.abs(np.linalg.eigvals(at)), axis=1) if full and n_pts else np.full(n_pts, np.nan)
    pq = np.zeros((n_pts, m, m))
    reduced = np.empty_like(at)
    if known is None:
        known = dict(unobservable=pq, controllable=pq, have=np.zeros(n_pts, dtype=bool))
    pn_in = np.ascontiguousarray(known["unobservable"])
    pc_in = np.ascontiguousarray(known["controllable"])
    have = np.ascontiguousarray(known["have"])
    over_points(lambda s: _minimal_kernel(at[s], tol, pn_in[s], pc_in[s], have[s], pq[s], reduced[s]), n_pts)
    if not radius:
        rho = np.full(n_pts, np.nan)
    else:
        rho = np.max(np.abs(np.linalg.eigvals(reduced)), axis=1) if n_pts else np.zeros(0)
    return dict(rho=rho, rho_full=rho_full, neutral=m - rank_of(pq), projector=pq)
