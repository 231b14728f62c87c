"""Bounded work and clean stops (issue 21, classes 5–7): inputs are regular files read with a
cap (a FIFO, a device or a socket is refused before it is opened), ``run`` checks its
memory need before allocating, SIGTERM stops like Ctrl-C (no temp file left, finished
trials kept), and the API raises the toolkit's own errors for bad arguments.

Every case that could hang on a regression runs under a time limit (SIGALRM in-process,
``timeout`` for subprocesses), so a regression fails instead of blocking the suite.
"""

from __future__ import annotations

import os
import resource
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import optuna
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner
from hang_guard import time_limit
from optuna.trial import TrialState

from ehfls_tune.cli import main
from ehfls_tune.control import GainError
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.model.scenarios import Scenario, ScenarioError, build_instances
from ehfls_tune.safe_io import InputError, read_text_file
from ehfls_tune.sim.simulate import simulate
from ehfls_tune.tuning.spec.checks import MAX_RUN_BYTES, run_memory
from ehfls_tune.tuning.store.storage import make_storage

REPO = Path(__file__).resolve().parents[2]
CASE_TIMEOUT_S = 30
PI = ["--controller", "pi", "--gain", "kp=1e-5", "--gain", "ki=1e-5", "--duration", "0.05"]


def one_line(r, needle: str, exit_code: int = 2) -> str:
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert r.exit_code == exit_code, r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1 and "Traceback" not in r.output, r.output
    assert needle in lines[0], lines[0]
    return lines[0]


def good_log(path: Path, n: int = 2000) -> Path:
    t = np.arange(n) * 1e-3
    pd.DataFrame(
        {
            "time_s": t,
            "valve_input_V": 0.01 * np.sin(2 * np.pi * t),
            "force_N": 5000 + 1000 * np.sin(2 * np.pi * t),
        }
    ).to_csv(path, index=False)
    return path


def study_doc(name="bd", **over) -> dict:
    d = {
        "name": name,
        "controller": "pi",
        "tune": ["kp", "ki"],
        "scenarios": [{"reference": "sine"}],
        "duration_s": 0.05,
        "objectives": [{"metric": "rmse"}],
        "optimizer": {"sampler": "random", "n_trials": 4, "batch_size": 2, "seed": 0},
    }
    d.update(over)
    return d


# ----------------------------------------------------------------- not regular files


def _commands(x: str, tmp: Path) -> dict[str, list[str]]:
    log = str(tmp / "log.csv")
    if tmp.is_dir():
        good_log(tmp / "log.csv")
    return {
        "calibrate": ["calibrate", x],
        "calibrate --validate": ["calibrate", log, "--validate", x],
        "check": ["check", x],
        "simulate --plant": ["simulate", *PI, "--plant", x],
        "simulate --gains": ["simulate", "--gains", x, "--duration", "0.05"],
        "simulate --reference-file": ["simulate", *PI, "--reference", "file", "--reference-file", x],
        "run": ["run", x, "--results-dir", str(tmp / "res"), "--quiet"],
        "worker": ["worker", x, "--storage", f"sqlite:///{tmp / 'w.db'}", "--quiet"],
        "report --gain-file": [
            "report",
            str(REPO / "tests" / "data" / "results" / "tiny_step"),
            "-o",
            str(tmp / "r.html"),
            "--gain-file",
            x,
        ],
    }


COMMANDS = list(_commands("x", Path("/nonexistent")))


@pytest.mark.parametrize("command", COMMANDS)
def test_a_fifo_is_refused_before_it_is_opened(tmp_path, command):
    fifo = tmp_path / "in.fifo"
    os.mkfifo(fifo)
    with time_limit(CASE_TIMEOUT_S):  # opening a FIFO for reading blocks until a writer comes: never here
        r = CliRunner().invoke(main, _commands(str(fifo), tmp_path)[command])
    one_line(r, "is a FIFO (named pipe), not a regular file")
    assert str(fifo) in r.output


@pytest.mark.parametrize("command", ["calibrate", "check", "simulate --plant", "run"])
def test_a_socket_is_refused(tmp_path, command):
    path = tmp_path / "s.sock"
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(path))
    try:
        with time_limit(CASE_TIMEOUT_S):
            r = CliRunner().invoke(main, _commands(str(path), tmp_path)[command])
    finally:
        sock.close()
    one_line(r, "is a socket, not a regular file")


def _limit_memory():  # a regression reading /dev/zero dies of MemoryError, not the machine
    resource.setrlimit(resource.RLIMIT_AS, (6 << 30, 6 << 30))


@pytest.mark.parametrize("command", ["calibrate", "check", "simulate --plant", "run"])
def test_dev_zero_is_refused_without_reading(tmp_path, command):
    args = _commands("/dev/zero", tmp_path)[command]
    proc = subprocess.run(
        [sys.executable, "-m", "ehfls_tune.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=_limit_memory,
        cwd=tmp_path,
    )
    lines = [x for x in proc.stderr.splitlines() if x.strip()]
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr[-2000:]
    assert "'/dev/zero' is a device, not a regular file" in lines[0], lines[0]


def test_a_study_whose_signal_file_is_a_fifo_is_refused(tmp_path):
    os.mkfifo(tmp_path / "ref.csv")
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(study_doc(scenarios=[{"reference": "file", "reference_file": "ref.csv"}])))
    with time_limit(CASE_TIMEOUT_S):
        r = CliRunner().invoke(main, ["run", str(p), "--results-dir", str(tmp_path / "res"), "--quiet"])
    one_line(r, "is a FIFO")
    assert not (tmp_path / "res" / "bd" / "trials.csv").exists()


def test_reads_are_capped_even_if_the_size_lies(tmp_path):
    p = tmp_path / "big.yaml"
    p.write_bytes(b"a" * 2000)
    with pytest.raises(InputError, match="allowed: at most 1000"):
        read_text_file(p, "study file", max_bytes=1000)
    assert read_text_file(p, "study file", max_bytes=2000) == "a" * 2000


# ----------------------------------------------------------------- run's memory need


def test_run_refuses_a_study_too_large_for_memory_before_allocating(tmp_path):
    d = study_doc(
        name="huge", duration_s=3600, scenarios=[{"reference": "sine", "uncertainty": {"n_plants": 64}}]
    )
    p = tmp_path / "huge.yaml"
    p.write_text(yaml.safe_dump(d))
    with time_limit(CASE_TIMEOUT_S):
        r = CliRunner().invoke(main, ["run", str(p), "--results-dir", str(tmp_path / "res"), "--quiet"])
    line = one_line(r, f"allowed: at most {MAX_RUN_BYTES / 1e9:g} GB")
    for key in ("huge.yaml", "duration_s 3600", "64 instance(s)", "uncertainty.n_plants 64", "batch_size 2"):
        assert key in line, line
    assert not (tmp_path / "res" / "huge").exists()
    # the same study shorter fits, and its estimate counts scenarios, plants and the batch
    n_inst, n_samples, need = run_memory(_spec(d | {"duration_s": 2.0}))
    assert (n_inst, n_samples) == (64, 2000) and 0 < need < MAX_RUN_BYTES
    _, _, need4 = run_memory(_spec(d | {"duration_s": 2.0}), workers=4)
    assert need4 == 4 * need


def _spec(d):
    from ehfls_tune.tuning.spec.study_file import StudySpec

    return StudySpec.model_validate(d)


def test_committed_studies_fit_the_run_limit():
    from ehfls_tune.tuning.spec.study_file import load_study_file

    for p in sorted((REPO / "studies").glob("*.yaml")):
        spec, _ = load_study_file(p)
        assert run_memory(spec)[2] < MAX_RUN_BYTES / 10, p


# ----------------------------------------------------------------- SIGTERM


def _wait_for(pred, timeout=120.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if pred():
            return
        time.sleep(0.05)
    raise AssertionError("timed out waiting")


def _trials(url, name):
    try:
        return optuna.load_study(study_name=name, storage=make_storage(url)).get_trials(deepcopy=False)
    except Exception:  # noqa: BLE001 - not created yet
        return []


def test_sigterm_on_run_finishes_the_batch_and_keeps_the_trials(tmp_path):
    d = study_doc(
        name="term",
        duration_s=20.0,
        optimizer={"sampler": "random", "n_trials": 96, "batch_size": 8, "seed": 0},
    )
    p = tmp_path / "term.yaml"
    p.write_text(yaml.safe_dump(d))
    res = tmp_path / "res"
    url = f"sqlite:///{res / 'term' / 'study.db'}"
    cmd = [sys.executable, "-m", "ehfls_tune.cli", "run", str(p), "--results-dir", str(res), "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(lambda: any(t.state == TrialState.RUNNING for t in _trials(url, "term")))
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "term: interrupted after finishing the current batch" in err and "Traceback" not in err, err
    trials = _trials(url, "term")
    done = [t for t in trials if t.state == TrialState.COMPLETE]
    assert all(t.state != TrialState.RUNNING for t in trials)
    assert 1 <= len(done) < 96, len(done)  # the batch asked so far is evaluated, not dropped
    assert len(pd.read_csv(res / "term" / "trials.csv")) == len(done)  # nothing computed lost
    r = CliRunner().invoke(main, ["run", str(p), "--results-dir", str(res), "--quiet"])
    assert r.exit_code == 0, r.output
    assert f"{96 - len(done)} new trials" in r.output and "of 96 feasible)" in r.output, r.output


def test_sigterm_during_simulate_trace_leaves_no_temp_file(tmp_path):
    target = tmp_path / "trace.csv"
    cmd = [
        sys.executable,
        "-m",
        "ehfls_tune.cli",
        "simulate",
        *PI[:-2],
        "--duration",
        "600",
        "--trace",
        str(target),
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        _wait_for(lambda: any(f.stat().st_size > 0 for f in tmp_path.glob(".trace.*")))  # mid-write
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130 and "ehfls-tune: interrupted" in err and "Traceback" not in err, err
    assert sorted(f.name for f in tmp_path.iterdir()) == [], "temp file or partial trace left behind"


# ----------------------------------------------------------------- the API's own errors

STABLE_PI = {"kp": 1e-5, "ki": 1e-5}
SHORT = Scenario(duration_s=0.01)

API_CASES = [
    ("empty array", dict(gains=np.empty((0, 2))), GainError, "shape (0, 2)"),
    ("3-D array", dict(gains=np.ones((2, 2, 2))), GainError, "shape (2, 2, 2)"),
    ("0-D array", dict(gains=np.float64(1.0)), GainError, "gains"),
    ("too few columns", dict(gains=np.ones((1, 1))), GainError, "1 columns"),
    ("text array", dict(gains=np.array([["a", "b"]])), GainError, "dtype <U1"),
    ("object array", dict(gains=np.array([[{}, None]], dtype=object)), GainError, "dtype object"),
    ("complex array", dict(gains=np.ones((1, 2), complex)), GainError, "dtype complex"),
    ("empty list", dict(gains=[]), GainError, "an empty list"),
    ("a string", dict(gains="kp"), GainError, "gains: str"),
    ("None", dict(gains=None), GainError, "gains: NoneType"),
    ("mixed list", dict(gains=[STABLE_PI, [1.0, 2.0]]), GainError, "mixing"),
    ("ragged list", dict(gains=[[1.0], [1.0, 2.0]]), GainError, "not a table of numbers"),
    ("negative gain", dict(gains=np.array([[-1.0, 1e-5]])), GainError, "kp"),
    ("nan gain", dict(gains={"kp": float("nan"), "ki": 1e-5}), GainError, "kp"),
    ("text gain", dict(gains={"kp": "a", "ki": 1e-5}), GainError, "kp='a'"),
    ("unknown gain", dict(gains={"kp": 1e-5, "ki": 1e-5, "zz": 1.0}), GainError, "zz"),
    ("controller int", dict(controller=3), GainError, "unknown controller 3"),
    ("controller unknown", dict(controller="pid"), GainError, "unknown controller 'pid'"),
    ("options int", dict(options=3), GainError, "options: int"),
    ("options unknown", dict(options={"x": "y"}), GainError, "unknown option 'x'"),
    ("nominal paper", dict(nominal="paper"), ScenarioError, "nominal: 'paper'"),
    ("nominal dict", dict(nominal={}), ScenarioError, "PlantParameters"),
    ("n_sub 0", dict(n_sub=0), ScenarioError, "n_sub=0"),
    ("n_sub text", dict(n_sub="x"), ScenarioError, "n_sub='x'"),
    ("n_sub 1.5", dict(n_sub=1.5), ScenarioError, "n_sub=1.5"),
    ("n_sub huge", dict(n_sub=10**6), ScenarioError, "1..1000"),
    ("n_sub bool", dict(n_sub=True), ScenarioError, "n_sub=True"),
    ("chunk 0", dict(chunk_samples=0), ScenarioError, "chunk_samples=0"),
    ("scenarios int", dict(scenarios=3), ScenarioError, "scenarios: int"),
    ("scenarios empty", dict(scenarios=[]), ScenarioError, "an empty list"),
    ("scenarios of str", dict(scenarios=["sine"]), ScenarioError, "holding a str"),
    ("scenarios str", dict(scenarios="sine"), ScenarioError, "scenarios: str"),
]


@pytest.mark.parametrize("case", API_CASES, ids=[c[0] for c in API_CASES])
def test_simulate_api_raises_the_toolkits_errors(case):
    _, kwargs, error, needle = case
    args = {"controller": "pi", "gains": STABLE_PI, "scenarios": SHORT} | kwargs
    with pytest.raises(error) as info:
        simulate(args.pop("controller"), args.pop("gains"), args.pop("scenarios"), **args)
    msg = str(info.value)
    assert needle in msg and "\n" not in msg, msg


def test_simulate_api_still_takes_what_it_documents():
    inst = build_instances([SHORT], PAPER_PARAMETERS)
    a = simulate("pi", STABLE_PI, SHORT)
    b = simulate("pi", [STABLE_PI, STABLE_PI], [SHORT], n_sub=10.0)
    c = simulate("pi", np.array([1e-5, 1e-5]), inst)
    d = simulate("pi", [[1e-5, 1e-5]], SHORT, nominal=PAPER_PARAMETERS, n_sub=np.int64(10))
    assert a.rmse_N.shape == (1, 1) and b.rmse_N.shape == (2, 1)
    assert a.rmse_N[0, 0] == b.rmse_N[1, 0] == c.rmse_N[0, 0] == d.rmse_N[0, 0]


# ----------------------------------------------------------------- progress of long calibrations


def test_calibration_progress_bar_on_stderr(tmp_path, capsys):
    from ehfls_tune.calibration.estimates import CalibrationError
    from ehfls_tune.calibration.fit import calibrate
    from ehfls_tune.calibration.log import load_log

    log = load_log(good_log(tmp_path / "log.csv"))

    def fit(**kw):  # the synthetic log is no rig's: its poor fit is refused after the bar ran
        with pytest.raises(CalibrationError, match="poor fit, refused"):
            calibrate(log, ("moving_mass_kg",), n_starts=1, max_nfev=2, **kw)

    fit(progress=True)
    err = capsys.readouterr().err
    assert "calibrate (start 1/1)" in err and "samples replayed" in err, err
    fit()  # default: terminals only
    assert capsys.readouterr().err == ""
    # the held-out log's replays are counted as well
    from ehfls_tune.calibration.fit import validate
    from ehfls_tune.model.parameters import PAPER_PARAMETERS

    with pytest.raises(CalibrationError, match="held-out log: poor fit"):
        validate(log, PAPER_PARAMETERS, progress=True)
    err = capsys.readouterr().err
    assert "validate" in err and "samples replayed" in err, err
    with pytest.raises(CalibrationError):
        validate(log, PAPER_PARAMETERS)
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("with_vd", [False, True])
def test_chunked_replay_equals_one_call_bit_for_bit(with_vd):
    """A long log is replayed chunk by chunk, the state carried: the same numbers exactly."""
    from ehfls_tune.calibration.replay import replay
    from ehfls_tune.model.parameters import PAPER_PARAMETERS

    rng = np.random.default_rng(3)
    n = 5003
    u = 0.05 * np.sin(2 * np.pi * 7 * np.arange(n) * 1e-3) + 0.01 * rng.standard_normal(n)
    vd = 1e-3 * rng.standard_normal(n) if with_vd else None
    P = np.stack([PAPER_PARAMETERS.vector(), PAPER_PARAMETERS.scaled(moving_mass_kg=1.5).vector()])
    x0 = np.array([[100.0, 0.0, 1e5], [-50.0, 1e-4, 0.0]])
    whole = replay(P, u, x0, 1e-3, vd, chunk=n)
    steps = []
    for chunk in (1, 2, 997, 1000, 4096, n - 1):
        parts = replay(P, u, x0, 1e-3, vd, chunk=chunk, progress=steps.append)
        assert np.array_equal(parts, whole, equal_nan=True), chunk
        assert sum(steps) == n and steps[0] == min(chunk, n)
        steps.clear()
    assert np.isfinite(whole).all()


def test_progress_bar_shows_within_the_first_chunk_of_a_long_log(tmp_path, monkeypatch, capsys):
    """Issue 21: a 2.5 M-sample log was silent for minutes — the bar advanced only after a
    whole replay.  Now it advances (and is drawn) per chunk: stop the fit inside its first
    replay, after one chunk, and the bar is already on stderr with that chunk's samples."""
    from ehfls_tune.calibration import fit as fit_mod
    from ehfls_tune.calibration import replay as replay_mod
    from ehfls_tune.calibration.log import load_log

    chunk = 700  # the 2000-sample log stands for a long one: 3 chunks per replay
    monkeypatch.setattr(replay_mod, "CHUNK_SAMPLES", chunk)
    monkeypatch.setattr(fit_mod, "CHUNK_SAMPLES", chunk)
    kernel, calls = replay_mod._replay_kernel, []

    class Stop(Exception):
        pass

    def first_chunk_only(*args):
        calls.append(args[-2:])
        if len(calls) > 1:
            raise Stop
        kernel(*args)

    monkeypatch.setattr(replay_mod, "_replay_kernel", first_chunk_only)
    log = load_log(good_log(tmp_path / "log.csv"))
    with pytest.raises(Stop):
        fit_mod.calibrate(log, ("moving_mass_kg",), n_starts=1, max_nfev=2, progress=True)
    assert calls == [(0, chunk), (chunk, 2 * chunk)]  # stopped inside the first replay
    err = capsys.readouterr().err
    assert f"{chunk} samples replayed" in err and "calibrate (start 1/1)" in err, err


@pytest.mark.parametrize(
    "size, shape",
    [
        ((0, 0), {"ncols": 80, "nrows": 24}),
        ((0, 50), {"ncols": 80, "nrows": 50}),
        ((120, 40), {"dynamic_ncols": True}),
    ],
)
def test_progress_bar_on_a_terminal_without_a_size(monkeypatch, size, shape):
    """A pseudo-terminal that reports 0 columns (script(1) without a size, CI runners) made
    tqdm draw an empty bar: the long fit looked silent.  Then the bar has a fixed size."""
    import os

    from ehfls_tune.calibration import fit as fit_mod

    monkeypatch.setattr(os, "get_terminal_size", lambda fd=None: os.terminal_size(size))
    assert fit_mod._bar_shape() == shape


RESULTS_CASES = [
    ("open_results int", lambda r: __import__("ehfls_tune.api").api.open_results(3), "path: 3"),
    ("open_comparison None", lambda r: __import__("ehfls_tune.api").api.open_comparison(None), "path: None"),
    ("trial text", lambda r: r.trial("x"), "trial_number: 'x'"),
    ("trial None", lambda r: r.trial(None), "trial_number: None"),
    ("trial 1.5", lambda r: r.trial(1.5), "trial_number: 1.5"),
    ("trial negative", lambda r: r.trial(-1), "trial_number: -1"),
    ("trial bool", lambda r: r.trial(True), "trial_number: True"),
    ("trial huge", lambda r: r.trial(10**30), "not found"),
    ("gains list", lambda r: r.gains([1]), "trial_number: [1]"),
    ("gains nan", lambda r: r.gains(float("nan")), "trial_number: nan"),
    ("evaluate text", lambda r: r.evaluate("a"), "trial_number: 'a'"),
    ("export fmt", lambda r: r.export(None, "x.yaml", fmt=3), "fmt 3"),
    ("export path int", lambda r: r.export(None, 3), "path: 3"),
]


@pytest.mark.parametrize("case", RESULTS_CASES, ids=[c[0] for c in RESULTS_CASES])
def test_results_api_raises_export_errors_for_bad_arguments(case):
    from ehfls_tune.api import open_results
    from ehfls_tune.rig.export import ExportError

    r = open_results(REPO / "tests" / "data" / "results" / "tiny_step")
    with pytest.raises(ExportError) as info:
        case[1](r)
    assert case[2] in str(info.value) and "\n" not in str(info.value), str(info.value)


def test_results_api_takes_numpy_and_integral_trial_numbers():
    from ehfls_tune.api import open_results

    r = open_results(REPO / "tests" / "data" / "results" / "tiny_step")
    n = r.best()["number"]  # a numpy integer from trials.csv
    assert r.trial(n)["number"] == r.trial(int(n))["number"] == r.trial(float(n))["number"] == n


def test_logs_have_their_own_larger_cap(tmp_path, monkeypatch):
    from ehfls_tune.calibration import log as log_mod
    from ehfls_tune.safe_io import MAX_INPUT_BYTES

    assert log_mod.MAX_LOG_BYTES > MAX_INPUT_BYTES  # documented in docs/calibration.md
    p = good_log(tmp_path / "log.csv")
    monkeypatch.setattr(log_mod, "MAX_LOG_BYTES", p.stat().st_size - 1)
    r = CliRunner().invoke(main, ["calibrate", str(p)])
    one_line(r, f"allowed: at most {p.stat().st_size - 1}")
