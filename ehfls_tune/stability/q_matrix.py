"""RASMC stability matrix Q (docs/model.md §5, paper eq. 49) and its margin.

For the RASMC gains h, c1, c2, k̄1, k̄2 (all ≥ 0)::

    Q = [[h k̄1² + c1,      h k̄1 k̄2 − 1/2,  h k̄1       ],
         [h k̄1 k̄2 − 1/2,   h k̄2² + c2,     h k̄2 − 1/2 ],
         [h k̄1,            h k̄2 − 1/2,     h          ]]

The design is admissible only where Q ≻ 0 (paper eq. 51); the margin is λ_min(Q).

Units
-----
Gains are in the paper's units (SI: N, s), the same as the controller
(docs/model.md §3.3): h, c1, c2, k̄2 in 1/s and k̄1 in 1/s². Q mixes them with the
dimensionless 1/2 of the paper's derivation, so Q — and therefore the margin —
is expressed in the units of the paper's Lyapunov function (eq. 53–59) and is
only meaningful for gains given in those units. The margin is *not* invariant
under a change of units or under any rescaling of the state, so compare margins
only between designs, not against an absolute physical threshold.

Two ways to get the margin
--------------------------
* :func:`q_margin` — vectorised ``np.linalg.eigvalsh`` over a whole batch (the
  tuning hot path).
* :func:`q_margin_lmi` — one gain set, the LMI ``max t s.t. Q − t I ⪰ 0`` solved
  with cvxpy + Clarabel, returning a :class:`QCertificate`. By default the LMI
  is solved in the exactly equivalent congruent form Q' − t TᵀT ⪰ 0 (see
  there), because the direct form cannot resolve λ_min ≪ tol·max|Q_ij|.

Accuracy note: Q is typically very badly conditioned (for the paper gains
λ_min/‖Q‖ ≈ 2e-12), because Q ≈ h u uᵀ with u = (k̄1, k̄2, 1). Its
*positive-definiteness* is nevertheless well conditioned:
:func:`positive_definite_sylvester` decides it through an exact unimodular
congruence without forming Q.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "q_matrix",
    "q_margin",
    "positive_definite",
    "positive_definite_sylvester",
    "QCertificate",
    "q_margin_lmi",
]

_GAIN_NAMES = ("h", "c1", "c2", "k1_bar", "k2_bar")

#: cvxpy status of a converged solve (QCertificate.status keeps cvxpy's strings verbatim)
_OPTIMAL = "optimal"


def _validated(values: tuple[ArrayLike, ...]) -> list[NDArray[np.float64]]:
    """Gains as float arrays; ValueError naming the first non-finite or negative gain."""
    out = []
    for name, value in zip(_GAIN_NAMES, values):
        try:
            arr = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"gain {name}={value!r} is not a real number") from exc
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"gain {name} must be finite; got {value!r}")
        if np.any(arr < 0.0):
            raise ValueError(f"gain {name} must be >= 0; got {value!r}")
        out.append(arr)
    return out


def q_matrix(h: ArrayLike, c1: ArrayLike, c2: ArrayLike,
             k1_bar: ArrayLike, k2_bar: ArrayLike) -> NDArray[np.float64]:
    """RASMC stability matrix Q (docs/model.md §5), broadcast over batches.

    Parameters
    ----------
    h, c1, c2 : array_like
        Reaching gain h [1/s] and surface gains c1, c2 [1/s]; finite, ≥ 0.
    k1_bar, k2_bar : array_like
        Sliding-variable gains k̄1 [1/s²] and k̄2 [1/s]; finite, ≥ 0.
        All five inputs are broadcast against each other.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        Symmetric Q for every broadcast gain set, in the units of the paper's
        Lyapunov function; ``...`` is the broadcast shape of the inputs.

    Raises
    ------
    ValueError
        If a gain is non-finite or negative (the message names the gain), or
        the shapes do not broadcast.
    """
    h, c1, c2, k1, k2 = np.broadcast_arrays(*_validated((h, c1, c2, k1_bar, k2_bar)))
    q = np.empty(h.shape + (3, 3), dtype=np.float64)
    hk1 = h * k1
    hk2 = h * k2
    q[..., 0, 0] = hk1 * k1 + c1
    q[..., 1, 1] = hk2 * k2 + c2
    q[..., 2, 2] = h
    q[..., 0, 1] = q[..., 1, 0] = hk1 * k2 - 0.5
    q[..., 0, 2] = q[..., 2, 0] = hk1
    q[..., 1, 2] = q[..., 2, 1] = hk2 - 0.5
    return q


def q_margin(h: ArrayLike, c1: ArrayLike, c2: ArrayLike,
             k1_bar: ArrayLike, k2_bar: ArrayLike) -> NDArray[np.float64]:
    """Stability margin λ_min(Q), vectorised over a batch of gain sets.

    One ``np.linalg.eigvalsh`` call on the stacked (..., 3, 3) batch; no Python
    loop over candidates. Q is not rescaled: λ_min is not invariant under a
    (diagonal) congruence, so the eigenvalues are those of Q itself.

    Parameters
    ----------
    h, c1, c2, k1_bar, k2_bar : array_like
        RASMC gains as in :func:`q_matrix` (broadcast; finite, ≥ 0).

    Returns
    -------
    numpy.ndarray, shape (...)
        λ_min(Q) in the units of the paper's Lyapunov function; > 0 iff Q ≻ 0.

    Notes
    -----
    Absolute accuracy is about eps·‖Q‖ (eps = 2.2e-16; ‖Q‖ ≈ h·(k̄1² + k̄2² + 1)
    can reach ~1e11 in the tuning ranges), so relative accuracy on λ_min is
    about eps·cond(Q) — e.g. ~1e-10 for cond(Q) = 1e6. Q is usually very
    ill-conditioned (paper gains: cond ≈ 4.5e11), but in practice LAPACK does
    much better than the bound on this graded matrix: for the paper gains the
    result agrees with an exact-rational root of det(Q − λI) to 1.2e-11
    relative, and on 1000 log-uniform random gain sets its sign agrees with an
    exact-rational Sylvester test on all of them. Margins below ~eps·‖Q‖ should
    nevertheless be treated as zero; use a ``delta`` in
    :func:`positive_definite`.
    """
    return np.linalg.eigvalsh(q_matrix(h, c1, c2, k1_bar, k2_bar))[..., 0]


def positive_definite(h: ArrayLike, c1: ArrayLike, c2: ArrayLike,
                      k1_bar: ArrayLike, k2_bar: ArrayLike,
                      delta: float = 0.0) -> NDArray[np.bool_]:
    """Admissibility mask ``λ_min(Q) > delta`` over a batch (eigvalsh path).

    Parameters
    ----------
    h, c1, c2, k1_bar, k2_bar : array_like
        RASMC gains as in :func:`q_matrix` (broadcast; finite, ≥ 0).
    delta : float, optional
        Required margin, in the units of the paper's Lyapunov function
        (default 0: plain Q ≻ 0).

    Returns
    -------
    numpy.ndarray of bool, shape (...)
    """
    return q_margin(h, c1, c2, k1_bar, k2_bar) > delta


def positive_definite_sylvester(h: ArrayLike, c1: ArrayLike, c2: ArrayLike,
                                k1_bar: ArrayLike, k2_bar: ArrayLike) -> NDArray[np.bool_]:
    """Q ≻ 0 decided in closed form, without forming the ill-conditioned Q.

    With T = [[1, 0, 0], [0, 1, 0], [−k̄1, −k̄2, 1]] (det T = 1),
    Tᵀ Q T = [[c1, (k̄1 − 1)/2, 0], [(k̄1 − 1)/2, c2 + k̄2, −1/2], [0, −1/2, h]],
    so by Sylvester's criterion Q ≻ 0 iff

        c1 > 0,   m2 = c1 (c2 + k̄2) − (k̄1 − 1)²/4 > 0,   h·m2 − c1/4 > 0.

    The congruence preserves definiteness (not eigenvalues, so this gives no
    margin). The formulas involve no large cancelling terms, so the decision is
    reliable even where λ_min(Q)/‖Q‖ is near machine precision.

    Parameters
    ----------
    h, c1, c2, k1_bar, k2_bar : array_like
        RASMC gains as in :func:`q_matrix` (broadcast; finite, ≥ 0).

    Returns
    -------
    numpy.ndarray of bool, shape (...)
    """
    h, c1, c2, k1, k2 = np.broadcast_arrays(*_validated((h, c1, c2, k1_bar, k2_bar)))
    m2 = c1 * (c2 + k2) - 0.25 * (k1 - 1.0) ** 2
    return (c1 > 0.0) & (m2 > 0.0) & (h * m2 - 0.25 * c1 > 0.0)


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


def _congruent_pair(h: float, c1: float, c2: float, k1: float, k2: float
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(Q', B) = (Tᵀ Q T, Tᵀ T) with T = [[1,0,0],[0,1,0],[−k̄1,−k̄2,1]] (det T = 1).

    Q' is formed from the gains directly (no cancellation):
    Q' = [[c1, (k̄1 − 1)/2, 0], [(k̄1 − 1)/2, c2 + k̄2, −1/2], [0, −1/2, h]].
    """
    qp = np.array([[c1, 0.5 * (k1 - 1.0), 0.0],
                   [0.5 * (k1 - 1.0), c2 + k2, -0.5],
                   [0.0, -0.5, h]])
    b = np.array([[1.0 + k1 * k1, k1 * k2, -k1],
                  [k1 * k2, 1.0 + k2 * k2, -k2],
                  [-k1, -k2, 1.0]])
    return qp, b


def _rayleigh_q(h: float, c1: float, c2: float, k1: float, k2: float,
                v: NDArray[np.float64]) -> float:
    """vᵀQv / vᵀv in structured form (Q's large entries never formed).

    vᵀQv = h (k̄1 v1 + k̄2 v2 + v3)² + c1 v1² + c2 v2² − v1 v2 − v2 v3.
    """
    v1, v2, v3 = (float(x) for x in v)
    w = k1 * v1 + k2 * v2 + v3
    num = h * w * w + c1 * v1 * v1 + c2 * v2 * v2 - v1 * v2 - v2 * v3
    return num / (v1 * v1 + v2 * v2 + v3 * v3)


def _rayleigh_congruent(h: float, c1: float, c2: float, k1: float, k2: float,
                        x: NDArray[np.float64]) -> float:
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


def _inverse_iteration(pencil: NDArray[np.float64], rhs_matrix: NDArray[np.float64],
                       x: NDArray[np.float64], steps: int) -> NDArray[np.float64]:
    """x ← (pencil)⁻¹ · rhs_matrix · x, normalised, ``steps`` times (stops on breakdown)."""
    for _ in range(steps):
        try:
            y = np.linalg.solve(pencil, rhs_matrix @ x)
        except np.linalg.LinAlgError:     # shift is (numerically) an exact eigenvalue
            break
        ny = float(np.linalg.norm(y))
        if not math.isfinite(ny) or ny == 0.0:
            break
        x = y / ny
    return x


def q_margin_lmi(h: float, c1: float, c2: float, k1_bar: float, k2_bar: float, *,
                 tol: float = 1e-10, retries: int = 3,
                 formulation: Literal["congruent", "direct"] = "congruent",
                 polish: bool = True, polish_rtol: float = 1e-2) -> QCertificate:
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

    Achieved accuracy (congruent, tol = 1e-10; tests/test_q_matrix.py: 1000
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
    vals = _validated((h, c1, c2, k1_bar, k2_bar))
    for name, arr in zip(_GAIN_NAMES, vals):
        if arr.size != 1:
            raise ValueError(f"gain {name} must be a scalar for q_margin_lmi; "
                             f"got shape {arr.shape} (use q_margin for batches)")
    gains = tuple(float(arr.reshape(())) for arr in vals)

    if formulation == "congruent":
        qp, b = _congruent_pair(*gains)
        s_q, s_b = float(np.max(np.abs(qp))), float(np.max(np.abs(b)))  # ≥ 1/2, ≥ 1
        lhs, rhs = qp / s_q, b / s_b
        scale = s_q / s_b
    else:
        q = q_matrix(*gains)
        s = float(np.max(np.abs(q)))                                     # ≥ 1/2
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
                problem.solve(solver=cp.CLARABEL, tol_gap_abs=cur_tol, tol_gap_rel=cur_tol,
                              tol_feas=cur_tol, max_iter=200)
            status = str(problem.status)
        except (cp.error.SolverError, ArithmeticError, ValueError,
                np.linalg.LinAlgError) as exc:
            status = f"solver_error: {type(exc).__name__}: {exc}"
        elapsed += time.perf_counter() - t0
        if status == _OPTIMAL:
            break

    t_val = t.value if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) else None
    if t_val is None or not math.isfinite(float(t_val)):
        return QCertificate(margin=math.nan, positive_definite=False, solver="CLARABEL",
                            status=status, solve_time_s=elapsed, scale=scale,
                            lmi_margin=math.nan, tol=cur_tol)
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
    return QCertificate(margin=float(margin), positive_definite=bool(pd), solver="CLARABEL",
                        status=status, solve_time_s=elapsed, scale=scale,
                        lmi_margin=raw, tol=cur_tol)
