"""Minimal part of a linearised loop: memory modes the plant neither sees nor drives removed
(docs/model.md §5; Kalman decomposition of the memory subsystem).

Adaptive memories may not take part in the loop: RASMC's Υ̂i act only through
w = Σκi Υ̂i, so two directions (ker κᵀ, driven by σ but never fed back) are
*unobservable* — eigenvalue exactly 1; with all εi = 0 also w is constant
(*uncontrollable*): three.  ABC's θ̂2, θ̂4 multiply ẋ_p (0 at rest) and are driven by
products ẋ_p·z (0 at rest): neither observable nor controllable; θ̂5 is decoupled too
when P_L = 0 (F0 = 0) or γ5 = 0.  Such modes lie in invariant subspaces and cannot be
stabilised by the loop; they are removed by a Kalman decomposition of the *memory
subsystem* (A_MM, B = A_MP, C = A_PM) in physically scaled coordinates
(:func:`~ehfls_tune.stability.linearise.state_scales`): first the unobservable
subspace (largest A_MM-invariant subspace of ker A_PM), then the uncontrollable part
of the remainder (complement of the smallest A_MM-invariant subspace containing
range A_MP).  Ranks: singular values > ``tol``
(absolute, in scaled units: "a full-scale memory moves the plant by less than 1e-9 of
its scale per sample", resp. the converse) and invariance defects > tol·max(1, ‖A_MM‖₂).
Both structures are exact invariant (block-triangular) ones, so eig(A) = eig(A_min) ∪
{removed modes}; the removed eigenvalues are reported as neutral modes (count and
values).  PI's integrator is in the loop (not removed) unless K_I = 0.  An adaptation
so weak that its coupling is below ``tol`` is counted as neutral.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .sample_map import N_PLANT

__all__ = ["MinimalPart", "minimal_part"]


def _orth(mat: np.ndarray, thr: float) -> tuple[np.ndarray, np.ndarray]:
    """(range basis, complement basis) of ``mat`` (orthonormal), singular values > thr."""
    u, s, _ = np.linalg.svd(mat)
    rank = int(np.sum(s > thr))
    return u[:, :rank], u[:, rank:]


def unobservable_memory(at: np.ndarray, tol: float) -> np.ndarray:
    """Orthonormal basis (scaled memory coordinates) of the unobservable memory subspace.

    The largest A_MM-invariant subspace inside ker A_PM: N0 = ker A_PM (singular values
    > ``tol``, absolute, in scaled units), N_{j+1} = {v ∈ N_j : A_MM v ∈ N_j} (component of
    A_MM N_j outside N_j below tol·max(1, ‖A_MM‖₂)).
    """
    apm, amm = at[:N_PLANT, N_PLANT:], at[N_PLANT:, N_PLANT:]
    m = amm.shape[0]
    n = _orth(apm.T, tol)[1]  # ker A_PM = complement of range(A_PMᵀ)
    thr = tol * max(1.0, float(np.linalg.norm(amm, 2)))
    for _ in range(m):
        if n.shape[1] == 0:
            break
        leak = (np.eye(m) - n @ n.T) @ amm @ n  # part of A_MM N leaving span N
        _, s, vt = np.linalg.svd(leak)
        keep = int(np.sum(s > thr))
        if keep == 0:
            break
        n = n @ vt[keep:].T
    return n


def controllable_memory(at: np.ndarray, tol: float) -> np.ndarray:
    """Orthonormal basis of the controllable memory subspace: the smallest A_MM-invariant
    subspace containing range A_MP (tolerances as in :func:`unobservable_memory`)."""
    amp, amm = at[N_PLANT:, :N_PLANT], at[N_PLANT:, N_PLANT:]
    m = amm.shape[0]
    r = _orth(amp, tol)[0]
    thr = tol * max(1.0, float(np.linalg.norm(amm, 2)))
    for _ in range(m):
        if r.shape[1] in (0, m):
            break
        new = (np.eye(m) - r @ r.T) @ amm @ r
        extra = _orth(new, thr)[0]
        if extra.shape[1] == 0:
            break
        r = _orth(np.hstack([r, extra]), 0.5)[0]
    return r


@dataclass(frozen=True)
class MinimalPart:
    """Kalman decomposition of the memory subsystem of one scaled A (module docstring).

    ``A_min`` acts on (scaled plant states, Qᵀ·scaled memory); ``Q`` (m × m_min,
    orthonormal) spans the kept memory directions; ``neutral`` are the eigenvalues of the
    removed (unobservable or uncontrollable) memory modes.
    """

    A_min: np.ndarray
    Q: np.ndarray
    neutral: np.ndarray

    @property
    def projector(self) -> np.ndarray:
        return self.Q @ self.Q.T


def _reduce(at: np.ndarray, q: np.ndarray) -> np.ndarray:
    p = N_PLANT
    return np.block([[at[:p, :p], at[:p, p:] @ q], [q.T @ at[p:, :p], q.T @ at[p:, p:] @ q]])


def minimal_part(at: np.ndarray, tol: float = 1e-9) -> MinimalPart:
    """Remove the memory modes that are unobservable from, or uncontrollable by, the plant.

    ``at`` is A in scaled coordinates (plant states first).  Step 1: the unobservable
    memory subspace N1 (:func:`unobservable_memory`) is A-invariant with A_PM N1 = 0, so
    in coordinates (plant, N1⊥, N1) A is block lower triangular; keep N1⊥.  Step 2: on
    the remainder, the controllable memory subspace R (:func:`controllable_memory`) is
    invariant and contains the range of A_MP, so in (plant, R, R⊥) A is block upper
    triangular; keep R.  The removed blocks' eigenvalues are the neutral modes.
    """
    p = N_PLANT
    m = at.shape[0] - p
    if m == 0:
        return MinimalPart(at.copy(), np.zeros((0, 0)), np.zeros(0, dtype=complex))
    neutral: list[complex] = []
    n1 = unobservable_memory(at, tol)
    if n1.shape[1]:
        neutral += list(np.linalg.eigvals(n1.T @ at[p:, p:] @ n1))
        q1 = _orth(np.eye(m) - n1 @ n1.T, 0.5)[0]
    else:
        q1 = np.eye(m)
    a1 = _reduce(at, q1)
    q = q1
    if q1.shape[1]:
        r = controllable_memory(a1, tol)
        if r.shape[1] < q1.shape[1]:
            n2 = _orth(np.eye(q1.shape[1]) - r @ r.T, 0.5)[0]
            neutral += list(np.linalg.eigvals(n2.T @ a1[p:, p:] @ n2))
        q = q1 @ r
    return MinimalPart(_reduce(at, q), q, np.asarray(neutral, dtype=complex))
