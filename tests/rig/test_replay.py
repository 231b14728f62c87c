"""``ehfls-tune replay``: a log written by ``simulate --trace`` replays through the generated C
at ≤ 1e-9 V against the logged command and the toolkit's law; an altered log, other gains and
edited C are detected at their first differing sample; bad logs are one-line errors."""

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner
from conftest import ACTIVE_GAINS
from gainfile_cases import assert_one_line_error

from ehfls_tune.cli import main
from ehfls_tune.codegen.loop import compiler
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.rig.gainfile import build_document, write_yaml

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler (gcc/cc): replay builds C")

RESULTS = Path(__file__).resolve().parents[2] / "results"
OPTIONS = {"pi": {}, "abc": {"scaling": "scaled"}, "rasmc": {}}


def gain_file(path, controller, gains=None):
    """A gain file of ``controller`` (ACTIVE_GAINS: every memory coupling on), tuned for the
    rig loop's one sample of delay."""
    doc = build_document(
        controller,
        gains or ACTIVE_GAINS[controller],
        OPTIONS[controller],
        PAPER_PARAMETERS,
        {},
        {},
        delay_samples=1,
    )
    return write_yaml(doc, path)


def simulated_log(tmp_path, gains_path, duration="1"):
    """``simulate --trace`` of the gain file on rig sensors (noise, 16-bit ADC, one sample of
    delay), a multisine reference and a random disturbance."""
    log = tmp_path / "log.csv"
    r = CliRunner().invoke(
        main,
        [
            "simulate",
            "--gains",
            str(gains_path),
            "--sensors",
            "rig",
            "--reference",
            "multisine",
            "--disturbance",
            "random",
            "--duration",
            duration,
            "--trace",
            str(log),
            "--json",
        ],
    )
    assert r.exit_code == 0, r.output
    return log


def run_replay(log, gains, code, *extra):
    r = CliRunner().invoke(main, ["replay", str(log), "--gains", str(gains), "--code", str(code), *extra])
    return r


@pytest.fixture(scope="module")
def rasmc_case(tmp_path_factory):
    d = tmp_path_factory.mktemp("replay")
    g = gain_file(d / "g.yaml", "rasmc")
    return g, simulated_log(d, g)


def test_simulated_trace_replays_within_1e_9_V(rasmc_case, tmp_path):
    g, log = rasmc_case
    code = tmp_path / "rig"  # missing: generated from the gain file
    r = run_replay(log, g, code, "--json", "--plot", str(tmp_path / "replay.png"))
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output)
    assert rep["ok"] and rep["code"]["generated"] and rep["code"]["matches"]
    assert (code / "ehfls_rasmc.c").is_file() and (tmp_path / "replay.png").stat().st_size > 0
    assert rep["samples"] == 1000 and rep["timing"]["delay_samples"] == 1
    for key in ("vs_python_law", "vs_logged_command", "vs_logged_valve_input"):
        assert rep[key]["max_abs_diff_V"] <= 1e-9 and rep[key]["first_difference"] is None, key
    assert rep["inputs"]["dist_accel"] == "disturbance_accel_m_s2"
    assert rep["inputs"]["ref_d3"] == "reference_d3_N_s3"
    logged = pd.read_csv(log, comment="#")
    assert rep["saturated_samples"] == int((logged.valve_command_V.abs() >= 10.0).sum())
    # the code folder now holds the code: replayed as it is, same verdict, text summary
    r = run_replay(log, g, code)
    assert r.exit_code == 0 and "within 1e-09 V" in r.output and "generated now" not in r.output


def test_altered_log_and_other_gains_are_detected_at_the_first_differing_sample(rasmc_case, tmp_path):
    g, log = rasmc_case
    lines = log.read_text().splitlines(keepends=True)
    header = lines[1].strip().split(",")
    row = 2 + 300  # comment line, header, then sample 300
    cells = lines[row].rstrip("\n").split(",")
    j = header.index("force_N")
    cells[j] = repr(float(cells[j]) + 50.0)
    lines[row] = ",".join(cells) + "\n"
    altered = tmp_path / "altered.csv"
    altered.write_text("".join(lines))
    r = run_replay(altered, g, tmp_path / "rig", "--json")
    assert r.exit_code == 1, r.output
    rep = json.loads(r.output)
    assert rep["vs_logged_command"]["first_difference"]["sample"] == 300
    assert rep["vs_logged_command"]["first_difference"]["time_s"] == pytest.approx(0.3)
    assert rep["vs_logged_valve_input"]["first_difference"]["sample"] == 301  # one sample of delay
    assert rep["vs_python_law"]["first_difference"] is None  # the law saw the same altered force
    # gains other than the ones that made the log
    other = dict(ACTIVE_GAINS["rasmc"], c1=310.0)
    g2 = gain_file(tmp_path / "other.yaml", "rasmc", other)
    r = run_replay(log, g2, tmp_path / "rig")
    assert r.exit_code == 1 and "DIFFERS from sample 0" in r.output, r.output


def test_edited_c_is_detected_against_the_toolkit_law(rasmc_case, tmp_path):
    g, log = rasmc_case
    code = tmp_path / "rig"
    assert CliRunner().invoke(main, ["codegen", "--controller", "rasmc", "-o", str(code)]).exit_code == 0
    src = code / "ehfls_rasmc.c"
    text = src.read_text()
    assert "fmin(" in text
    src.write_text(text.replace("fmin(", "fmax(", 1))  # the saturation's upper clip, say
    rep = json.loads(run_replay(log, g, code, "--json").output)
    assert not rep["ok"] and not rep["code"]["matches"]
    assert rep["vs_python_law"]["first_difference"] is not None
    assert rep["vs_logged_command"]["first_difference"] is not None


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["pi", "abc"])
def test_every_controller_replays_its_simulated_trace(tmp_path, controller):
    """The committed tuned gains of PI and ABC (ABC adapting its θ̂'s), on a trace of the
    rig loop (ACTIVE_GAINS' ABC diverges with one sample of delay)."""
    g = tmp_path / "g.yaml"
    shutil.copy(RESULTS / "compare_controllers" / controller / "best.yaml", g)
    log = simulated_log(tmp_path, g)
    r = run_replay(log, g, tmp_path / "rig", "--json")
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output)
    for key in ("vs_python_law", "vs_logged_command", "vs_logged_valve_input"):
        assert rep[key]["max_abs_diff_V"] <= 1e-9, (key, rep[key])
    if controller == "pi":  # PI reads the force and the reference only
        assert rep["inputs"]["pressure"] == "not read by the law (load_pressure_Pa ignored)"


def _log_without(log, tmp_path, drop=(), edit=None, name="bad.csv"):
    df = pd.read_csv(log, comment="#").drop(columns=list(drop))
    if edit is not None:
        edit(df)
    out = tmp_path / name
    df.to_csv(out, index=False)
    return out


def test_bad_logs_and_outputs_are_one_line_errors(rasmc_case, tmp_path):
    g, log = rasmc_case
    code = tmp_path / "rig"
    runner = CliRunner()
    missing = _log_without(log, tmp_path, drop=["disturbance_accel_m_s2"])
    r = run_replay(missing, g, code)
    assert_one_line_error(r, str(missing), "disturbance_accel_m_s2", "rasmc")

    def text_cell(df):
        df["reference_N"] = df["reference_N"].astype(object)
        df.loc[5, "reference_N"] = "abc"

    bad = _log_without(log, tmp_path, edit=text_cell)
    assert_one_line_error(run_replay(bad, g, code), str(bad), "reference_N row 7", "not a number")

    def slow(df):
        df["time_s"] = df["time_s"] * 2

    half = _log_without(log, tmp_path, edit=slow)
    assert_one_line_error(run_replay(half, g, code), str(half), "500 Hz", "1000 Hz only")
    assert_one_line_error(run_replay(log, g, code, "--tol", "-1"), "--tol")
    # the reference derivatives, when not logged, come from reference_N (Savitzky–Golay)
    no_d = _log_without(log, tmp_path, drop=["reference_d1_N_s", "reference_d2_N_s2", "reference_d3_N_s3"])
    rep = json.loads(run_replay(no_d, g, code, "--json").output)
    assert rep["inputs"]["ref_d1"].startswith("reference_N, Savitzky–Golay")
    # outputs: an existing file that is not the toolkit's figure is never replaced
    foreign = tmp_path / "mine.png"
    foreign.write_bytes(b"not a figure of ours")
    r = run_replay(log, g, code, "--plot", str(foreign))
    assert r.exit_code == 2 and foreign.read_bytes() == b"not a figure of ours"
    r = run_replay(log, g, code, "--plot", str(log))
    assert r.exit_code == 2 and ("extension" in r.output or "input" in r.output), r.output
    file_as_code = tmp_path / "file"
    file_as_code.write_text("x")
    assert_one_line_error(run_replay(log, g, file_as_code), "not a folder")
    assert runner.invoke(main, ["replay", str(log), "--gains", str(log), "--code", str(code)]).exit_code == 2


def test_a_fifo_log_is_refused_before_it_is_opened(rasmc_case, tmp_path):
    import os

    g, _ = rasmc_case
    fifo = tmp_path / "log.fifo"
    os.mkfifo(fifo)
    r = run_replay(fifo, g, tmp_path / "rig")
    assert_one_line_error(r, str(fifo), "FIFO")
    assert not (tmp_path / "rig").exists()  # refused before any code is written
