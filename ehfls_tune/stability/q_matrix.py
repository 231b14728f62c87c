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
* :func:`~ehfls_tune.stability.q_lmi.q_margin_lmi` — one gain set, the LMI ``max t s.t. Q − t I ⪰ 0`` solved
  with cvxpy + Clarabel, returning a :class:`~ehfls_tune.stability.q_lmi.QCertificate`. By default the LMI
  is solved in the exactly equivalent congruent form Q' − t TᵀT ⪰ 0 (see
  there), because the direct form cannot resolve λ_min ≪ tol·max|Q_ij|.

Accuracy note: Q is typically very badly conditioned (for the paper gains
λ_min/‖Q‖ ≈ 2e-12), because Q ≈ h u uᵀ with u = (k̄1, k̄2, 1). Its
*positive-definiteness* is nevertheless well conditioned:
:func:`positive_definite_sylvester` decides it through an exact unimodular
congruence without forming Q.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "q_matrix",
    "q_margin",
    "positive_definite",
    "positive_definite_sylvester",
]

GAIN_NAMES = ("h", "c1", "c2", "k1_bar", "k2_bar")


def validated_gains(values: tuple[ArrayLike, ...]) -> list[NDArray[np.float64]]:
    """Gains as float arrays; ValueError naming the first non-finite or negative gain."""
    out = []
    for name, value in zip(GAIN_NAMES, values):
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


def q_matrix(
    h: ArrayLike, c1: ArrayLike, c2: ArrayLike, k1_bar: ArrayLike, k2_bar: ArrayLike
) -> NDArray[np.float64]:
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
    h, c1, c2, k1, k2 = np.broadcast_arrays(*validated_gains((h, c1, c2, k1_bar, k2_bar)))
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


def q_margin(
    h: ArrayLike, c1: ArrayLike, c2: ArrayLike, k1_bar: ArrayLike, k2_bar: ArrayLike
) -> NDArray[np.float64]:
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


def positive_definite(
    h: ArrayLike, c1: ArrayLike, c2: ArrayLike, k1_bar: ArrayLike, k2_bar: ArrayLike, delta: float = 0.0
) -> NDArray[np.bool_]:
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


def positive_definite_sylvester(
    h: ArrayLike, c1: ArrayLike, c2: ArrayLike, k1_bar: ArrayLike, k2_bar: ArrayLike
) -> NDArray[np.bool_]:
    """Q ≻ 0 decided in closed form, without forming the ill-conditioned Q.

    With T = [[1, 0, 0], [0, 1, 0], [−k̄1, −k̄2, 1]] (det T = 1),
    Tᵀ Q T = [[c1, (k̄1 − 1)/2, 0], [(k̄1 − 1)/2, c2 + k̄2, −1/2], [0, −1/2, h]],
    so by Sylvester's criterion Q ≻ 0 iff

        c1 > 0,   m2 = c1 (c2 + k̄2) − (k̄1 − 1)²/4 > 0,   h·m2 − c1/4 > 0.

    The congruence preserves definiteness (not eigenvalues, so this gives no
    margin). The formulas involve no large cancelling terms, so the decision is
    reliable even where λ_min(Q)/‖Q‖ is near machine precision.  Gains and result as
    for :func:`positive_definite` (without ``delta``).
    """
    h, c1, c2, k1, k2 = np.broadcast_arrays(*validated_gains((h, c1, c2, k1_bar, k2_bar)))
    m2 = c1 * (c2 + k2) - 0.25 * (k1 - 1.0) ** 2
    return (c1 > 0.0) & (m2 > 0.0) & (h * m2 - 0.25 * c1 > 0.0)
