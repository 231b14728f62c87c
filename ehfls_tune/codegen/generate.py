"""C code of a controller's sample step, generated from the law source.

The step is the engine's per-sample law dispatch (:func:`ehfls_tune.control.command.valve_command`
over the controller's law (its module in :mod:`ehfls_tune.control`), with the eq. 67 valve inversion) followed by
the saturation (:func:`ehfls_tune.model.ops.clip`) — the same Python functions the numba
engine compiles, re-bound to CasADi ``SX`` symbols with the *exact* primitives by
:func:`ehfls_tune.model.symbolic.symbolic`.  CasADi turns that into a straight-line
algorithm (common subexpressions shared, on-the-fly simplifications off, so every
floating-point operation is the simulator's); :func:`emit_algorithm` writes it out as
C99, one assignment per instruction, constants in shortest round-trip form, ``sgn`` as
CasADi's ``x<0 ? -1 : x>0 ? 1 : x``, ``if_else`` as selects.  A hand-written wrapper adds only what
is not law: struct access, the finiteness guard (a fault holds the memory and commands
0 V) and the initial memory of :mod:`.interface`.

Compiled without FMA contraction (``-ffp-contract=off``; the default of
``gcc -std=c99`` and of every x86-64 target without ``-mfma``) the step reproduces the
simulator's commands bit for bit (tests/codegen/test_codegen_loop.py).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import casadi

from .. import __version__
from ..control import command, get_controller
from ..errors import BadInput
from ..model import ops
from ..model.parameters import N_PARAMS, TS
from ..model.symbolic import symbolic
from ..safe_io import OutputError, atomic_write_text, guard_output, own_text
from . import interface as itf
from .source import law_hash, law_hash32

__all__ = ["CodegenError", "GeneratedCode", "step_function", "emit_algorithm", "generate_code", "write_code"]


class CodegenError(BadInput):
    """A controller law that cannot be written as C (one line)."""


@dataclass(frozen=True)
class GeneratedCode:
    """The two files of one controller and what they were generated from."""

    controller: str
    options: dict[str, str]
    law_hash: str
    header_name: str
    header: str
    source_name: str
    source: str
    n_instructions: int


# ------------------------------------------------------------ the SX step


def step_function(controller: str, options: Mapping[str, str] | None = None) -> casadi.Function:
    """``step(gains, model, memory, input) -> (u_cmd, u, memory_next)`` as a CasADi SX function.

    Vector arguments in the field order of :mod:`.interface`; options (e.g. ABC's
    ``scaling``) and numeric options are fixed numbers, as in the engine's gain vector.
    """
    spec = get_controller(controller)
    opts = spec.resolve_options(None, options)
    simplify = casadi.GlobalOptions.getSimplificationOnTheFly()
    casadi.GlobalOptions.setSimplificationOnTheFly(False)  # see _build_step
    try:
        return _build_step(spec, opts)
    finally:
        casadi.GlobalOptions.setSimplificationOnTheFly(simplify)


def _build_step(spec, opts: dict) -> casadi.Function:
    """The SX graph of one sample.  CasADi's on-the-fly simplifications are off while it
    is built: some (``(a·b)/b → a``, ``(a+b)−b → a``) are exact only in real arithmetic,
    and the C must do the simulator's floating-point operations, not equivalent ones."""
    name = spec.name
    gsym = casadi.SX.sym("gains", len(spec.gains))
    msym = casadi.SX.sym("model", len(itf.MODEL_FIELDS))
    memsym = casadi.SX.sym("memory", len(itf.memory_fields(name)))
    xsym = casadi.SX.sym("input", len(itf.INPUT_FIELDS))
    # the engine gain vector: gains, then option codes and numeric options as numbers
    g = [gsym[i] for i in range(len(spec.gains))]
    g += [float(o.choices[opts[o.name]]) for o in spec.options]
    g += [float(v) for v in spec.numeric_options.values()]
    # the engine's nominal parameter vector; entries the law does not read stay NaN
    nom: list = [math.nan] * N_PARAMS
    for j, (_, index, _) in enumerate(itf.MODEL):
        if index is not None:
            nom[index] = msym[j]
    nom[TS] = 1.0 / msym[len(itf.MODEL_FIELDS) - 1]
    x = [xsym[i] for i in range(len(itf.INPUT_FIELDS))]
    ucmd, memory_next = command.valve_command(
        spec,
        symbolic,
        x[0],
        x[1],
        x[2],
        x[3],
        x[4],
        tuple(x[5:9]),
        tuple(memsym[i] for i in range(memsym.numel())),
        g,
        nom,
    )
    umax = msym[[f.name for f in itf.MODEL_FIELDS].index("u_max")]
    u = symbolic(ops.clip)(ucmd, -umax, umax)
    return casadi.Function(
        f"ehfls_{name}_law",
        [gsym, msym, memsym, xsym],
        [ucmd, u, casadi.vertcat(*memory_next)],
        ["gains", "model", "memory", "input"],
        ["u_cmd", "u", "memory_next"],
    )


# ------------------------------------------------------------ SX algorithm → C

_BINARY = {
    "OP_ADD": "{0}+{1}",
    "OP_SUB": "{0}-{1}",
    "OP_MUL": "{0}*{1}",
    "OP_DIV": "{0}/{1}",
    "OP_LT": "{0}<{1}",
    "OP_LE": "{0}<={1}",
    "OP_EQ": "{0}=={1}",
    "OP_NE": "{0}!={1}",
    "OP_AND": "{0}&&{1}",
    "OP_OR": "{0}||{1}",
    "OP_FMIN": "fmin({0},{1})",
    "OP_FMAX": "fmax({0},{1})",
    "OP_IF_ELSE_ZERO": "{0}?{1}:0.0",
}
_UNARY = {
    "OP_NEG": "-{0}",
    "OP_SQRT": "sqrt({0})",
    "OP_FABS": "fabs({0})",
    "OP_SQ": "{0}*{0}",
    "OP_TWICE": "2.0*{0}",
    "OP_INV": "1.0/{0}",
    "OP_NOT": "!{0}",
    "OP_ASSIGN": "{0}",
    "OP_SIGN": "{0}<0.0 ? -1.0 : ({0}>0.0 ? 1.0 : {0})",
    "OP_FLOOR": "floor({0})",
}
_OP_NAMES = {
    getattr(casadi, n): n
    for n in dir(casadi)
    if n.startswith("OP_") and n in (*_BINARY, *_UNARY, "OP_CONST", "OP_INPUT", "OP_OUTPUT")
}


def _c_double(value: float) -> str:
    if not math.isfinite(value):
        raise CodegenError(f"non-finite constant {value!r} in the law (a model entry the law must not read?)")
    text = repr(float(value))
    return text if any(c in text for c in ".en") else text + ".0"


def emit_algorithm(f: casadi.Function, inputs: list[list[str]], outputs: list[list[str]]) -> list[str]:
    """C statements of an SX function: ``inputs[i][nz]`` / ``outputs[i][nz]`` are the C
    expressions of its arguments' and results' entries."""
    n_w = f.sz_w()
    lines = [f"    double w[{max(n_w, 1)}];"]
    for k in range(f.n_instructions()):
        op = _OP_NAMES.get(f.instruction_id(k))
        i, o = f.instruction_input(k), f.instruction_output(k)
        if op == "OP_INPUT":
            lines.append(f"    w[{o[0]}] = {inputs[i[0]][i[1]]};")
        elif op == "OP_OUTPUT":
            lines.append(f"    {outputs[o[0]][o[1]]} = w[{i[0]}];")
        elif op == "OP_CONST":
            lines.append(f"    w[{o[0]}] = {_c_double(f.instruction_constant(k))};")
        elif op in _BINARY:
            lines.append(f"    w[{o[0]}] = " + _BINARY[op].format(*(f"w[{j}]" for j in i[:2])) + ";")
        elif op in _UNARY:
            lines.append(f"    w[{o[0]}] = " + _UNARY[op].format(f"w[{i[0]}]") + ";")
        else:
            raise CodegenError(
                f"{f.name()}: CasADi operation {f.instruction_id(k)} has no C "
                "translation here; extend ehfls_tune/codegen/generate.py"
            )
    return lines


# ------------------------------------------------------------ the two files


def _law_name(spec) -> str:
    law = getattr(spec.law, "py_func", spec.law)
    return f"{law.__module__}.{law.__name__}"


def _banner(spec, opts: dict, digest: str, what: str) -> list[str]:
    opt_text = ", ".join(f"{k}={v}" for k, v in opts.items()) or "(none)"
    title = spec.title.replace("§", "sec. ")  # ASCII-only files (MATLAB mex, old toolchains)
    return [
        f"/* ehfls_{spec.name}.{what} -- {title}: one 1 kHz sample of the rig controller.",
        f" * Generated by ehfls_tune {__version__} (ehfls-tune codegen --controller {spec.name}"
        + "".join(f" --option {k}={v}" for k, v in opts.items())
        + ") -- do not edit.",
        f" * Source: the law {_law_name(spec)} and the dispatch of",
        " * ehfls_tune/control/command.py (the simulator's own), via their CasADi binding.",
        f" * Law source hash: {digest}",
        f" * Options: {opt_text}",
        " * C99 + libm; no dynamic allocation, no loops, no static state (re-entrant).",
        " * Docs: docs/rig-code.md (1 kHz loop, MATLAB/Simulink wrapping). */",
    ]


def _header(spec, opts: dict, digest: str) -> str:
    c, C = spec.name, spec.name.upper()
    t = lambda s: itf.type_name(c, s)  # noqa: E731
    out = _banner(spec, opts, digest, "h") + [
        f"#ifndef EHFLS_{C}_H",
        f"#define EHFLS_{C}_H",
        "",
        f'#define EHFLS_{C}_TOOLKIT_VERSION "{__version__}"',
        f'#define EHFLS_{C}_LAW_HASH "{digest}"',
        f"#define EHFLS_{C}_LAW_HASH32 0x{law_hash32(digest):08x}UL",
        f'#define EHFLS_{C}_OPTIONS "' + ",".join(f"{k}={v}" for k, v in opts.items()) + '"',
    ]
    for o in spec.options:
        out.append(
            f"#define EHFLS_{C}_OPTION_{o.name.upper()} {list(o.choices).index(opts[o.name])}"
            f"  /* {', '.join(f'{i} = {n}' for i, n in enumerate(o.choices))} */"
        )
    layout = itf.memory_layout(c)
    out += [
        f"#define EHFLS_{C}_N_MEMORY {len(layout)}",
        "",
        "/* a gain header (ehfls-tune export --format c-header) made for other law code */",
        f"#if defined(EHFLS_{C}_GAINS_LAW_HASH32) && (EHFLS_{C}_GAINS_LAW_HASH32 != EHFLS_{C}_LAW_HASH32)",
        f'#error "gain file exported for another law source than ehfls_{c}.c; regenerate one of them"',
        "#endif",
    ]
    for o in spec.options:
        O = o.name.upper()
        out += [
            f"#if defined(EHFLS_{C}_GAINS_OPTION_{O}) && (EHFLS_{C}_GAINS_OPTION_{O} != EHFLS_{C}_OPTION_{O})",
            f'#error "gain file tuned with another {o.name} option than ehfls_{c}.c was generated for"',
            "#endif",
        ]
    out += [
        "",
        "#ifndef EHFLS_STATUS_CODES",
        "#define EHFLS_STATUS_CODES",
        "#define EHFLS_OK 0     /* command computed */",
        "#define EHFLS_FAULT 1  /* non-finite input, memory or command: valve = 0 V, memory held */",
        "#endif",
        "",
        "#ifdef __cplusplus",
        'extern "C" {',
        "#endif",
        "",
        "/* gains (ehfls-tune export --format c-header initialises this struct: EHFLS_GAINS) */",
    ]
    out += itf.struct_typedef(c, "gains", itf.gain_fields(c), guard=True)
    out += [
        "",
        "/* the controller's nominal model and valve (gain file: nominal_model, valve,",
        " * sample_rate_hz; export --format c-header initialises it: EHFLS_MODEL) */",
    ]
    out += itf.struct_typedef(c, "model", itf.MODEL_FIELDS, guard=True)
    out += ["", "/* controller memory (ehfls_" + c + "_init sets it as the simulator starts a run) */"]
    out += itf.struct_typedef(c, "memory", itf.memory_fields(c), guard=False)
    out += ["", "/* this sample's measurements (sampled at t_k) and reference F_r(t_k) with derivatives */"]
    out += itf.struct_typedef(c, "input", itf.INPUT_FIELDS, guard=False)
    out += [""]
    out += itf.struct_typedef(c, "output", itf.OUTPUT_FIELDS, guard=False)
    out += [
        "",
        f"/* memory at the start of a run: {', '.join(f.name + ' = ' + (v if isinstance(v, str) else repr(v)) for f, v in layout)} */",
        f"void ehfls_{c}_init(const {t('model')} *model, {t('memory')} *memory);",
        "",
        "/* one sample: command and memory for the next sample; memory_next may be memory.",
        " * Returns EHFLS_OK, or EHFLS_FAULT (output->valve = 0, memory_next = memory). */",
        f"int ehfls_{c}_step(const {t('gains')} *gains, const {t('model')} *model,",
        f"    const {t('memory')} *memory, const {t('input')} *input,",
        f"    {t('output')} *output, {t('memory')} *memory_next);",
        "",
        "#ifdef __cplusplus",
        "}",
        "#endif",
        "",
        f"#endif /* EHFLS_{C}_H */",
        "",
    ]
    return "\n".join(out)


def _source(spec, opts: dict, digest: str, f: casadi.Function) -> str:
    c = spec.name
    t = lambda s: itf.type_name(c, s)  # noqa: E731
    gains, mem = itf.gain_fields(c), itf.memory_fields(c)
    inputs = [
        [f"gains->{x.name}" for x in gains],
        [f"model->{x.name}" for x in itf.MODEL_FIELDS],
        [f"memory->{x.name}" for x in mem],
        [f"input->{x.name}" for x in itf.INPUT_FIELDS],
    ]
    read = {
        tuple(f.instruction_input(k))
        for k in range(f.n_instructions())
        if _OP_NAMES.get(f.instruction_id(k)) == "OP_INPUT"
    }
    checked = (
        [f"input->{x.name}" for j, x in enumerate(itf.INPUT_FIELDS) if (3, j) in read]
        + [f"memory->{x.name}" for x in mem]
        + ["u_cmd"]
        + [f"m[{j}]" for j in range(len(mem))]
    )
    init = [
        f"    memory->{x.name} = " + (f"model->{v}" if isinstance(v, str) else _c_double(v)) + ";"
        for x, v in itf.memory_layout(c)
    ]
    out = _banner(spec, opts, digest, "c") + [
        f'#include "ehfls_{c}.h"',
        "",
        "#include <math.h>",
        "",
        f"void ehfls_{c}_init(const {t('model')} *model, {t('memory')} *memory)",
        "{",
    ]
    if not any(isinstance(v, str) for _, v in itf.memory_layout(c)):
        out.append("    (void)model;")
    out += init + [
        "}",
        "",
        f"/* the law: {f.n_instructions()} CasADi SX instructions of",
        " * valve_command(...) + clip(u_cmd, -u_max, u_max), in evaluation order */",
        f"static void law(const {t('gains')} *gains, const {t('model')} *model,",
        f"    const {t('memory')} *memory, const {t('input')} *input,",
        "    double *u_cmd_out, double *u_out, double *m_out)",
        "{",
    ]
    body = emit_algorithm(f, inputs, [["*u_cmd_out"], ["*u_out"], [f"m_out[{j}]" for j in range(len(mem))]])
    out += body + [
        "}",
        "",
        f"int ehfls_{c}_step(const {t('gains')} *gains, const {t('model')} *model,",
        f"    const {t('memory')} *memory, const {t('input')} *input,",
        f"    {t('output')} *output, {t('memory')} *memory_next)",
        "{",
        f"    double u_cmd, u, m[{len(mem)}];",
        f"    {t('memory')} held = *memory;",
        "    int ok;",
        "    law(gains, model, memory, input, &u_cmd, &u, m);",
        "    ok = " + "\n        && ".join(f"isfinite({e})" for e in checked) + ";",
        "    if (!ok) {",
        "        output->valve_command = u_cmd;",
        "        output->valve = 0.0;",
        "        *memory_next = held;",
        "        return EHFLS_FAULT;",
        "    }",
        "    output->valve_command = u_cmd;",
        "    output->valve = u;",
    ]
    out += [f"    memory_next->{x.name} = m[{j}];" for j, x in enumerate(mem)]
    out += ["    return EHFLS_OK;", "}", ""]
    return "\n".join(out)


def generate_code(controller: str, options: Mapping[str, str] | None = None) -> GeneratedCode:
    """The header and C source of ``controller`` with ``options`` (validated)."""
    spec = get_controller(controller)
    opts = spec.resolve_options(None, options)
    digest = law_hash(spec.name)
    f = step_function(spec.name, opts)
    return GeneratedCode(
        spec.name,
        opts,
        digest,
        f"ehfls_{spec.name}.h",
        _header(spec, opts, digest),
        f"ehfls_{spec.name}.c",
        _source(spec, opts, digest, f),
        f.n_instructions(),
    )


def write_code(
    controller: str, options: Mapping[str, str] | None, out_dir: str | Path, force: bool = False
) -> tuple[GeneratedCode, list[Path]]:
    """Write ``ehfls_<controller>.h`` and ``.c`` into ``out_dir`` (created if missing).

    The output rule (:func:`~ehfls_tune.safe_io.guard_output`): a file there that codegen
    did not write (its banner's "Generated by ehfls_tune" line) is never replaced, an
    earlier generated one only with ``force``."""
    code = generate_code(controller, options)
    d = Path(out_dir)
    if d.exists() and not d.is_dir():
        raise OutputError(f"output folder {str(d)!r} is a file; give a folder")
    if d.is_dir():
        for name in (code.header_name, code.source_name):
            guard_output(d / name, "-o", own=own_text("generated code"), what="generated code", force=force)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"output folder {str(d)!r}: {exc.strerror or type(exc).__name__}") from None
    paths = [
        atomic_write_text(d / code.header_name, code.header),
        atomic_write_text(d / code.source_name, code.source),
    ]
    return code, paths
