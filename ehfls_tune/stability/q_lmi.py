"""LMI margin of the RASMC matrix Q: ``max t s.t. Q − t I ⪰ 0`` (cvxpy + Clarabel).

One gain set at a time (:func:`q_margin_lmi` → :class:`QCertificate`); the batched
eigenvalue margin and Q itself are in :mod:`ehfls_tune.stability.q_matrix`.  By default
the LMI is solved in the exactly equivalent congruent form Q' − t TᵀT ⪰ 0 (see
:func:`q_margin_lmi`), because the direct form cannot resolve λ_min ≪ tol·max|Q_ij|.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .q_matrix import GAIN_NAMES, q_matrix, validated_gains

__all__ = ["QCertificate", "q_margin_lmi"]

#: cvxpy status of a converged solve (QCertificate.status keeps cvxpy's strings verbatim)
_OPTIMAL = "optimal"


@dataclass(frozen=True)
class QCertificate:
    """Result of the LMI margin computation :func:`q_margin_lmi` for one gain set.

    Attributes
    ----------
    margin : float
        λ_min(Q) from the LMI, polished (see :func:`q_margin_lmi`), in the units
        of the paper's Lyapunov function; NaN if the solver returned no point.
    positive_definite : bool
        True only if the final solve is ``optimal``, the polish is consistent
        with it and ``margin > 0`` (``"direct"`` formulation: additionally the
        raw LMI optimum must exceed 10·tol·scale).
    solver : str
        Solver name (``"CLARABEL"``).
    status : str
        cvxpy status of the final attempt (``"optimal"``, ``"optimal_inaccurate"``,
        ``"infeasible"``, …), ``"solver_error: …"`` if the solver raised, or
        ``"polish_mismatch"`` if the polished value disagrees with the LMI optimum.
    solve_time_s : float
        Wall-clock time of all solve attempts including cvxpy canonicalisation [s].
    scale : float
        Factor from the scaled LMI variable to the margin, t = scale·t'
        (``"direct"``: s = max |Q_ij|; ``"congruent"``: s_Q'/s_B); same units
        as ``margin``.
    lmi_margin : float
        Raw LMI optimum scale·t' before polishing; NaN if none.
    tol : float
        Clarabel tolerance (tol_gap_abs = tol_gap_rel = tol_feas) of the final attempt,
        on the scaled problem.
    """

    margin: float
    positive_definite: bool
    solver: str
    status: str
    solve_time_s: float
    scale: float
    lmi_margin: float = math.nan
    tol: float = math.nan


def _congruent_pair(
    h: float, c1: float, c2: float, k1: float, k2: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(Q', B) = (Tᵀ Q T, Tᵀ T) with T = [[1,0,0],[0,1,0],[−k̄1,−k̄2,1]] (det T = 1).

    Q' is formed from the gains directly (no cancellation):
    Q' = [[c1, (k̄1 − 1)/2, 0], [(k̄1 − 1)/2, c2 + k̄2, −1/2], [0, −1/2, h]].
    """
    qp = np.array([[c1, 0.5 * (k1 - 1.0), 0.0], [0.5 * (k1 - 1.0), c2 + k2, -0.5], [0.0, -0.5, h]])
    b = np.array([[1.0 + k1 * k1, k1 * k2, -k1], [k1 * k2, 1.0 + k2 * k2, -k2], [-k1, -k2, 1.0]])
    return qp, b


def _rayleigh_q(h: float, c1: float, c2: float, k1: float, k2: float, v: NDArray[np.float64]) -> float:
    """vᵀQv / vᵀv in structured form (Q's large entries never formed).

    vᵀQv = h (k̄1 v1 + k̄2 v2 + v3)² + c1 v1² + c2 v2² − v1 v2 − v2 v3.
    """
    v1, v2, v3 = (float(x) for x in v)
    w = k1 * v1 + k2 * v2 + v3
    num = h * w * w + c1 * v1 * v1 + c2 * v2 * v2 - v1 * v2 - v2 * v3
    return num / (v1 * v1 + v2 * v2 + v3 * v3)


def _rayleigh_congruent(
    h: float, c1: float, c2: float, k1: float, k2: float, x: NDArray[np.float64]
) -> float:
    """xᵀQ'x / xᵀBx = vᵀQv / vᵀv for v = T x, in structured form.

    xᵀQ'x = h x3² + c1 x1² + (c2 + k̄2) x2² + (k̄1 − 1) x1 x2 − x2 x3 and
    xᵀBx = x1² + x2² + (x3 − k̄1 x1 − k̄2 x2)².
    """
    x1, x2, x3 = (float(z) for z in x)
    num = h * x3 * x3 + c1 * x1 * x1 + (c2 + k2) * x2 * x2 + (k1 - 1.0) * x1 * x2 - x2 * x3
    v3 = x3 - k1 * x1 - k2 * x2
    return num / (x1 * x1 + x2 * x2 + v3 * v3)


def _dual_vector(z: NDArray[np.float64] | None) -> NDArray[np.float64] | None:
    """Dominant eigenvector of the LMI dual matrix (≈ the λ_min direction), or None."""
    if z is None:
        return None
    z = np.asarray(z, dtype=np.float64)
    if z.shape != (3, 3) or not np.all(np.isfinite(z)):
        return None
    return np.linalg.eigh(0.5 * (z + z.T))[1][:, -1]


def _inverse_iteration(
    pencil: NDArray[np.float64], rhs_matrix: NDArray[np.float64], x: NDArray[np.float64], steps: int
) -> NDArray[np.float64]:
    """x ← (pencil)⁻¹ · rhs_matrix · x, normalised, ``steps`` times (stops on breakdown)."""
    for _ in range(steps):
        try:
            y = np.linalg.solve(pencil, rhs_matrix @ x)
        except np.linalg.LinAlgError:  # shift is (numerically) an exact eigenvalue
            break
        ny = float(np.linalg.norm(y))
        if not math.isfinite(ny) or ny == 0.0:
            break
        x = y / ny
    return x


def q_margin_lmi(
    h: float,
    c1: float,
    c2: float,
    k1_bar: float,
    k2_bar: float,
    *,
    tol: float = 1e-10,
    retries: int = 3,
    formulation: Literal["congruent", "direct"] = "congruent",
    polish: bool = True,
    polish_rtol: float = 1e-2,
) -> QCertificate:
    """Margin λ_min(Q) for one gain set from the LMI ``max t s.t. Q − t I ⪰ 0``.

    Formulations
    ------------
    ``"congruent"`` (default)
        The constraint is multiplied out by the unimodular T of
        :func:`positive_definite_sylvester`: Q − tI ⪰ 0 ⇔ Tᵀ(Q − tI)T ⪰ 0 ⇔
        Q' − t B ⪰ 0 with Q' = TᵀQT (formed from the gains without cancellation;
        usually far better conditioned than Q) and
        B = TᵀT. This is the *same* LMI (congruence of the whole constraint
        preserves ⪰ for every t, so the optimum is still exactly λ_min(Q); Q
        itself is not rescaled). Solved as Q'/s_Q' − τ B/s_B ⪰ 0 with s = max
        |entries|, t = τ·s_Q'/s_B; ``scale`` = s_Q'/s_B.
    ``"direct"``
        The LMI as written, on Q/s with s = max |Q_ij|; ``scale`` = s. Its
        absolute accuracy is only ~tol·s, which for typical gains is far larger
        than λ_min (paper gains: λ_min/s ≈ 3e-12, raw LMI value 40 % off), so
        ``positive_definite`` is then granted only when the raw LMI optimum
        exceeds 10·tol·s (certified lower bound; the paper gains fail this).

    Both use Clarabel with ``tol_gap_abs = tol_gap_rel = tol_feas = tol``; if
    the status is not ``optimal`` the solve is retried with the tolerance
    loosened ×10, up to ``retries`` times (≈2 % of random gain sets need a
    retry, almost all strongly indefinite ones; ~1 in 3000 still ends
    ``optimal_inaccurate``).

    Polish (``polish=True``): the reported margin is the Rayleigh quotient of the
    dual certificate's dominant eigenvector, evaluated in structured form
    (without forming Q's large entries); in the congruent form the vector is
    first refined by two steps of generalised inverse iteration on
    (Q' − t B) x = B x at the LMI optimum. If the polished value differs from
    the raw LMI optimum by more than ``polish_rtol`` relative (plus 10·tol·scale)
    the status becomes ``"polish_mismatch"`` and the design is not certified.

    Achieved accuracy (congruent, tol = 1e-10; tests/stability/test_q_matrix.py: 1000
    seeded log-uniform gain sets h ∈ [1e-2, 1e3], c1, c2 ∈ [1, 1e5],
    k̄1, k̄2 ∈ [1e-1, 1e4]; 3 seeds tried): the sign of the margin agrees with
    ``eigvalsh`` and with an exact-rational Sylvester test on every set, both
    raw and polished, and no indefinite Q is ever certified; on the sets with
    cond(Q) < 1e6 the polished value agrees with ``eigvalsh`` to ≤ 2e-10
    relative (eigvalsh's own eps·cond(Q) limit), ≤ 3e-6 on all sets; the raw
    LMI value is within ~2e-5 relative on cond(Q) < 1e6 (≤ 6e-4 on all, ~1e-11
    median). Paper gains: polished margin equals the exact-rational λ_min to
    ~1e-15 relative. One call ≈ 4 ms (first call in a process ≈ 15 ms).

    Parameters
    ----------
    h, c1, c2, k1_bar, k2_bar : float
        One RASMC gain set (scalars; finite, ≥ 0); units as in :func:`q_matrix`.
    tol : float, optional
        Clarabel tolerance on the scaled problem (default 1e-10).
    retries : int, optional
        Retries with a 10× looser tolerance when the status is not ``optimal``.
    formulation : {"congruent", "direct"}, optional
        See above.
    polish : bool, optional
        Report the polished value (default) instead of the raw LMI optimum.
    polish_rtol : float, optional
        Allowed relative |polished − raw| before ``"polish_mismatch"``.

    Returns
    -------
    QCertificate
        ``margin`` in the units of the paper's Lyapunov function. Never raises
        for finite non-negative inputs: solver failures give
        ``positive_definite=False`` and the status string.

    Raises
    ------
    ValueError
        If a gain is non-finite, negative or not a scalar (message names it), or
        ``formulation`` is unknown.
    """
    import cvxpy as cp

    if formulation not in ("congruent", "direct"):
        raise ValueError(f"formulation must be 'congruent' or 'direct'; got {formulation!r}")
    vals = validated_gains((h, c1, c2, k1_bar, k2_bar))
    for name, arr in zip(GAIN_NAMES, vals):
        if arr.size != 1:
            raise ValueError(
                f"gain {name} must be a scalar for q_margin_lmi; "
                f"got shape {arr.shape} (use q_margin for batches)"
            )
    gains = tuple(float(arr.reshape(())) for arr in vals)

    if formulation == "congruent":
        qp, b = _congruent_pair(*gains)
        s_q, s_b = float(np.max(np.abs(qp))), float(np.max(np.abs(b)))  # ≥ 1/2, ≥ 1
        lhs, rhs = qp / s_q, b / s_b
        scale = s_q / s_b
    else:
        q = q_matrix(*gains)
        s = float(np.max(np.abs(q)))  # ≥ 1/2
        lhs, rhs = q / s, np.eye(3)
        scale = s

    t = cp.Variable()
    constraint = lhs - t * rhs >> 0
    problem = cp.Problem(cp.Maximize(t), [constraint])

    status = "unsolved"
    cur_tol = float(tol)
    elapsed = 0.0
    for attempt in range(int(retries) + 1):
        if attempt:
            cur_tol *= 10.0
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                # "Solution may be inaccurate": reported through the status instead
                warnings.simplefilter("ignore", UserWarning)
                problem.solve(
                    solver=cp.CLARABEL,
                    tol_gap_abs=cur_tol,
                    tol_gap_rel=cur_tol,
                    tol_feas=cur_tol,
                    max_iter=200,
                )
            status = str(problem.status)
        except (cp.error.SolverError, ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
            status = f"solver_error: {type(exc).__name__}: {exc}"
        elapsed += time.perf_counter() - t0
        if status == _OPTIMAL:
            break

    t_val = t.value if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) else None
    if t_val is None or not math.isfinite(float(t_val)):
        return QCertificate(
            margin=math.nan,
            positive_definite=False,
            solver="CLARABEL",
            status=status,
            solve_time_s=elapsed,
            scale=scale,
            lmi_margin=math.nan,
            tol=cur_tol,
        )
    tau = float(t_val)
    raw = scale * tau

    margin = raw
    if polish:
        x = _dual_vector(constraint.dual_value)
        if x is not None:
            if formulation == "congruent":
                x = _inverse_iteration(lhs - tau * rhs, rhs, x, steps=2)
                polished = _rayleigh_congruent(*gains, x)
            else:
                polished = _rayleigh_q(*gains, x)
            if math.isfinite(polished):
                margin = polished
                allowed = polish_rtol * max(abs(raw), abs(polished)) + 10.0 * cur_tol * scale
                if status == _OPTIMAL and abs(polished - raw) > allowed:
                    status = "polish_mismatch"

    if formulation == "congruent":
        pd = status == _OPTIMAL and margin > 0.0
    else:
        pd = status == _OPTIMAL and margin > 0.0 and raw > 10.0 * cur_tol * scale
    return QCertificate(
        margin=float(margin),
        positive_definite=bool(pd),
        solver="CLARABEL",
        status=status,
        solve_time_s=elapsed,
        scale=scale,
        lmi_margin=raw,
        tol=cur_tol,
    )
