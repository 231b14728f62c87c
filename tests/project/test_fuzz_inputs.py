"""Property-based fuzzing (Hypothesis) of the other inputs (issue 21): rig logs through
``ehfls-tune calibrate``, plant files through ``simulate --plant``, and the Python API's
``simulate()``.  A CLI input is accepted (exit 0/1) or refused with exit 2 and one line;
the API returns or raises the toolkit's own errors — never a traceback or another
exception, never a hang (every case under a time limit).  Example counts stay modest:
each CLI case runs a (short) calibration or simulation."""

from __future__ import annotations

import copy
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner
from hang_guard import time_limit
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ehfls_tune.cli import main
from ehfls_tune.control import GainError
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.model.scenarios import Scenario, ScenarioError
from ehfls_tune.sim.simulate import simulate

CASE_TIMEOUT_S = 60
REPO = Path(__file__).resolve().parents[2]
FUZZ = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def cli_property(args: list[str], path: Path) -> int:
    with time_limit(CASE_TIMEOUT_S):
        r = CliRunner().invoke(main, args)
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert "Traceback" not in r.output
    assert r.exit_code in (0, 1, 2), (r.exit_code, r.output)
    event(f"exit {r.exit_code}")
    if r.exit_code == 2:
        lines = [ln for ln in r.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("ehfls-tune: error"), r.output
    return r.exit_code


numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(2**70), 2**70),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, 1e6, -1e6, 5e4]),
)
cells = st.one_of(
    numbers, st.text(max_size=8), st.sampled_from(["", "nan", "inf", "-inf", "1e", "0x10", " "])
)


# ----------------------------------------------------------------- rig logs → calibrate

LOG_COLUMNS = ["time_s", "valve_input_V", "force_N", "load_pressure_Pa", "piston_velocity_m_s"]


def base_log() -> pd.DataFrame:
    """A valid 1.2 s log at 100 Hz (the smallest the validation takes)."""
    t = np.arange(120) * 0.01
    return pd.DataFrame(
        {
            "time_s": t,
            "valve_input_V": 0.01 * np.sin(2 * np.pi * t),
            "force_N": 5000 + 1000 * np.sin(2 * np.pi * t),
            "load_pressure_Pa": 2e6 + 1e5 * np.sin(2 * np.pi * t),
            "piston_velocity_m_s": 1e-3 * np.cos(2 * np.pi * t),
        }
    )


log_edits = st.lists(
    st.one_of(
        st.tuples(st.just("cell"), st.integers(0, 119), st.sampled_from(LOG_COLUMNS), cells),
        st.tuples(st.just("drop"), st.sampled_from(LOG_COLUMNS)),
        st.tuples(st.just("constant"), st.sampled_from(LOG_COLUMNS), numbers),
        st.tuples(st.just("scale"), st.sampled_from(LOG_COLUMNS), numbers),
        st.tuples(st.just("rows"), st.integers(0, 130)),
        st.tuples(st.just("duplicate"), st.sampled_from(LOG_COLUMNS)),
        st.tuples(st.just("rename"), st.sampled_from(LOG_COLUMNS), st.text(max_size=12)),
    ),
    max_size=3,
)


def apply_log_edits(df: pd.DataFrame, edits) -> str:
    cols = [[name, list(df[name])] for name in df.columns]  # (header, cells): duplicates allowed
    n = len(df)

    def find(name):
        return next((c for c in cols if c[0] == name), None)

    for kind, *a in edits:
        col = find(a[0]) if kind not in ("cell", "rows") else find(a[1]) if kind == "cell" else None
        if kind == "cell" and col is not None and a[0] < n:
            col[1][a[0]] = a[2]
        elif kind == "drop" and col is not None:
            cols.remove(col)
        elif kind == "constant" and col is not None:
            col[1] = [a[1]] * n
        elif kind == "scale" and col is not None:
            col[1] = [v * a[1] if isinstance(v, float) else v for v in col[1]]
        elif kind == "rows":
            n = min(n, a[0])
        elif kind == "duplicate" and col is not None:
            cols.append([col[0], list(col[1])])
        elif kind == "rename" and col is not None:
            col[0] = a[1]
    out = pd.DataFrame({i: c[1][:n] for i, c in enumerate(cols)})
    out.columns = [c[0] for c in cols]
    return out.to_csv(index=False)


@pytest.mark.slow  # ~20 s: each accepted log is a full (small) calibration
@FUZZ
@given(log_edits, st.one_of(st.none(), st.integers(0, 6000)))
def test_fuzzed_logs_calibrate_or_are_refused_in_one_line(edits, cut):
    text = apply_log_edits(base_log(), edits)
    if cut is not None:
        text = text[:cut]
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "log.csv"
        p.write_text(text)
        out = Path(tmp) / "plant.yaml"
        code = cli_property(["calibrate", str(p), "--plant-out", str(out), "--json"], p)
        if code == 0 and out.exists():  # what it wrote is a loadable plant file
            from ehfls_tune.calibration.plantfile import load_plant_file

            load_plant_file(out)


# ----------------------------------------------------------------- plant files → simulate --plant

PLANT = yaml.safe_load((REPO / "studies" / "calibration" / "true_plant.yaml").read_text())
#: parameters mutated; sample_period_s has its own physics checks (issue 21, class 4)
PLANT_FIELDS = [k for k in PLANT["parameters"] if k != "sample_period_s"]
plant_values = st.one_of(
    numbers,
    st.none(),
    st.booleans(),
    st.text(max_size=10),
    st.lists(st.integers(), max_size=2),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
)
plant_edits = st.lists(
    st.one_of(
        st.tuples(st.just("value"), st.sampled_from(PLANT_FIELDS), plant_values),
        st.tuples(st.just("unit"), st.sampled_from(PLANT_FIELDS), plant_values),
        st.tuples(st.just("drop"), st.sampled_from(PLANT_FIELDS)),
        st.tuples(
            st.just("top"), st.sampled_from(["schema_version", "kind", "provenance", "extra"]), plant_values
        ),
        st.tuples(st.just("factor"), st.sampled_from(PLANT_FIELDS), st.floats(1e-6, 1e6)),
    ),
    min_size=1,
    max_size=3,
)


def apply_plant_edits(edits) -> dict:
    d = copy.deepcopy(PLANT)
    for kind, name, *v in edits:
        par = d["parameters"]
        if kind == "value" and name in par:
            par[name]["value"] = v[0]
        elif kind == "unit" and name in par:
            par[name]["unit"] = v[0]
        elif kind == "drop":
            par.pop(name, None)
        elif kind == "top":
            d[name] = v[0]
        elif kind == "factor" and name in par and isinstance(par[name].get("value"), float):
            par[name]["value"] *= v[0]
    return d


@FUZZ
@given(plant_edits)
def test_fuzzed_plant_files_simulate_or_are_refused_in_one_line(edits):
    d = apply_plant_edits(edits)
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "plant.yaml"
        p.write_text(yaml.safe_dump(d, allow_unicode=True))
        args = ["simulate", "--controller", "pi", "--gain", "kp=1e-5", "--gain", "ki=1e-5"]
        cli_property([*args, "--duration", "0.05", "--plant", str(p)], p)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(st.one_of(st.binary(max_size=300), st.text(max_size=300).map(str.encode)))
def test_fuzzed_raw_plant_bytes_are_refused_in_one_line(blob):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "plant.yaml"
        p.write_bytes(blob)
        args = ["simulate", "--controller", "pi", "--gain", "kp=1e-5", "--gain", "ki=1e-5"]
        assert cli_property([*args, "--duration", "0.05", "--plant", str(p)], p) == 2


# ----------------------------------------------------------------- the API: simulate()

SHORT = Scenario(duration_s=0.01)
dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.bool_, np.complex128, object, np.str_])


@st.composite
def gain_arrays(draw):
    shape = tuple(draw(st.lists(st.integers(0, 4), max_size=3)))
    dtype = draw(dtypes)
    values = draw(st.lists(numbers, min_size=int(np.prod(shape)), max_size=int(np.prod(shape))))
    try:
        return np.array(values, dtype=dtype).reshape(shape)
    except (ValueError, OverflowError, TypeError):
        return np.array(values, dtype=object).reshape(shape)


gain_dicts = st.dictionaries(
    st.sampled_from(["kp", "ki", "h", "beta", "c1", "zz", ""]),
    st.one_of(numbers, st.text(max_size=3)),
    max_size=4,
)
valid_gains = st.one_of(
    st.builds(lambda n, v: np.full((n, 2), v), st.integers(1, 3), st.floats(0, 1e-3)),
    st.builds(lambda a, b: {"kp": a, "ki": b}, st.floats(0, 1e-3), st.floats(0, 1e-3)),
    st.builds(lambda a: [[a, a]], st.integers(0, 2)),
)
api_gains = st.one_of(
    valid_gains,
    valid_gains,
    gain_arrays(),
    gain_dicts,
    st.lists(gain_dicts, max_size=3),
    st.lists(st.lists(numbers, max_size=3), max_size=3),
    st.sampled_from([None, "kp", 3, 1.5, b"x", {"kp": 1e-5, "ki": 1e-5}]),
)


@settings(max_examples=80, deadline=None, derandomize=True)
@given(
    controller=st.sampled_from(["pi"] * 6 + ["rasmc", "pid", 3, None]),
    gains=api_gains,
    scenarios=st.sampled_from([SHORT] * 6 + [[SHORT], [], "sine", 3, [SHORT, "x"], None]),
    nominal=st.sampled_from([PAPER_PARAMETERS] * 8 + ["paper", None, 1.0, {}]),
    n_sub=st.one_of(
        st.integers(-2, 12), st.integers(1, 12), st.sampled_from([1.0, 2.5, "10", None, True, 10**7])
    ),
    options=st.sampled_from([None] * 8 + [{}, {"x": "y"}, 3, "scaling"]),
)
def test_fuzzed_api_calls_raise_only_the_toolkits_errors(
    controller, gains, scenarios, nominal, n_sub, options
):
    with time_limit(CASE_TIMEOUT_S):
        try:
            res = simulate(controller, gains, scenarios, nominal=nominal, n_sub=n_sub, options=options)
        except (GainError, ScenarioError) as exc:
            msg = str(exc)
            assert msg and "\n" not in msg, msg
            event(type(exc).__name__)
            return
    event("simulated")
    assert res.rmse_N.ndim == 2 and res.rmse_N.shape[0] >= 1
