"""Generated rig controller code: strict C99 / C++ builds, self-containedness, law hash,
gain-file and c-header integration, ``check FILE --code DIR``, CLI contract.

The in-the-loop agreement with the simulator is tests/codegen/test_codegen_loop.py.
"""

import json
import re
import shutil
import subprocess

import pytest
import yaml
from click.testing import CliRunner
from conftest import STABLE_GAINS

from ehfls_tune.cli import main
from ehfls_tune.codegen import generate_code, law_hash, write_code
from ehfls_tune.codegen.loop import build_library
from ehfls_tune.codegen.source import law_algorithm, law_source
from ehfls_tune.codegen.verify import CodeStampError, compare_code
from ehfls_tune.control import get_controller
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.rig.export import check_file
from ehfls_tune.rig.formats import write_c_header
from ehfls_tune.rig.gainfile import build_document, load_gain_file, render_yaml, write_yaml

GCC, GXX = shutil.which("gcc"), shutil.which("g++")
needs_gcc = pytest.mark.skipif(
    GCC is None, reason="gcc not on PATH: generated C code cannot be compiled here"
)
needs_gxx = pytest.mark.skipif(GXX is None, reason="g++ not on PATH: C++ build of the generated code skipped")

VARIANTS = [("pi", {}), ("abc", {}), ("abc", {"scaling": "paper"}), ("rasmc", {})]
STRICT_C = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
STRICT_CXX = ["-x", "c++", "-std=c++11", "-Wall", "-Wextra", "-Werror", "-pedantic"]


def _variant_id(v):
    return v[0] + "".join(f"-{k}={x}" for k, x in v[1].items())


@pytest.fixture(scope="module")
def code_dirs(tmp_path_factory):
    out = {}
    for c, opts in VARIANTS:
        d = tmp_path_factory.mktemp(_variant_id((c, opts)))
        write_code(c, opts, d)
        out[_variant_id((c, opts))] = d
    return out


@needs_gcc
@pytest.mark.parametrize("variant", VARIANTS, ids=_variant_id)
def test_compiles_strict_c99_and_links_only_libm(code_dirs, variant, tmp_path):
    c = variant[0]
    d = code_dirs[_variant_id(variant)]
    obj = tmp_path / f"{c}.o"
    subprocess.run([GCC, *STRICT_C, "-O2", "-c", str(d / f"ehfls_{c}.c"), "-o", str(obj)], check=True)
    nm = subprocess.run(["nm", str(obj)], capture_output=True, text=True, check=True).stdout
    defined = sorted(line.split()[-1] for line in nm.splitlines() if re.search(r" [TDBR] ", line))
    undefined = {line.split()[-1] for line in nm.splitlines() if " U " in line}
    # the public API is init and step; nothing else is exported, no data (static state) at all
    assert defined == [f"ehfls_{c}_init", f"ehfls_{c}_step"]
    assert undefined <= {"fmin", "fmax", "sqrt", "fabs", "floor"}, undefined  # libm only
    assert not re.search(r" [bBdD] ", nm), "no static or global data (re-entrant)"


@needs_gxx
@pytest.mark.parametrize("variant", VARIANTS, ids=_variant_id)
def test_compiles_as_cpp(code_dirs, variant, tmp_path):
    c = variant[0]
    d = code_dirs[_variant_id(variant)]
    subprocess.run([GXX, *STRICT_CXX, "-c", str(d / f"ehfls_{c}.c"), "-o", str(tmp_path / "x.o")], check=True)


@pytest.mark.parametrize("variant", VARIANTS, ids=_variant_id)
def test_source_is_straight_line_without_allocation(variant):
    code = generate_code(*variant)
    body = re.sub(r"/\*.*?\*/", "", code.source, flags=re.S)
    for word in (
        "malloc",
        "calloc",
        "free(",
        "for (",
        "for(",
        "while",
        "goto",
        "static double",
        "static int",
    ):
        assert word not in body, word
    assert body.count("#include") == 2 and "#include <math.h>" in body  # its header and libm
    assert code.header.isascii() and code.source.isascii()
    assert f'#define EHFLS_{variant[0].upper()}_LAW_HASH "{law_hash(variant[0])}"' in code.header
    assert f"Law source hash: {law_hash(variant[0])}" in code.source


def test_law_hash_covers_the_executed_algorithm_only():
    """The hashed algorithm is the step the rig runs: the saturation for every law (fmin/fmax),
    the valve inversion of eq. 67 (sqrt) only for flow laws, the relays' sign, ABC's |z|
    robust terms; nothing of the plant (its RK4 is not part of the step)."""
    algo = {c: law_algorithm(c) for c in ("pi", "abc", "rasmc")}
    assert all("fmin(" in a and "fmax(" in a for a in algo.values())
    assert "sqrt(" in algo["abc"] and "sqrt(" in algo["rasmc"] and "sqrt(" not in algo["pi"]
    assert "? -1.0" in algo["rasmc"] and "? -1.0" in algo["abc"] and "? -1.0" not in algo["pi"]
    assert "fabs(" in algo["abc"] and "fabs(" not in algo["rasmc"]
    assert len(algo["pi"].splitlines()) < len(algo["rasmc"].splitlines()) < len(algo["abc"].splitlines())
    src = law_source("abc")
    assert "numeric options: {'delta': 1.0}" in src and "theta2_hat" in src
    assert "options: scaling=paper" in src and "options: scaling=scaled" in src  # every option set
    hashes = {c: law_hash(c) for c in ("pi", "abc", "rasmc")}
    assert len(set(hashes.values())) == 3 and all(
        re.fullmatch(r"sha256:[0-9a-f]{64}", h) for h in hashes.values()
    )
    assert law_hash("rasmc") == hashes["rasmc"]  # deterministic


def _pi_clone(name, law):
    import dataclasses

    from ehfls_tune.control import register

    return register(dataclasses.replace(get_controller("pi"), name=name, law=law), replace=True)


def test_law_hash_follows_the_arithmetic_not_the_source_text():
    """The same arithmetic written differently (other names, layout, comments, module) traces
    to the same algorithm; one reordered sum gives another one."""
    from ehfls_tune.control import unregister
    from ehfls_tune.model.ops import model_function

    @model_function
    def retyped(a, b, c, d, e, f, g_, h, i, s0, s1, s2, gains, nominal):
        # the PI law of control/pi.py, typed again
        error = f - a
        total = s0 + error
        return (gains[0] * error + gains[1] * total), total, s1, s2, total

    @model_function
    def reordered(a, b, c, d, e, f, g_, h, i, s0, s1, s2, gains, nominal):
        error = f - a
        total = s0 + error
        return gains[1] * total + gains[0] * error, total, s1, s2, total

    try:
        _pi_clone("pi_retyped", retyped)
        _pi_clone("pi_reordered", reordered)
        assert law_algorithm("pi_retyped") == law_algorithm("pi")
        assert law_algorithm("pi_reordered") != law_algorithm("pi")
    finally:
        unregister("pi_retyped")
        unregister("pi_reordered")


def test_abc_options_change_the_code_not_the_hash():
    scaled, paper = generate_code("abc"), generate_code("abc", {"scaling": "paper"})
    assert scaled.law_hash == paper.law_hash and scaled.source != paper.source
    assert "#define EHFLS_ABC_OPTION_SCALING 0" in scaled.header
    assert "#define EHFLS_ABC_OPTION_SCALING 1" in paper.header
    assert '#define EHFLS_ABC_OPTIONS "scaling=paper"' in paper.header


# ------------------------------------------------------------ gain files and check --code


def _doc(controller, options=None, **prov):
    spec = get_controller(controller)
    return build_document(
        controller,
        spec.resolve(None, STABLE_GAINS[controller]),
        options or {},
        PAPER_PARAMETERS,
        prov,
        {"sampled_data": {"requirements": {}}},  # records no margin requirements: judged on the certificate
    )


def test_gain_file_states_the_law_hash_and_old_files_still_load(tmp_path):
    doc = _doc("rasmc")
    assert doc["provenance"]["law_hash"] == law_hash("rasmc")
    p = write_yaml(doc, tmp_path / "g.yaml")
    assert load_gain_file(p).doc.provenance.law_hash == law_hash("rasmc")
    old = load_gain_file("tests/data/results/tiny_pareto/best.yaml")  # schema 1, before law hashes
    assert old.doc.provenance.law_hash is None and old.controller == "rasmc"


def test_compare_code_reports_each_mismatch(tmp_path):
    write_code("abc", {}, tmp_path / "scaled")
    write_code("abc", {"scaling": "paper"}, tmp_path / "paper")
    good = compare_code("abc", {"scaling": "scaled"}, law_hash("abc"), tmp_path / "scaled")
    assert good["matches"] and good["code_is_current"] and not good["problems"]
    opt = compare_code("abc", {"scaling": "scaled"}, law_hash("abc"), tmp_path / "paper")
    assert not opt["matches"] and "options mismatch" in opt["problems"][0]
    other = compare_code("abc", {"scaling": "scaled"}, "sha256:" + "0" * 64, tmp_path / "scaled")
    assert not other["matches"] and "law source mismatch" in other["problems"][0]
    unknown = compare_code("abc", {"scaling": "scaled"}, None, tmp_path / "scaled")
    assert not unknown["matches"] and "states no law hash" in unknown["problems"][0]
    with pytest.raises(CodeStampError, match=r"no ehfls_rasmc\.h"):
        compare_code("rasmc", {}, law_hash("rasmc"), tmp_path / "scaled")
    src = tmp_path / "scaled" / "ehfls_abc.c"
    src.write_text(src.read_text().replace(law_hash("abc"), "sha256:" + "1" * 64))
    with pytest.raises(CodeStampError, match="different generations"):
        compare_code("abc", {"scaling": "scaled"}, law_hash("abc"), tmp_path / "scaled")


def test_cli_check_code_exit_status(tmp_path):
    p = write_yaml(_doc("pi"), tmp_path / "g.yaml")
    write_code("pi", {}, tmp_path / "code")
    r = CliRunner().invoke(main, ["check", str(p), "--code", str(tmp_path / "code")])
    assert r.exit_code == 0, r.output
    assert "law hash and options match" in r.output
    data = yaml.safe_load(p.read_text())
    data["provenance"]["law_hash"] = "sha256:" + "0" * 64  # re-exported with another law source
    p.write_text(render_yaml(data))  # (checksum over the whole file)
    r = CliRunner().invoke(main, ["check", str(p), "--code", str(tmp_path / "code"), "--json"])
    assert r.exit_code == 1
    rep = json.loads(r.output)
    assert rep["code"]["matches"] is False and "law source mismatch" in rep["code"]["problems"][0]
    r = CliRunner().invoke(main, ["check", str(p), "--code", str(tmp_path / "nowhere")])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1 and "not a folder" in r.output
    r = CliRunner().invoke(
        main, ["check", "--controller", "pi", "--preset", "paper", "--code", str(tmp_path)]
    )
    assert r.exit_code == 2 and "needs a gain FILE.yaml" in r.output


def _first_changed_line(a: str, b: str) -> int:
    x, y = a.split("\n"), b.split("\n")
    return next((i + 1 for i in range(min(len(x), len(y))) if x[i] != y[i]), min(len(x), len(y)) + 1)


# (file, edit of its text): each keeps the stamps (law hash, options) intact
CODE_EDITS = {
    "fmin-into-fmax": ("ehfls_rasmc.c", lambda t: t.replace("fmin(", "fmax(", 1)),
    "constant-digit": ("ehfls_rasmc.c", lambda t: re.sub(r"(\d)\.(\d)", r"\1.9", t, count=1)),
    "guard-removed": ("ehfls_rasmc.c", lambda t: t.replace("isfinite", "!isnan", 1)),
    "one-byte-appended": ("ehfls_rasmc.h", lambda t: t + " "),
    "truncated": ("ehfls_rasmc.c", lambda t: "\n".join(t.split("\n")[:-8])),
}


@pytest.mark.parametrize("edit", list(CODE_EDITS))
def test_check_code_compares_every_byte_with_the_code_generated_from_the_law(tmp_path, edit):
    """The stamps alone (law hash, options) do not vouch for the code: check --code generates
    it again and names the file and the first differing line (exit 1, no traceback)."""
    p = write_yaml(_doc("rasmc"), tmp_path / "g.yaml")
    write_code("rasmc", {}, tmp_path / "code")
    name, fn = CODE_EDITS[edit]
    f = tmp_path / "code" / name
    text = f.read_text()
    edited = fn(text)
    assert edited != text, edit
    f.write_text(edited)
    line = _first_changed_line(edited, text)
    before = {q: q.read_bytes() for q in tmp_path.rglob("*") if q.is_file()}
    r = CliRunner().invoke(main, ["check", str(p), "--code", str(tmp_path / "code"), "--json"])
    assert r.exit_code == 1, r.output
    rep = json.loads(r.output)["code"]
    assert rep["law_hash"] == law_hash("rasmc") and rep["options"] == {}  # the stamps still agree
    assert rep["matches"] is False and rep["sources_identical"] is False
    assert rep["files"][name]["identical"] is False
    assert rep["files"][name]["first_difference_line"] == line
    other = "ehfls_rasmc.h" if name.endswith(".c") else "ehfls_rasmc.c"
    assert rep["files"][other]["identical"] is True
    r = CliRunner().invoke(main, ["check", str(p), "--code", str(tmp_path / "code")])
    assert r.exit_code == 1 and "Traceback" not in r.output
    mismatch = [x for x in r.output.splitlines() if "MISMATCH" in x]
    assert len(mismatch) == 1 and f"{name}: differs" in mismatch[0] and f"at line {line} " in mismatch[0]
    assert mismatch[0].startswith(f"  generated code in {tmp_path / 'code'}/ (")  # the folder, not one file
    assert {q: q.read_bytes() for q in tmp_path.rglob("*") if q.is_file()} == before  # nothing rewritten
    f.write_text(text)  # restored: identical again
    r = CliRunner().invoke(main, ["check", str(p), "--code", str(tmp_path / "code"), "--json"])
    code = json.loads(r.output)["code"]
    assert code["matches"] is True and code["sources_identical"] is True and not code["problems"]


def test_check_file_without_code_has_no_code_report(tmp_path):
    rep = check_file(write_yaml(_doc("pi"), tmp_path / "g.yaml"))
    assert "code" not in rep


# ------------------------------------------------------------ CLI codegen


def test_cli_codegen_writes_both_files(tmp_path):
    r = CliRunner().invoke(
        main, ["codegen", "--controller", "abc", "--option", "scaling=paper", "-o", str(tmp_path / "out")]
    )
    assert r.exit_code == 0, r.output
    assert (tmp_path / "out" / "ehfls_abc.h").is_file() and (tmp_path / "out" / "ehfls_abc.c").is_file()
    assert "scaling=paper" in r.output and law_hash("abc")[:19] in r.output


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--controller", "lqr"], "unknown controller 'lqr'"),
        (["--controller", "abc", "--option", "scaling=wrong"], "allowed: scaled, paper"),
        (["--controller", "pi", "--option", "scaling=paper"], "unknown option 'scaling'"),
        (["--controller", "pi", "--option", "scaling"], "expected NAME=VALUE"),
    ],
)
def test_cli_codegen_refuses_bad_input(tmp_path, args, needle):
    r = CliRunner().invoke(main, ["codegen", *args, "-o", str(tmp_path)])
    assert r.exit_code == 2 and needle in r.output and len(r.output.strip().splitlines()) == 1


def test_cli_codegen_refuses_a_file_as_folder(tmp_path):
    (tmp_path / "f").write_text("x")
    r = CliRunner().invoke(main, ["codegen", "--controller", "pi", "-o", str(tmp_path / "f")])
    assert r.exit_code == 2 and "is a file" in r.output


# ------------------------------------------------------------ c-header + generated code


def _rig_program(controller):
    return f"""#include <stdio.h>
#include "gains.h"
#include "ehfls_{controller}.h"
int main(void) {{
    ehfls_{controller}_memory_t mem;
    ehfls_{controller}_input_t in = {{5100.0, 1e-4, 2.7e6, 0.0, 0.0, 5000.0, 6.0e4, 0.0, -1.0e6}};
    ehfls_{controller}_output_t out;
    ehfls_{controller}_init(&EHFLS_MODEL, &mem);
    if (ehfls_{controller}_step(&EHFLS_GAINS, &EHFLS_MODEL, &mem, &in, &out, &mem) != EHFLS_OK) return 1;
    printf("%.17g %.17g\\n", out.valve_command, out.valve);
    return 0;
}}
"""


@needs_gcc
@pytest.mark.parametrize("controller", ["pi", "abc", "rasmc"])
def test_c_header_initialises_the_generated_structs(tmp_path, controller):
    doc = _doc(controller)
    write_c_header(doc, tmp_path / "gains.h")
    write_code(controller, doc["options"], tmp_path)
    (tmp_path / "rig.c").write_text(_rig_program(controller))
    exe = tmp_path / "rig"
    # the gain header first, then the code (and the other order below): one typedef each
    subprocess.run(
        [
            GCC,
            *STRICT_C,
            "-I",
            str(tmp_path),
            str(tmp_path / "rig.c"),
            str(tmp_path / f"ehfls_{controller}.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        check=True,
    )
    u_cmd, u = map(
        float, subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    )
    ctrl = build_library(controller, doc["options"], tmp_path / "lib")
    m = ctrl.model(PAPER_PARAMETERS)
    r = ctrl.step(
        ctrl.gains({k: q["value"] for k, q in doc["gains"].items()}),
        m,
        ctrl.init(m),
        (5100.0, 1e-4, 2.7e6, 0.0, 0.0),
        (5000.0, 6.0e4, 0.0, -1.0e6),
    )
    assert (u_cmd, u) == (r.valve_command, r.valve)
    assert u == max(-10.0, min(10.0, u_cmd))
    (tmp_path / "rig2.c").write_text(
        _rig_program(controller).replace(
            f'#include "gains.h"\n#include "ehfls_{controller}.h"',
            f'#include "ehfls_{controller}.h"\n#include "gains.h"',
        )
    )
    subprocess.run(
        [GCC, *STRICT_C, "-I", str(tmp_path), "-c", str(tmp_path / "rig2.c"), "-o", str(tmp_path / "rig2.o")],
        check=True,
    )


@needs_gcc
@pytest.mark.parametrize("order", ["gains-first", "code-first"])
def test_c_header_of_another_law_does_not_compile(tmp_path, order):
    doc = _doc("rasmc")
    doc["provenance"]["law_hash"] = "sha256:" + "ab" * 32
    write_c_header(doc, tmp_path / "gains.h")
    write_code("rasmc", {}, tmp_path)
    incs = ['#include "gains.h"', '#include "ehfls_rasmc.h"']
    (tmp_path / "t.c").write_text("\n".join(incs if order == "gains-first" else incs[::-1]) + "\nint x;\n")
    r = subprocess.run(
        [GCC, *STRICT_C, "-I", str(tmp_path), "-c", str(tmp_path / "t.c"), "-o", str(tmp_path / "t.o")],
        capture_output=True,
        text=True,
    )
    assert r.returncode != 0 and "another law source" in r.stderr


@needs_gcc
def test_c_header_of_another_abc_scaling_does_not_compile(tmp_path):
    write_c_header(_doc("abc", {"scaling": "paper"}), tmp_path / "gains.h")
    write_code("abc", {"scaling": "scaled"}, tmp_path)
    (tmp_path / "t.c").write_text('#include "gains.h"\n#include "ehfls_abc.h"\nint x;\n')
    r = subprocess.run(
        [GCC, *STRICT_C, "-I", str(tmp_path), "-c", str(tmp_path / "t.c"), "-o", str(tmp_path / "t.o")],
        capture_output=True,
        text=True,
    )
    assert r.returncode != 0 and "another scaling option" in r.stderr


@needs_gcc
def test_step_faults_on_non_finite_input_and_holds_memory(tmp_path):
    ctrl = build_library("rasmc", {}, tmp_path)
    m = ctrl.model(PAPER_PARAMETERS)
    g = ctrl.gains(get_controller("rasmc").resolve(None, STABLE_GAINS["rasmc"]))
    mem = (1.0, 2.0, 3.0)
    r = ctrl.step(g, m, mem, (float("nan"), 0.0, 2.6e6, 0.0, 0.0), (5000.0, 0.0, 0.0, 0.0))
    assert r.status == 1 and r.valve == 0.0 and r.memory == mem
    ok = ctrl.step(g, m, mem, (5000.0, 0.0, 5000.0 / 1.88e-3, 0.0, 0.0), (5000.0, 0.0, 0.0, 0.0))
    assert ok.status == 0 and abs(ok.valve) <= 10.0


@needs_gcc
def test_documented_1khz_loop_compiles_and_runs(tmp_path):
    """The real-time loop of docs/rig-code.md, with stub I/O, against generated code and an
    exported header: it compiles strictly and writes each command one tick later."""
    text = open("docs/rig-code.md", encoding="utf-8").read()
    loop = next(b for b in re.findall(r"```c\n(.*?)```", text, re.S) if "controller_tick" in b)
    stubs = r"""
#include <stdio.h>
static double written[4]; static int n_written = 0, tripped = 0;
static void dac_write_valve(double u) { if (n_written < 4) written[n_written++] = u; }
static double adc_force_N(void) { return 5200.0; }
static double adc_load_pressure_Pa(void) { return 5200.0 / 1.88e-3; }
static double piston_velocity_m_s(void) { return 0.0; }
static double platform_velocity_m_s(void) { return 0.0; }
static double platform_accel_m_s2(void) { return 0.0; }
static void reference_at_tick(double *r, double *r1, double *r2, double *r3) { *r = 5000.0; *r1 = *r2 = *r3 = 0.0; }
static void trip_interlock(void) { tripped = 1; }
static void log_sample(const ehfls_rasmc_input_t *i, const ehfls_rasmc_output_t *o, const ehfls_rasmc_memory_t *m)
{ (void)i; (void)o; (void)m; }
"""
    main_fn = r"""
int main(void) {
    int k;
    controller_start();
    for (k = 0; k < 3; ++k) controller_tick();
    printf("%d %.17g %.17g %.17g\n", tripped, written[0], written[1], written[2]);
    return 0;
}
"""
    head, rest = loop.split("static ehfls_rasmc_memory_t mem;", 1)
    (tmp_path / "loop.c").write_text(head + stubs + "static ehfls_rasmc_memory_t mem;" + rest + main_fn)
    write_c_header(_doc("rasmc"), tmp_path / "gains.h")
    write_code("rasmc", {}, tmp_path)
    subprocess.run(
        [
            GCC,
            *STRICT_C,
            "-I",
            str(tmp_path),
            str(tmp_path / "loop.c"),
            str(tmp_path / "ehfls_rasmc.c"),
            "-o",
            str(tmp_path / "loop"),
            "-lm",
        ],
        check=True,
    )
    tripped, w0, w1, w2 = subprocess.run(
        [str(tmp_path / "loop")], capture_output=True, text=True, check=True
    ).stdout.split()
    assert tripped == "0" and float(w0) == 0.0  # nothing computed before the first tick
    ctrl = build_library("rasmc", {}, tmp_path / "lib")
    m = ctrl.model(PAPER_PARAMETERS)
    first = ctrl.step(
        ctrl.gains(get_controller("rasmc").resolve(None, STABLE_GAINS["rasmc"])),
        m,
        ctrl.init(m),
        (5200.0, 0.0, 5200.0 / 1.88e-3, 0.0, 0.0),
        (5000.0, 0.0, 0.0, 0.0),
    )
    assert float(w1) == first.valve != 0.0  # tick 0's command, written at tick 1
    assert float(w2) == float(w1)  # constant signals, no adaptation (eps = 0)
