"""Property-based fuzzing of plant files (issue 21): any document is either refused with one
line (:class:`PlantFileError`; exit status 2 through ``simulate --plant``) or accepted as
a physically consistent plant — the loop's sample period, finite numbers everywhere,
intervals inside physics and around their values, ``from_plant`` ranges finite and
positive.  Never a traceback.  Loading only: nothing is simulated."""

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

from ehfls_tune.calibration.fit import PARAMETERS
from ehfls_tune.calibration.plantfile import LOOP_SAMPLE_PERIOD_S, PlantFileError, load_plant_file
from ehfls_tune.cli import main

ROOT = Path(__file__).resolve().parents[2]
BASE = yaml.safe_load((ROOT / "studies" / "calibration" / "calibrated_plant.yaml").read_text())

#: key paths worth hitting (plus random new keys)
PATHS = [
    ("schema_version",),
    ("kind",),
    ("parameters",),
    ("parameters", "sample_period_s", "value"),
    ("parameters", "sample_period_s", "unit"),
    ("parameters", "moving_mass_kg", "value"),
    ("parameters", "bulk_modulus_Pa", "value"),
    ("parameters", "leakage_m3_per_s_Pa"),
    ("estimates",),
    ("estimates", "moving_mass_kg", "value"),
    ("estimates", "moving_mass_kg", "ci95"),
    ("estimates", "moving_mass_kg", "ci95", 0),
    ("estimates", "moving_mass_kg", "ci95", 1),
    ("estimates", "moving_mass_kg", "identifiable"),
    ("estimates", "bulk_modulus_Pa", "ci95", 1),
    ("estimates", "force_offset_N"),
    ("unidentifiable",),
    ("fit",),
    ("fit", "fit_percent", "force_N"),
    ("fit", "force_offset_N"),
    ("provenance",),
    ("provenance", "method"),
    ("provenance", "sample_rate_hz"),
    ("provenance", "log_sha256"),
    ("provenance", "time_range_s"),
]

scalars = st.one_of(
    st.floats(min_value=1e-4, max_value=1e4),
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 0.5, 1e-3, 2e-3, 0.001000001, 1e308, 1e-308, 1e-300, 583.0, 582.0]),
    st.text(max_size=12),
    st.sampled_from(["ehfls_plant", "ehfls_gains", "s", "kg", "Pa", "moving_mass_kg", ""]),
)
values = nested(scalars)


@st.composite
def documents(draw):
    d = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.one_of(st.sampled_from(PATHS), st.tuples(st.text(min_size=1, max_size=8))))
        if len(path) == 1 and path[0] in d and draw(st.booleans()):
            d.pop(path[0])
        else:
            set_at(d, path, draw(values))
    return d


def check(path: Path) -> None:
    try:
        plant = load_plant_file(path)
    except PlantFileError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and "Traceback" not in msg, msg
        r = CliRunner().invoke(
            main,
            [
                "simulate",
                "--controller",
                "pi",
                "--gain",
                "kp=1e-5",
                "--gain",
                "ki=1e-6",
                "--plant",
                str(path),
            ],
        )
        assert r.exit_code == 2, r.output
        assert len([x for x in r.output.splitlines() if x.strip()]) == 1, r.output
        return
    # accepted: physically consistent through and through
    assert plant.plant.sample_period_s == LOOP_SAMPLE_PERIOD_S or math.isclose(
        plant.plant.sample_period_s, LOOP_SAMPLE_PERIOD_S, rel_tol=1e-9
    )
    assert all(math.isfinite(v) and v > 0 for v in plant.plant.vector())
    for name, (lo, hi) in plant.intervals.items():
        p = PARAMETERS[name]
        assert p.low <= lo <= plant.estimates[name] <= hi <= p.high
    for _name, a, b in plant.uncertainty_ranges():
        assert 0 < a <= b and math.isfinite(b)


FUZZ = settings(
    max_examples=100,
    deadline=timedelta(seconds=3),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


@FUZZ
@given(documents())
def test_fuzzed_plant_files_are_accepted_consistent_or_refused_in_one_line(d):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "plant.yaml"
        p.write_text(yaml.safe_dump(d, allow_unicode=True))
        check(p)
