"""Parameter covariance that holds under correlated residuals, and the residual whiteness
test (docs/calibration.md "Intervals"; issue 22).

The estimate minimises ½Σ r² over the log.  Its covariance is the sandwich (Huber 1967,
White 1982) A⁻¹ B A⁻¹ with A = JᵀJ and B the long-run covariance of the score series
g_t = Σ_channels J_t,cᵀ r_t,c (one row per sample), estimated by Newey & West (1987):
Bartlett weights 1 − l/(L+1) over lags l ≤ L, the bandwidth L by Andrews' (1991) AR(1)
plug-in rule.  For white residuals B ≈ s² JᵀJ and this is the classical s²(JᵀJ)⁻¹; for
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
    "(Bartlett kernel, Andrews 1991 AR(1) bandwidth)"
)


def floored_inverse(a: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric positive semi-definite matrix through its eigen-decomposition
    with tiny eigenvalues floored (a direction the log does not inform gets a huge
    variance; a pseudo-inverse would give 0)."""
    lam, v = np.linalg.eigh(a)
    lam = np.maximum(lam, max(float(lam.max()), 1e-300) * 1e-16)
    return (v / lam) @ v.T


def andrews_bandwidth(g: np.ndarray) -> int:
    """Bartlett-kernel bandwidth [samples] of Andrews (1991, eq. 6.4) from AR(1) fits of
    each score column of ``g`` (N, p); at most :data:`MAX_BANDWIDTH_SHARE` of N."""
    n = g.shape[0]
    num = den = 0.0
    for a in g.T:
        a = a - a.mean()
        d = float(np.dot(a[:-1], a[:-1]))
        if d <= 0.0:
            continue
        rho = min(max(float(np.dot(a[1:], a[:-1])) / d, -0.97), 0.97)
        s2 = float(np.mean((a[1:] - rho * a[:-1]) ** 2))
        num += 4.0 * rho**2 * s2**2 / ((1 - rho) ** 6 * (1 + rho) ** 2)
        den += s2**2 / (1 - rho) ** 4
    alpha = num / den if den > 0 else 0.0
    return int(min(math.ceil(1.1447 * (alpha * n) ** (1.0 / 3.0)), MAX_BANDWIDTH_SHARE * n))


def hac_covariance(jac: np.ndarray, resid: np.ndarray, n_channels: int) -> tuple[np.ndarray, int, np.ndarray]:
    """(sandwich covariance, bandwidth L [samples], classical s²(JᵀJ)⁻¹) of a least-squares
    estimate: ``jac`` (n_channels·N, p) and ``resid`` (n_channels·N,) channel-major, as the
    fit stacks them."""
    m, p = jac.shape
    n = m // n_channels
    J = jac.reshape(n_channels, n, p)
    r = resid.reshape(n_channels, n)
    g = np.einsum("cnp,cn->np", J, r)  # score per sample
    a_inv = floored_inverse(jac.T @ jac)
    L = andrews_bandwidth(g)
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
