"""Property-based fuzzing of study files (issue #11): any document is either accepted and
valid, or refused with one line (exit status 2 through the CLI) — never a traceback,
never a hang (Hypothesis deadline per case).  Validation only: nothing is simulated."""

from __future__ import annotations

import copy
import math
import tempfile
from datetime import timedelta
from pathlib import Path

import yaml
from click.testing import CliRunner
from fuzz_documents import nested, set_at
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ehfls_tune.cli import main
from ehfls_tune.tuning.spec.study_file import (
    ComparisonSpec,
    StudyError,
    StudySpec,
    load_study_file,
)

BASE = {
    "name": "fz",
    "controller": "rasmc",
    "tune": {"h": {"low": 1, "high": 300}, "c1": None},
    "fixed": {
        "beta": 1.0,
        "c2": 300.0,
        "k1_bar": 9e4,
        "k2_bar": 300.0,
        "eps1": 0.0,
        "eps2": 0.0,
        "eps3": 0.0,
    },
    "scenarios": [{"reference": "sine", "disturbance": "step", "uncertainty": {"n_plants": 4, "seed": 1}}],
    "duration_s": 0.5,
    "objectives": [{"metric": "rmse"}, {"metric": "chattering_energy", "aggregate": "cvar"}],
    "constraints": [{"type": "q_margin", "min": 0}, {"type": "saturation_fraction", "max": 0.01}],
    "optimizer": {"sampler": "nsga2", "n_trials": 8, "batch_size": 4, "seed": 0},
}

#: key paths worth hitting (plus random new keys)
PATHS = [
    ("name",),
    ("controller",),
    ("tune",),
    ("tune", "h"),
    ("tune", "h", "low"),
    ("tune", "h", "high"),
    ("tune", "h", "log"),
    ("tune", "c1"),
    ("fixed",),
    ("fixed", "beta"),
    ("fixed", "eps1"),
    ("scenarios",),
    ("scenarios", 0),
    ("scenarios", 0, "reference"),
    ("scenarios", 0, "seed"),
    ("scenarios", 0, "reference_file"),
    ("scenarios", 0, "uncertainty", "n_plants"),
    ("scenarios", 0, "uncertainty", "ranges"),
    ("duration_s",),
    ("n_sub",),
    ("objectives",),
    ("objectives", 0, "metric"),
    ("objectives", 1, "alpha"),
    ("constraints",),
    ("constraints", 0, "min"),
    ("constraints", 1, "max"),
    ("constraints", 1, "type"),
    ("optimizer",),
    ("optimizer", "n_trials"),
    ("optimizer", "batch_size"),
    ("optimizer", "seed"),
    ("optimizer", "sampler"),
    ("optimizer", "type"),
    ("optimizer", "smoothing"),
    ("storage",),
    ("controllers",),
    ("options",),
    ("description",),
]

scalars = st.one_of(
    st.floats(min_value=1e-3, max_value=1e3),
    st.integers(min_value=0, max_value=64),  # plausible values
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 0.5, 1e308, 1e-308, 2**32, 2**31]),
    st.text(max_size=12),
    st.sampled_from(
        [
            "..",
            "../../etc/hostname",
            "/",
            "",
            "sine",
            "file",
            "rmse",
            "cvar",
            "tpe",
            "cmaes",
            "pi",
            "abc",
            "mysql://x",
            "\x00",
        ]
    ),
)
values = nested(scalars)


@st.composite
def documents(draw):
    d = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.one_of(st.sampled_from(PATHS), st.tuples(st.text(min_size=1, max_size=8))))
        if draw(st.booleans()) and len(path) == 1 and path[0] in d and draw(st.booleans()):
            d.pop(path[0])
        else:
            set_at(d, path, draw(values))
    return d


def _finite_everywhere(x) -> bool:
    if isinstance(x, float):
        return math.isfinite(x)
    if isinstance(x, dict):
        return all(_finite_everywhere(v) for v in x.values())
    if isinstance(x, (list, tuple)):
        return all(_finite_everywhere(v) for v in x)
    return True


def check(path: Path) -> None:
    try:
        spec, _ = load_study_file(path)
    except StudyError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and "Traceback" not in msg, msg
        r = CliRunner().invoke(main, ["run", str(path), "--results-dir", str(path.parent / "res"), "--quiet"])
        assert r.exit_code == 2, r.output
        assert len([x for x in r.output.splitlines() if x.strip()]) == 1, r.output
        assert not (path.parent / "res").exists() or not any((path.parent / "res").rglob("*.csv"))
        return
    # accepted: valid through and through
    subs = spec.studies() if isinstance(spec, ComparisonSpec) else [spec]
    for s in subs:
        dumped = s.model_dump(mode="json")
        assert _finite_everywhere(dumped)
        assert StudySpec.model_validate(dumped).model_dump(mode="json") == dumped  # round trip
        assert len(s.problem_hash()) == 16
        assert s.optimizer.seed < 2**32 and s.optimizer.n_trials >= 1
        for name in s.tune:
            lo, hi, _ = s.bounds(name)
            assert 0 < lo < hi and math.isfinite(hi)


FUZZ = settings(
    max_examples=100,
    deadline=timedelta(seconds=3),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


@FUZZ
@given(documents())
def test_fuzzed_study_documents_are_accepted_valid_or_refused_in_one_line(d):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "study.yaml"
        p.write_text(yaml.safe_dump(d, allow_unicode=True))
        check(p)


@settings(max_examples=60, deadline=timedelta(seconds=3))
@given(st.one_of(st.binary(max_size=200), st.text(max_size=200).map(str.encode)))
def test_fuzzed_raw_bytes_are_refused_in_one_line(blob):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "study.yaml"
        p.write_bytes(blob)
        check(p)
