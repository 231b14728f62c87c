"""A controller's sample step as CasADi SX, and that step's algorithm as C statements.

:func:`step_function` re-binds the engine's per-sample law dispatch
(:func:`ehfls_tune.control.command.valve_command`, the eq. 67 valve inversion) and the
saturation (:func:`ehfls_tune.model.ops.clip`) to CasADi ``SX`` symbols with the exact
primitives (:func:`ehfls_tune.model.symbolic.symbolic`); :func:`emit_algorithm` writes
the straight-line algorithm CasADi makes of it as C99, one assignment per instruction.
What both the law hash (:mod:`.source`) and the generated files (:mod:`.generate`) are
taken from.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import casadi

from ..control import command, get_controller
from ..errors import BadInput
from ..model import ops
from ..model.parameters import N_PARAMS, TS
from ..model.symbolic import symbolic
from . import interface as itf

__all__ = ["CodegenError", "OP_NAMES", "step_function", "emit_algorithm", "c_double"]


class CodegenError(BadInput):
    """A controller law that cannot be written as C (one line)."""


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
#: CasADi operation code → its name (the operations the C translation knows)
OP_NAMES = {
    getattr(casadi, n): n
    for n in dir(casadi)
    if n.startswith("OP_") and n in (*_BINARY, *_UNARY, "OP_CONST", "OP_INPUT", "OP_OUTPUT")
}


def c_double(value: float) -> str:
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
        op = OP_NAMES.get(f.instruction_id(k))
        i, o = f.instruction_input(k), f.instruction_output(k)
        if op == "OP_INPUT":
            lines.append(f"    w[{o[0]}] = {inputs[i[0]][i[1]]};")
        elif op == "OP_OUTPUT":
            lines.append(f"    {outputs[o[0]][o[1]]} = w[{i[0]}];")
        elif op == "OP_CONST":
            lines.append(f"    w[{o[0]}] = {c_double(f.instruction_constant(k))};")
        elif op in _BINARY:
            lines.append(f"    w[{o[0]}] = " + _BINARY[op].format(*(f"w[{j}]" for j in i[:2])) + ";")
        elif op in _UNARY:
            lines.append(f"    w[{o[0]}] = " + _UNARY[op].format(f"w[{i[0]}]") + ";")
        else:
            raise CodegenError(
                f"{f.name()}: CasADi operation {f.instruction_id(k)} has no C "
                "translation here; extend ehfls_tune/codegen/law.py"
            )
    return lines
