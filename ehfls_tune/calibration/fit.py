"""Estimation of plant parameters from a rig log by simulation error (docs/calibration.md).

The logged valve input is replayed through the plant (:mod:`.replay`, the equations of
:mod:`ehfls_tune.model.plant`) and the parameters are fitted to the logged channels by
weighted least squares (``scipy.optimize.least_squares``, trust-region reflective, bounds
from physics).  Positive parameters are fitted as log(value / nominal), the force-sensor
offset linearly; the initial plant state (F, ẋ_p, P_L at the first sample) is estimated
with them as a nuisance.  Several starts; the best is kept, its replay's substeps doubled
while that still changes the simulated channels (:func:`integration_substeps`).  The Jacobian is a central
difference computed in one batched replay.

Uncertainty: the sandwich covariance with a Newey–West HAC estimate of the score
autocorrelation (:mod:`.intervals`), which holds when the residuals are coloured (model
error), and is the classical s² (JᵀJ)⁻¹ when they are white.  A parameter whose
95 % interval would exceed a factor of 2 either way (log-scaled) or ±1 kN (offset), which
ends on a physical bound, or which another start fits as well (likelihood ratio) at a value outside its interval, is
*unidentifiable* from this log (judged on the marginal intervals of the joint fit, so a
parameter hidden behind a correlated one is caught as well): it gets no interval and is
reported, and written to the plant file, at its nominal value.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import chi2

from ..model.parameters import PAPER_PARAMETERS, PlantParameters
from ..schema import first_non_finite
from .estimates import (  # noqa: F401  (re-exported: the calibration API)
    DEFAULT_PARAMETERS,
    FORCE_OFFSET,
    PARAMETERS,
    CalibrationError,
    CalibrationParameter,
    CalibrationResult,
    apply_estimates,
    nominal_value,
    parse_parameter_names,
)
from .intervals import METHOD as CI95_METHOD
from .intervals import hac_covariance, ljung_box
from .log import OUTPUT_CHANNELS, RigLog
from .replay import CHUNK_SAMPLES, replay

__all__ = [
    "Z95",
    "MAX_LOG_HALF_WIDTH",
    "MAX_OFFSET_HALF_WIDTH_N",
    "STATE_SCALE",
    "FD_STEP",
    "INTEGRATION_TOL",
    "MAX_N_SUB",
    "MIN_FIT_PERCENT",
    "FIT_JUDGED_CHANNEL",
    "MAX_RESIDUAL_MEAN",
    "SCALE_RANGE",
    "PoorFitError",
    "offset_advice",
    "fit_problem",
    "fit_percent",
    "integration_substeps",
    "calibrate",
    "validate",
]

Z95 = 1.959963984540054
#: unidentifiable when the 95 % interval is wider than a factor 2 either way (log) …
MAX_LOG_HALF_WIDTH = math.log(2.0)
#: … or wider than ± this [N] (force offset)
MAX_OFFSET_HALF_WIDTH_N = 1000.0
#: initial-state nuisance scaling: F [N], ẋ_p [m/s], P_L [Pa]
STATE_SCALE = np.array([100.0, 1e-3, 1e5])
#: finite-difference step in the scaled coordinates (0.01 % for log-scaled parameters): the
#: valve's √(P_s − sgn(u)·P_L) has a kink where P_L reaches the supply pressure, so much
#: smaller steps see roughness instead of the slope
FD_STEP = 1e-4

#: replay substeps: doubled from the default while doubling moves the simulated channels by
#: more than this share of the residual RMS (:func:`integration_substeps`), at most MAX_N_SUB
INTEGRATION_TOL = 0.01
MAX_N_SUB = 80

#: Fit-quality refusal (docs/calibration.md "When a calibration is refused"): a calibration
#: writes no plant file when the NRMSE fit % of the force (the load cell, always logged) is
#: below this — velocity and pressure sensors may be mostly noise (a correct 10 s fit can
#: explain a quarter of a velocity signal), so their fit % is reported, not judged — …
MIN_FIT_PERCENT = 50.0
FIT_JUDGED_CHANNEL = "force_N"
#: … or, on any fitted channel, the mean residual exceeds this share of the channel's
#: standard deviation (an offset the model cannot follow, e.g. a load-cell offset not
#: estimated; noise does not move it) …
MAX_RESIDUAL_MEAN = 0.2
#: … or the scale of measured on simulated (least-squares slope) lies outside this range
#: (a sensor gain or unit error)
SCALE_RANGE = (0.8, 1.25)


class PoorFitError(CalibrationError):
    """A fit refused by :func:`fit_problem`; carries the refused fit's simulated channels
    (for a figure of it) — never a plant file."""

    def __init__(self, message: str, simulated: dict[str, np.ndarray], held_out: bool = False) -> None:
        super().__init__(message)
        self.simulated, self.held_out = simulated, held_out


def offset_advice(names: tuple[str, ...] | None, held_out: bool = False) -> str:
    """What to do about a force offset: the full ``--params`` list to paste (``names``, the
    parameters fitted, plus force_offset_N), or, for a held-out log, the offset's cause."""
    if held_out:
        return " (an offset on the held-out log only: was the load cell re-zeroed between the two logs?)"
    names = tuple(DEFAULT_PARAMETERS if names is None else names)
    if FORCE_OFFSET in names:
        return f" ({FORCE_OFFSET} was estimated: the offset is not constant — drift, or the wrong channel?)"
    return f" estimate it with --params {','.join(names + (FORCE_OFFSET,))}"


def fit_problem(
    measured: dict[str, np.ndarray],
    simulated: dict[str, np.ndarray],
    names: tuple[str, ...] | None = None,
    held_out: bool = False,
) -> str | None:
    """The first evident fit problem over the channels as one phrase with the figure and
    its threshold, or None when the fit is usable.  ``names``: the parameters fitted
    (default: the default set), for the advice on a force offset; ``held_out``: the log is
    a held-out one (parameters fixed)."""
    for c, y in measured.items():
        yh = simulated[c]
        fit = fit_percent(y, yh)
        r = y - yh
        sd = float(np.std(y))
        dy = yh - yh.mean()
        den = float(np.dot(dy, dy))
        slope = float(np.dot(y - y.mean(), dy) / den) if den > 0 else float("nan")
        rel_mean = float(np.mean(r)) / sd if sd > 0 else float("nan")
        if not (math.isfinite(fit) and math.isfinite(rel_mean)):
            return f"{c}: the simulated channel is not finite (the model diverges on this log)"
        if abs(rel_mean) > MAX_RESIDUAL_MEAN:
            return (
                f"{c}: mean residual {float(np.mean(r)):+.4g} is {rel_mean:+.3g} x the channel's standard "
                f"deviation (allowed: |…| <= {MAX_RESIDUAL_MEAN:g}; fit {fit:.1f} %) — a sensor offset or gain error?"
                + (offset_advice(names, held_out) if c == "force_N" else "")
            )
        if not (math.isfinite(slope) and SCALE_RANGE[0] <= slope <= SCALE_RANGE[1]):
            return (
                f"{c}: measured is {slope:.3g} x simulated (allowed: {SCALE_RANGE[0]:g} .. "
                f"{SCALE_RANGE[1]:g}; fit {fit:.1f} %) — a sensor gain or unit error?"
            )
        if c == FIT_JUDGED_CHANNEL and fit < MIN_FIT_PERCENT:
            return (
                f"{c}: fit {fit:.1f} %; allowed: >= {MIN_FIT_PERCENT:g} % (the model does not explain "
                "the force: wrong channel, unmodelled dynamics or too little excitation)"
            )
    return None


def _non_finite(result: CalibrationResult) -> str | None:
    """The key of the first non-finite number a calibration result would report, else None."""
    hit = first_non_finite(
        {
            "estimates": result.estimates,
            "fit_percent": result.fit_percent,
            "residual_std": result.residual_std,
            "initial_state": result.initial_state,
            "ci95": result.ci95,
            "correlation": result.correlation,
        }
    )
    return None if hit is None else ".".join(map(str, hit[0]))


class _Problem:
    """Weighted simulation-error residuals of one log for a subset of free parameters."""

    def __init__(
        self,
        log: RigLog,
        nominal: PlantParameters,
        free: list[str],
        held: dict[str, float],
        weights: dict[str, float],
        n_sub: int,
    ) -> None:
        self.log, self.nominal, self.free, self.held, self.n_sub = log, nominal, free, held, n_sub
        self.bar = None  # progress bar (tqdm) counting replayed samples
        self.channels = log.outputs
        self.idx = [OUTPUT_CHANNELS.index(c) for c in self.channels]
        self.y = np.stack([log.columns[c] for c in self.channels])
        self.weights = weights
        self.w = np.array([weights[c] for c in self.channels])[:, None]
        self.vd, self.xd, self.vd_source = log.disturbance_input()
        self.u = log.valve_input_V
        f0 = float(log.columns["force_N"][0])
        v0 = float(log.columns.get("piston_velocity_m_s", [0.0])[0])
        p0 = (
            float(log.columns["load_pressure_Pa"][0])
            if "load_pressure_Pa" in log.columns
            else f0 / nominal.piston_area_m2
        )
        self.state_guess = np.array([f0, v0, p0])

    @property
    def n_free(self) -> int:
        return len(self.free)

    def values(self, x: np.ndarray) -> dict[str, float]:
        out = dict(self.held)
        for name, xi in zip(self.free, x[: self.n_free]):
            p = PARAMETERS[name]
            out[name] = nominal_value(self.nominal, name) * math.exp(xi) if p.log else xi * p.scale
        return out

    def scaled(self, values: dict[str, float]) -> np.ndarray:
        out = []
        for name in self.free:
            p = PARAMETERS[name]
            v = values[name]
            out.append(math.log(v / nominal_value(self.nominal, name)) if p.log else v / p.scale)
        return np.array(out)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = [], []
        for name in self.free:
            p = PARAMETERS[name]
            if p.log:
                nv = nominal_value(self.nominal, name)
                lo.append(math.log(p.low / nv))
                hi.append(math.log(p.high / nv))
            else:
                lo.append(p.low / p.scale)
                hi.append(p.high / p.scale)
        return (np.array(lo + [-np.inf] * 3), np.array(hi + [np.inf] * 3))

    def state(self, x: np.ndarray) -> np.ndarray:
        return self.state_guess + STATE_SCALE * x[self.n_free :]

    def simulate(self, X: np.ndarray) -> np.ndarray:
        """Rows of X (scaled) → simulated measured channels (m, n_channels, N)."""
        X = np.atleast_2d(X)
        vecs, x0s, offs = [], [], []
        for x in X:
            vals = self.values(x)
            vecs.append(apply_estimates(self.nominal, vals).vector())
            x0s.append(self.state(x))
            offs.append(vals.get(FORCE_OFFSET, 0.0))
        bar, m = self.bar, X.shape[0]
        y = replay(
            np.array(vecs),
            self.u,
            np.array(x0s),
            self.log.sample_period_s,
            self.vd,
            self.n_sub,
            progress=None if bar is None else (lambda k: _advance(bar, m * k, self.u.size > CHUNK_SAMPLES)),
            xd=self.xd,
        )[:, self.idx, :]
        if "force_N" in self.channels:
            y[:, self.channels.index("force_N"), :] += np.array(offs)[:, None]
        return y

    def residuals_of(self, y: np.ndarray) -> np.ndarray:
        r = (y - self.y[None]) * self.w[None]
        r = r.reshape(y.shape[0], -1)
        return np.where(np.isfinite(r), r, 1e12)

    def fun(self, x: np.ndarray) -> np.ndarray:
        return self.residuals_of(self.simulate(x))[0]

    def jac(self, x: np.ndarray) -> np.ndarray:
        """Central differences (all 2·n columns in one batched replay)."""
        E = FD_STEP * np.eye(x.size)
        R = self.residuals_of(self.simulate(np.vstack([x + E, x - E])))
        return ((R[: x.size] - R[x.size :]) / (2 * FD_STEP)).T


def _advance(bar, n: int, long_log: bool) -> None:
    """Count ``n`` replayed samples; on a long log (chunked replays, each chunk a visible
    step) draw the bar at every chunk once its delay has passed."""
    drawn = bar.update(n)
    if long_log and not drawn and not bar.disable and time.time() >= bar.start_t + bar.delay:
        bar.refresh()


def _bar_shape() -> dict:
    """tqdm's size options: a fixed 80 x 24 when stderr is a terminal that reports no size
    (a pseudo-terminal without one, as test harnesses and some CI runners make: tqdm would
    draw an empty or hidden bar — silence), else follow the terminal."""
    import os
    import sys

    try:
        size = os.get_terminal_size(sys.stderr.fileno())
    except (OSError, ValueError, AttributeError):
        return {"dynamic_ncols": True}
    if size.columns > 0 and size.lines > 0:
        return {"dynamic_ncols": True}
    return {"ncols": size.columns or 80, "nrows": size.lines or 24}


def fit_percent(y: np.ndarray, yhat: np.ndarray) -> float:
    """100·(1 − ‖y − ŷ‖/‖y − ȳ‖) [%] (NRMSE fit; 100 = perfect, 0 = no better than the mean)."""
    den = float(np.linalg.norm(y - y.mean()))
    if den == 0.0:
        return float("nan")
    return 100.0 * (1.0 - float(np.linalg.norm(y - yhat)) / den)


def _solve(prob: _Problem, x0: np.ndarray, max_nfev: int) -> least_squares:
    lo, hi = prob.bounds()
    x0 = np.clip(x0, lo + 1e-9, hi - 1e-9)
    with np.errstate(over="ignore", invalid="ignore"):  # far-off trial points: scored, not warned
        return _least_squares(prob, x0, lo, hi, max_nfev)


def _least_squares(prob: _Problem, x0: np.ndarray, lo: np.ndarray, hi: np.ndarray, max_nfev: int):
    return least_squares(
        prob.fun,
        x0,
        jac=prob.jac,
        bounds=(lo, hi),
        method="trf",
        x_scale=1.0,
        max_nfev=max_nfev,
        xtol=1e-10,
        ftol=1e-12,
        gtol=1e-10,
    )


def integration_substeps(prob: _Problem, x: np.ndarray) -> int:
    """RK4 substeps per sample for the replay at the scaled point ``x``: ``prob.n_sub``
    doubled (up to :data:`MAX_N_SUB`) while doubling it again still moves a simulated
    channel by more than :data:`INTEGRATION_TOL` of that channel's residual RMS."""
    scale = np.sqrt(np.mean((prob.simulate(x)[0] - prob.y) ** 2, axis=1))
    n = prob.n_sub
    while n < MAX_N_SUB:
        coarse = _Problem(prob.log, prob.nominal, prob.free, prob.held, prob.weights, n)
        fine = _Problem(prob.log, prob.nominal, prob.free, prob.held, prob.weights, 2 * n)
        d = np.sqrt(np.mean((fine.simulate(x) - coarse.simulate(x))[0] ** 2, axis=1))
        if np.all(d <= INTEGRATION_TOL * scale):
            break
        n *= 2
    return n


def _rivals_refined(prob: _Problem, best, ends: list[np.ndarray], std: np.ndarray, max_nfev: int) -> set[str]:
    """The parameters that another start's end point, polished with the refined replay
    (``prob``: its substeps and channel weights), fits as well as ``best`` (likelihood ratio
    within the 95 % χ² bound) at a value outside their interval (``std``: the refined fit's
    σ in the scaled coordinates).  On the coarse replay the integration error of a valve-flow
    kink makes the cost rough, and the starts end apart by more than the interval of the
    refined fit although they share one optimum."""
    dof = max(best.fun.size - best.x.size, 1)
    as_good = best.cost * (1.0 + chi2.ppf(0.95, best.x.size) / dof)
    out = set()
    for x in ends:
        sol = _solve(prob, x, max_nfev)
        if sol.cost <= as_good:
            out |= {n for i, n in enumerate(prob.free) if abs(sol.x[i] - best.x[i]) > Z95 * std[i]}
    return out


def _too_uncertain(name: str, std_scaled: float) -> bool:
    p = PARAMETERS[name]
    if not math.isfinite(std_scaled):
        return True
    if p.log:
        return Z95 * std_scaled > MAX_LOG_HALF_WIDTH
    return Z95 * std_scaled * p.scale > MAX_OFFSET_HALF_WIDTH_N


def _progress_bar(progress: bool | None, desc: str):
    """The replayed-samples bar on stderr (see :func:`calibrate`), or None."""
    if progress is False:
        return None
    from tqdm import tqdm

    return tqdm(
        desc=desc,
        unit=" samples",
        unit_scale=True,
        bar_format="{desc}{n_fmt} samples replayed [{elapsed}, {rate_fmt}]",
        delay=1.0 if progress is None else 0.0,
        disable=None if progress is None else False,
        **_bar_shape(),
    )


def calibrate(
    log: RigLog,
    names: tuple[str, ...] = DEFAULT_PARAMETERS,
    *,
    nominal: PlantParameters = PAPER_PARAMETERS,
    n_starts: int = 3,
    seed: int = 0,
    n_sub: int = 10,
    max_nfev: int = 60,
    progress: bool | None = None,
) -> CalibrationResult:
    """Estimate ``names`` from ``log`` (see the module docstring).  ``progress``: a progress
    bar on stderr (replayed samples, the start being fitted); None = only when stderr is a
    terminal and the fit takes longer than a second."""
    bar = _progress_bar(progress, "calibrate")
    try:
        return _calibrate(log, names, nominal, n_starts, seed, n_sub, max_nfev, bar)
    finally:
        if bar is not None:
            bar.close()


def _calibrate(log, names, nominal, n_starts, seed, n_sub, max_nfev, bar) -> CalibrationResult:
    t0 = time.perf_counter()
    names = tuple(names)
    for n in names:
        if n not in PARAMETERS:
            raise CalibrationError(f"unknown parameter {n!r}; allowed: {', '.join(PARAMETERS)}")
    # channel weights: first the signal spread, then each channel's residual RMS
    weights = {c: 1.0 / max(float(np.std(log.columns[c])), 1e-300) for c in log.outputs}
    prob = _Problem(log, nominal, list(names), {}, weights, n_sub)
    prob.bar = bar
    rng = np.random.default_rng(seed)
    starts = [np.zeros(prob.n_free)]
    for _ in range(max(n_starts, 1) - 1):  # factors log-uniform in ×[1/2, 2]
        starts.append(
            np.array([rng.uniform(-math.log(2), math.log(2)) if PARAMETERS[n].log else 0.0 for n in names])
        )
    best, tried, ends = None, [], []
    for k, s in enumerate(starts):
        if bar is not None:
            bar.set_description(f"calibrate (start {k + 1}/{len(starts)})", refresh=False)
        sol = _solve(prob, np.concatenate([s, np.zeros(3)]), max_nfev)
        tried.append(
            {
                "start": prob.values(np.concatenate([s, np.zeros(3)])),
                "cost": float(sol.cost),
                "nfev": int(sol.nfev),
            }
        )
        ends.append(sol.x)
        if best is None or sol.cost < best.cost:
            best = sol
    # the starts, judged with the weights they were fitted with: an end point that fits as
    # well (likelihood ratio within the 95 % χ² bound) but lies outside a parameter's
    # interval makes that interval a lie
    cov0 = hac_covariance(best.jac, best.fun, len(prob.channels))[0]
    std0 = np.sqrt(np.maximum(np.diag(cov0), 0.0))
    dof = max(best.fun.size - best.x.size, 1)
    as_good = best.cost * (1.0 + chi2.ppf(0.95, best.x.size) / dof)
    rival, rival_ends = set(), []
    for x in ends:
        if 0.5 * float(np.sum(prob.fun(x) ** 2)) <= as_good:
            flagged = {n for i, n in enumerate(prob.free) if abs(x[i] - best.x[i]) > Z95 * std0[i]}
            rival |= flagged
            if flagged:
                rival_ends.append(x)
    # the replay's integration error at the optimum: finer substeps until it is negligible
    # against the residuals (a load pressure that reaches the supply pressure puts a kink in
    # the valve flow that 10 substeps integrate to first order only)
    n_fine, n_coarse = integration_substeps(prob, best.x), n_sub
    # re-weight by the residual RMS per channel and polish
    if len(prob.channels) > 1 or n_fine != n_sub:
        r = prob.simulate(best.x)[0] - prob.y
        if len(prob.channels) > 1:
            weights = {
                c: 1.0 / max(float(np.sqrt(np.mean(r[i] ** 2))), 1e-300) for i, c in enumerate(prob.channels)
            }
        n_sub = n_fine
        prob = _Problem(log, nominal, list(names), {}, weights, n_sub)
        prob.bar = bar
        if bar is not None:
            bar.set_description("calibrate (polish)", refresh=False)
        best = _solve(prob, best.x, max_nfev)
    # identifiability from the marginal intervals of the joint fit (correlations included)
    cov, bandwidth, classical = hac_covariance(best.jac, best.fun, len(prob.channels))
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    if rival_ends and n_sub != n_coarse:
        rival = _rivals_refined(prob, best, rival_ends, std, max_nfev)
    widening = std / np.sqrt(np.maximum(np.diag(classical), 1e-300))
    lo, hi = prob.bounds()
    at_bound = (np.abs(best.x - lo) < 1e-3) | (np.abs(best.x - hi) < 1e-3)
    unident = [n for i, n in enumerate(prob.free) if _too_uncertain(n, std[i]) or at_bound[i] or n in rival]
    fitted = prob.values(best.x)
    values = {n: (nominal_value(nominal, n) if n in unident else fitted[n]) for n in names}
    estimates = {n: float(values[n]) for n in names}
    ci95: dict[str, list[float] | None] = dict.fromkeys(names)
    std_scaled: dict[str, float] = {}
    ident = [i for i, n in enumerate(prob.free) if n not in unident]
    widen = {prob.free[i]: float(widening[i]) for i in ident}
    for i in ident:
        n = prob.free[i]
        p = PARAMETERS[n]
        std_scaled[n] = float(std[i])
        v = estimates[n]
        ci95[n] = (
            [v * math.exp(-Z95 * std[i]), v * math.exp(Z95 * std[i])]
            if p.log
            else [v - Z95 * std[i] * p.scale, v + Z95 * std[i] * p.scale]
        )
    d = np.sqrt(np.maximum(np.diag(cov), 1e-300))
    corr = cov / np.outer(d, d)
    correlation = {
        prob.free[i]: {prob.free[j]: float(np.clip(corr[i, j], -1, 1)) for j in ident} for i in ident
    }
    # the plant as reported: unidentifiable parameters at their nominal values
    held = _Problem(
        log,
        nominal,
        [n for n in prob.free if n not in unident],
        {n: values[n] for n in unident},
        weights,
        n_sub,
    )
    prob, best_x = held, np.concatenate([held.scaled(values), best.x[prob.n_free :]])
    y = prob.simulate(best_x)[0]
    fits = {c: fit_percent(prob.y[i], y[i]) for i, c in enumerate(prob.channels)}
    resid = {c: float(np.sqrt(np.mean((prob.y[i] - y[i]) ** 2))) for i, c in enumerate(prob.channels)}
    problem = fit_problem(
        {c: prob.y[i] for i, c in enumerate(prob.channels)},
        {c: y[i] for i, c in enumerate(prob.channels)},
        names,
    )
    if problem is not None:
        raise PoorFitError(
            f"{log.path}: poor fit, refused: {problem}", {c: y[i] for i, c in enumerate(prob.channels)}
        )
    x0 = prob.state(best_x)
    whiteness = {c: ljung_box(prob.y[i] - y[i]) for i, c in enumerate(prob.channels)}
    result = CalibrationResult(
        names=names,
        estimates=estimates,
        ci95=ci95,
        std_scaled=std_scaled,
        correlation=correlation,
        unidentifiable=list(unident),
        fit_percent=fits,
        residual_std=resid,
        initial_state={
            "force_N": float(x0[0]),
            "piston_velocity_m_s": float(x0[1]),
            "load_pressure_Pa": float(x0[2]),
        },
        plant=apply_estimates(nominal, values),
        force_offset_N=float(values.get(FORCE_OFFSET, 0.0)),
        channels=tuple(prob.channels),
        simulated={c: y[i] for i, c in enumerate(prob.channels)},
        disturbance_source=prob.vd_source,
        n_starts=len(starts),
        cost=float(best.cost),
        wall_s=time.perf_counter() - t0,
        nominal=nominal,
        n_sub=n_sub,
        starts=tried,
        ci95_method=f"{CI95_METHOD}, L = {bandwidth} samples",
        residual_whiteness=whiteness,
        interval_widening=widen,
    )
    bad = _non_finite(result)
    if bad is not None:
        raise CalibrationError(f"{log.path}: the fit gives a non-finite {bad}; refused (nothing written)")
    return result


def validate(
    log: RigLog,
    plant: PlantParameters,
    force_offset_N: float = 0.0,
    n_sub: int = 10,
    progress: bool | None = None,
) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Fit % per channel of ``plant`` on a held-out log (only its initial state is
    estimated, parameters fixed) and the simulated channels.  ``progress`` as for
    :func:`calibrate`."""
    held = {n: float(getattr(plant, n)) for n, p in PARAMETERS.items() if p.plant_field}
    held[FORCE_OFFSET] = force_offset_N
    weights = {c: 1.0 / max(float(np.std(log.columns[c])), 1e-300) for c in log.outputs}
    prob = _Problem(log, plant, [], held, weights, n_sub)
    prob.bar = _progress_bar(progress, "validate")
    try:
        sol = least_squares(prob.fun, np.zeros(3), jac=prob.jac, method="trf", max_nfev=30)
        y = prob.simulate(sol.x)[0]
    finally:
        if prob.bar is not None:
            prob.bar.close()
    problem = fit_problem(
        {c: prob.y[i] for i, c in enumerate(prob.channels)},
        {c: y[i] for i, c in enumerate(prob.channels)},
        held_out=True,
    )
    if problem is not None:
        raise PoorFitError(
            f"{log.path}: held-out log: poor fit, refused: {problem}",
            {c: y[i] for i, c in enumerate(prob.channels)},
            held_out=True,
        )
    return (
        {c: fit_percent(prob.y[i], y[i]) for i, c in enumerate(prob.channels)},
        {c: y[i] for i, c in enumerate(prob.channels)},
    )
