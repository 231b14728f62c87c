"""Property-based fuzzing of rig logs (issue 21): any CSV is either refused with one line
(:class:`LogError`) or accepted as a log the fit can use — finite columns, each known
column once, strictly increasing uniform time, varying measured channels.  Never a
traceback, never a ``np.float64(…)`` in a message.  Loading only: nothing is fitted."""

from __future__ import annotations

import tempfile
from datetime import timedelta
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ehfls_tune.calibration.log import OPTIONAL, OUTPUT_CHANNELS, REQUIRED, LogError, load_log

N = 200
COLUMNS = list(REQUIRED + OPTIONAL)


def _base() -> dict[str, list[str]]:
    t = np.arange(N) * 5e-3  # 200 Hz, 1 s
    return {
        "time_s": [repr(float(v)) for v in t],
        "valve_input_V": [repr(float(v)) for v in 0.1 * np.sin(2 * np.pi * t)],
        "force_N": [repr(float(v)) for v in 5000 + 1000 * np.sin(2 * np.pi * t)],
        "load_pressure_Pa": [repr(float(v)) for v in 2e6 * np.sin(2 * np.pi * t)],
        "piston_velocity_m_s": [repr(float(v)) for v in 1e-3 * np.cos(2 * np.pi * t)],
        "disturbance_position_m": ["0.0"] * N,
        "disturbance_velocity_m_s": ["0.0"] * N,
    }


cells = st.one_of(
    st.sampled_from(
        ["nan", "inf", "-inf", "", "abc", "1e400", "0", "-0", "1e-320", "0x10", "1,5", '"', "\x00"]
    ),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-(2**70), max_value=2**70).map(str),
    st.text(max_size=6),
)


@st.composite
def logs(draw) -> str:
    cols = _base()
    names = list(cols)
    for _ in range(draw(st.integers(1, 4))):
        action = draw(
            st.sampled_from(["cell", "column-constant", "drop", "duplicate", "rename", "scale", "rows"])
        )
        name = draw(st.sampled_from(names))
        if action == "cell" and cols[name]:
            cols[name][draw(st.integers(0, len(cols[name]) - 1))] = draw(cells)
        elif action == "column-constant":
            cols[name] = [draw(cells)] * len(cols[name])
        elif action == "drop" and len(names) > 1:
            names.remove(name)
        elif action == "duplicate":
            names.append(name)
        elif action == "rename":
            new = draw(st.one_of(st.sampled_from(COLUMNS + [" force_N", "FORCE_N", ""]), st.text(max_size=6)))
            cols[new] = cols[name]
            names[names.index(name)] = new
        elif action == "scale":
            f = draw(st.sampled_from([0.0, 1e-3, -1.0, 1e3, 1e9, 1e-300]))
            try:
                cols[name] = [repr(float(v) * f) for v in cols[name]]
            except ValueError:
                pass
        elif action == "rows":
            k = draw(st.integers(0, N))
            cols = {c: v[:k] for c, v in cols.items()}
    n = min(len(cols[c]) for c in names) if names else 0
    quote = (lambda s: '"' + s.replace('"', '""') + '"') if draw(st.booleans()) else (lambda s: s)
    lines = [",".join(quote(c) for c in names)]
    lines += [",".join(quote(cols[c][i]) for c in names) for i in range(n)]
    return "\n".join(lines) + "\n"


def check(path: Path) -> None:
    try:
        log = load_log(path)
    except LogError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and "Traceback" not in msg and "np.float64" not in msg, msg
        return
    # accepted: what the fit needs
    assert log.n_samples >= 100 and np.all(np.diff(log.time_s) > 0)
    assert np.isfinite(log.sample_period_s) and log.sample_period_s > 0
    for name, v in log.columns.items():
        assert v.shape == log.time_s.shape and np.all(np.isfinite(v)), name
    for name in OUTPUT_CHANNELS:
        if name in log.columns:
            assert np.ptp(log.columns[name]) > 0, name


@settings(
    max_examples=150,
    deadline=timedelta(seconds=3),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(logs())
def test_fuzzed_logs_are_accepted_usable_or_refused_in_one_line(text):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "log.csv"
        p.write_text(text, encoding="utf-8", errors="surrogatepass")
        check(p)
