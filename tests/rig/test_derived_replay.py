"""The rig files derived from an approved gain file (rig/derived.py) and the Python side of a
replay (rig/replay.py), called directly: no results folder, no C compiler (the CLI and the
compiled replay: tests/rig/test_export.py, tests/rig/test_replay.py)."""

from __future__ import annotations

import numpy as np
import pytest

from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.rig.derived import check_derived, export_from, file_values, named_gain_file, yaml_reference
from ehfls_tune.rig.gainfile import GainFileError, build_document, load_gain_file, write_yaml
from ehfls_tune.rig.replay import COMPARISONS, applied_valve, compare, law_inputs, python_commands

PI_GAINS = {"kp": 1e-4, "ki": 2e-3}


@pytest.fixture
def pi_yaml(tmp_path):
    doc = build_document("pi", PI_GAINS, {}, PAPER_PARAMETERS, {}, {}, delay_samples=1)
    (tmp_path / "approved").mkdir()
    return write_yaml(doc, tmp_path / "approved" / "g.yaml")


@pytest.mark.parametrize(
    "ext, fmt, key", [("h", "c-header", "EHFLS_GAINS.kp"), ("m", "matlab", "ehfls.gains.kp")]
)
def test_derived_file_names_its_yaml_carries_its_values_and_checks(pi_yaml, tmp_path, ext, fmt, key):
    out = tmp_path / "rig" / f"g.{ext}"
    out.parent.mkdir()
    doc = export_from(pi_yaml, out)
    text = out.read_text()
    assert named_gain_file(text) == yaml_reference(pi_yaml, out) == "../approved/g.yaml"
    values = dict(file_values(text, fmt))
    assert float(values[key]) == PI_GAINS["kp"] == doc["gains"]["kp"]["value"]
    report = check_derived(out)
    assert report["ok"] and report["identical"] and report["checksum"] == doc["checksum"]
    assert report["format"] == fmt and report["controller"] == "pi"
    # one value edited: the key, the value in the file and the one the YAML gives
    written = values[key]
    out.write_text(text.replace(f".kp = {written}", f".kp = {2 * PI_GAINS['kp']!r}", 1))
    first = check_derived(out)["first_difference"]
    assert first == {"key": key, "in_file": repr(2 * PI_GAINS["kp"]), "in_yaml": written}


def test_check_derived_refuses_other_files_naming_them(pi_yaml, tmp_path):
    txt = tmp_path / "g.txt"
    txt.write_text("x")
    with pytest.raises(GainFileError, match=r"g\.txt: not a derived rig file; allowed: \.h .* or \.m"):
        check_derived(txt)
    h = tmp_path / "hand.h"
    h.write_text("#define X 1\n")
    with pytest.raises(GainFileError, match=r"hand\.h: not a C header written by ehfls-tune export"):
        check_derived(h)
    out = tmp_path / "g.h"
    export_from(pi_yaml, out)
    pi_yaml.unlink()
    with pytest.raises(
        GainFileError, match=r"g\.h: names the gain file 'approved/g\.yaml' .*which is missing"
    ):
        check_derived(out)


def test_pi_reads_force_and_reference_only():
    """u = K_p e + K_I Σe with e = F_r − F: the PI step reads two of the nine inputs."""
    assert law_inputs("pi", {}) == ("force", "ref")
    rasmc = law_inputs("rasmc", {})
    assert {"force", "velocity", "pressure", "ref", "ref_d1", "ref_d2", "ref_d3"} <= set(rasmc)


def test_python_commands_are_the_pi_law_with_its_sum_carried(pi_yaml):
    g = load_gain_file(pi_yaml)
    rng = np.random.default_rng(1)
    inputs = np.zeros((6, 9))
    inputs[:, 0] = rng.normal(1000.0, 50.0, 6)  # force
    inputs[:, 5] = 1100.0  # reference
    u = python_commands(g, inputs)
    e = inputs[:, 5] - inputs[:, 0]
    assert u == pytest.approx(PI_GAINS["kp"] * e + PI_GAINS["ki"] * np.cumsum(e), rel=1e-13)


def test_applied_valve_is_the_command_delayed_with_zero_before():
    v = np.array([1.0, 2.0, 3.0])
    assert applied_valve(v, 0).tolist() == [1.0, 2.0, 3.0]
    assert applied_valve(v, 1).tolist() == [0.0, 1.0, 2.0]
    assert applied_valve(v, 5).tolist() == [0.0, 0.0, 0.0]


def test_compare_reports_the_peak_and_the_first_sample_over_tolerance():
    t = np.arange(4) * 1e-3
    c = np.array([1.0, 2.0, np.nan, 4.0])
    other = np.array([1.0, 2.0 + 1e-6, np.nan, 4.5])
    rep = compare(c, other, t, tol=1e-9)
    assert rep["max_abs_diff_V"] == pytest.approx(0.5)
    assert rep["samples_over_tolerance"] == 2  # NaN on both sides agrees
    assert rep["first_difference"]["sample"] == 1 and rep["first_difference"]["time_s"] == pytest.approx(1e-3)
    assert compare(c, c, t, 1e-9)["first_difference"] is None
    # finite on one side only: no finite peak (None), and that sample is over any tolerance
    one_sided = compare(np.array([1.0]), np.array([np.nan]), t[:1], 1.0)
    assert one_sided["samples_over_tolerance"] == 1 and one_sided["max_abs_diff_V"] is None
    assert set(COMPARISONS) == {"vs_python_law", "vs_logged_command", "vs_logged_valve_input"}
