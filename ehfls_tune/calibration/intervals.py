"""Parameter covariance that holds under correlated residuals, and the residual whiteness
test (docs/calibration.md "Intervals"; issue 22).

The estimate minimises ½Σ r² over the log.  Its covariance is the sandwich (Huber 1967,
White 1982) A⁻¹ B A⁻¹ with A = JᵀJ and B the long-run covariance of the score series
g_t = Σ_channels J_t,cᵀ r_t,c (one row per sample), estimated by Newey & West (1987):
Bartlett weights 1 − l/(L+1) over lags l ≤ L, the bandwidth L Politis & White's (2004;
Patton, Politis & White 2009) automatic rule for the Bartlett kernel, its pilot lag m̂ the
lag after which the sample autocorrelation of the score stays inside its noise band (Politis
2003; the band from the heteroskedasticity-robust standard error of the sample
autocorrelation, Taylor 1984, Lobato, Nankervis & Savin 2001), taken over the score of each channel and parameter apart (the
most persistent one decides: a slowly correlated score is not averaged away by a white one).  For white residuals B ≈ s² JᵀJ and this is the classical s²(JᵀJ)⁻¹; for
coloured residuals (model error, coloured sensor noise) it widens the intervals by what
the autocorrelation costs.  Whiteness per channel: Ljung & Box (1978), :data:`LB_LAGS` lags.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "LB_LAGS",
    "WHITENESS_ALPHA",
    "MAX_BANDWIDTH_SHARE",
    "METHOD",
    "floored_inverse",
    "decorrelation_lag",
    "bartlett_bandwidth",
    "bandwidth",
    "hac_covariance",
    "ljung_box",
]

#: Ljung–Box lags and the p-value below which a channel's residuals are called coloured
LB_LAGS = 20
WHITENESS_ALPHA = 0.01
#: the HAC bandwidth never exceeds this share of the log
MAX_BANDWIDTH_SHARE = 0.25

METHOD = (
    "sandwich covariance A^-1 B A^-1 (Huber-White) with a Newey-West HAC estimate of B "
    "(Bartlett kernel, Politis-White 2004 automatic bandwidth, pilot lag from a "
    "heteroskedasticity-robust autocorrelation band)"
)


def floored_inverse(a: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric positive semi-definite matrix through its eigen-decomposition
    with tiny eigenvalues floored (a direction the log does not inform gets a huge
    variance; a pseudo-inverse would give 0)."""
    lam, v = np.linalg.eigh(a)
    lam = np.maximum(lam, max(float(lam.max()), 1e-300) * 1e-16)
    return (v / lam) @ v.T


def decorrelation_lag(a: np.ndarray) -> int:
    """Politis' (2003) empirical rule: the smallest lag m after which the sample
    autocorrelation of ``a`` stays inside its noise band for K_N = max(5, √log10 N)
    consecutive lags [samples].  The band is 2·√(log10 N)·se_l with se_l the
    heteroskedasticity-robust standard error of the lag-l sample autocorrelation,
    √(Σ x_t² x_{t+l}²) / Σ x_t² (Taylor 1984; Lobato, Nankervis & Savin 2001): 1/√N for an iid
    series (Politis' ±2·√(log10 N / N)), wider for a score whose sensitivity comes in bursts
    (the initial state's, a step's), whose sample autocorrelations are that much noisier."""
    n = a.size
    x = a - a.mean()
    f = np.fft.rfft(x, 2 * n)
    acov = np.fft.irfft(f * np.conj(f))[: n // 2]
    if acov[0] <= 0.0:
        return 0
    f2 = np.fft.rfft(x * x, 2 * n)
    fourth = np.maximum(np.fft.irfft(f2 * np.conj(f2))[: n // 2], 0.0)  # Σ x_t² x_{t+l}²
    inside = np.abs(acov) < 2.0 * math.sqrt(math.log10(n)) * np.sqrt(fourth)
    k = max(5, math.ceil(math.sqrt(math.log10(n))))
    run = 0
    for lag in range(1, inside.size):
        run = run + 1 if inside[lag] else 0
        if run == k:
            return lag - k
    return inside.size


def bartlett_bandwidth(a: np.ndarray) -> int:
    """Politis & White's (2004) automatic Bartlett bandwidth of the series ``a`` [samples],
    with Patton, Politis & White's (2009) correction: L = (2Ĝ²/D̂)^(1/3)·N^(1/3), where
    Ĝ = Σ λ(k/M)·|k|·R̂(k) and D̂ = (4/3)·ĝ(0)², ĝ(0) = Σ λ(k/M)·R̂(k), over |k| ≤ M = 2·m̂ with
    the flat-top weights λ (1 up to ½, then falling linearly to 0 at 1) and m̂ the
    :func:`decorrelation_lag`.  White: m̂ = 0 and L = 1."""
    n = a.size
    M = 2 * decorrelation_lag(a)
    if M == 0:
        return 1
    x = a - a.mean()
    f = np.fft.rfft(x, 2 * n)
    R = np.fft.irfft(f * np.conj(f))[: M + 1] / n
    k = np.arange(1, M + 1)
    lam = np.where(k / M <= 0.5, 1.0, 2.0 * (1.0 - k / M))
    G = 2.0 * float(np.sum(lam * k * R[1:]))
    g0 = float(R[0] + 2.0 * np.sum(lam * R[1:]))
    if g0 <= 0.0:
        return M
    return max(1, math.ceil((2.0 * G * G / (4.0 / 3.0 * g0 * g0)) ** (1.0 / 3.0) * n ** (1.0 / 3.0)))


def bandwidth(g: np.ndarray) -> int:
    """Bartlett bandwidth L [samples]: the largest :func:`bartlett_bandwidth` of the columns
    of ``g`` (N, k) (the most persistent score decides); 1 … :data:`MAX_BANDWIDTH_SHARE` of N."""
    L = max((bartlett_bandwidth(a) for a in g.T), default=1)
    return int(min(max(L, 1), MAX_BANDWIDTH_SHARE * g.shape[0]))


def hac_covariance(jac: np.ndarray, resid: np.ndarray, n_channels: int) -> tuple[np.ndarray, int, np.ndarray]:
    """(sandwich covariance, bandwidth L [samples], classical s²(JᵀJ)⁻¹) of a least-squares
    estimate: ``jac`` (n_channels·N, p) and ``resid`` (n_channels·N,) channel-major, as the
    fit stacks them."""
    m, p = jac.shape
    n = m // n_channels
    J = jac.reshape(n_channels, n, p)
    r = resid.reshape(n_channels, n)
    gc = J * r[:, :, None]  # score per channel and sample
    g = gc.sum(axis=0)  # score per sample
    a_inv = floored_inverse(jac.T @ jac)
    # the bandwidth from each channel's score apart: a coloured channel is not hidden behind
    # a white, larger one (velocity noise) in their sum
    L = bandwidth(np.concatenate(list(gc), axis=1))
    b = g.T @ g
    for lag in range(1, L + 1):
        gam = g[lag:].T @ g[:-lag]
        b += (1.0 - lag / (L + 1.0)) * (gam + gam.T)
    dof = max(m - p, 1)
    cov = (m / dof) * (a_inv @ b @ a_inv)
    classical = float(np.dot(resid, resid)) / dof * a_inv
    return 0.5 * (cov + cov.T), L, classical


def ljung_box(r: np.ndarray, lags: int = LB_LAGS) -> float:
    """p-value of the Ljung–Box test that the series ``r`` is white (lags 1 … ``lags``)."""
    from scipy.stats import chi2

    x = np.asarray(r, float) - float(np.mean(r))
    n = x.size
    den = float(np.dot(x, x))
    if den <= 0.0 or n <= lags + 1:
        return float("nan")
    q = sum(float(np.dot(x[k:], x[:-k])) ** 2 / den**2 / (n - k) for k in range(1, lags + 1))
    return float(chi2.sf(n * (n + 2) * q, lags))
