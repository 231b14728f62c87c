"""Batched sampled-data certificate: every gain set × plant × operating force in one pass.

The per-gain path of :mod:`ehfls_tune.stability.sampled_data` (CasADi Jacobians, one
point at a time) is the reference; this module computes the same quantities for a whole
batch of points:

* **map and Jacobian** — one numba kernel (``prange`` over points) runs the engine's
  sample (law → flow-to-voltage → non-finite → 0 → clip → ``n_sub`` RK4 substeps).  Φ(ξ)
  comes from the engine's own compiled functions (bit-identical to the per-gain map); A
  from the same orchestration bound to the
  :func:`~ehfls_tune.model.complex_step.complex_version` of those functions: column j is
  Im Φ(ξ + i·h·e_j)/h (complex step, exact to round-off), with the law run in every
  direction, the RK4 substeps in the three plant directions (x and u moving together)
  and once in u alone for the memory columns (chain rule through the held u);
* **equilibrium** — the reference's Newton iteration (same initial guess, same
  projections of residual rows and step columns, same convergence test) on stacked
  arrays, at most ``max_iter`` iterations, only on the points not yet converged;
* **minimal part** — the same Kalman decomposition with subspaces held as orthogonal
  projectors (m × m, m ≤ 3), computed per point in numba with a one-sided Jacobi SVD
  (LAPACK's per-call overhead dominates on 3 × 3 matrices); as in the reference, the
  controllable part is searched in the reduction by the kept basis Q1 and A_min is formed
  in reduced coordinates [[A_PP, A_PM Q], [Qᵀ A_MP, Qᵀ A_MM Q]], zero-padded to n × n
  (padding only adds zero eigenvalues).  Not the compressed n × n matrix with Π = Q Qᵀ:
  when A_MP is huge (~1e26 in scaled units at gains far beyond their bounds), round-off
  of Π in the removed directions times A_MP adds spurious ranks and moves ρ by ~50 %;
* **spectral radii** — stacked ``numpy.linalg.eigvals``.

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

__all__ = ["A_LIMIT", "STEP", "map_and_jacobian", "initial_guess", "linearise_points",
           "minimal_radii", "jacobian_in_range"]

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


# ------------------------------------------------------------ initial guess


def initial_guess(kind: int, f0: np.ndarray, true: np.ndarray, nominal: np.ndarray,
                  gains: np.ndarray) -> np.ndarray:
    """Newton's starting points (P, n): F = F0, ẋ_p = 0, P_L = F0·θ3/θ1 (true plant), and
    the memory that supplies the true plant's leakage flow at rest (PI: Σe = u*/K_I;
    ABC: θ̂5 from the leakage balance when γ5 > 0, θ̂2, θ̂4 nominal; RASMC: Υ̂ along
    (εiκi) with Σκi Υ̂i holding P_L).  Used by the per-gain path too."""
    t, nm = np.atleast_2d(true), np.asarray(nominal, dtype=float)
    g = np.atleast_2d(gains)
    f0 = np.asarray(f0, dtype=float)
    zero = np.zeros_like(f0)
    with np.errstate(all="ignore"):
        x3 = f0 * t[:, TH3] / t[:, TH1]
        q_leak = t[:, TH5] * x3 / t[:, TH6]                     # true leakage flow at rest
        if kind == 0:
            drop = np.maximum(t[:, PS] - np.sign(q_leak) * x3, 0.0)   # valve pressure drop
            u_star = np.where(drop > 0, t[:, UMAX] * q_leak / (t[:, QR] * np.sqrt(drop / t[:, DPR])),
                              0.0)
            mem = [np.where(g[:, 1] > 0, u_star / g[:, 1], 0.0)]
        elif kind == 1:
            th5 = np.where((g[:, 5] > 0) & (x3 != 0.0), nm[TH6] * q_leak / x3, nm[TH5])
            mem = [zero + nm[TH2], zero + nm[TH4], th5]
        else:
            sigma, f, k0, k1, k2, k3 = laws.rasmc_surface.py_func(
                f0, zero, x3, zero, zero, f0, zero, zero, zero, g[:, 2], g[:, 3], g[:, 4], g[:, 5],
                nm[KF], nm[TH1], nm[TH2], nm[TH3], nm[TH4], nm[TH5], nm[TH6])
            w = -f - k0 * q_leak - g[:, 0] * sigma               # Σ κi Υ̂i that holds P_L
            b = [g[:, 6] * k1, g[:, 7] * k2, g[:, 8] * k3]
            kb = (k1 * b[0] + k2 * b[1]) + k3 * b[2]
            mem = [np.where(kb != 0.0, bi * (w / kb), 0.0) for bi in b]
    return np.column_stack([f0, zero, x3] + mem)


# ------------------------------------------------------------ subspaces as projectors


def jacobian_in_range(at: np.ndarray) -> np.ndarray:
    """(…) bool: every entry of the scaled Jacobian(s) finite and ≤ :data:`A_LIMIT`."""
    with np.errstate(invalid="ignore"):
        return np.all(np.abs(at) <= A_LIMIT, axis=(-2, -1))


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
        W, s, V = _jacobi_svd(np.ascontiguousarray(M.T))     # M = V diag(s) Uᵀ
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


@njit(parallel=True, cache=True, error_model="numpy")
def _newton_subspaces(at, tol, pn, pc, fro):
    """Per point: unobservable and controllable memory projectors, ‖A‖_F (≥ ‖A‖₂)."""
    for q in prange(at.shape[0]):
        a = np.ascontiguousarray(at[q])
        fro[q] = math.sqrt(np.sum(a * a))
        if pn.shape[1]:
            nmm = _norm2_one(np.ascontiguousarray(a[N_PLANT:, N_PLANT:]))
            pn[q] = _unobservable_one(a, tol, nmm)
            pc[q] = _controllable_one(a, tol, nmm)


@njit(parallel=True, cache=True, error_model="numpy")
def _minimal_kernel(at, tol, pn_in, pc_in, have, pq, reduced):
    """Per point: kept memory projector Π = Q Qᵀ and the minimal part in the reference's
    reduced coordinates (plant, Qᵀ·memory), zero-padded to n × n (the padding only adds
    zero eigenvalues).  The controllable part is searched in the (3 + k)-dimensional
    reduction by the kept basis Q1, as the reference does: on m × m projectors, round-off
    in the removed directions times a huge A_MP would add spurious ranks and spoil ρ.
    ``have``: ``pn_in``/``pc_in`` are this A's projectors already (Newton's last step)."""
    m = pq.shape[1]
    for q in prange(at.shape[0]):
        a = np.ascontiguousarray(at[q])
        if m == 0:
            reduced[q] = a
            continue
        if have[q]:
            pn1 = pn_in[q].copy()
        else:
            pn1 = _unobservable_one(a, tol, _norm2_one(np.ascontiguousarray(a[N_PLANT:, N_PLANT:])))
        if np.trace(pn1) < 0.5:                       # nothing unobservable: Q1 = I
            q1 = np.eye(m)
        else:
            q1 = _basis_of(np.eye(m) - pn1)
        if have[q] and np.trace(pn1) < 0.5:           # A itself: its controllable projector
            qk = _basis_of(pc_in[q])
        elif q1.shape[1] == 0:
            qk = q1
        else:
            a1 = _reduce_one(a, q1)
            pr = _controllable_one(a1, tol,
                                   _norm2_one(np.ascontiguousarray(a1[N_PLANT:, N_PLANT:])))
            qk = _mm(q1, _basis_of(pr))
        pq[q] = _mm(qk, np.ascontiguousarray(qk.T))
        red = _reduce_one(a, qk)
        reduced[q] = 0.0
        reduced[q, :red.shape[0], :red.shape[0]] = red


def _norm2(m: np.ndarray) -> np.ndarray:
    """‖·‖₂ of stacked matrices (LAPACK; only for the few points that need it)."""
    return np.linalg.svd(m, compute_uv=False)[:, 0]


def rank_of(proj: np.ndarray) -> np.ndarray:
    return np.rint(np.trace(proj, axis1=1, axis2=2)).astype(int)


# ------------------------------------------------------------ equilibria


def linearise_points(kind: int, gains: np.ndarray, nominal: np.ndarray, true: np.ndarray,
                     f0: np.ndarray, scale: np.ndarray, n_sub: int, tol: float = 1e-9,
                     max_iter: int = 30) -> dict[str, np.ndarray]:
    """Operating points and Jacobians of P points (the per-gain ``linearise``, stacked).

    ``gains`` (P, n_engine) with the relays dropped.  Returns arrays ``state`` (P, n),
    ``A`` (P, n, n, SI units), ``residual``, ``converged``, ``in_range`` (scaled A finite
    and ≤ A_LIMIT), ``iterations``.  At most ``max_iter`` Newton steps per point.
    """
    n_pts, n = scale.shape
    m = n - N_PLANT
    xi = initial_guess(kind, f0, true, nominal, gains)
    A = np.full((n_pts, n, n), np.nan)
    residual = np.full(n_pts, np.inf)
    converged = np.zeros(n_pts, dtype=bool)
    in_range = np.zeros(n_pts, dtype=bool)
    iterations = np.zeros(n_pts, dtype=int)
    active = np.arange(n_pts)
    eye = np.eye(n)
    pn_last, pc_last = np.full((n_pts, m, m), np.nan), np.full((n_pts, m, m), np.nan)
    have = np.zeros(n_pts, dtype=bool)    # projectors of the returned A known
    for _ in range(max_iter):
        if active.size == 0:
            break
        sc = scale[active]
        nxt, a, _ = map_and_jacobian(kind, xi[active], f0[active], gains[active], nominal,
                                     true[active], n_sub, sc)
        A[active] = a
        iterations[active] += 1
        with np.errstate(all="ignore"):
            at = a / sc[:, :, None] * sc[:, None, :]
            r = (nxt - xi[active]) / sc
        ok = jacobian_in_range(at)
        in_range[active] = ok
        go = active[ok]                    # the others stop: residual inf, not converged
        at, r, sc = at[ok], r[ok], sc[ok]
        jm = at - eye
        cols = np.broadcast_to(eye, at.shape).copy()
        pn, pc = np.empty((len(at), m, m)), np.empty((len(at), m, m))
        fro = np.empty(len(at))
        _newton_subspaces(np.ascontiguousarray(at), tol, pn, pc, fro)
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
            step = -np.einsum("pij,pj->pi", np.linalg.pinv(jm[j] @ cols[j], rcond=1e-12), r[j])
            xi[go[j]] += sc[j] * step
        active = go[step_rows]
    if active.size:                        # iteration cap reached: A at the last iterate
        sc = scale[active]
        _, a, _ = map_and_jacobian(kind, xi[active], f0[active], gains[active], nominal,
                                   true[active], n_sub, sc)
        A[active] = a
        have[active] = False
        with np.errstate(all="ignore"):
            in_range[active] = jacobian_in_range(a / sc[:, :, None] * sc[:, None, :])
    return dict(state=xi, A=A, residual=residual, converged=converged, in_range=in_range,
                iterations=iterations, unobservable=pn_last, controllable=pc_last, have=have)


def minimal_radii(at: np.ndarray, tol: float = 1e-9, full: bool = True,
                  known: dict | None = None) -> dict[str, np.ndarray]:
    """Spectral radii of the minimal part and (``full``) of the whole scaled A (P points,
    all in range), the number of removed neutral modes and the kept memory projector.
    ``known``: ``unobservable``, ``controllable`` projectors and ``have`` flags of these
    A from :func:`linearise_points` (reused where ``have``)."""
    n_pts, n, _ = at.shape
    m = n - N_PLANT
    at = np.ascontiguousarray(at)
    rho_full = (np.max(np.abs(np.linalg.eigvals(at)), axis=1) if full and n_pts
                else np.full(n_pts, np.nan))
    pq = np.zeros((n_pts, m, m))
    reduced = np.empty_like(at)
    if known is None:
        known = dict(unobservable=pq, controllable=pq, have=np.zeros(n_pts, dtype=bool))
    _minimal_kernel(at, tol, np.ascontiguousarray(known["unobservable"]),
                    np.ascontiguousarray(known["controllable"]),
                    np.ascontiguousarray(known["have"]), pq, reduced)
    rho = np.max(np.abs(np.linalg.eigvals(reduced)), axis=1) if n_pts else np.zeros(0)
    return dict(rho=rho, rho_full=rho_full, neutral=m - rank_of(pq), projector=pq)
