"""Loop timing (issue 20, item 1): k = 0…4 samples of computation delay and the extra loop gain,
the same in the engine, the codegen loop harness and the gradient rollout; study files,
gain files and ``simulate`` carry it."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from conftest import STABLE_GAINS
from gainfile_cases import assert_one_line_error, edited, make_gain_file

from ehfls_tune.cli import main
from ehfls_tune.codegen.loop import build_library, compiler, replay_measurements, run_closed_loop
from ehfls_tune.control import get_controller
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.model.scenarios import (
    MAX_DELAY_SAMPLES,
    RIG_DELAY_SAMPLES,
    Scenario,
    ScenarioError,
    Uncertainty,
    build_instances,
    timing_dict,
)
from ehfls_tune.rig.gainfile import GainFileError, build_document, load_gain_file, write_yaml
from ehfls_tune.sim import engine
from ehfls_tune.sim.simulate import simulate, with_timing
from ehfls_tune.tuning.problem.constraints import study_delay_samples
from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
from ehfls_tune.tuning.search.gradient import SmoothedRollout
from ehfls_tune.tuning.spec.study_file import StudyError, StudySpec, load_study

UMAX = PAPER_PARAMETERS.valve_max_input_V


def stable(controller):
    return get_controller(controller).resolve(None, STABLE_GAINS[controller])


# ------------------------------------------------------------------ scenarios


def test_scenario_timing_defaults_labels_and_refusals():
    assert (MAX_DELAY_SAMPLES, RIG_DELAY_SAMPLES) == (4, 1)
    assert Scenario(sensors="rig").delay_samples == 1 and Scenario().delay_samples == 0
    # the default timing keeps the labels of before (results reproduce); another one is named
    assert Scenario("sine", "step", "rig", delay_samples=1).label == "sine/step/rig"
    assert Scenario("sine", "step", "ideal", delay_samples=2).label == "sine/step/ideal/delay2"
    assert Scenario("sine", "step", "rig", delay_samples=0).label == "sine/step/rig/delay0"
    assert timing_dict(3) == {
        "delay_samples": 3,
        "sample_period_s": 0.001,
        "description": "3 sample(s) computation delay",
    }
    for bad in (5, -1, True, 1.0, "2"):
        with pytest.raises(ScenarioError, match=r"delay_samples=.*allowed: integers 0\.\.4"):
            Scenario(delay_samples=bad)
    inst = build_instances(
        [Scenario(sensors="rig"), Scenario(delay_samples=3, uncertainty=Uncertainty(n_plants=2))]
    )
    assert inst.delay.tolist() == [1, 3, 3] and inst.delay.dtype == np.int64
    assert inst.loop_gain.tolist() == [1.0, 1.0, 1.0]


@pytest.mark.parametrize("value", [5, -1, True, 1.5, "one"])
def test_study_file_delay_samples_out_of_range_is_one_line(value, tmp_path):
    doc = {
        "name": "t",
        "controller": "pi",
        "tune": ["kp", "ki"],
        "scenarios": [{"sensors": "rig", "delay_samples": value}],
        "objectives": [{"metric": "rmse"}],
    }
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(StudyError) as err:
        load_study(tmp_path / "s.yaml")
    msg = str(err.value)
    assert "\n" not in msg and "scenarios.0" in msg and "delay_samples" in msg, msg
    assert ("0 .. 4" if value is not True else "a number") in msg, msg


def test_study_delay_and_gain_file_record_the_slowest_scenario():
    doc = {
        "name": "t",
        "controller": "pi",
        "tune": ["kp", "ki"],
        "scenarios": [{"sensors": "ideal"}, {"sensors": "rig"}, {"delay_samples": 3}],
        "duration_s": 0.05,
        "objectives": [{"metric": "rmse"}],
    }
    pr = TuningProblem(StudySpec.model_validate(doc))
    assert pr.instances.delay.tolist() == [0, 1, 3]
    assert study_delay_samples(pr.spec) == 3 == int(pr.instances.delay.max())
    # explicit default timing = no timing key: the same problem, the same hash (old results stay valid)
    same = {
        **doc,
        "scenarios": [{"sensors": "ideal", "delay_samples": 0}, {"sensors": "rig"}, {"delay_samples": 3}],
    }
    assert StudySpec.model_validate(same).problem_hash() == pr.spec.problem_hash()
    other = {
        **doc,
        "scenarios": [{"sensors": "ideal", "delay_samples": 1}, {"sensors": "rig"}, {"delay_samples": 3}],
    }
    assert StudySpec.model_validate(other).problem_hash() != pr.spec.problem_hash()


# ------------------------------------------------------------------ engine


@pytest.mark.parametrize("sensors", ["ideal", "rig"])
def test_valve_input_is_the_clipped_command_delayed_by_k(sensors):
    """The delay line identity on the engine's own traces: valve_V[n] = clip(u_cmd[n − k])
    for n ≥ k, 0 before (the valve holds 0 V until the first command arrives)."""
    sc = [Scenario("multisine", "random", sensors, duration_s=0.3, seed=2)]
    for k in range(MAX_DELAY_SAMPLES + 1):
        res = simulate("abc", stable("abc"), sc, traces=True, delay_samples=k)
        tr = res.traces[0, 0]
        u, ucmd = tr[engine.T_U], tr[engine.T_UCMD]
        assert np.isfinite(u).all()
        np.testing.assert_array_equal(u[:k], 0.0)
        np.testing.assert_array_equal(u[k:], np.clip(ucmd[: len(ucmd) - k], -UMAX, UMAX))
        # chattering energy is of the applied valve input (from the second sample on)
        np.testing.assert_allclose(res.chattering_energy_V2[0, 0], np.sum(np.diff(u) ** 2), rtol=1e-12)


def test_default_timing_and_unit_gain_are_bit_identical():
    """delay_samples equal to a scenario's own, and extra_gain 1, change nothing at all."""
    sc = [
        Scenario("multisine", "step", "rig", duration_s=0.3),
        Scenario("sine", "random", "ideal", duration_s=0.3),
    ]
    for c in ("pi", "abc", "rasmc"):
        ref = simulate(c, stable(c), sc, traces=True)
        inst = build_instances(sc)
        for kwargs in ({"extra_gain": 1.0}, {"extra_gain": 1}):
            again = simulate(c, stable(c), inst, traces=True, **kwargs)
            np.testing.assert_array_equal(again.traces, ref.traces)
        explicit = [
            Scenario(s.reference, s.disturbance, s.sensors, 0.3, delay_samples=s.delay_samples) for s in sc
        ]
        np.testing.assert_array_equal(simulate(c, stable(c), explicit, traces=True).traces, ref.traces)
        assert simulate(c, stable(c), sc, delay_samples=0).rmse_N[0, 1] == ref.rmse_N[0, 1]
        assert simulate(c, stable(c), sc, delay_samples=1).rmse_N[0, 0] == ref.rmse_N[0, 0]


def test_extra_gain_multiplies_the_command_before_the_clip():
    sc = [Scenario("multisine", "random", "ideal", duration_s=0.2)]
    res = simulate("pi", stable("pi"), sc, traces=True, extra_gain=2.0)
    tr = res.traces[0, 0]
    np.testing.assert_array_equal(tr[engine.T_U], np.clip(tr[engine.T_UCMD], -UMAX, UMAX))
    # u_0 = 0 (no error at t_0) in both runs, so the plant and the PI memory are the same at
    # t_1: there the command is exactly twice the unit-gain one
    one = simulate("pi", stable("pi"), sc, traces=True).traces[0, 0]
    assert tr[engine.T_UCMD, 0] == one[engine.T_UCMD, 0] == 0.0
    assert tr[engine.T_UCMD, 1] == 2.0 * one[engine.T_UCMD, 1] != 0.0
    for bad in (0.0, -1.0, float("nan"), float("inf"), True, "2"):
        with pytest.raises(ScenarioError, match="extra_gain"):
            with_timing(build_instances(sc), extra_gain=bad)


def test_a_loop_stable_at_one_sample_is_lost_with_more_delay_or_more_gain():
    """Physics: the ABC loop that tracks within 70 N with the rig's one-sample delay
    (no saturation) rings into the valve limits at three samples, or at +6 dB of loop gain."""
    sc = [Scenario("multisine", "random", "ideal", duration_s=2.0)]
    g = stable("abc")
    base = simulate("abc", g, sc, delay_samples=1)
    assert base.rmse_N[0, 0] < 100 and base.saturation_fraction[0, 0] == 0
    for kwargs in ({"delay_samples": 3}, {"delay_samples": 1, "extra_gain": 10 ** (6 / 20)}):
        worse = simulate("abc", g, sc, **kwargs)
        assert worse.rmse_N[0, 0] > 10 * base.rmse_N[0, 0], kwargs
        assert worse.saturation_fraction[0, 0] > 0.1, kwargs
        assert worse.chattering_energy_V2[0, 0] > 10 * base.chattering_energy_V2[0, 0], kwargs
    # and the RMSE grows with every sample of delay
    rmse = [simulate("abc", g, sc, delay_samples=k).rmse_N[0, 0] for k in range(5)]
    assert rmse == sorted(rmse), rmse


# ------------------------------------------------------------------ other loops


@pytest.mark.skipif(compiler() is None, reason="no C compiler (gcc/cc)")
@pytest.mark.parametrize("k", [2, 3])
def test_codegen_loop_harness_runs_the_engines_timing(k, tmp_path):
    """The generated C step in closed loop at k = 2, 3 (rig sensors: noise + ADC) equals the
    engine sample for sample, and so does the open-loop replay of the engine's measurements;
    with an extra loop gain too."""
    sc = [Scenario("multisine", "random", "rig", duration_s=0.3, delay_samples=k)]
    inst = build_instances(sc)
    ctrl = build_library("rasmc", {}, tmp_path)
    g = stable("rasmc")
    for gain in (1.0, 1.5):
        lifted = with_timing(inst, extra_gain=gain)
        tr = simulate("rasmc", g, lifted, traces=True).traces[0, 0]
        cl = run_closed_loop(ctrl, g, PAPER_PARAMETERS, lifted, 0)
        assert cl.diverged_at is None
        np.testing.assert_allclose(cl.force, tr[engine.T_FORCE], rtol=1e-9, atol=0)
        np.testing.assert_allclose(cl.valve_command, tr[engine.T_UCMD], rtol=1e-9, atol=0)
        np.testing.assert_allclose(cl.valve, tr[engine.T_U], rtol=1e-9, atol=0)
    tr = simulate("rasmc", g, inst, traces=True).traces[0, 0]
    op = replay_measurements(ctrl, g, PAPER_PARAMETERS, inst, tr, 0)
    np.testing.assert_allclose(op.valve, tr[engine.T_U], rtol=1e-9, atol=0)


def test_gradient_rollout_runs_the_engines_timing():
    """The smoothed rollout (widths → 0) follows the engine's force and valve traces at
    k = 0, 2 and 4 samples of delay (ideal sensors: nothing the rollout leaves out)."""
    doc = {
        "name": "t",
        "controller": "pi",
        "tune": ["kp"],
        "fixed": {"ki": STABLE_GAINS["pi"]["ki"]},
        "scenarios": [
            {"reference": "multisine", "disturbance": "random", "delay_samples": k} for k in (0, 2, 4)
        ],
        "duration_s": 0.3,
        "objectives": [{"metric": "rmse"}],
    }
    pr = TuningProblem(StudySpec.model_validate(doc))
    g = stable("pi")
    exact = pr.evaluate_gains([g], traces=True).result
    roll = SmoothedRollout(pr, {k: 1e-9 * w for k, w in SmoothedRollout(pr).widths.items()})
    assert sorted(roll._rolls) == [0, 2, 4]
    gvec = np.array([g[n] for n in pr.controller.gain_names])
    forces = [np.array(roll.trajectory(j, gvec)[0]) for j in range(3)]
    for j, k in enumerate((0, 2, 4)):
        X, tr = forces[j], exact.traces[0, j]
        # the rollout's state after sample n is the engine's at t_{n+1}; u_prev = valve at t_n.
        # Tolerance 1e-5 of the force range: the surrogates' residue near flow reversals
        # (measured ≤ 0.02 N of 24 kN); a rollout with another timing is off by > 1 kN
        scale = np.abs(tr[engine.T_FORCE]).max()
        np.testing.assert_allclose(X[0, :-1], tr[engine.T_FORCE, 1:], rtol=0, atol=1e-5 * scale)
        np.testing.assert_allclose(X[8], tr[engine.T_U], rtol=0, atol=1e-5 * UMAX)
        np.testing.assert_array_equal(X[8, :k], 0.0)
        for jj in {0, 1, 2} - {j}:
            assert np.abs(X[0, :-1] - exact.traces[0, jj, engine.T_FORCE, 1:]).max() > 1e3
    # the extra loop gain too (k = 2 instance, command × 1.5)
    pr.instances = with_timing(pr.instances, extra_gain=1.5)
    lifted = simulate("pi", g, pr.instances, traces=True, n_sub=pr.spec.n_sub).traces[0, 1]
    roll = SmoothedRollout(pr, {k: 1e-9 * w for k, w in SmoothedRollout(pr).widths.items()})
    X = np.array(roll.trajectory(1, gvec)[0])
    scale = np.abs(lifted[engine.T_FORCE]).max()
    np.testing.assert_allclose(X[0, :-1], lifted[engine.T_FORCE, 1:], rtol=0, atol=1e-5 * scale)
    assert np.abs(X[0, :-1] - forces[1][0, :-1]).max() > 1e2


# ------------------------------------------------------------------ gain files and simulate


def _doc_with_delay(tmp_path, k):
    g = load_gain_file(make_gain_file(tmp_path / "base.yaml"))
    prov = g.doc.provenance.model_dump(
        mode="json", exclude_none=True, exclude={"toolkit_version", "source_revision", "created_utc"}
    )
    certs = g.doc.certificates.model_dump(mode="json", exclude_none=True)
    doc = build_document(g.controller, g.gains, g.options, g.nominal, prov, certs, delay_samples=k)
    return write_yaml(doc, tmp_path / f"g{k}.yaml")


def test_gain_file_timing_round_trip(tmp_path):
    for k in range(MAX_DELAY_SAMPLES + 1):
        g = load_gain_file(_doc_with_delay(tmp_path, k))
        assert g.delay_samples == k and g.doc.schema_version == 3
        assert g.timing == timing_dict(k)
        assert yaml.safe_load(g.path.read_text())["timing"] == {"delay_samples": k, "sample_period_s": 0.001}
    old = load_gain_file("tests/data/results/tiny_step/best.yaml")  # schema 1: no timing
    assert old.doc.timing is None and old.delay_samples == 0


def test_export_records_the_studys_timing(tmp_path):
    out = tmp_path / "g.yaml"
    r = CliRunner().invoke(main, ["export", "tests/data/results/tiny_step", "--best", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert load_gain_file(out).delay_samples == 0  # an ideal-sensor study
    assert "timing:\n  delay_samples: 0\n  sample_period_s: 0.001\n" in out.read_text()


BAD_TIMING = {
    "delay 5": (lambda d: d["timing"].update(delay_samples=5), ["timing.delay_samples", "0..4"]),
    "delay -1": (lambda d: d["timing"].update(delay_samples=-1), ["timing.delay_samples", "0..4"]),
    "delay true": (lambda d: d["timing"].update(delay_samples=True), ["timing.delay_samples", "0..4"]),
    "delay 1.5": (lambda d: d["timing"].update(delay_samples=1.5), ["timing.delay_samples", "0..4"]),
    "period 2 ms": (
        lambda d: d["timing"].update(sample_period_s=0.002),
        ["timing.sample_period_s", "0.001 s"],
    ),
    "no timing": (lambda d: d.pop("timing"), ["timing missing"]),
    "timing in schema 2": (lambda d: d.update(schema_version=2), ["schema-3 key"]),
    "unknown timing key": (lambda d: d["timing"].update(jitter=1), ["timing.jitter", "unknown key"]),
}


@pytest.mark.parametrize("case", list(BAD_TIMING))
def test_bad_gain_file_timing_is_one_line(case, tmp_path):
    edit, needles = BAD_TIMING[case]
    bad = edited(_doc_with_delay(tmp_path, 2), edit, tmp_path / "bad.yaml")
    with pytest.raises(GainFileError):
        load_gain_file(bad)
    r = CliRunner().invoke(main, ["simulate", "--gains", str(bad), "--duration", "0.05"])
    assert_one_line_error(r, str(bad), *needles)


def _simulate_json(*args):
    r = CliRunner().invoke(main, ["simulate", "--duration", "0.2", "--json", *args])
    assert r.exit_code in (0, 1), r.output
    return json.loads(r.output)


def test_simulate_timing_flags_and_the_gain_files_timing(tmp_path):
    g2 = str(_doc_with_delay(tmp_path, 2))
    g0 = str(_doc_with_delay(tmp_path, 0))
    # the gain file's timing, unless rig sensors or the flag ask for a slower / another loop
    assert _simulate_json("--gains", g2)["timing"] == timing_dict(2)
    assert _simulate_json("--gains", g2, "--sensors", "rig")["timing"]["delay_samples"] == 2
    assert _simulate_json("--gains", g0, "--sensors", "rig")["timing"]["delay_samples"] == 1
    assert _simulate_json("--gains", g0)["timing"]["delay_samples"] == 0
    flagged = _simulate_json("--gains", g2, "--delay-samples", "0")
    assert flagged["timing"]["delay_samples"] == 0
    assert flagged["rmse_N"] == _simulate_json("--gains", g0)["rmse_N"]
    # --extra-gain-dB 0 changes nothing; +6 dB is the loop with the command doubled
    plain = _simulate_json("--controller", "abc", "--preset", "paper", "--option", "scaling=scaled")
    zero = _simulate_json(
        "--controller", "abc", "--preset", "paper", "--option", "scaling=scaled", "--extra-gain-dB", "0"
    )
    assert plain["rmse_N"] == zero["rmse_N"] and zero["extra_gain_dB"] == 0.0
    lifted = _simulate_json(
        "--controller", "pi", "--gain", "kp=1e-5", "--gain", "ki=1e-5", "--extra-gain-dB", "6"
    )
    direct = simulate(
        "pi",
        stable("pi"),
        Scenario(duration_s=0.2),
        extra_gain=10 ** (6 / 20),
    )
    assert lifted["rmse_N"] == direct.rmse_N[0, 0] and lifted["extra_gain_dB"] == 6.0
    text = CliRunner().invoke(
        main,
        ["simulate", "--controller", "pi", "--preset", "paper", "--duration", "0.05", "--delay-samples", "3"],
    )
    assert "timing      3 sample(s) computation delay (--delay-samples)" in text.output


@pytest.mark.parametrize(
    "flag, value, needle",
    [
        ("--delay-samples", "5", "0..4"),
        ("--delay-samples", "1.5", "integers"),
        ("--extra-gain-dB", "x", "not a number"),
    ],
)
def test_simulate_bad_timing_flags_are_one_line(flag, value, needle):
    r = CliRunner().invoke(
        main, ["simulate", "--controller", "pi", "--preset", "paper", "--duration", "0.05", flag, value]
    )
    assert_one_line_error(r, flag, needle)
