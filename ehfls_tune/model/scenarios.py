"""Canonical scenarios (docs/model.md §2): references, disturbances, sensors, uncertainty.

A :class:`Scenario` is a declarative description; :func:`build_instances` turns a list
of them into the arrays the engine reads at the sample instants t_k = k·T_s — one
*instance* per (scenario, sampled plant).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import BadInput
from .parameters import PAPER_PARAMETERS, PlantParameters

__all__ = [
    "REFERENCES",
    "DISTURBANCES",
    "SENSORS",
    "MAX_DELAY_SAMPLES",
    "RIG_DELAY_SAMPLES",
    "NOISE_FORCE_N",
    "NOISE_PRESSURE_PA",
    "NOISE_VELOCITY_M_S",
    "NOISE_ACCEL_M_S2",
    "FORCE_ADC_RANGE_N",
    "FORCE_ADC_BITS",
    "DEFAULT_UNCERTAINTY",
    "ScenarioError",
    "check_delay_samples",
    "default_delay_samples",
    "timing_dict",
    "Uncertainty",
    "Scenario",
    "sample_times",
    "reference_signal",
    "sine_reference",
    "disturbance_command",
    "FILE_RANGES",
    "MAX_FILE_ROWS",
    "read_signal_csv",
    "smoothed_derivatives",
    "Instances",
    "build_instances",
]

REFERENCES = ("sine", "multisine", "file")
DISTURBANCES = ("none", "step", "random", "file")
SENSORS = ("ideal", "rig")

#: loop timing (docs/model.md §2.5): whole samples of computation delay between measuring at
#: t_k and the valve receiving the command; the rig code of docs/rig-code.md writes at t_{k+1}
MAX_DELAY_SAMPLES = 4
RIG_DELAY_SAMPLES = 1

#: rig sensor model (docs/model.md §2.3)
NOISE_FORCE_N = 20.0
NOISE_PRESSURE_PA = 20e3
NOISE_VELOCITY_M_S = 1e-3
NOISE_ACCEL_M_S2 = 0.05
FORCE_ADC_RANGE_N = 50e3
FORCE_ADC_BITS = 16

#: default parameter-uncertainty ranges: multiplicative factor bounds (docs/model.md §2.4)
DEFAULT_UNCERTAINTY = {
    "viscous_damping_Ns_per_m": (0.5, 2.0),
    "leakage_m3_per_s_Pa": (0.5, 5.0),
    "bulk_modulus_Pa": (0.7, 1.3),
    "moving_mass_kg": (0.9, 1.1),
}


class ScenarioError(BadInput):
    """A scenario that cannot be built (unknown name, unreadable file, bad range)."""


def check_delay_samples(value, key: str = "delay_samples") -> int:
    """``value`` as a loop delay in whole samples, an integer 0..MAX_DELAY_SAMPLES (no bools, no
    floats); anything else → one-line :class:`ScenarioError` naming ``key`` (if any) and the range."""
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    if not ok or not 0 <= value <= MAX_DELAY_SAMPLES:
        msg = f"{value!r:.60}; allowed: integers 0..{MAX_DELAY_SAMPLES} (samples of computation delay)"
        raise ScenarioError(f"{key}={msg}" if key else msg)
    return int(value)


def default_delay_samples(sensors: str) -> int:
    """The timing a scenario has when it declares none: the rig code's one sample for
    ``sensors: rig``, none for ideal sensors."""
    return RIG_DELAY_SAMPLES if sensors == "rig" else 0


def timing_dict(delay_samples: int) -> dict:
    """The loop timing as JSON/YAML: delay in samples, the loop's sample period, in words."""
    k = check_delay_samples(delay_samples)
    return {
        "delay_samples": k,
        "sample_period_s": PAPER_PARAMETERS.sample_period_s,  # the 1 kHz loop's T_s
        "description": f"{k} sample(s) computation delay",
    }


@dataclass(frozen=True)
class Uncertainty:
    """Sampled true plants: ``n_plants`` draws, log-uniform factors in ``ranges``."""

    n_plants: int = 32
    seed: int = 0
    ranges: tuple[tuple[str, float, float], ...] = tuple(
        (k, lo, hi) for k, (lo, hi) in DEFAULT_UNCERTAINTY.items()
    )
    include_nominal: bool = False

    def sample(self, nominal: PlantParameters) -> list[PlantParameters]:
        rng = np.random.default_rng(self.seed)
        plants = [nominal] if self.include_nominal else []
        for _ in range(self.n_plants - len(plants)):
            factors = {
                name: float(math.exp(rng.uniform(math.log(lo), math.log(hi)))) for name, lo, hi in self.ranges
            }
            plants.append(nominal.scaled(**factors))
        return plants


@dataclass(frozen=True)
class Scenario:
    """One operating scenario of docs/model.md §2 (durations in s, seeds for every random part)."""

    reference: str = "sine"
    disturbance: str = "none"
    sensors: str = "ideal"
    duration_s: float = 2.0
    seed: int = 0
    reference_file: str | None = None
    disturbance_file: str | None = None
    uncertainty: Uncertainty | None = None
    name: str | None = None
    #: samples of computation delay (None: the sensors' default, :func:`default_delay_samples`)
    delay_samples: int | None = None

    def __post_init__(self) -> None:
        for key, value, allowed in (
            ("reference", self.reference, REFERENCES),
            ("disturbance", self.disturbance, DISTURBANCES),
            ("sensors", self.sensors, SENSORS),
        ):
            if value not in allowed:
                raise ScenarioError(f"{key}={value!r}; allowed: {', '.join(allowed)}")
        delay = default_delay_samples(self.sensors) if self.delay_samples is None else self.delay_samples
        object.__setattr__(self, "delay_samples", check_delay_samples(delay))
        if not (math.isfinite(self.duration_s) and 0.01 <= self.duration_s <= 3600):
            raise ScenarioError(f"duration={self.duration_s!r} s; allowed: 0.01..3600")
        if self.reference == "file" and not self.reference_file:
            raise ScenarioError("reference 'file' needs reference_file (CSV with columns t, F_ref)")
        if self.disturbance == "file" and not self.disturbance_file:
            raise ScenarioError("disturbance 'file' needs disturbance_file (CSV with columns t, x_d)")
        if self.reference_file and self.reference != "file":
            raise ScenarioError(
                f"reference_file is read only with reference 'file' (got {self.reference!r}); "
                "set reference (--reference) to file or drop the file"
            )
        if self.disturbance_file and self.disturbance != "file":
            raise ScenarioError(
                f"disturbance_file is read only with disturbance 'file' (got {self.disturbance!r}); "
                "set disturbance (--disturbance) to file or drop the file"
            )

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        label = f"{self.reference}/{self.disturbance}/{self.sensors}"
        if self.delay_samples != default_delay_samples(self.sensors):
            label += f"/delay{self.delay_samples}"
        return label


# ------------------------------------------------------------------ signals


def sample_times(duration_s: float, ts: float) -> np.ndarray:
    """Sample instants t_k = k·T_s, k = 0 … N−1, N = round(T/T_s)."""
    return np.arange(int(round(duration_s / ts))) * ts


def _sum_of_sines(t, freqs, amps, phases):
    """Σ a sin(ωt+φ) and its first three derivatives, each of shape (len(t),)."""
    w = 2 * np.pi * np.asarray(freqs)[:, None]
    arg = w * t[None, :] + np.asarray(phases)[:, None]
    a = np.asarray(amps)[:, None]
    s, c = np.sin(arg), np.cos(arg)
    return np.stack([(a * s).sum(0), (a * w * c).sum(0), (-a * w**2 * s).sum(0), (-a * w**3 * c).sum(0)])


def _fine_peak(t, freqs, amps, phases, chunk: int = 1 << 18) -> float:
    """max |Σ a sin(ωt+φ)| on the 20× oversampled grid ``linspace(0, t[-1], 20·len(t))``,
    evaluated in chunks (bounded memory; the same grid points as ``np.linspace``)."""
    n = 20 * max(len(t), 1)
    stop = float(t[-1]) if len(t) else 0.0
    step = stop / (n - 1) if n > 1 else 0.0
    w = 2 * np.pi * np.asarray(freqs)[:, None]
    a, ph = np.asarray(amps)[:, None], np.asarray(phases)[:, None]
    peak = 0.0
    for i0 in range(0, n, chunk):
        x = np.arange(i0, min(i0 + chunk, n), dtype=float) * step
        if i0 + chunk >= n and n > 1:
            x[-1] = stop  # np.linspace sets the end point exactly
        peak = max(peak, float(np.abs((a * np.sin(w * x[None, :] + ph)).sum(0)).max()))
    return peak


def reference_signal(scenario: Scenario, t: np.ndarray) -> np.ndarray:
    """F_r and its first three derivatives at t: array (4, len(t)) [N, N/s, N/s², N/s³]."""
    if scenario.reference == "file":
        return _file_signal(scenario.reference_file, "F_ref", t)
    if scenario.reference == "sine":
        out = 5e3 * _sum_of_sines(t, [2.0], [1.0], [0.0])
    else:  # multisine
        rng = np.random.default_rng(scenario.seed + 1_000)
        freqs = np.linspace(0.2, 2.0, 10)
        amps = rng.uniform(0.5, 1.0, 10)
        phases = rng.uniform(0, 2 * np.pi, 10)
        peak = _fine_peak(t, freqs, amps, phases)
        out = 5e3 / peak * _sum_of_sines(t, freqs, amps, phases)
    out[0] += 5e3
    return out


def sine_reference(t: np.ndarray, offset_N: float, amplitude_N: float, frequency_Hz: float) -> np.ndarray:
    """F_r = offset + amplitude·sin(2πft) and its exact derivatives at t: (4, len(t)) (a sine
    dwell of ``ehfls-tune frequency --verify``)."""
    out = amplitude_N * _sum_of_sines(t, [frequency_Hz], [1.0], [0.0])
    out[0] += offset_N
    return out


def disturbance_command(scenario: Scenario, t: np.ndarray) -> np.ndarray:
    """Disturbance-cylinder position command x_c at t [m] (held between samples)."""
    if scenario.disturbance == "none":
        return np.zeros_like(t)
    if scenario.disturbance == "step":
        return 0.5e-3 * (1 + np.sign(np.sin(2 * np.pi * 2.0 * t))) / 2
    if scenario.disturbance == "random":
        rng = np.random.default_rng(scenario.seed + 2_000)
        freqs = np.linspace(0.5, 10.0, 20)
        phases = rng.uniform(0, 2 * np.pi, 20)
        peak = _fine_peak(t, freqs, np.ones(20), phases)
        return 1e-3 / peak * _sum_of_sines(t, freqs, np.ones(20), phases)[0]
    return _file_signal(scenario.disturbance_file, "x_d", t)[0]


#: allowed ranges of a recorded signal file: column → (low, high, unit)
FILE_RANGES = {"t": (-1e6, 1e6, "s"), "F_ref": (-1e7, 1e7, "N"), "x_d": (-1.0, 1.0, "m")}
#: a signal file holds at most this many rows (1 h at 1 kHz is 3.6e6)
MAX_FILE_ROWS = 4_000_000


def read_signal_csv(path: str | Path, column: str) -> tuple[np.ndarray, np.ndarray]:
    """Columns ``t`` [s] and ``column`` of a signal CSV, validated.

    Every refusal is one :class:`ScenarioError` line naming the file, the line / column
    and the allowed range; no content of the file is echoed (it may not be a CSV at all).
    """
    import io
    import re
    import warnings

    import pandas as pd

    from ..safe_io import InputError, read_text_file

    p = Path(str(path))
    if not p.exists():
        raise ScenarioError(f"{p}: cannot read (no such file)")
    try:
        text = read_text_file(p, "signal file", max_bytes=256 * 1024 * 1024)
    except InputError as exc:
        raise ScenarioError(str(exc)) from None
    need = f"a header line with columns 't' [s] and {column!r} [{FILE_RANGES[column][2]}], then one row per sample"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", pd.errors.ParserWarning)  # a row longer than the header
            df = pd.read_csv(
                io.StringIO(text), dtype=str, keep_default_na=False, skipinitialspace=True, index_col=False
            )
    except pd.errors.ParserWarning:
        raise ScenarioError(f"{p}: a row has more fields than the header; needs {need}") from None
    except pd.errors.EmptyDataError:
        raise ScenarioError(f"{p}: empty; needs {need}") from None
    except (pd.errors.ParserError, ValueError) as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise ScenarioError(
            f"{p}: not a CSV table{f' (at line {m.group(1)})' if m else ''}; needs {need}"
        ) from None
    cols = [str(c).strip() for c in df.columns]
    if "t" not in cols or column not in cols:
        raise ScenarioError(
            f"{p}: needs columns 't' [s] and {column!r} [{FILE_RANGES[column][2]}] in its header "
            f"line; its header has {len(cols)} column(s) without them"
        )
    if len(df) == 0:
        raise ScenarioError(f"{p}: only a header, no data rows; needs {need}")
    if len(df) > MAX_FILE_ROWS:
        raise ScenarioError(f"{p}: {len(df)} rows; allowed: at most {MAX_FILE_ROWS}")
    out = []
    for name in ("t", column):
        raw = df.iloc[:, cols.index(name)].astype(str).str.strip()
        vals = pd.to_numeric(raw.where(raw != "", None), errors="coerce").to_numpy(float)
        lo, hi, unit = FILE_RANGES[name]
        bad = ~(np.isfinite(vals) & (vals >= lo) & (vals <= hi))
        if bad.any():
            i = int(np.argmax(bad))
            cell = raw.iloc[i].lower()
            what = (
                "empty"
                if cell == ""
                else "NaN"
                if cell.lstrip("+-") == "nan"
                else "not a number"
                if np.isnan(vals[i])
                else "out of range"
            )
            raise ScenarioError(
                f"{p}: data row {i + 1}, column {name!r}: {what}; allowed: finite numbers "
                f"{lo:g}..{hi:g} {unit}"
            )
        out.append(vals)
    tt, yy = out
    step = np.diff(tt)
    if (step <= 0).any():
        i = int(np.argmax(step <= 0))
        raise ScenarioError(
            f"{p}: data row {i + 2}, column 't': time does not increase (row {i + 1} is "
            "later or equal); allowed: strictly increasing t"
        )
    return tt, yy


def _file_signal(path: str | None, column: str, t: np.ndarray) -> np.ndarray:
    """A recorded signal resampled at t, with derivatives by a Savitzky–Golay
    differentiator (cubic, 21-sample window) — array (4, len(t))."""
    p = Path(str(path))
    tt, yy = read_signal_csv(p, column)
    if len(t) and (t[-1] > tt[-1] + 1e-12 or t[0] < tt[0] - 1e-12):
        raise ScenarioError(f"{p}: covers t = {tt[0]:g}..{tt[-1]:g} s; the scenario needs 0..{t[-1]:g} s")
    y = np.interp(t, tt, yy)
    return smoothed_derivatives(y, t[1] - t[0] if len(t) > 1 else 1.0)


def smoothed_derivatives(y: np.ndarray, dt: float) -> np.ndarray:
    """(4, len(y)): a signal sampled every ``dt`` [s] and its first three derivatives by the
    Savitzky–Golay differentiator of recorded references (cubic, 21-sample window; zero
    derivatives for fewer than 5 samples) — what the rig code must use too (docs/rig-code.md)."""
    from scipy.signal import savgol_filter

    win = min(21, len(y) - (1 - len(y) % 2))
    if win < 5:
        return np.stack([y, 0 * y, 0 * y, 0 * y])
    return np.stack([y] + [savgol_filter(y, win, 3, deriv=d, delta=dt) for d in (1, 2, 3)])


# ---------------------------------------------------------------- instances


@dataclass
class Instances:
    """Engine inputs for a list of scenario instances (one per scenario × plant)."""

    labels: list[str]
    scenario_index: np.ndarray  # (n_inst,) which input scenario
    plant_index: np.ndarray  # (n_inst,) which sampled plant of that scenario
    true_params: np.ndarray  # (n_inst, N_PARAMS)
    reference: np.ndarray  # (n_inst, 4, N)
    disturbance: np.ndarray  # (n_inst, N)  x_c
    noise: np.ndarray  # (n_inst, 5, N)  F, P_L, ẋ_p, ẋ_d, ẍ_d
    quant_step: np.ndarray  # (n_inst,) force quantisation step [N], 0 = none
    delay: np.ndarray  # (n_inst,) int samples of computation delay, 0..MAX_DELAY_SAMPLES
    plants: list[PlantParameters] = field(default_factory=list)
    #: (n_inst,) extra loop gain at the valve command (multiplies u_cmd before the clip); None → 1
    loop_gain: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.loop_gain is None:
            self.loop_gain = np.ones(len(self.labels))

    @property
    def n_samples(self) -> int:
        return self.reference.shape[2]


def build_instances(scenarios: list[Scenario], nominal: PlantParameters = PAPER_PARAMETERS) -> Instances:
    """Expand scenarios (× sampled plants) into engine arrays.  All scenarios must share
    one duration (one time grid per simulator call)."""
    if not scenarios:
        raise ScenarioError("no scenarios given")
    durations = {s.duration_s for s in scenarios}
    if len(durations) > 1:
        raise ScenarioError(f"scenarios in one call must share a duration; got {sorted(durations)}")
    ts = nominal.sample_period_s
    t = sample_times(scenarios[0].duration_s, ts)
    labels, sidx, pidx, params, refs, dists, noises, quant, delay, plants = ([] for _ in range(10))
    for i, sc in enumerate(scenarios):
        ref = reference_signal(sc, t)
        xc = disturbance_command(sc, t)
        sampled = sc.uncertainty.sample(nominal) if sc.uncertainty else [nominal]
        for j, plant in enumerate(sampled):
            labels.append(sc.label if len(sampled) == 1 else f"{sc.label}#{j}")
            sidx.append(i)
            pidx.append(j)
            params.append(plant.vector())
            refs.append(ref)
            dists.append(xc)
            plants.append(plant)
            if sc.sensors == "rig":
                rng = np.random.default_rng([sc.seed, 3_000, j])
                sig = np.array(
                    [
                        NOISE_FORCE_N,
                        NOISE_PRESSURE_PA,
                        NOISE_VELOCITY_M_S,
                        NOISE_VELOCITY_M_S,
                        NOISE_ACCEL_M_S2,
                    ]
                )
                noises.append(sig[:, None] * rng.standard_normal((5, len(t))))
                quant.append(2 * FORCE_ADC_RANGE_N / 2**FORCE_ADC_BITS)
            else:
                noises.append(np.zeros((5, len(t))))
                quant.append(0.0)
            delay.append(sc.delay_samples)
    return Instances(
        labels,
        np.array(sidx),
        np.array(pidx),
        np.array(params),
        np.ascontiguousarray(refs),
        np.ascontiguousarray(dists),
        np.ascontiguousarray(noises),
        np.array(quant),
        np.array(delay, dtype=np.int64),
        plants,
    )
