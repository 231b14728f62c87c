"""Stability margins of the linearised 1 kHz loop broken at the valve command (docs/model.md §5).

At every point of the certificate (gain set × true plant × operating force, the same
equilibria and minimal memory subspaces) the loop is split at the valve
(:mod:`~ehfls_tune.stability.delay`) into the open loop (A_open, B, K) with the loop
transfer L(z) = −K (zI − A_open)⁻¹ B z⁻ᵏ (k = ``delay_samples``, negative-feedback
convention: the closed loop has a pole at z where 1 + L(z) = 0).  On the unit circle
z = e^{jθ}, θ = ωT_s ∈ [0, π]:

* **gain margin** — the extra factor g on the valve command (around the equilibrium) at
  which a closed-loop pole reaches the unit circle: at each phase crossover
  (L(e^{jθ}) real and negative, θ = 0 and π included) g = −1/L.  Upper margin: the
  smallest g > 1, lower margin: the largest g < 1 (a conditionally stable loop; None when
  there is none), in dB.  As g moves from 1 the closed-loop poles move continuously and
  can leave the disc only at such a g, so the loop is stable for every gain between the
  lower and the upper margin (given it is stable at g = 1).
* **phase margin** — at each gain crossover (|L| = 1) the phase 180° + arg L (wrapped to
  (−180°, 180°]); the smallest in magnitude over the crossovers: the loop stays stable for
  every phase shift (lag or lead) below it.  A resonance whose peak pokes above |L| = 1
  adds crossovers where L is far from −1 in the lag direction but close in the lead one.
* **delay margin** [samples] — the extra loop delay the loop tolerates: at each gain
  crossover ((arg L + π) mod 2π)/θ_c, the smallest over the crossovers.  For an integer
  extra delay d the closed loop has a pole on the unit circle exactly when d equals one
  of the values ((arg L + π) mod 2π + 2πm)/θ_c, so it stays stable for every integer
  d below the delay margin (given |L(−1)| < 1, true for a strictly proper plant).
* the spectral radius of the closed loop (with the delay), as the certificate.

The aggregate over the points of a gain set is the worst: min of the upper gain, phase
and delay margins, max of the lower gain margin, max of the radius.  A gain set with a
point that is saturated, has no equilibrium, an out-of-range Jacobian or a closed loop
that is not stable (ρ ≥ 1) gets no margins (None; ``valid`` False).

Method: per point A_open is diagonalised once (stacked ``numpy.linalg.eig``), L on a
dense grid of θ (log-spaced 1e-6…π, refined around every open- and closed-loop
eigenvalue near the unit circle) is a sum of partial fractions, and each crossover is
refined by bisection (numba, a serial ``nogil`` loop spread over threads by points; cos θ,
sin θ of the base grid once per call).  With a delay the open loop and the closed-loop
eigenvalues are the certificate's own (``certificate_points(...)["loop"]``), not formed
again.  Every crossover is re-evaluated by
a direct solve of (zI − A_open) x = B; where the two disagree (a nearly defective A_open)
the point is redone with direct solves on the whole grid.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from numba import njit

from ..control import ControllerSpec, get_controller
from ..model.parameters import PAPER_PARAMETERS, PlantParameters
from ..sim.point_threads import over_points, stacked
from .batch_certificate import certificate_points, memory_basis
from .batch_map import jacobian_in_range
from .certificate import gains_beyond_numeric_range
from .delay import check_delay, closed_loop, reduce_memory, scaled_open_loop

__all__ = [
    "loop_margins",
    "margins_of",
    "point_margins",
    "margin_problems",
    "gain_margin_both_dB",
    "MARGIN_KEYS",
    "DEFAULT_REQUIREMENTS",
    "N_GRID",
]

#: the default margin requirements (docs/model.md §5): minimum gain margin (upper and
#: lower) [dB], phase margin [deg], delay margin [samples]; maximum spectral radius
DEFAULT_REQUIREMENTS = {
    "gain_margin_dB": 6.0,
    "phase_margin_deg": 30.0,
    "delay_margin_samples": 1.0,
    "spectral_radius_max": 0.999,
}

#: keys of the margin set of one gain set (``margins_of``, ``check --json``)
MARGIN_KEYS = (
    "gain_margin_dB",
    "gain_margin_low_dB",
    "phase_margin_deg",
    "delay_margin_samples",
    "spectral_radius_max",
    "crossover_Hz",
)
#: base grid points in θ = ωT_s ∈ [1e-6, π] (log-spaced)
N_GRID = 200
_THETA_MIN = 1e-6
#: refinement offsets around an eigenvalue μ near the unit circle, in units of |1 − |μ||
_OFFSETS = np.array([-3.0, -1.0, -0.3, 0.0, 0.3, 1.0, 3.0])
_BISECT = 32


@njit(cache=True, error_model="numpy")
def _l_z(zr, zi, lam, res, k):
    """L at z = zr + j·zi on the unit circle: z⁻ᵏ Σ res_i/(z − λ_i) (plain arithmetic)."""
    sr = 0.0
    si = 0.0
    for i in range(lam.size):
        wr, wi = zr - lam[i].real, zi - lam[i].imag
        d = wr * wr + wi * wi
        rr, ri = res[i].real, res[i].imag
        sr += (rr * wr + ri * wi) / d
        si += (ri * wr - rr * wi) / d
    for _ in range(k):  # times conj(z) = z⁻¹
        sr, si = sr * zr + si * zi, si * zr - sr * zi
    return complex(sr, si)


@njit(cache=True, error_model="numpy")
def _l_pf(theta, lam, res, k):
    """L(e^{jθ}) = z⁻ᵏ Σ res_i/(z − λ_i)."""
    return _l_z(math.cos(theta), math.sin(theta), lam, res, k)


@njit(cache=True, error_model="numpy")
def _l_direct(theta, a, b, c, k):
    """L(e^{jθ}) = −c (zI − a)⁻¹ b z⁻ᵏ by Gaussian elimination with partial pivoting."""
    n = b.size
    z = complex(math.cos(theta), math.sin(theta))
    m = np.empty((n, n + 1), dtype=np.complex128)
    for i in range(n):
        for j in range(n):
            m[i, j] = -a[i, j]
        m[i, i] += z
        m[i, n] = b[i]
    for col in range(n):
        piv = col
        for r in range(col + 1, n):
            if abs(m[r, col]) > abs(m[piv, col]):
                piv = r
        if m[piv, col] == 0:
            return complex(np.inf, 0.0)
        if piv != col:
            for j in range(n + 1):
                m[col, j], m[piv, j] = m[piv, j], m[col, j]
        for r in range(col + 1, n):
            f = m[r, col] / m[col, col]
            for j in range(col, n + 1):
                m[r, j] -= f * m[col, j]
    x = np.empty(n, dtype=np.complex128)
    for i in range(n - 1, -1, -1):
        acc = m[i, n]
        for j in range(i + 1, n):
            acc -= m[i, j] * x[j]
        x[i] = acc / m[i, i]
    s = 0j
    for i in range(n):
        s -= c[i] * x[i]
    return s * complex(math.cos(k * theta), -math.sin(k * theta))


@njit(cache=True, error_model="numpy")
def _l_at(theta, lam, res, a, b, c, k, direct):
    if direct:
        return _l_direct(theta, a, b, c, k)
    return _l_pf(theta, lam, res, k)


@njit(cache=True, error_model="numpy")
def _grid(base, base_cs, lam, mu, start_zero):
    """The base grid plus points around the open-loop (``lam``) and closed-loop (``mu``)
    eigenvalues near the unit circle, sorted, with θ = 0 first if ``start_zero``; and
    (cos θ, sin θ) of every point (``base_cs``: those of ``base``, computed once)."""
    extra = np.empty((lam.size + mu.size) * _OFFSETS.size)
    n = 0
    for src in (lam, mu):
        for i in range(src.size):
            r = abs(src[i])
            if not (r > 0.5) or not math.isfinite(r):
                continue
            th = abs(math.atan2(src[i].imag, src[i].real))
            d = max(abs(1.0 - r), 1e-7)
            for o in _OFFSETS:
                t = th + o * d
                if t > _THETA_MIN and t < math.pi:
                    extra[n] = t
                    n += 1
    extra = np.sort(extra[:n])
    z = 1 if start_zero else 0
    out = np.empty(z + base.size + n)
    cs = np.empty((out.size, 2))
    if start_zero:
        out[0], cs[0, 0], cs[0, 1] = 0.0, math.cos(0.0), math.sin(0.0)
    i, j = 0, 0
    for q in range(z, out.size):  # merge (equal θ: equal cos, sin; order immaterial)
        if j >= n or (i < base.size and base[i] <= extra[j]):
            out[q], cs[q, 0], cs[q, 1] = base[i], base_cs[i, 0], base_cs[i, 1]
            i += 1
        else:
            out[q], cs[q, 0], cs[q, 1] = extra[j], math.cos(extra[j]), math.sin(extra[j])
            j += 1
    return out, cs


@njit(cache=True, error_model="numpy")
def _cos_sin(theta):
    """(cos θ, sin θ) per point (the same libm calls as :func:`_l_pf`)."""
    out = np.empty((theta.size, 2))
    for i in range(theta.size):
        out[i, 0], out[i, 1] = math.cos(theta[i]), math.sin(theta[i])
    return out


@njit(cache=True, error_model="numpy")
def _scan(grid, cs, lam, res, a, b, c, k, direct, start_zero, out):
    """Margins of one point on ``grid`` (``cs``: cos θ, sin θ of its points); ``out`` =
    (g_up, g_low, pm [rad], dm [samples], θ at the smallest pm, largest relative
    difference partial fractions vs direct at the crossovers)."""
    g_up, g_low = np.inf, 0.0
    pm, dm, th_pm = np.inf, np.inf, np.nan
    mismatch = 0.0
    n = grid.size
    vals = np.empty(n, dtype=np.complex128)
    for i in range(n):
        if direct:
            vals[i] = _l_direct(grid[i], a, b, c, k)
        else:
            vals[i] = _l_z(cs[i, 0], cs[i, 1], lam, res, k)
    # the real endpoints θ = 0 (when L is finite there) and θ = π
    for i in (0, n - 1):
        if i == 0 and not start_zero:
            continue
        v = vals[i].real
        if v < 0.0 and math.isfinite(v):
            g = -1.0 / v
            if g > 1.0:
                g_up = min(g_up, g)
            elif g < 1.0:
                g_low = max(g_low, g)
    for i in range(n - 1):
        l0, l1 = vals[i], vals[i + 1]
        m0 = l0.real * l0.real + l0.imag * l0.imag
        m1 = l1.real * l1.real + l1.imag * l1.imag
        if not (m0 < np.inf and m1 < np.inf):
            continue
        # gain crossover: log|L| changes sign
        if (m0 > 1.0) != (m1 > 1.0):
            # the side of |L| = 1, as the sign of log(|L| + 1e-300) (log y > 0 ⇔ y > 1)
            lo, hi, above = grid[i], grid[i + 1], math.sqrt(m0) + 1e-300 > 1.0
            for _ in range(_BISECT):
                mid = 0.5 * (lo + hi)
                if (abs(_l_at(mid, lam, res, a, b, c, k, direct)) + 1e-300 > 1.0) == above:
                    lo = mid
                else:
                    hi = mid
            th = 0.5 * (lo + hi)
            lv = _l_at(th, lam, res, a, b, c, k, direct)
            if not direct:
                ld = _l_direct(th, a, b, c, k)
                mismatch = max(mismatch, abs(ld - lv) / max(abs(ld), 1e-300))
            ph = math.atan2(lv.imag, lv.real) + math.pi  # in (0, 2π]
            wrapped = ph - 2.0 * math.pi if ph > math.pi else ph
            if abs(wrapped) < pm:
                pm, th_pm = abs(wrapped), th
            dm = min(dm, (ph % (2.0 * math.pi)) / th)
        # phase crossover: Im L changes sign with Re L < 0
        if (l0.imag > 0.0) != (l1.imag > 0.0):
            lo, hi, slo = grid[i], grid[i + 1], l0.imag > 0.0
            for _ in range(_BISECT):
                mid = 0.5 * (lo + hi)
                if (_l_at(mid, lam, res, a, b, c, k, direct).imag > 0.0) == slo:
                    lo = mid
                else:
                    hi = mid
            th = 0.5 * (lo + hi)
            lv = _l_at(th, lam, res, a, b, c, k, direct)
            if lv.real < 0.0 and abs(lv) < 1e12 and abs(lv.imag) <= 1e-6 * abs(lv):
                if not direct:
                    ld = _l_direct(th, a, b, c, k)
                    mismatch = max(mismatch, abs(ld - lv) / max(abs(ld), 1e-300))
                g = -1.0 / lv.real
                if g > 1.0:
                    g_up = min(g_up, g)
                elif g < 1.0:
                    g_low = max(g_low, g)
    out[0], out[1], out[2], out[3], out[4], out[5] = g_up, g_low, pm, dm, th_pm, mismatch


@njit(cache=True, error_model="numpy")
def _one_point(base, base_cs, lam, res, a, b, c, mu, k, out):
    """``out`` = (g_up, g_low, pm [rad], dm [samples], θ_pm, direct) of one point."""
    start_zero = True
    for i in range(lam.size):
        if abs(1.0 - lam[i]) < 1e-9:
            start_zero = False  # a pole at z = 1 (an integrator): L(1) infinite
    grid, cs = _grid(base, base_cs, lam, mu, start_zero)
    r = np.empty(6)
    _scan(grid, cs, lam, res, a, b, c, k, False, start_zero, r)
    direct = 0.0
    if not r[5] <= 1e-6:  # nearly defective A_open: partial fractions unreliable
        _scan(grid, cs, lam, res, a, b, c, k, True, start_zero, r)
        direct = 1.0
    out[:5] = r[:5]
    out[5] = direct


@njit(nogil=True, cache=True, error_model="numpy")
def _margin_kernel(base, lam, res, a, b, c, mu, k, out):
    """Per point: ``out[p]`` = (g_up, g_low, pm [rad], dm [samples], θ_pm, direct)."""
    base_cs = _cos_sin(base)
    for p in range(lam.shape[0]):
        _one_point(base, base_cs, lam[p], res[p], a[p], b[p], c[p], mu[p], k, out[p])


_BASE = np.geomspace(_THETA_MIN, math.pi, N_GRID)


def _modes(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues λ, eigenvectors V of A_open and V⁻¹ B (stacked)."""
    lam, vec = np.linalg.eig(a)
    with np.errstate(all="ignore"):
        return lam, vec, np.linalg.solve(vec, b.astype(complex)[..., None])[..., 0]


def point_margins(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, delay_samples: int = 0, poles: np.ndarray | None = None
) -> dict[str, np.ndarray]:
    """Margins of P open loops (A_open (P, n, n), B (P, n), K (P, n), any consistent
    scaling): arrays ``gain_margin`` / ``gain_margin_low`` (factors; inf / 0 when none),
    ``phase_margin_deg`` (inf: no gain crossover), ``delay_margin_samples`` (inf: none),
    ``crossover_theta`` (θ = ωT_s [rad] of the smallest phase margin), ``rho`` (closed
    loop), ``direct`` (grid evaluated by direct solves).  Finite inputs only.  ``poles``
    (P, n + k): the eigenvalues of the closed loop with the delay when the caller has them
    (the certificate's), else computed here."""
    k = check_delay(delay_samples)
    n_pts = a.shape[0]
    out = np.full((n_pts, 6), np.nan)
    rho = np.zeros(n_pts)
    if n_pts:
        lam, vec, right = stacked(_modes, a, b)
        with np.errstate(all="ignore"):
            left = -np.einsum("pi,pij->pj", c.astype(complex), vec)
        res = left * right
        fine = np.all(np.isfinite(res), axis=1)
        res[~fine] = 0.0  # forces the direct evaluation (partial fractions disagree)
        mu = stacked(np.linalg.eigvals, closed_loop(a, b, c, k)) if poles is None else poles
        rho = np.max(np.abs(mu), axis=1)
        lam, res, mu = np.ascontiguousarray(lam), np.ascontiguousarray(res), np.ascontiguousarray(mu)
        a, b, c = (np.ascontiguousarray(v, dtype=float) for v in (a, b, c))
        over_points(
            lambda s: _margin_kernel(_BASE, lam[s], res[s], a[s], b[s], c[s], mu[s], k, out[s]), n_pts
        )
    return dict(
        gain_margin=out[:, 0],
        gain_margin_low=out[:, 1],
        phase_margin_deg=np.degrees(out[:, 2]),
        delay_margin_samples=out[:, 3],
        crossover_theta=out[:, 4],
        rho=rho,
        direct=out[:, 5] > 0.5,
    )


def _db(g: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(g)


def loop_margins(
    controller: str | ControllerSpec,
    gains: Sequence[Mapping[str, float]],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    delay_samples: int = 0,
    tol: float = 1e-9,
    **kwargs,
) -> dict:
    """Margins of many gain sets over the certificate's points in one batched pass.

    ``kwargs``: ``scenario``, ``operating_forces``, ``uncertainty``, ``include_nominal``,
    ``plants``, ``n_sub`` (as :func:`~ehfls_tune.stability.batch_certificate.certificate_points`).
    Returns a dict of (S,) arrays ``gain_margin_dB`` (upper; inf when there is no phase
    crossover), ``gain_margin_low_dB`` (NaN when there is no lower margin),
    ``phase_margin_deg``, ``delay_margin_samples`` (inf: no gain crossover),
    ``spectral_radius_max`` (the certificate's ρ with the delay), ``crossover_Hz`` (of the
    smallest phase margin), ``valid`` (every point linearisable, unsaturated, closed loop
    stable, gains in range; the margins are NaN where not); ``points``: the same per point
    (S, V, F) plus ``direct``; ``certificate``: :func:`certificate_points`' dict.
    """
    if isinstance(gains, Mapping):
        gains = [gains]
    spec = get_controller(controller)
    k = check_delay(delay_samples)
    pts = certificate_points(
        spec, gains, options, nominal, full_radius=False, tol=tol, delay_samples=k, split=True, **kwargs
    )
    shape = pts["rho"].shape
    n = pts["A"].shape[-1]
    flat = lambda x: x.reshape((-1,) + x.shape[len(shape) :])  # noqa: E731
    A, bu, kk, scale, proj = (flat(pts[x]) for x in ("A", "B_u", "K", "scale", "projector"))
    rho = flat(pts["rho"])
    S = shape[0]
    ok = flat(pts["in_range"]) & flat(pts["converged"]) & ~flat(pts["saturated"])
    ok &= np.all(np.isfinite(bu), axis=1) & np.all(np.isfinite(kk), axis=1) & (rho < 1.0 - tol)
    huge = np.array([bool(gains_beyond_numeric_range(spec, g)) for g in gains])
    ok &= np.repeat(np.all(ok.reshape(S, -1), axis=1) & ~huge, ok.size // S)  # only whole valid sets
    poles = None
    if "loop" in pts:  # the certificate's minimal open loop and its closed-loop poles (k > 0)
        a, b, c, poles = (flat(pts["loop"][x])[ok] for x in ("A", "B", "K", "poles"))
    else:
        a, b, c = scaled_open_loop(A[ok], bu[ok], kk[ok], scale[ok], nominal.valve_max_input_V)
        a, b, c = reduce_memory(a, b, c, memory_basis(proj[ok]))
    fine = jacobian_in_range(a) & np.all(np.isfinite(b) & np.isfinite(c), axis=1)
    idx = np.flatnonzero(ok)[fine]
    per = {x: np.full(ok.size, np.nan) for x in ("gm", "gl", "pm", "dm", "th")}
    direct = np.zeros(ok.size, dtype=bool)
    with np.errstate(all="ignore"):
        pm_ = point_margins(a[fine], b[fine], c[fine], k, None if poles is None else poles[fine])
    per["gm"][idx], per["gl"][idx] = pm_["gain_margin"], pm_["gain_margin_low"]
    per["pm"][idx], per["dm"][idx] = pm_["phase_margin_deg"], pm_["delay_margin_samples"]
    per["th"][idx], direct[idx] = pm_["crossover_theta"], pm_["direct"]
    point_ok = np.zeros(ok.size, dtype=bool)
    point_ok[idx] = True
    ts = nominal.sample_period_s
    points = dict(
        gain_margin_dB=_db(per["gm"]).reshape(shape),
        gain_margin_low_dB=np.where(per["gl"] > 0, _db(per["gl"]), np.nan).reshape(shape),
        phase_margin_deg=per["pm"].reshape(shape),
        delay_margin_samples=per["dm"].reshape(shape),
        crossover_Hz=(per["th"] / (2 * math.pi * ts)).reshape(shape),
        rho=rho.reshape(shape),
        valid=point_ok.reshape(shape),
        direct=direct.reshape(shape),
    )
    valid = np.all(point_ok.reshape(S, -1), axis=1)
    pf = {key: v.reshape(S, -1) for key, v in points.items()}
    with np.errstate(all="ignore"):
        gm = np.min(pf["gain_margin_dB"], axis=1)
        gl = np.nanmax(
            np.where(np.isnan(pf["gain_margin_low_dB"]), -np.inf, pf["gain_margin_low_dB"]), axis=1
        )
        pmin = np.argmin(np.where(np.isnan(pf["phase_margin_deg"]), np.inf, pf["phase_margin_deg"]), axis=1)
        pm = pf["phase_margin_deg"][np.arange(S), pmin]
        wc = pf["crossover_Hz"][np.arange(S), pmin]
        dm = np.min(pf["delay_margin_samples"], axis=1)
        rho_max = np.max(pf["rho"], axis=1)
    nan = np.where(valid, 0.0, np.nan)
    return dict(
        gain_margin_dB=gm + nan,
        gain_margin_low_dB=np.where(np.isfinite(gl), gl, np.nan) + nan,
        phase_margin_deg=pm + nan,
        delay_margin_samples=dm + nan,
        spectral_radius_max=rho_max,
        crossover_Hz=wc + nan,
        valid=valid,
        delay_samples=k,
        points=points,
        certificate=pts,
        n_states=n,
    )


def margins_of(
    controller: str | ControllerSpec,
    gains: Mapping[str, float],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    delay_samples: int = 0,
    **kwargs,
) -> dict:
    """The margin set of one gain set (:func:`loop_margins`): a dict with
    :data:`MARGIN_KEYS` (floats; None where not defined: no lower gain margin, or the
    loop not linearisable or not stable, ``valid`` False; inf where unlimited, e.g. no
    gain crossover), ``valid``, ``delay_samples`` and ``worst`` (vertex, F0 of the smallest
    phase margin)."""
    r = loop_margins(controller, [gains], options, nominal, delay_samples=delay_samples, **kwargs)
    out: dict = {}
    for key in MARGIN_KEYS:
        v = float(r[key][0])
        out[key] = None if math.isnan(v) else v
    out["valid"] = bool(r["valid"][0])
    out["delay_samples"] = r["delay_samples"]
    pm = r["points"]["phase_margin_deg"][0]
    if np.any(np.isfinite(pm)):
        v, f = np.unravel_index(np.nanargmin(np.where(np.isfinite(pm), pm, np.nan)), pm.shape)
        out["worst"] = {
            "vertex": r["certificate"]["vertices"][v],
            "force_N": float(r["certificate"]["forces"][f]),
        }
    else:
        out["worst"] = None
    return out


def gain_margin_both_dB(upper, lower):
    """The smaller of the upper gain margin and the lower one's magnitude [dB] (the lower
    is negative; NaN or None: there is none)."""
    up = np.asarray(np.nan if upper is None else upper, dtype=float)
    low = np.asarray(np.nan if lower is None else lower, dtype=float)
    return np.minimum(up, np.where(np.isnan(low), np.inf, -low))


def margin_problems(rep: Mapping, requirements: Mapping[str, float]) -> list[str]:
    """What a margin report (keys :data:`MARGIN_KEYS`, ``valid`` or ``margins_valid``) fails of ``requirements``
    (keys of :data:`DEFAULT_REQUIREMENTS`; absent: not required)."""
    req = dict(requirements)
    k = rep.get("delay_samples", 0)
    out = []
    r_max = req.get("spectral_radius_max")
    rho = rep.get("spectral_radius_max")
    if r_max is not None and not (rho is not None and rho <= r_max):
        out.append(f"spectral radius {rho:.6g} > {r_max:g} (delay {k})")
    if not any(x in req for x in MARGIN_KEYS[:4]):
        return out
    if not rep.get("valid", rep.get("margins_valid")):
        return out + [
            f"no stability margins: the loop with {k} sample(s) delay is not linearisable or not stable"
        ]
    up = rep.get("gain_margin_dB")
    gm = float(gain_margin_both_dB(math.inf if up is None else up, rep.get("gain_margin_low_dB")))
    for key, value, unit in (
        ("gain_margin_dB", gm, "dB"),
        ("phase_margin_deg", rep.get("phase_margin_deg"), "deg"),
        ("delay_margin_samples", rep.get("delay_margin_samples"), "samples"),
    ):
        need = req.get(key)
        value = math.inf if value is None else value  # valid, None: unlimited (no crossover)
        if need is not None and not value >= need:
            out.append(f"{key.rsplit('_', 1)[0].replace('_', ' ')} {value:.3g} {unit} < {need:g} (delay {k})")
    return out
