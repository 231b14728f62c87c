"""A controller registered at runtime runs through every backend: simulate (API and engine),
a small study, the sampled-data certificate (batched ≡ reference) and export/check.

The controller is defined here and nowhere else: adding a controller is one module (this
file's first part) plus its tests (docs/adding-a-controller.md).
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from ehfls_tune.control import Controller, GainSpec, MemoryState, get_controller, register, unregister
from ehfls_tune.model.ops import model_function
from ehfls_tune.model.parameters import KF

# ------------------------------------------------------------ the controller (one module)


@model_function
def pid_law(x1, x2, vd, fr, dfr, integral, kp, kd, ki, kf):
    """u = K_p e + K_d ė + K_I Σe [V], e = F_r − F, ė = Ḟ_r − k_f (ẋ_p + ẋ_d) (measured rate)."""
    e = fr - x1
    e_dot = dfr - kf * (x2 + vd)
    integral = integral + e
    return kp * e + kd * e_dot + ki * integral, integral, e_dot


@model_function
def pid_control(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, m0, m1, m2, g, nom):
    """The uniform law: (u [V], Σe [N], m1, m2, aux = ė [N/s])."""
    u, integral, e_dot = pid_law(x1, x2, vd, fr, dfr, m0, g[0], g[1], g[2], nom[KF])
    return u, integral, m1, m2, e_dot


@model_function
def pid_initial_memory(nom):
    return 0.0, 0.0, 0.0


PID = Controller(
    name="pid_test",
    title="PID on force (test controller)",
    gains=(
        GainSpec("kp", "V/N", 1e-7, 1e-2, description="proportional gain"),
        GainSpec("kd", "V*s/N", 1e-12, 1e-6, description="gain on the force-error rate"),
        GainSpec("ki", "V/N per sample", 1e-9, 1e-2, description="gain on the error sum"),
    ),
    presets={"paper": {"kp": 0.0008, "kd": 1e-8, "ki": 0.025}},
    law=pid_control,
    output="voltage",
    memory=(MemoryState("sum_e_N", "N", "error_sum_before_N", "error_sum", "sum of F_r - F"),),
    initial_memory=pid_initial_memory,
    aux="error_rate_N_s",
    memory_scales=lambda gains, nominal, force: [
        nominal.valve_max_input_V / gains["ki"] if gains["ki"] > 0 else force
    ],
)

# ------------------------------------------------------------ its tests


@pytest.fixture()
def pid():
    register(PID, replace=True)
    yield PID
    unregister(PID.name)


def test_registered_controller_simulates_like_its_law(pid):
    from ehfls_tune.model.scenarios import Scenario
    from ehfls_tune.sim import engine
    from ehfls_tune.sim.simulate import simulate

    g = pid.resolve("paper")
    res = simulate("pid_test", [g, {**g, "kd": 0.0}], [Scenario(disturbance="step")], traces=True)
    assert not res.diverged.any() and np.all(np.isfinite(res.rmse_N))
    frame = res.trace_frame(0, 0)
    assert {"error_rate_N_s", "error_sum_before_N"} <= set(frame.columns)
    # the engine ran this file's law: Σe in the trace is the running sum of the errors
    e = frame.reference_N - frame.force_N
    np.testing.assert_allclose(
        frame.error_sum_before_N.iloc[1:].to_numpy(), np.cumsum(e)[:-1], rtol=1e-9, atol=1e-6
    )
    assert res.rmse_N[0, 0] != res.rmse_N[1, 0]  # kd acts
    assert not engine.needs_compiling("pid_test")  # compiled in this process now
    # kd = 0 is the PI controller with the same kp, ki: same runs to round-off
    pi = simulate("pi", {"kp": g["kp"], "ki": g["ki"]}, [Scenario(disturbance="step")])
    np.testing.assert_allclose(res.rmse_N[1, 0], pi.rmse_N[0, 0], rtol=1e-12)


def test_registered_controller_runs_a_study_exports_and_checks(pid, tmp_path):
    from ehfls_tune.app.run import run_study
    from ehfls_tune.rig.export import check_file, export

    doc = {
        "name": "pid_tiny",
        "controller": "pid_test",
        "tune": {"kp": {"low": 1e-4, "high": 2e-3}, "ki": {"low": 1e-3, "high": 3e-2}},
        "fixed": {"kd": 1e-8},
        "scenarios": [{"disturbance": "step"}],
        "duration_s": 0.3,
        "objectives": [{"metric": "rmse", "aggregate": "mean"}],
        "constraints": [{"type": "sampled_data"}],
        "optimizer": {"sampler": "tpe", "n_trials": 4, "batch_size": 4, "seed": 1},
    }
    study = tmp_path / "pid.yaml"
    study.write_text(yaml.safe_dump(doc))
    run = run_study(study, results_root=tmp_path / "res", progress=False)
    assert run.n_new == 4
    out = tmp_path / "pid_gains.yaml"
    exported = export(tmp_path / "res" / "pid_tiny", out, trial=0, force=True)
    assert exported["controller"] == "pid_test"
    report = check_file(out)
    assert report["controller"] == "pid_test" and report["reproduces"]
    assert "q_margin_lmi" not in report["certificates"]  # no Q-matrix constraint declared


def test_q_margin_is_refused_for_a_controller_without_one(pid, tmp_path):
    from ehfls_tune.tuning.spec.study_file import StudyError, load_study

    doc = {
        "name": "pid_q",
        "controller": "pid_test",
        "tune": ["kp"],
        "fixed": {"kd": 0.0, "ki": 0.0},
        "scenarios": [{"disturbance": "step"}],
        "objectives": [{"metric": "rmse"}],
        "constraints": [{"type": "q_margin", "min": 0}],
    }
    p = tmp_path / "q.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(StudyError, match="q_margin applies to controller rasmc only"):
        load_study(p)


def test_registered_controller_certificate_batched_matches_reference(pid):
    from ehfls_tune.stability.batch_certificate import certificate_constraint, sampled_data_certificates
    from ehfls_tune.stability.certificate import sampled_data_certificate
    from ehfls_tune.stability.sample_map import one_sample_map

    sets = [pid.resolve("paper"), {"kp": 2e-4, "kd": 0.0, "ki": 1e-3}, {"kp": 1e-2, "kd": 1e-6, "ki": 1e-2}]
    ref = [sampled_data_certificate("pid_test", g, lmi=False) for g in sets]
    got = sampled_data_certificates("pid_test", sets, lmi=False)
    for r, b in zip(ref, got):
        assert r.certified == b.certified and r.neutral_modes == b.neutral_modes and r.worst == b.worst
        np.testing.assert_allclose(
            [x for _, _, x in b.spectral_radii], [x for _, _, x in r.spectral_radii], rtol=1e-9
        )
    g_batch = certificate_constraint("pid_test", sets)
    g_ref = certificate_constraint("pid_test", sets, reference=True)
    np.testing.assert_allclose(g_batch, g_ref, rtol=1e-6, atol=1e-9)
    assert one_sample_map("pid_test", sets[0]).state_names[-1] == "sum_e_N"


def test_registered_controller_generates_c(pid):
    from ehfls_tune.codegen import generate_code

    code = generate_code("pid_test")
    assert "memory->error_sum = 0.0;" in code.source and "ehfls_pid_test_step" in code.header
    assert get_controller("pid_test") is pid
