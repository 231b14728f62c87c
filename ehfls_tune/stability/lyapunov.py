"""Common quadratic Lyapunov function of a set of scaled Jacobians (LMI, cvxpy + Clarabel).

P with I ⪯ P ⪯ t·I (t ≤ 1e9, minimised) and A_iᵀ P A_i ⪯ ρ² P for all points (cvxpy +
Clarabel, one P per group of points that share the same minimal memory subspace — usually
one group; ABC with γ5 > 0 has two, because θ̂5 decouples at F0 = 0), with 1 − ρ bisected on
a log scale from the spectral bound.  ``rho_lmi`` is the ρ *verified* in numpy for the
returned P (max_i √λ_max(L⁻¹ A_iᵀPA_i L⁻ᵀ), P = LLᵀ), not the solver's value;
``lmi_certified`` ⇔ verified ρ < 1 for every group.  It is reported separately from
``certified`` because it is much more conservative: it would also hold if the plant jumped
between the vertices and operating points at every sample, and lightly damped loops (a PI
that leaves the ≈ 50 Hz hydraulic–mechanical resonance to the plant's own damping) are
stable at every vertex without having a common P.  The LMI is solved in the physically
scaled coordinates after an additional diagonal (Osborne) balancing of Σ|A_i|.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

__all__ = ["solve_common_lyapunov", "balance"]


def solve_common_lyapunov(
    mats: list[np.ndarray], rho_lo: float, rho: float | None, cond_max: float = 1e9, max_solves: int = 10
) -> tuple[float | None, str, float, int]:
    """Common P for ``mats`` (already balanced).  Returns (verified ρ or None, status,
    time [s], solves).  ``rho`` given: one test at that ρ; else bisection of 1 − ρ
    (log scale) between the spectral bound ``rho_lo`` and 1."""
    import cvxpy as cp

    n = mats[0].shape[0]
    P = cp.Variable((n, n), symmetric=True)
    t = cp.Variable()
    r2 = cp.Parameter(nonneg=True)
    cons = [P >> np.eye(n), t * np.eye(n) - P >> 0, t <= cond_max]
    for a in mats:
        m = r2 * P - a.T @ P @ a
        cons.append(0.5 * (m + m.T) >> 0)
    prob = cp.Problem(cp.Minimize(t), cons)
    elapsed, solves = 0.0, 0
    best: float | None = None
    last = "unsolved"

    def attempt(r: float) -> float | None:
        nonlocal elapsed, solves, last
        r2.value = r * r
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                prob.solve(solver=cp.CLARABEL)
            last = str(prob.status)
        except (cp.error.SolverError, ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
            last = f"solver_error: {type(exc).__name__}"
        elapsed += time.perf_counter() - t0
        solves += 1
        if P.value is None or last not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            return None
        return _verified_rho(0.5 * (P.value + P.value.T), mats)

    if rho is not None:
        best = attempt(rho)
        return best, last, elapsed, solves
    gap_hi = 1.0 - rho_lo  # ρ = rho_lo: the most one can hope for
    gap_fail = gap_hi * 1.0000001  # smallest gap known infeasible (none yet)
    gap = 0.5 * gap_hi
    gap_ok = None
    while solves < max_solves:
        got = attempt(1.0 - gap)
        if got is not None and got < 1.0:
            best = got if best is None else min(best, got)
            gap_ok = max(gap, 1.0 - got)
            if gap_fail / gap_ok < 1.05:
                break
            gap = math.sqrt(gap_ok * gap_fail)
        else:
            gap_fail = gap
            if gap_ok is None:
                gap = gap * 0.05
                if gap < 1e-9 * gap_hi:
                    break
            else:
                gap = math.sqrt(gap_ok * gap_fail)
                if gap_fail / gap_ok < 1.05:
                    break
    status = "optimal" if best is not None else last
    return best, status, elapsed, solves


def _verified_rho(P: np.ndarray, mats: list[np.ndarray]) -> float | None:
    """max_i √λ_max(L⁻¹ A_iᵀ P A_i L⁻ᵀ), P = L Lᵀ — exact contraction rate of V = ξᵀPξ."""
    try:
        L = np.linalg.cholesky(P)
    except np.linalg.LinAlgError:
        return None
    Li = np.linalg.inv(L)
    worst = 0.0
    for a in mats:
        m = Li @ a.T @ P @ a @ Li.T
        worst = max(worst, float(np.linalg.eigvalsh(0.5 * (m + m.T))[-1]))
    return math.sqrt(max(worst, 0.0))


def balance(mats: list[np.ndarray]) -> list[np.ndarray]:
    from scipy.linalg import matrix_balance

    _, (s, _) = matrix_balance(sum(np.abs(a) for a in mats), permute=False, separate=True)
    return [a / s[:, None] * s[None, :] for a in mats]
