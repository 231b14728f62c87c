"""The pieces the generated C is made of, each against an independent path: the SX step
(codegen/law.py) against the engine's own law dispatch for one sample, its C algorithm
executed line by line, the struct layout and initial memory (codegen/interface.py), and the
generated files' contents (codegen/generate.py).  Compiled C: tests/codegen/test_codegen.py."""

from __future__ import annotations

import re

import casadi
import numpy as np
import pytest
from conftest import ACTIVE_GAINS

from ehfls_tune.codegen.generate import generate_code, write_code
from ehfls_tune.codegen.interface import (
    INPUT_FIELDS,
    MODEL_FIELDS,
    ascii_text,
    gain_fields,
    initial_memory,
    memory_layout,
    model_values,
    struct_typedef,
)
from ehfls_tune.codegen.law import CodegenError, c_double, emit_algorithm, step_function
from ehfls_tune.control import get_controller
from ehfls_tune.control.command import valve_command
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.model.symbolic import py_func
from ehfls_tune.safe_io import OutputError

MODEL = model_values(PAPER_PARAMETERS)
#: one sample: F, ẋ_p, P_L, ẋ_d, ẍ_d, F_r and three derivatives
SAMPLE = (2000.0, 1e-4, 1.5e6, 2e-4, 0.05, 2100.0, 40.0, 2.0, 0.1)


@pytest.mark.parametrize("controller", ["pi", "abc", "rasmc"])
def test_sx_step_is_the_engine_law_for_one_sample(controller):
    spec = get_controller(controller)
    gains = ACTIVE_GAINS[controller]
    memory = [m * 1.01 + 0.1 for m in initial_memory(controller, MODEL)]  # not at rest
    f = step_function(controller)
    u_cmd, u, mem_next = f(
        [gains[n] for n in spec.gain_names], [MODEL[x.name] for x in MODEL_FIELDS], memory, SAMPLE
    )
    ref_cmd, ref_mem = valve_command(
        spec, py_func, *SAMPLE[:5], SAMPLE[5:], memory, spec.vector(gains), PAPER_PARAMETERS.vector()
    )
    assert float(u_cmd) == pytest.approx(ref_cmd, rel=1e-12, abs=1e-15)
    umax = PAPER_PARAMETERS.valve_max_input_V
    assert float(u) == pytest.approx(min(max(ref_cmd, -umax), umax), rel=1e-12, abs=1e-15)
    assert np.asarray(mem_next).ravel() == pytest.approx(ref_mem, rel=1e-12, abs=1e-300)


def run_c_lines_as_python(lines: list[str], env: dict) -> None:
    """The C statements of the PI step are assignments of + - * / fmin fmax: run them."""
    code = []
    for line in lines:
        line = line.strip()
        m = re.fullmatch(r"double w\[(\d+)\];", line)
        if m:
            code.append(f"w = [0.0] * {m.group(1)}")
            continue
        assert line.endswith(";"), line
        code.append(line[:-1].replace("fmin(", "min(").replace("fmax(", "max("))
    exec("\n".join(code), env)  # the test's own generated lines


def test_emitted_algorithm_computes_what_the_sx_function_computes():
    f = step_function("pi")
    names = [[f"g[{i}]" for i in range(2)], [f"mo[{i}]" for i in range(len(MODEL_FIELDS))]]
    names += [["me[0]"], [f"x[{i}]" for i in range(len(INPUT_FIELDS))]]
    lines = emit_algorithm(f, names, [["out[0]"], ["out[1]"], ["out[2]"]])
    assert len(lines) == 1 + f.n_instructions()
    gains = [1e-4, 1e-3]
    env = {
        "g": gains,
        "mo": [MODEL[x.name] for x in MODEL_FIELDS],
        "me": [12.0],
        "x": list(SAMPLE),
        "out": [None] * 3,
    }
    run_c_lines_as_python(lines, env)
    want = f(gains, env["mo"], [12.0], SAMPLE)
    assert env["out"] == pytest.approx([float(want[0]), float(want[1]), float(want[2])], rel=1e-15)
    e = SAMPLE[5] - SAMPLE[0]
    assert env["out"][0] == pytest.approx(1e-4 * e + 1e-3 * (12.0 + e))  # the PI law by hand


def test_c_double_spells_a_c_constant_and_refuses_non_finite():
    assert [c_double(v) for v in (1.0, 2, 1e-5, -0.25)] == ["1.0", "2.0", "1e-05", "-0.25"]
    with pytest.raises(CodegenError, match=r"non-finite constant nan in the law"):
        c_double(float("nan"))


def test_unknown_casadi_operation_names_the_function():
    x = casadi.SX.sym("x")
    f = casadi.Function("f_exp", [x], [casadi.exp(x)])
    with pytest.raises(CodegenError, match=r"f_exp: CasADi operation \d+ has no C translation here"):
        emit_algorithm(f, [["in"]], [["out"]])


def test_initial_memory_is_what_the_simulator_starts_with():
    """ABC starts its estimates at the nominal θ2, θ4, θ5; PI and RASMC at 0."""
    th = PAPER_PARAMETERS.theta
    assert initial_memory("abc", MODEL) == pytest.approx((th[1], th[3], th[4]))
    assert [v for _, v in memory_layout("abc")] == ["theta2", "theta4", "theta5"]
    assert initial_memory("pi", MODEL) == (0.0,)
    assert initial_memory("rasmc", MODEL) == (0.0, 0.0, 0.0)
    assert MODEL["sample_rate_hz"] == pytest.approx(1.0 / PAPER_PARAMETERS.sample_period_s)
    assert MODEL["sensor_stiffness"] == PAPER_PARAMETERS.sensor_stiffness_N_per_m


def test_struct_typedef_and_ascii_text():
    assert ascii_text("Σe [m³/s] θ̂2 ≥ 0") == "sum e [m^3/s] theta_hat2 >= 0"
    assert ascii_text("日") == "?"
    lines = struct_typedef("pi", "gains", gain_fields("pi"), guard=True)
    assert lines[0] == "#ifndef EHFLS_PI_GAINS_T_DEFINED" and lines[-1].startswith("#endif")
    assert "} ehfls_pi_gains_t;" in lines
    assert [re.match(r"\s+double (\w+);", x).group(1) for x in lines if "double" in x] == ["kp", "ki"]


def test_generated_files_carry_the_interface_and_the_sx_algorithm(tmp_path):
    code = generate_code("pi")
    assert code.n_instructions == step_function("pi").n_instructions()
    for line in struct_typedef("pi", "gains", gain_fields("pi"), guard=True):
        assert line in code.header.splitlines()
    assert f'#define EHFLS_PI_LAW_HASH "{code.law_hash}"' in code.header
    assert "int ehfls_pi_step(" in code.source
    _, paths = write_code("pi", None, tmp_path)
    assert [p.read_text() for p in paths] == [code.header, code.source]
    with pytest.raises(OutputError, match=r"ehfls_pi\.h' exists \(an earlier generated code.*--force"):
        write_code("pi", None, tmp_path)
    write_code("pi", None, tmp_path, force=True)
