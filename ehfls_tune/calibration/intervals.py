"""Parameter covariance that holds under correlated residuals, and the residual whiteness
test (docs/calibration.md "Intervals"; issue 22).

The estimate minimises ½Σ r² over the log.  Its covariance is the sandwich (Huber 1967,
White 1982) A⁻¹ B A⁻¹ with A = JᵀJ and B the long-run covariance of the score series
g_t = Σ_channels J_t,cᵀ r_t,c (one row per sample), estimated by Newey & West (1987):
Bartlett weights 1 − l/(L+1) over lags l ≤ L, the bandwidth L = 2·m̂ where m̂ is the lag
after which the sample autocorrelation of the score stays inside its noise band (Politis
2003; Politis & White 2004), taken over the score of each channel and parameter apart (the
most persistent one decides: a slowly correlated score is not averaged away by a white one).  For white residuals B ≈ s² JᵀJ and this is the classical s²(JᵀJ)⁻¹; for
coloured residuals (model error, coloured sensor noise) it widens the intervals by what
the autocorrelation costs.  Whiteness per channel: Ljung & Box (1978), :data:`LB_LAGS` lags.
"""

from __future__ import annotations

import math

import numpy as np

#: Ljung–Box lags and the p-value below which a channel's residuals are called coloured
LB_LAGS = 20
WHITENESS_ALPHA = 0.01
#: the HAC bandwidth never exceeds this share of the log
MAX_BANDWIDTH_SHARE = 0.25

METHOD = (
    "sandwich covariance A^-1 B A^-1 (Huber-White) with a Newey-West HAC estimate of B "
    "(Bartlett kernel, bandwidth 2x the scores' decorrelation lag, Politis-White 2004)"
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
    autocorrelation of ``a`` stays inside ±2·√(log10 N / N) for K_N = max(5, √log10 N)
    consecutive lags [samples]."""
    n = a.size
    x = a - a.mean()
    f = np.fft.rfft(x, 2 * n)
    acov = np.fft.irfft(f * np.conj(f))[: n // 2]
    if acov[0] <= 0.0:
        return 0
    inside = np.abs(acov / acov[0]) < 2.0 * math.sqrt(math.log10(n) / n)
    k = max(5, math.ceil(math.sqrt(math.log10(n))))
    run = 0
    for lag in range(1, inside.size):
        run = run + 1 if inside[lag] else 0
        if run == k:
            return lag - k
    return inside.size


def bandwidth(g: np.ndarray) -> int:
    """Bartlett bandwidth L = 2·m̂ [samples] (Politis & White 2004), m̂ the largest
    :func:`decorrelation_lag` of the columns of ``g`` (N, k); 1 … :data:`MAX_BANDWIDTH_SHARE` of N."""
    m = max((decorrelation_lag(a) for a in g.T), default=0)
    return int(min(max(2 * m, 1), MAX_BANDWIDTH_SHARE * g.shape[0]))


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
