"""Rig logs (docs/calibration.md): the CSV format, its validation, and the log columns of
a simulated run.

A log is a CSV file with a header.  Required columns: ``time_s`` [s], ``valve_input_V``
(the valve input applied from this sample to the next) [V], ``force_N`` (measured) [N];
optional: ``load_pressure_Pa``, ``piston_velocity_m_s``, ``disturbance_position_m``,
``disturbance_velocity_m_s``.  Other columns are ignored.  Every refusal is one
:class:`LogError` line naming the file, the column (and row) and what is allowed.
"""

from __future__ import annotations

import hashlib
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import BadInput
from ..safe_io import InputError, read_text_file

__all__ = [
    "REQUIRED",
    "OPTIONAL",
    "OUTPUT_CHANNELS",
    "MAGNITUDE_LIMITS",
    "NOISE_ONLY_SPREAD",
    "MIN_FORCE_SPAN_N",
    "MIN_PRESSURE_PEAK_PA",
    "MIN_DURATION_S",
    "MIN_SAMPLES",
    "SAMPLE_RATE_RANGE_HZ",
    "SAMPLING_JITTER",
    "MAX_LOG_BYTES",
    "LogError",
    "RigLog",
    "position_slopes",
    "position_noise_std",
    "load_log",
    "log_frame",
    "log_table",
    "REPLAY_TRACE_COLUMNS",
]

REQUIRED = ("time_s", "valve_input_V", "force_N")
OPTIONAL = ("load_pressure_Pa", "piston_velocity_m_s", "disturbance_position_m", "disturbance_velocity_m_s")
#: measured plant outputs a fit can use, in the replay's channel order
OUTPUT_CHANNELS = ("force_N", "piston_velocity_m_s", "load_pressure_Pa")

#: plausibility bounds (max |value|) that catch wrong units (kN, mV, bar, mm/s, ms)
MAGNITUDE_LIMITS = {
    "valve_input_V": 20.0,  # rig servo-valve inputs are ±10 V
    "force_N": 1e7,
    "load_pressure_Pa": 1e8,  # 1000 bar
    "piston_velocity_m_s": 10.0,
    "disturbance_position_m": 1.0,
    "disturbance_velocity_m_s": 10.0,
    "reference_N": 1e7,  # replay columns (rig/replay.py)
    "disturbance_accel_m_s2": 1e4,
}
#: a disturbance position whose spread is at most this many times its sensor noise σ
#: carries no motion the log can tell from the noise: no disturbance input (replaying the
#: noise feeds k_f·noise into the force — errors in variables, docs/calibration.md)
NOISE_ONLY_SPREAD = 3.0
#: the force must vary by at least this much [N] (a log in kN would not)
MIN_FORCE_SPAN_N = 100.0
#: a pressure log must reach this much somewhere [Pa] (a log in bar or MPa would not)
MIN_PRESSURE_PEAK_PA = 1e4
MIN_DURATION_S = 1.0
MIN_SAMPLES = 100
SAMPLE_RATE_RANGE_HZ = (50.0, 1e6)
#: allowed relative deviation of a sample interval from the median (uniform sampling)
SAMPLING_JITTER = 0.01
MAX_LOG_BYTES = 512 * 1024 * 1024


class LogError(BadInput):
    """A log that cannot be used (one line: file, column, row, allowed)."""


@dataclass
class RigLog:
    """A validated rig log (SI units, uniform sampling)."""

    path: str
    sha256: str
    time_s: np.ndarray
    sample_period_s: float
    columns: dict[str, np.ndarray]

    @property
    def n_samples(self) -> int:
        return self.time_s.size

    @property
    def valve_input_V(self) -> np.ndarray:
        return self.columns["valve_input_V"]

    @property
    def outputs(self) -> list[str]:
        """Measured outputs present, in :data:`OUTPUT_CHANNELS` order."""
        return [c for c in OUTPUT_CHANNELS if c in self.columns]

    @property
    def time_range_s(self) -> tuple[float, float]:
        return float(self.time_s[0]), float(self.time_s[-1])

    def disturbance_input(self) -> tuple[np.ndarray | None, np.ndarray | None, str]:
        """(ẋ_d [m/s] at the samples, x_d [m] at the samples or None, where they came from).
        The logged position is preferred (a displacement sensor is far less noisy than a
        velocity signal): the replay follows the cubic Hermite curve through the logged
        positions, with slopes from a Savitzky–Golay derivative (cubic, 11 samples), so the
        force sees exactly the logged displacement between samples; else the logged velocity
        (linear between samples); without either ẋ_d = 0.  A position that is zero
        throughout, or only sensor noise (spread ≤ :data:`NOISE_ONLY_SPREAD` × its noise σ,
        :func:`position_noise_std`), means no disturbance."""
        if "disturbance_position_m" in self.columns:
            x = self.columns["disturbance_position_m"]
            if not np.any(x):
                return None, None, "none (disturbance_position_m is zero)"
            noise = position_noise_std(x)
            if float(np.std(x)) <= NOISE_ONLY_SPREAD * noise:
                return (
                    None,
                    None,
                    f"none (disturbance_position_m is sensor noise only: spread {float(np.std(x)):.3g} m, "
                    f"noise {noise:.3g} m)",
                )
            return (
                position_slopes(x, self.sample_period_s),
                x,
                "disturbance_position_m (cubic Hermite through the positions)",
            )
        if "disturbance_velocity_m_s" in self.columns:
            return self.columns["disturbance_velocity_m_s"], None, "disturbance_velocity_m_s"
        return None, None, "none (not logged; zero disturbance velocity assumed)"


def position_slopes(x: np.ndarray, sample_period_s: float) -> np.ndarray:
    """Slopes [m/s] of a logged position x [m] for the replay's Hermite curve: the
    Savitzky–Golay derivative (cubic, 11 samples)."""
    from scipy.signal import savgol_filter

    return savgol_filter(x, 11, 3, deriv=1, delta=sample_period_s)


def position_noise_std(x: np.ndarray, window: int = 11, order: int = 3) -> float:
    """σ [m] of white noise on a logged position ``x`` [m]: the robust (MAD) spread of x minus
    its Savitzky–Golay smooth (cubic, 11 samples), over √(1 − h₀) — h₀ the smoother's
    central weight, so that white noise of σ gives σ.  The disturbance cylinder's own motion
    (100 rad/s against 1 kHz sampling) is smooth on that window, and the few samples of a
    step's corner do not move the median."""
    from scipy.signal import savgol_coeffs, savgol_filter

    if x.size < window:
        return 0.0
    r = x - savgol_filter(x, window, order)
    h0 = float(savgol_coeffs(window, order)[window // 2])
    return float(1.4826 * np.median(np.abs(r - np.median(r))) / np.sqrt(1.0 - h0))


def load_log(path: str | Path, extra: tuple[str, ...] = ()) -> RigLog:
    """Read and validate a rig log CSV; refusals are one-line :class:`LogError`.  ``extra``:
    further columns to read when present (validated as the optional ones: finite numbers,
    once each, within :data:`MAGNITUDE_LIMITS` where it names them)."""
    import pandas as pd

    p = str(path)
    try:
        text = read_text_file(path, "log", max_bytes=MAX_LOG_BYTES)
    except InputError as exc:
        raise LogError(str(exc)) from None
    try:
        df = pd.read_csv(io.StringIO(text), skipinitialspace=True, skiprows=_comment_lines(text))
    except (ValueError, pd.errors.ParserError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise LogError(f"{p}: not a CSV table ({first})") from None
    df.columns = [str(c).strip() for c in df.columns]
    _check_header(p, text, extra)
    missing = [c for c in REQUIRED if c not in df.columns]
    if missing:
        raise LogError(
            f"{p}: missing column(s) {', '.join(missing)}; required: {', '.join(REQUIRED)} "
            f"(optional: {', '.join(OPTIONAL)}); found: {', '.join(map(_name, df.columns)) or 'none'}"
        )
    columns: dict[str, np.ndarray] = {}
    for name in REQUIRED + OPTIONAL + tuple(c for c in extra if c not in REQUIRED + OPTIONAL):
        if name not in df.columns:
            continue
        raw = df[name]
        values = pd.to_numeric(raw, errors="coerce").to_numpy(float)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            r = int(bad[0])
            what = (
                "not a number"
                if pd.isna(pd.to_numeric(raw.iloc[r], errors="coerce")) and not _is_nan_text(raw.iloc[r])
                else "not finite"
            )
            raise LogError(
                f"{p}: {name} row {r + 2}: {_plain(raw.iloc[r])} is {what}; allowed: finite numbers"
            )
        columns[name] = values
    t = columns.pop("time_s")
    n = t.size
    if n < MIN_SAMPLES:
        raise LogError(f"{p}: {n} samples; allowed: at least {MIN_SAMPLES} samples and {MIN_DURATION_S:g} s")
    dt = np.diff(t)
    if np.any(dt == 0):
        r = int(np.flatnonzero(dt == 0)[0]) + 1
        raise LogError(
            f"{p}: time_s row {r + 2}: duplicated time {_plain(t[r])}; time_s must be strictly increasing"
        )
    if np.any(dt < 0):
        r = int(np.flatnonzero(dt < 0)[0]) + 1
        raise LogError(
            f"{p}: time_s row {r + 2}: {_plain(t[r])} after {_plain(t[r - 1])}; time_s must be strictly increasing"
        )
    ts = float(np.median(dt))
    rate = 1.0 / ts
    if not SAMPLE_RATE_RANGE_HZ[0] <= rate <= SAMPLE_RATE_RANGE_HZ[1]:
        raise LogError(
            f"{p}: time_s sampled at {rate:.6g} Hz; allowed: {SAMPLE_RATE_RANGE_HZ[0]:g} Hz .. "
            f"{SAMPLE_RATE_RANGE_HZ[1]:g} Hz (time in seconds)"
        )
    jitter = np.abs(dt - ts) / ts
    if np.any(jitter > SAMPLING_JITTER):
        r = int(np.argmax(jitter > SAMPLING_JITTER)) + 1
        raise LogError(
            f"{p}: time_s row {r + 2}: interval {dt[r - 1]:.6g} s vs median {ts:.6g} s; "
            f"allowed: uniform sampling within {SAMPLING_JITTER:.0%} (resample the log first)"
        )
    duration = n * ts  # n samples of one period each
    if duration < MIN_DURATION_S * (1 - 1e-9):
        raise LogError(f"{p}: covers {duration:.6g} s; allowed: at least {MIN_DURATION_S:g} s")
    for name, values in columns.items():
        peak = float(np.max(np.abs(values)))
        if peak > MAGNITUDE_LIMITS.get(name, math.inf):
            r = int(np.argmax(np.abs(values)))
            raise LogError(
                f"{p}: {name} row {r + 2}: |{values[r]:.6g}| exceeds {MAGNITUDE_LIMITS[name]:g}; "
                f"check the units (column names give them: {name.rsplit('_', 1)[-1]})"
            )
    span = float(np.ptp(columns["force_N"]))
    if span < MIN_FORCE_SPAN_N:
        raise LogError(
            f"{p}: force_N varies by {span:.6g} N only; allowed: at least {MIN_FORCE_SPAN_N:g} N "
            "(is the force in kN? the column must be in N)"
        )
    if "load_pressure_Pa" in columns:
        peak = float(np.max(np.abs(columns["load_pressure_Pa"])))
        if peak < MIN_PRESSURE_PEAK_PA:
            raise LogError(
                f"{p}: load_pressure_Pa peaks at {peak:.6g}; allowed: a pressure log in Pa "
                f"(reaching at least {MIN_PRESSURE_PEAK_PA:g} Pa; bar or MPa?)"
            )
    u = columns["valve_input_V"]
    if float(np.ptp(u)) == 0.0:  # nothing drove the plant: no fit can tell parameters apart
        raise LogError(
            f"{p}: valve_input_V is {_plain(u[0])} on every row: no excitation; allowed: a valve "
            "input that varies (a multisine, chirp or steps of the valve during the log)"
        )
    for name in OUTPUT_CHANNELS[1:]:  # a constant measured channel carries no information
        if name in columns and float(np.ptp(columns[name])) == 0.0:
            raise LogError(
                f"{p}: {name} is {_plain(columns[name][0])} on every row; allowed: a measured "
                "channel that varies (drop the column if the sensor was not logged)"
            )
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return RigLog(path=p, sha256=digest, time_s=t, sample_period_s=ts, columns=columns)


def _comment_lines(text: str) -> int:
    """How many leading ``#`` comment lines a log has (``simulate --trace`` writes one, its
    marker); row numbers in messages count from the header line below them."""
    n, pos = 0, 0
    while text.startswith("#", pos):
        n += 1
        end = text.find("\n", pos)
        if end < 0:
            break
        pos = end + 1
    return n


def _check_header(p: str, text: str, extra: tuple[str, ...] = ()) -> None:
    """A known column named twice is refused (pandas would rename the second 'force_N.1'
    and the first would be used silently)."""
    import csv

    rows = csv.reader(io.StringIO(text))
    for _ in range(_comment_lines(text)):  # the marker line(s) of a simulated trace
        next(rows, None)
    header = [c.strip() for c in next(rows, [])]
    for name in REQUIRED + OPTIONAL + tuple(extra):
        if header.count(name) > 1:
            cols = [i + 1 for i, c in enumerate(header) if c == name]
            raise LogError(
                f"{p}: column {name!r} appears {len(cols)} times (columns {', '.join(map(str, cols))}); "
                "allowed: each column once"
            )


def _name(c) -> str:
    """A column name as a message shows it: printable as it is, else quoted (one line)."""
    return str(c) if str(c).isprintable() else repr(str(c))


def _plain(v) -> str:
    """A cell or value as the log shows it: numbers plainly (0.1, nan — not np.float64(0.1)),
    text quoted."""
    if isinstance(v, (bool, np.bool_)):
        return repr(str(v))
    if isinstance(v, (int, float, np.integer, np.floating)):
        return repr(float(v)) if isinstance(v, (float, np.floating)) else str(int(v))
    return repr(str(v))


def _is_nan_text(v) -> bool:
    return isinstance(v, float) or str(v).strip().lower() in ("nan", "inf", "-inf", "+inf", "infinity")


def log_frame(result, candidate: int = 0, instance: int = 0):
    """The trace of one simulated run as a rig log (see :func:`log_table`)."""
    inst = result.instances
    return log_table(result.trace_frame(candidate, instance), inst, instance, 0)


def log_table(tr, inst, instance: int = 0, k0: int = 0):
    """A trace table (:meth:`SimulationResult.trace_frame` columns, samples k0 … k0 + n − 1
    of ``instance`` of the Instances ``inst``) as a rig log: the log columns first (what the
    rig's sensors read: with ``rig`` sensors force, pressure and velocities carry the
    scenario's noise and the force its 16-bit quantisation; ``valve_input_V`` is the
    applied input), then the simulator's own trace columns (``force_N`` of the trace,
    the true force, becomes ``true_force_N``), then the rest of what the controller saw
    (:data:`REPLAY_TRACE_COLUMNS`: the measured ẍ_d with its noise, the reference's first
    three derivatives), so that ``replay`` feeds the rig code exactly the simulator's inputs."""
    import pandas as pd

    from ..model.parameters import OMEGA_D

    noise = inst.noise[instance][:, k0 : k0 + len(tr)]
    q = float(inst.quant_step[instance])
    force = tr.force_N.to_numpy() + noise[0]
    if q > 0:
        force = np.clip(np.floor(force / q + 0.5) * q, -q * 32768.0, q * 32767.0)  # as lanes.measure_lane
    log = pd.DataFrame(
        {
            "time_s": tr.t_s.to_numpy(),
            "valve_input_V": tr.valve_V.to_numpy(),
            "force_N": force,
            "load_pressure_Pa": tr.pressure_Pa.to_numpy() + noise[1],
            "piston_velocity_m_s": tr.velocity_m_s.to_numpy() + noise[2],
            "disturbance_position_m": tr.xd_m.to_numpy(),
            "disturbance_velocity_m_s": tr.vd_m_s.to_numpy() + noise[3],
        },
        index=tr.index,
    )
    own = tr.rename(columns={"force_N": "true_force_N"})
    omega = float(inst.true_params[instance, OMEGA_D])
    xc = inst.disturbance[instance, k0 : k0 + len(tr)]
    ref = inst.reference[instance][:, k0 : k0 + len(tr)]
    # the engine's measured ẍ_d: disturbance_accel(x_d, ẋ_d, x_c, ω) + noise, operation for operation
    accel = omega * omega * (xc - tr.xd_m.to_numpy()) - 2.0 * omega * tr.vd_m_s.to_numpy() + noise[4]
    seen = pd.DataFrame(
        {
            "disturbance_accel_m_s2": accel,
            **{name: ref[j + 1] for j, name in enumerate(REPLAY_TRACE_COLUMNS[1:])},
        },
        index=tr.index,
    )
    return pd.concat([log, own, seen], axis=1)


#: the columns a simulated trace adds after its own for ``replay``: the measured ẍ_d
#: [m/s²] and the reference's derivatives dF_r/dt [N/s], d²F_r/dt² [N/s²], d³F_r/dt³ [N/s³]
#: (optional in a rig log: rig/replay.py)
REPLAY_TRACE_COLUMNS = (
    "disturbance_accel_m_s2",
    "reference_d1_N_s",
    "reference_d2_N_s2",
    "reference_d3_N_s3",
)
