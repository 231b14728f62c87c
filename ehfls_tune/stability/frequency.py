"""Frequency response of the linearised 1 kHz loop and its check by sine dwells (docs/model.md §6).

The loop is linearised at the operating force F0 (the equilibrium of
:func:`~ehfls_tune.stability.linearise.linearise`, relays dropped) by running
:func:`~ehfls_tune.sim.sample.closed_loop_sample` and the plant's
:func:`~ehfls_tune.sim.sample.plant_substeps` on CasADi symbols.  With ξ = (F, ẋ_p, P_L,
memory), r = (F_r, Ḟ_r, F̈_r, F⃛_r), w = (x_d, ẋ_d, x_c) of the disturbance actuator and k
samples of computation delay, at z = e^{jωT}:

    z ξ = A_x ξ + B_u z^{-k} u + B_r r + B_w w,      u = K_x ξ + K_r r + K_w w

(A_x: ∂ξ⁺/∂ξ with the valve voltage held; B_u: ∂ξ⁺/∂u; K_·: ∂u_cmd/∂·).  A sine
F_r = e^{jωt} has the exact sampled derivatives r = ((jω)^n), the disturbance actuator
(x_d, ẋ_d)⁺ = A_d (x_d, ẋ_d) + b_d x_c follows its own servo.  Outputs:

* force tracking T(e^{jωT}) = F/F_r;
* surplus force S = (F_r − F)/x_d [N/mm]: force error per unit disturbance-actuator motion;
* the loop broken at the valve command, G(z) = −K_x (zI − A_x)^{-1} B_u z^{-k}
  (closed loop 1/(1 + G)): gain, phase and delay margins.

``bandwidth_Hz``: first frequency where |T| < −3 dB; ``double_ten_Hz``: first frequency
where | |T| − 1 | > 10 % or the phase lag exceeds 10° (both interpolated on the grid).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..control import get_controller
from ..model.parameters import PAPER_PARAMETERS, PlantParameters
from ..model.scenarios import MAX_DELAY_SAMPLES, timing_dict
from .check import finite_or_none  # plain float, None when absent or non-finite (strict JSON)
from .delay import check_delay
from .linearise import linearisation_gains, linearise
from .sample_map import N_PLANT, one_sample_map, symbolic_sample_inputs

__all__ = [
    "MAX_DELAY_SAMPLES",
    "LoopPieces",
    "FrequencyResponse",
    "loop_pieces",
    "frequency_grid",
    "frequency_response",
    "frequency_metrics",
    "sine_dwells",
    "timing_of",
    "verify",
    "settle_time",
    "dwell_frequencies",
    "grid_margins",
]


def timing_of(delay_samples: int, sample_period_s: float = 0.001) -> dict:
    """The timing dict of ``delay_samples`` (``model.scenarios.timing_dict``)."""
    out = dict(timing_dict(int(delay_samples)))
    out["sample_period_s"] = float(sample_period_s)
    return out


@functools.cache
def _casadi_pieces(controller: str, n_gains: int, tail: tuple[float, ...], n_sub: int):
    """CasADi Function (ξ, ref[4], w[3], gains, nominal, true) → (A_cl, B_r,cl, B_w,cl,
    K_x, K_r, K_w, B_u, A_d, b_d, u_cmd) of one sample, the closed-loop Jacobians from
    :func:`closed_loop_sample`, B_u and the disturbance actuator's (A_d, b_d) from
    :func:`plant_substeps` at the applied voltage."""
    import casadi as ca

    from ..model.ops import clip
    from ..model.parameters import TS, UMAX
    from ..model.symbolic import symbolic
    from ..sim.sample import closed_loop_sample, plant_substeps

    spec = get_controller(controller)
    sy = symbolic_sample_inputs(spec, n_gains, tail)
    xi, ref, nom, tl = sy.xi, sy.ref, sy.nom, sy.true_l
    w = ca.SX.sym("w", 3)
    out, ucmd = closed_loop_sample(
        spec, symbolic, sy.xi_l, sy.ref_l, sy.g_l, sy.nom_l, tl, n_sub, (w[0], w[1], w[2]), numeric=False
    )
    nxt = ca.vertcat(*out)
    u = ca.SX.sym("u")
    plant = symbolic(plant_substeps)(xi[0], xi[1], xi[2], w[0], w[1], u, w[2], n_sub, nom[TS] / n_sub, tl)
    p3, dist = ca.vertcat(*plant[:3]), ca.vertcat(*plant[3:])
    u_applied = symbolic(clip)(ucmd, -nom[UMAX], nom[UMAX])
    bu = ca.substitute(ca.jacobian(p3, u), u, u_applied)
    jd = ca.jacobian(dist, w)
    return ca.Function(
        "frequency_pieces",
        [xi, ref, w, sy.gains, nom, sy.true],
        [
            ca.jacobian(nxt, xi),
            ca.jacobian(nxt, ref),
            ca.jacobian(nxt, w),
            ca.jacobian(ucmd, xi),
            ca.jacobian(ucmd, ref),
            ca.jacobian(ucmd, w),
            bu,
            jd[:, :2],
            jd[:, 2],
            ucmd,
        ],
    )


@dataclass(frozen=True)
class LoopPieces:
    """The loop linearised at one operating point (SI; module docstring for the symbols).

    ``A_x`` (n, n), ``B_u`` (n,), ``B_r`` (n, 4), ``B_w`` (n, 3), ``K_x`` (n,), ``K_r`` (4,),
    ``K_w`` (3,), ``A_d`` (2, 2), ``b_d`` (2,); ``A_cl`` = A_x + B_u K_x the delay-free
    closed-loop Jacobian; ``force_N`` F0, ``u_cmd_V`` the command there, ``saturated``,
    ``converged`` (equilibrium found), ``sample_period_s``.
    """

    A_x: np.ndarray
    B_u: np.ndarray
    B_r: np.ndarray
    B_w: np.ndarray
    K_x: np.ndarray
    K_r: np.ndarray
    K_w: np.ndarray
    A_d: np.ndarray
    b_d: np.ndarray
    A_cl: np.ndarray
    force_N: float
    u_cmd_V: float
    saturated: bool
    converged: bool
    sample_period_s: float
    scale: np.ndarray

    def closed_loop_radius(self, delay_samples: int = 0) -> float:
        """Spectral radius of the closed loop with ``delay_samples`` pending commands (ξ
        augmented with the k commands in flight), memory modes the plant neither sees nor
        drives removed (:func:`~ehfls_tune.stability.minimal.minimal_part` of A_cl: the
        same modes with any delay, the memory neither sees u nor feeds the queue)."""
        from .batch_map import jacobian_in_range
        from .minimal import minimal_part

        k = check_delay(delay_samples)
        s = self.scale
        at = self.A_cl / s[:, None] * s[None, :]
        if not jacobian_in_range(at):
            return math.inf
        q = minimal_part(at).Q
        n, nm = self.A_x.shape[0], q.shape[1]
        t = np.zeros((n + k, N_PLANT + nm + k))  # kept coordinates of (plant, memory, queue)
        t[:N_PLANT, :N_PLANT] = np.eye(N_PLANT)
        t[N_PLANT:n, N_PLANT : N_PLANT + nm] = q
        t[n:, N_PLANT + nm :] = np.eye(k)
        a = np.zeros((n + k, n + k))
        a[:n, :n] = self.A_x / s[:, None] * s[None, :]
        if k == 0:
            a[:n, :n] += np.outer(self.B_u / s, self.K_x * s)
        else:
            a[:n, n] = self.B_u / s  # the oldest pending command is applied now
            a[n : n + k - 1, n + 1 : n + k] = np.eye(k - 1)  # the queue moves up
            a[n + k - 1, :n] = self.K_x * s  # the newest command enters the queue
        a = t.T @ a @ t
        if not np.all(np.isfinite(a)):
            return math.inf
        return float(np.max(np.abs(np.linalg.eigvals(a))))


def loop_pieces(
    controller: str,
    gains: Mapping[str, float],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    plant: PlantParameters | None = None,
    force_N: float = 5e3,
    n_sub: int = 10,
) -> LoopPieces:
    """The loop of ``gains`` linearised at the equilibrium at ``force_N`` [N] on the true
    ``plant`` (default: ``nominal``), the controller on ``nominal`` (relays dropped)."""
    from ..model.parameters import TS

    spec = get_controller(controller)
    plant = nominal if plant is None else plant
    m = one_sample_map(spec, linearisation_gains(spec, gains), options, plant, nominal, n_sub)
    lin = linearise(m, float(force_N))
    ng = len(spec.gains)
    fn = _casadi_pieces(spec.name, ng, tuple(m.gains[ng:]), m.n_sub)
    res = fn(lin.state, [force_N, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0], m.gains[:ng], m.nominal, m.true)
    a_cl, br, bw, kx, kr, kw, bu, ad, bd, _ = (np.asarray(r, dtype=float) for r in res)
    kx = kx.ravel()
    bu = np.concatenate([bu.ravel(), np.zeros(kx.size - N_PLANT)])  # the memory does not see u
    return LoopPieces(
        A_x=a_cl - np.outer(bu, kx),
        B_u=bu,
        B_r=br - np.outer(bu, kr.ravel()),
        B_w=bw - np.outer(bu, kw.ravel()),
        K_x=kx,
        K_r=kr.ravel(),
        K_w=kw.ravel(),
        A_d=ad,
        b_d=bd.ravel(),
        A_cl=a_cl,
        force_N=float(force_N),
        u_cmd_V=float(lin.u_cmd_V),
        saturated=bool(lin.saturated),
        converged=bool(lin.converged),
        sample_period_s=float(m.nominal[TS]),
        scale=np.asarray(lin.scale, dtype=float),
    )


def frequency_grid(n: int = 1000, low_Hz: float = 0.1, sample_period_s: float = 1e-3) -> np.ndarray:
    """``n`` log-spaced frequencies [Hz] from ``low_Hz`` to Nyquist 1/(2T)."""
    return np.geomspace(low_Hz, 0.5 / sample_period_s, int(n))


def _solve(p: LoopPieces, z: np.ndarray, delay: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """ξ phasors (nf, n) of (zI − A_x − B_u z^{-k} K_x) ξ = rhs (nf, n)."""
    n = p.A_x.shape[0]
    m = z[:, None, None] * np.eye(n) - p.A_x[None] - delay[:, None, None] * np.outer(p.B_u, p.K_x)[None]
    with np.errstate(all="ignore"):
        return np.linalg.solve(m, rhs[..., None])[..., 0]


@dataclass(frozen=True)
class FrequencyResponse:
    """Linear frequency response of one loop (module docstring).

    ``frequencies_Hz`` (nf,); ``tracking`` T = F/F_r (complex); ``surplus_N_per_mm``
    (F_r − F)/x_d [N/mm] (complex); ``loop`` G = −K_x(zI − A_x)^{-1}B_u z^{-k} (complex);
    ``delay_samples``; ``pieces`` the linearisation; ``stable`` closed-loop spectral
    radius < 1.
    """

    frequencies_Hz: np.ndarray
    tracking: np.ndarray
    surplus_N_per_mm: np.ndarray
    loop: np.ndarray
    delay_samples: int
    pieces: LoopPieces
    spectral_radius: float

    @property
    def stable(self) -> bool:
        return bool(self.spectral_radius < 1.0 and not self.pieces.saturated)

    @property
    def magnitude_dB(self) -> np.ndarray:
        return _dB(self.tracking)

    @property
    def phase_deg(self) -> np.ndarray:
        """Unwrapped phase of F/F_r [deg] (starting in (−180, 180] at the lowest frequency)."""
        return _unwrapped_deg(self.tracking)

    @property
    def surplus_magnitude_dB(self) -> np.ndarray:
        """20 log10 |(F_r − F)/x_d| with x_d in mm (0 dB = 1 N/mm)."""
        return _dB(self.surplus_N_per_mm)

    @property
    def surplus_phase_deg(self) -> np.ndarray:
        return _unwrapped_deg(self.surplus_N_per_mm)

    @property
    def bandwidth_Hz(self) -> float:
        """First −3 dB crossing of |F/F_r| [Hz]; Nyquist if it never drops below; 0 for an
        unstable loop."""
        if not self.stable:
            return 0.0
        return _first_crossing(self.frequencies_Hz, self.magnitude_dB + 3.0)

    @property
    def double_ten_Hz(self) -> float:
        """Highest frequency up to which | |T| − 1 | ≤ 10 % and the phase lag ≤ 10° [Hz]
        (Nyquist if never violated; 0 for an unstable loop)."""
        if not self.stable:
            return 0.0
        amp = 0.1 - np.abs(np.abs(self.tracking) - 1.0)
        lag = 10.0 + self.phase_deg
        f = self.frequencies_Hz
        return min(_first_crossing(f, amp), _first_crossing(f, lag))

    def margins(self) -> dict:
        """``gain_margin_dB`` (smallest gain increase to instability, None if unbounded on
        the grid), ``gain_margin_low_dB`` (largest gain decrease, negative dB, None if none),
        ``phase_margin_deg``, ``delay_margin_samples`` (extra delay the loop tolerates:
        PM/(ω_c T), the smallest over the gain crossovers; None without crossover),
        ``crossover_Hz`` (that crossover's frequency); all None for an unstable loop (the
        margins of a stable loop only)."""
        mg = grid_margins(self.frequencies_Hz, self.loop, self.pieces.sample_period_s)
        return mg if self.stable else dict.fromkeys(mg)

    def to_dict(self) -> dict:
        """The JSON-ready report (strict JSON: non-finite → None)."""
        out = {
            "frequencies_Hz": _list(self.frequencies_Hz),
            "magnitude_dB": _list(self.magnitude_dB),
            "phase_deg": _list(self.phase_deg),
            "surplus_magnitude_dB_N_per_mm": _list(self.surplus_magnitude_dB),
            "surplus_phase_deg": _list(self.surplus_phase_deg),
            "bandwidth_Hz": finite_or_none(self.bandwidth_Hz),
            "double_ten_Hz": finite_or_none(self.double_ten_Hz),
        }
        mg = self.margins()
        out.update({k: finite_or_none(v) for k, v in mg.items()})
        p = self.pieces
        out.update(
            stable=self.stable,
            spectral_radius=finite_or_none(self.spectral_radius),
            operating_force_N=p.force_N,
            operating_u_cmd_V=finite_or_none(p.u_cmd_V),
            saturated=p.saturated,
            equilibrium_converged=p.converged,
            timing=timing_of(self.delay_samples, p.sample_period_s),
        )
        return out


def _dB(h: np.ndarray) -> np.ndarray:
    """20 log10 |h| (−inf at a zero)."""
    with np.errstate(divide="ignore"):
        return 20 * np.log10(np.abs(h))


def _unwrapped_deg(h: np.ndarray) -> np.ndarray:
    """The phase of ``h`` along the frequency grid, unwrapped [deg]."""
    return np.degrees(np.unwrap(np.angle(h)))


def _list(a: np.ndarray) -> list:
    return [finite_or_none(v) for v in np.asarray(a, dtype=float)]


def _first_crossing(f: np.ndarray, y: np.ndarray) -> float:
    """First frequency where y goes from ≥ 0 to < 0 (interpolated in log f); f[0]·0 = 0
    if y[0] < 0; f[-1] if never (or NaN: treated as < 0)."""
    bad = ~(y >= 0)
    if not bad.any():
        return float(f[-1])
    i = int(np.argmax(bad))
    if i == 0:
        return 0.0
    y0, y1 = y[i - 1], y[i]
    if not np.isfinite(y1):
        return float(f[i - 1])
    s = y0 / (y0 - y1)
    return float(np.exp(np.log(f[i - 1]) + s * (np.log(f[i]) - np.log(f[i - 1]))))


def grid_margins(f: np.ndarray, g: np.ndarray, sample_period_s: float = 1e-3) -> dict:
    """Margins of the loop transfer G(e^{jωT}) on the grid f [Hz] (closed loop 1/(1 + G)),
    crossings interpolated linearly in log f, Nyquist (where G is real) included when the
    grid ends there (keys: :meth:`FrequencyResponse.margins`)."""
    mag = np.abs(g)
    logm = np.log10(np.where(mag > 0, mag, 1e-300))
    ph = np.unwrap(np.angle(g))
    lf = np.log(f)
    gm_up, gm_low = math.inf, -math.inf
    # phase crossovers: arg G = −180° (mod 360°)
    q = (ph + np.pi) / (2 * np.pi)
    for i in np.nonzero(np.floor(q[:-1]) != np.floor(q[1:]))[0]:
        level = np.floor(max(q[i], q[i + 1]))
        s = (level - q[i]) / (q[i + 1] - q[i])
        gm = -20.0 * float(logm[i] + s * (logm[i + 1] - logm[i]))
        if gm > 0:
            gm_up = min(gm_up, gm)
        else:
            gm_low = max(gm_low, gm)
    if abs(2 * f[-1] * sample_period_s - 1) < 1e-9 and g[-1].real < 0:  # G(−1) is real
        gm = -20.0 * float(logm[-1])
        gm_up, gm_low = (min(gm_up, gm), gm_low) if gm > 0 else (gm_up, max(gm_low, gm))
    pm, dm, fc = math.inf, math.inf, None
    for i in np.nonzero(np.sign(logm[:-1]) != np.sign(logm[1:]))[0]:
        s = logm[i] / (logm[i] - logm[i + 1])
        phc = ph[i] + s * (ph[i + 1] - ph[i])
        wc = 2 * np.pi * float(np.exp(lf[i] + s * (lf[i + 1] - lf[i])))
        m = math.degrees((phc + np.pi + np.pi) % (2 * np.pi) - np.pi)  # 180° + arg G in [−180, 180)
        if abs(m) < abs(pm):
            pm = m
        d = math.radians(m % 360.0) / (wc * sample_period_s)  # delay rotates G clockwise
        if d < dm:
            dm, fc = d, wc / (2 * np.pi)
    return {
        "gain_margin_dB": gm_up if math.isfinite(gm_up) else None,
        "gain_margin_low_dB": gm_low if math.isfinite(gm_low) else None,
        "phase_margin_deg": pm if math.isfinite(pm) else None,
        "delay_margin_samples": dm if math.isfinite(dm) else None,
        "crossover_Hz": fc,
    }


def frequency_response(
    controller: str,
    gains: Mapping[str, float],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    plant: PlantParameters | None = None,
    delay_samples: int = 0,
    force_N: float = 5e3,
    frequencies_Hz: Sequence[float] | None = None,
    n_sub: int = 10,
    pieces: LoopPieces | None = None,
) -> FrequencyResponse:
    """F/F_r, surplus force and the loop transfer of ``gains`` (module docstring) on the
    grid ``frequencies_Hz`` (default :func:`frequency_grid`), ``delay_samples`` k ∈ 0..4."""
    k = check_delay(delay_samples)
    p = pieces or loop_pieces(controller, gains, options, nominal, plant, force_N, n_sub)
    ts = p.sample_period_s
    f = frequency_grid(sample_period_s=ts) if frequencies_Hz is None else np.asarray(frequencies_Hz, float)
    w = 2 * np.pi * f
    z = np.exp(1j * w * ts)
    d = z ** (-k)
    n = p.A_x.shape[0]
    # tracking: r = ((jω)^n) for F_r = e^{jωt}
    r = (1j * w[:, None]) ** np.arange(4)[None, :]
    xi = _solve(p, z, d, r @ p.B_r.T + (d * (r @ p.K_r))[:, None] * p.B_u[None])
    tracking = xi[:, 0]
    # surplus force: x_c = e^{jωt}; (x_d, ẋ_d) through the actuator's servo
    with np.errstate(all="ignore"):
        xd = np.linalg.solve(
            z[:, None, None] * np.eye(2) - p.A_d[None], np.broadcast_to(p.b_d, (f.size, 2))[..., None]
        )[..., 0]
    wv = np.column_stack([xd, np.ones(f.size)])
    xi_w = _solve(p, z, d, wv @ p.B_w.T + (d * (wv @ p.K_w))[:, None] * p.B_u[None])
    with np.errstate(all="ignore"):
        surplus = -xi_w[:, 0] / xd[:, 0] * 1e-3  # N/m → N/mm
        # loop broken at the valve command
        ol = np.linalg.solve(
            z[:, None, None] * np.eye(n) - p.A_x[None], np.broadcast_to(p.B_u, (f.size, n))[..., None]
        )[..., 0]
    loop = -(ol @ p.K_x) * d
    return FrequencyResponse(f, tracking, surplus, loop, k, p, p.closed_loop_radius(k))


def frequency_metrics(
    controller: str,
    gains_list: Sequence[Mapping[str, float]],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    delay_samples: int = 0,
    force_N: float = 5e3,
    n_sub: int = 10,
) -> dict[str, np.ndarray]:
    """``bandwidth_Hz`` and ``double_ten_Hz`` (n,) of each gain set at the nominal plant
    (study objectives and constraints; 0 where the loop is unstable or not linearisable)."""
    out = {"bandwidth_Hz": np.zeros(len(gains_list)), "double_ten_Hz": np.zeros(len(gains_list))}
    for i, g in enumerate(gains_list):
        try:
            with np.errstate(all="ignore"):
                fr = frequency_response(
                    controller, g, options, nominal, delay_samples=delay_samples, force_N=force_N, n_sub=n_sub
                )
                out["bandwidth_Hz"][i] = fr.bandwidth_Hz
                out["double_ten_Hz"][i] = fr.double_ten_Hz
        except (np.linalg.LinAlgError, ValueError, OverflowError, ZeroDivisionError):
            pass  # not linearisable: 0 Hz (the failing value)
    return out


#: a dwell counts as linear when the valve never saturates, the output's departure from the
#: fitted sine (harmonics, chattering) is at most LINEAR_DISTORTION of its amplitude and the
#: dwell at half the amplitude gives the same response within SUPERPOSITION_DB / _DEG
#: (superposition: catches amplitude-dependent effects such as adaptation driven by products
#: of states, boundary layers, relays)
LINEAR_DISTORTION = 0.05
SUPERPOSITION_DB = 0.2
SUPERPOSITION_DEG = 1.0
#: verify tolerances: dwell vs linear curve
VERIFY_DB = 1.0
VERIFY_DEG = 5.0


def dwell_frequencies(bandwidth_Hz: float, n: int = 6, sample_period_s: float = 1e-3) -> np.ndarray:
    """``n`` log-spaced dwell frequencies [Hz] from 1 Hz to min(bandwidth, 0.35/T) — up to
    and past 0.7·bandwidth, below 0.7·Nyquist."""
    hi = min(max(float(bandwidth_Hz), 10.0), 0.35 / sample_period_s)
    return np.geomspace(1.0, hi, int(n))


def _fit_sine(t: np.ndarray, y: np.ndarray, f: float) -> tuple[complex, float]:
    """Least-squares y ≈ c0 + c1·t + a sin ωt + b cos ωt; (a + jb, rms residual)."""
    w = 2 * np.pi * f
    basis = np.column_stack([np.ones_like(t), t - t.mean(), np.sin(w * t), np.cos(w * t)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    res = y - basis @ coef
    return complex(coef[2], coef[3]), float(np.sqrt(np.mean(res**2)))


def settle_time(controller, gains, options, nominal, plant, delay_samples, force_N, n_sub=10) -> float:
    """Dwell settling time [s]: 10 time constants of the slowest closed-loop mode,
    −10·T/ln ρ, within 1…20 s (a lightly damped resonance excited by the dwell's start
    must have died out before the fit)."""
    p = loop_pieces(controller, gains, options, nominal, plant, force_N, n_sub)
    rho = p.closed_loop_radius(delay_samples)
    if not 0 < rho < 1:
        return 1.0
    return float(min(20.0, max(1.0, -10 * p.sample_period_s / math.log(rho))))


def sine_dwells(
    controller: str,
    gains: Mapping[str, float],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    frequencies_Hz: Sequence[float],
    plant: PlantParameters | None = None,
    delay_samples: int = 0,
    force_N: float = 5e3,
    amplitude_N: float = 20.0,
    surplus_mm: float | None = None,
    settle_s: float | None = None,
    periods: int = 3,
    n_sub: int = 10,
) -> list[dict]:
    """Simulated sine dwells (ideal sensors, ``delay_samples`` of computation delay, one
    engine call for every frequency), the steady state fitted by least squares (offset,
    drift, sine, cosine) over the last whole periods after ``settle_s`` (default
    :func:`settle_time`).  Tracking: F_r = F0 + a·sin 2πft, response F/F_r; with
    ``surplus_mm`` = X: F_r = F0 held, disturbance command x_c = X·sin 2πft [mm], response
    (F_r − F)/x_d [N/mm] (x_d as simulated).

    Every frequency is run at the amplitude and at half of it.  Per frequency:
    ``frequency_Hz``, ``magnitude_dB`` and ``phase_deg`` (in (−180, 180]) at the full
    amplitude, ``distortion`` (rms fit residual / fitted output amplitude, the larger of the
    two), ``superposition_dB``/``_deg`` (half-amplitude response relative to the full one),
    ``saturation_fraction``, ``diverged``, ``linear`` (no saturation, distortion ≤
    :data:`LINEAR_DISTORTION`, superposition within :data:`SUPERPOSITION_DB` /
    :data:`SUPERPOSITION_DEG`).
    """
    from ..model.scenarios import Scenario, build_instances, sample_times, sine_reference
    from ..sim.simulate import simulate

    k = check_delay(delay_samples)
    f = np.asarray(frequencies_Hz, dtype=float)
    plant = nominal if plant is None else plant
    ts = nominal.sample_period_s
    if settle_s is None:
        settle_s = settle_time(controller, gains, options, nominal, plant, k, force_N, n_sub)
    duration = settle_s + periods / float(f.min())
    inst = build_instances([Scenario(duration_s=duration)] * (2 * f.size), plant)
    t = sample_times(duration, ts)
    scale = np.repeat([1.0, 0.5], f.size)  # every frequency at the amplitude and at half of it
    for j, fj in enumerate(np.tile(f, 2)):
        if surplus_mm is None:
            inst.reference[j] = sine_reference(t, force_N, scale[j] * amplitude_N, fj)
        else:
            inst.reference[j] = sine_reference(t, force_N, 0.0, fj)
            inst.disturbance[j] = sine_reference(t, 0.0, scale[j] * surplus_mm * 1e-3, fj)[0]
    inst.delay[:] = k
    res = simulate(controller, gains, inst, options=options, nominal=nominal, n_sub=n_sub, traces=True)

    def fitted(j: int, fj: float) -> tuple[complex, float, bool]:
        """(response, distortion, diverged) of instance j."""
        frame = res.trace_frame(0, j)
        n_per = max(1, int((duration - settle_s) * fj))
        start = len(t) - int(round(n_per / fj / ts))
        tt, y = t[start:], frame["force_N"].to_numpy()[start:]
        if bool(res.diverged[0, j]) or not np.all(np.isfinite(y)):
            return complex("nan"), math.inf, True
        if surplus_mm is None:
            out, rms = _fit_sine(tt, y, fj)
            ratio = out / (scale[j] * amplitude_N)
        else:
            out, rms = _fit_sine(tt, frame["reference_N"].to_numpy()[start:] - y, fj)
            ratio = out / _fit_sine(tt, frame["xd_m"].to_numpy()[start:], fj)[0] * 1e-3
        return ratio, (rms / abs(out) if abs(out) > 0 else math.inf), False

    rows = []
    sat = res.metric("saturation_fraction")[0]
    for j, fj in enumerate(f):
        ratio, dist, diverged = fitted(j, fj)
        half, dist2, diverged2 = fitted(j + f.size, fj)
        with np.errstate(all="ignore"):
            sup_db = 20 * np.log10(abs(half) / abs(ratio))
            sup_deg = (math.degrees(np.angle(half / ratio)) + 180.0) % 360.0 - 180.0
        linear = (
            not (diverged or diverged2)
            and max(sat[j], sat[j + f.size]) == 0.0
            and max(dist, dist2) <= LINEAR_DISTORTION
            and abs(sup_db) <= SUPERPOSITION_DB
            and abs(sup_deg) <= SUPERPOSITION_DEG
        )
        rows.append(
            {
                "frequency_Hz": float(fj),
                "magnitude_dB": finite_or_none(20 * math.log10(abs(ratio))) if abs(ratio) > 0 else None,
                "phase_deg": finite_or_none(math.degrees(np.angle(ratio))),
                "distortion": finite_or_none(max(dist, dist2)),
                "superposition_dB": finite_or_none(sup_db),
                "superposition_deg": finite_or_none(sup_deg),
                "saturation_fraction": float(max(sat[j], sat[j + f.size])),
                "diverged": bool(diverged or diverged2),
                "linear": bool(linear),
            }
        )
    return rows


def verify(fr: FrequencyResponse, controller, gains, options=None, nominal=PAPER_PARAMETERS, **kw) -> dict:
    """Sine dwells vs the linear curve ``fr`` (same loop: plant, delay, force): per
    frequency the dwell and the linear magnitude/phase, their differences and ``ok``
    (|ΔdB| ≤ 1, |Δphase| ≤ 5° where the dwell is linear).  ``passed``: at least one dwell
    linear and every linear dwell ok."""
    freqs = kw.pop("frequencies_Hz", None)
    if freqs is None:
        freqs = dwell_frequencies(fr.bandwidth_Hz, sample_period_s=fr.pieces.sample_period_s)
    dw = sine_dwells(
        controller,
        gains,
        options,
        nominal,
        frequencies_Hz=freqs,
        delay_samples=fr.delay_samples,
        force_N=fr.pieces.force_N,
        **kw,
    )
    lin = frequency_response(
        controller,
        gains,
        options,
        nominal,
        delay_samples=fr.delay_samples,
        frequencies_Hz=freqs,
        pieces=fr.pieces,
    )
    rows = []
    for d, tl in zip(dw, lin.tracking):
        mdb = 20 * math.log10(abs(tl))
        ph = math.degrees(np.angle(tl))
        ddb = None if d["magnitude_dB"] is None else d["magnitude_dB"] - mdb
        dph = None if d["phase_deg"] is None else (d["phase_deg"] - ph + 180.0) % 360.0 - 180.0
        ok = None
        if d["linear"]:
            ok = bool(abs(ddb) <= VERIFY_DB and abs(dph) <= VERIFY_DEG)
        rows.append(
            {
                **d,
                "linear_magnitude_dB": finite_or_none(mdb),
                "linear_phase_deg": finite_or_none(ph),
                "delta_dB": finite_or_none(ddb),
                "delta_deg": finite_or_none(dph),
                "ok": ok,
            }
        )
    checked = [r for r in rows if r["ok"] is not None]
    return {"dwells": rows, "passed": bool(checked) and all(r["ok"] for r in checked)}
