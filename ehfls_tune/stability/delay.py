"""The linearised loop broken at the valve command, and closed again with k samples of
computation delay (docs/model.md §5).

The one-sample map linearised at an operating point (:mod:`~ehfls_tune.stability.linearise`,
no delay) is A = ∂ξ⁺/∂ξ with ξ = (F, ẋ_p, P_L, memory).  Split at the valve:

* B_u = ∂(F, ẋ_p, P_L)⁺/∂u — the plant over one sample with the command u [V] held;
* K = ∂u/∂ξ — the applied (clipped) command of the law at t_k;
* A_x = A_PP − B_u K_P — the plant over one sample with u held at its rest value; the
  memory rows of A are the law's memory update (they do not depend on u).

Open loop (states ξ, input u): ξ⁺ = A_open ξ + B u with A_open = [[A_x, 0], [A_MP, A_MM]],
B = [B_u; 0]; the law's command is u_cmd = K ξ.  Closing it with k ≥ 0 samples of delay
(the command computed at t_j reaches the valve at t_{j+k}) appends the k pending commands
q_1 (oldest, applied now) … q_k: plant⁺ = A_x x + B_u q_1, q_i⁺ = q_{i+1}, q_k⁺ = K ξ.
The equilibrium is unchanged (every pending command equals u*), so the operating points
and the minimal memory subspace of the undelayed loop carry over.  k = 0 gives back A.

The loop transfer from the valve input back to the command, negative-feedback sign
convention: L(z) = −K (zI − A_open)⁻¹ B z⁻ᵏ (:mod:`~ehfls_tune.stability.margins`).

Everything here works on stacked arrays (leading dimensions: points) and in the scaled
coordinates of the certificate (:func:`~ehfls_tune.stability.linearise.state_scales`,
pending commands in units of u_max).
"""

from __future__ import annotations

import numpy as np

from .batch_map import N_PLANT, jacobian_in_range
from .minimal import MinimalPart, minimal_part

__all__ = [
    "scaled_open_loop",
    "reduce_memory",
    "closed_loop",
    "delayed_minimal",
    "check_delay",
    "timing_dict",
]

from ..model.scenarios import MAX_DELAY_SAMPLES, check_delay_samples, timing_dict  # noqa: F401  (re-exported)


def check_delay(delay_samples) -> int:
    """``delay_samples`` as an int in 0..MAX_DELAY_SAMPLES (else a one-line ValueError:
    :func:`~ehfls_tune.model.scenarios.check_delay_samples`)."""
    return check_delay_samples(delay_samples)


def scaled_open_loop(
    A: np.ndarray, bu: np.ndarray, K: np.ndarray, scale: np.ndarray, u_scale: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A_open, B, K) in scaled coordinates from A (…, n, n) [SI], B_u (…, 3) [SI/V],
    K (…, n) [V/SI] and the state scales (…, n); ``u_scale`` [V] (u_max)."""
    s = np.asarray(scale, dtype=float)
    with np.errstate(all="ignore"):
        at = A / s[..., :, None] * s[..., None, :]
        b = np.zeros(s.shape)
        b[..., :N_PLANT] = bu / s[..., :N_PLANT] * u_scale
        c = K * s / u_scale
        a = at.copy()
        a[..., :N_PLANT, :N_PLANT] = (
            at[..., :N_PLANT, :N_PLANT] - b[..., :N_PLANT, None] * c[..., None, :N_PLANT]
        )
    a[..., :N_PLANT, N_PLANT:] = 0.0
    return a, b, c


def reduce_memory(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The open loop in (plant, Qᵀ·memory) coordinates: the minimal memory subspace
    spanned by the columns of Q (…, m, r; zero columns allowed: they add decoupled
    zero modes)."""
    p = N_PLANT
    r = q.shape[-1]
    qt = np.swapaxes(q, -1, -2)
    lead = a.shape[:-2]
    out = np.zeros(lead + (p + r, p + r))
    out[..., :p, :p] = a[..., :p, :p]
    out[..., p:, :p] = qt @ a[..., p:, :p]
    out[..., p:, p:] = qt @ a[..., p:, p:] @ q
    bo = np.zeros(lead + (p + r,))
    bo[..., :p] = b[..., :p]
    co = np.zeros(lead + (p + r,))
    co[..., :p] = c[..., :p]
    co[..., p:] = (c[..., None, p:] @ q)[..., 0, :]
    return out, bo, co


def closed_loop(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, delay_samples: int, gain: float | np.ndarray = 1.0
) -> np.ndarray:
    """The closed loop (…, n + k, n + k) with k = ``delay_samples`` pending commands and an
    extra loop gain (the command times ``gain``, around the equilibrium)."""
    k = int(delay_samples)
    g = np.asarray(gain, dtype=float)[..., None, None] if np.ndim(gain) else float(gain)
    if k == 0:
        return a + g * b[..., :, None] * c[..., None, :]
    n = a.shape[-1]
    out = np.zeros(a.shape[:-2] + (n + k, n + k))
    out[..., :n, :n] = a
    out[..., :n, n] = b
    for i in range(k - 1):
        out[..., n + i, n + i + 1] = 1.0
    out[..., n + k - 1, :n] = g * c[..., None, :] if np.ndim(gain) else g * c
    return out


def delayed_minimal(
    A: np.ndarray,
    bu: np.ndarray,
    K: np.ndarray,
    scale: np.ndarray,
    u_scale: float,
    delay_samples: int,
    tol: float,
) -> tuple[MinimalPart, float]:
    """Minimal part (memory basis and neutral modes of the undelayed loop, A_min of the
    delayed one) and the spectral radius of the whole delayed loop, one point; a Jacobian
    out of range gives ρ = inf."""
    s = np.asarray(scale, dtype=float)
    with np.errstate(all="ignore"):
        at = A / s[:, None] * s[None, :]
    if not jacobian_in_range(at) or not np.all(np.isfinite(bu)) or not np.all(np.isfinite(K)):
        return MinimalPart(at, np.eye(at.shape[0] - N_PLANT), np.zeros(0, dtype=complex)), np.inf
    mp = minimal_part(at, tol)
    a, b, c = scaled_open_loop(A, bu, K, s, u_scale)
    full = closed_loop(a, b, c, delay_samples)
    a_min = closed_loop(*reduce_memory(a, b, c, mp.Q), delay_samples)
    rho_full = float(np.max(np.abs(np.linalg.eigvals(full)))) if jacobian_in_range(full) else np.inf
    return MinimalPart(a_min, mp.Q, mp.neutral), rho_full
