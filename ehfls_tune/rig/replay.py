"""Software in the loop on a rig log (``ehfls-tune replay``, docs/rig-code.md "Replay").

The generated C step (``codegen`` output in a folder, compiled with gcc as the in-the-loop
tests build it: ``-O2 -ffp-contract=off``) is driven open loop with a log's sensor columns,
sample by sample in the rig loop's order (sample every sensor at tick k → step with the
memory of tick k − 1 → the valve input of tick k is the command computed
``delay_samples`` ticks earlier, clipped to ±u_max; 0 V before the first one), with the gains
and nominal model of a gain file.  The same inputs go through the toolkit's own law
(:func:`ehfls_tune.control.command.valve_command`, the functions the engine compiles).
Compared: the C command u_cmd with the toolkit's law, with the logged command
(``valve_command_V``, when the log has it) and the C valve input with the logged applied
input (``valve_input_V``).  The log is read as ``calibrate`` reads it
(:func:`ehfls_tune.calibration.log.load_log`), plus the columns of :data:`INPUT_COLUMNS`.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..calibration.log import LogError, RigLog, load_log
from ..codegen import interface as itf
from ..errors import BadInput
from ..model.scenarios import smoothed_derivatives, timing_dict
from .gainfile import LOOP_SAMPLE_RATE_HZ, LoadedGains

__all__ = [
    "TOLERANCE_V",
    "INPUT_COLUMNS",
    "COMMAND_COLUMN",
    "COMPARISONS",
    "ReplayError",
    "law_inputs",
    "replay_inputs",
    "python_commands",
    "CRun",
    "c_commands",
    "applied_valve",
    "compare",
    "prepare_code",
    "Replay",
    "replay",
]

#: default tolerance on |Δ command| [V]
TOLERANCE_V = 1e-9
#: the log column each input of the generated step (``ehfls_NAME_input_t``) is read from
INPUT_COLUMNS = {
    "force": "force_N",
    "velocity": "piston_velocity_m_s",
    "pressure": "load_pressure_Pa",
    "dist_velocity": "disturbance_velocity_m_s",
    "dist_accel": "disturbance_accel_m_s2",
    "ref": "reference_N",
    "ref_d1": "reference_d1_N_s",
    "ref_d2": "reference_d2_N_s2",
    "ref_d3": "reference_d3_N_s3",
}
#: the logged command u_cmd before saturation [V] (``out.valve_command`` of the rig loop)
COMMAND_COLUMN = "valve_command_V"
#: the comparisons of a replay: report key → what the C side is compared with
COMPARISONS = {
    "vs_python_law": "the toolkit's law on the same inputs (u_cmd)",
    "vs_logged_command": f"the log's {COMMAND_COLUMN} (u_cmd)",
    "vs_logged_valve_input": "the log's valve_input_V (clipped command after the delay)",
}


class ReplayError(BadInput):
    """A replay that cannot run (one line: file, column or folder, and what is allowed)."""


def law_inputs(controller: str, options: dict) -> tuple[str, ...]:
    """The input fields the law of ``controller`` reads (u_cmd or the memory update depends
    on them: the sparsity of the CasADi step the C is generated from)."""
    from ..codegen import step_function

    f = step_function(controller, options)
    used: set[int] = set()
    for out in (0, 2):  # u_cmd, memory_next
        used |= set(f.sparsity_jac(3, out).get_triplet()[1])
    return tuple(fld.name for i, fld in enumerate(itf.INPUT_FIELDS) if i in used)


def replay_inputs(log: RigLog, controller: str, options: dict) -> tuple[np.ndarray, dict[str, str]]:
    """(N, 9) step inputs in :data:`~ehfls_tune.codegen.interface.INPUT_FIELDS` order, and
    where each came from.  A column the law reads must be in the log; the reference's
    derivatives, when not logged, are those of ``reference_N`` by the Savitzky–Golay
    differentiator of recorded references; an input the law does not read is 0 (a logged
    column of it is ignored)."""
    used = law_inputs(controller, options)
    cols = log.columns
    out = np.zeros((log.n_samples, len(itf.INPUT_FIELDS)))
    sources: dict[str, str] = {}
    derived = None
    for j, fld in enumerate(itf.INPUT_FIELDS):
        name = INPUT_COLUMNS[fld.name]
        if fld.name not in used:
            sources[fld.name] = f"not read by the law{f' ({name} ignored)' if name in cols else ''}"
        elif name in cols:
            out[:, j], sources[fld.name] = cols[name], name
        elif fld.name.startswith("ref_d") and "reference_N" in cols:
            if derived is None:
                derived = smoothed_derivatives(cols["reference_N"], log.sample_period_s)
            out[:, j] = derived[int(fld.name[-1])]
            sources[fld.name] = "reference_N, Savitzky–Golay derivative (cubic, 21 samples)"
        else:
            raise LogError(
                f"{log.path}: column {name} missing; the {controller} law reads it ({fld.name} "
                f"[{fld.unit}] of ehfls_{controller}_input_t); columns read: "
                + ", ".join(INPUT_COLUMNS[u] for u in used)
            )
    return out, sources


def python_commands(g: LoadedGains, inputs: np.ndarray) -> np.ndarray:
    """u_cmd [V] of the toolkit's law (:func:`~ehfls_tune.control.command.valve_command`,
    the engine's functions called from Python) for each row of ``inputs``, its memory
    carried from sample to sample from the initial memory of a run."""
    from ..control import get_controller
    from ..control.command import valve_command

    spec = get_controller(g.controller)
    gvec = tuple(float(v) for v in spec.vector(g.gains, g.options))
    nom_vec = g.nominal.vector()
    nom = tuple(float(v) for v in nom_vec)
    mem = tuple(float(v) for v in spec.initial_memory.py_func(nom_vec))[: spec.n_memory]

    def bind(f):
        return getattr(f, "py_func", f)

    out = np.empty(len(inputs))
    for k, row in enumerate(inputs.tolist()):
        u, mem = valve_command(spec, bind, *row[:5], tuple(row[5:9]), mem, gvec, nom)
        out[k] = u
    return out


@dataclass
class CRun:
    """The C step over a log: u_cmd and valve [V] per sample, status (0 ok, 1 fault)."""

    command: np.ndarray
    valve: np.ndarray
    status: np.ndarray


def c_commands(ctrl, g: LoadedGains, inputs: np.ndarray) -> CRun:
    """The compiled step (:class:`~ehfls_tune.codegen.loop.CController`) over ``inputs``,
    memory carried from ``ehfls_NAME_init`` on; a fault (``EHFLS_FAULT``) gives u_cmd NaN
    and holds the memory, as the step does."""
    gains, model = ctrl.gains(g.gains), ctrl.model(g.nominal)
    mem = ctrl.init(model)
    n = len(inputs)
    run = CRun(np.empty(n), np.empty(n), np.zeros(n, dtype=int))
    for k, row in enumerate(inputs.tolist()):
        r = ctrl.step(gains, model, mem, row[:5], row[5:9])
        run.status[k] = r.status
        run.command[k] = r.valve_command if r.status == 0 else math.nan
        run.valve[k] = r.valve
        mem = r.memory
    return run


def applied_valve(valve: np.ndarray, delay_samples: int) -> np.ndarray:
    """The valve input at each tick: the output computed ``delay_samples`` ticks earlier
    (0 V before the first), as the rig loop writes it (docs/rig-code.md)."""
    if delay_samples == 0:
        return valve.copy()
    return np.concatenate([np.zeros(min(delay_samples, len(valve))), valve[:-delay_samples]])


def compare(c: np.ndarray, other: np.ndarray, time_s: np.ndarray, tol: float) -> dict:
    """max |c − other| [V] (None when a sample is finite on one side only) and the first
    sample where they differ by more than ``tol`` (row of the log from 0, its time, both
    values), None when they never do."""
    both_nan = np.isnan(c) & np.isnan(other)
    diff = np.where(both_nan, 0.0, np.abs(c - other))
    diff = np.where(np.isnan(diff), np.inf, diff)
    bad = np.flatnonzero(diff > tol)
    peak = float(diff.max()) if diff.size else 0.0
    first = None
    if bad.size:
        k = int(bad[0])
        first = {
            "sample": k,
            "time_s": float(time_s[k]),
            "c_V": _num(c[k]),
            "other_V": _num(other[k]),
            "abs_diff_V": _num(diff[k]),
        }
    return {"max_abs_diff_V": _num(peak), "samples_over_tolerance": int(bad.size), "first_difference": first}


def _num(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def prepare_code(code_dir: str | Path, g: LoadedGains) -> tuple[Path, dict]:
    """The generated source to build, and what the folder holds: a missing or empty folder
    gets ``codegen`` output for the gain file's controller and options (``generated``);
    else its code is compared with the law and the gain file as ``check --code`` does
    (:func:`~ehfls_tune.codegen.verify.compare_code`).  Code generated from another law
    version (another C interface, possibly) is refused: regenerate it."""
    from ..codegen import write_code
    from ..codegen.source import law_hash
    from ..codegen.verify import CodeStampError, compare_code

    d = Path(code_dir)
    if d.exists() and not d.is_dir():
        raise ReplayError(f"--code {str(d)!r}: not a folder (give the -o folder of ehfls-tune codegen)")
    generated = not d.exists() or not any(d.iterdir())
    if generated:
        write_code(g.controller, g.options, d)
    try:
        rep = compare_code(g.controller, g.options, g.doc.provenance.law_hash, d)
    except CodeStampError as exc:
        raise ReplayError(str(exc)) from None
    if rep["law_hash"] != law_hash(g.controller):
        raise ReplayError(
            f"{d}: ehfls_{g.controller}.h was generated from another law ({rep['law_hash'][:19]}…, this "
            f"toolkit's is {law_hash(g.controller)[:19]}…) whose C interface may differ; regenerate "
            f"it: ehfls-tune codegen --controller {g.controller} -o {d} --force"
        )
    return d / f"ehfls_{g.controller}.c", {**rep, "generated": generated}


@dataclass
class Replay:
    """A replay's report (:meth:`to_dict`) and its per-sample series for the plot."""

    report: dict
    time_s: np.ndarray
    c_command: np.ndarray
    python_command: np.ndarray
    logged_command: np.ndarray | None
    tolerance_V: float

    def to_dict(self) -> dict:
        return self.report


def replay(
    log_path: str | Path,
    g: LoadedGains,
    code_dir: str | Path,
    tol: float = TOLERANCE_V,
    delay_samples: int | None = None,
) -> Replay:
    """Replay ``log_path`` through the C in ``code_dir`` and the toolkit's law with the gain
    file ``g`` (``delay_samples``: the loop timing, default the file's).  Report keys:
    docs/rig-code.md ("Replay"); ``ok``: every comparison within ``tol`` [V], no fault, and
    the code is the law's and the gain file's (``code.matches``)."""
    from ..codegen.loop import BuildError, compile_library

    log = load_log(log_path, extra=tuple(INPUT_COLUMNS.values()) + (COMMAND_COLUMN,))
    rate = 1.0 / log.sample_period_s
    if not math.isclose(rate, LOOP_SAMPLE_RATE_HZ, rel_tol=1e-6):
        raise LogError(
            f"{log.path}: time_s sampled at {rate:.6g} Hz; allowed: {LOOP_SAMPLE_RATE_HZ:g} Hz only "
            "(the gains are per sample of the control loop: replay a log of the loop itself)"
        )
    inputs, sources = replay_inputs(log, g.controller, g.options)
    source, code = prepare_code(code_dir, g)
    with tempfile.TemporaryDirectory(prefix="ehfls_replay_") as build:
        try:
            ctrl = compile_library(source, g.controller, build)
        except BuildError as exc:
            raise ReplayError(str(exc)) from None
        run = c_commands(ctrl, g, inputs)
    k = g.delay_samples if delay_samples is None else delay_samples
    py = python_commands(g, inputs)
    t = log.time_s
    logged = log.columns.get(COMMAND_COLUMN)
    umax = g.nominal.valve_max_input_V
    faults = np.flatnonzero(run.status != 0)
    report = {
        "log": log.path,
        "log_sha256": log.sha256,
        "gain_file": str(g.path),
        "controller": g.controller,
        "options": dict(g.options),
        "code": code,
        "samples": log.n_samples,
        "duration_s": log.n_samples * log.sample_period_s,
        "timing": timing_dict(k),
        "recorded_timing": timing_dict(g.delay_samples),
        "inputs": sources,
        "tolerance_V": tol,
        "vs_python_law": compare(run.command, py, t, tol),
        "vs_logged_command": compare(run.command, logged, t, tol) if logged is not None else None,
        "vs_logged_valve_input": compare(applied_valve(run.valve, k), log.valve_input_V, t, tol),
        "saturated_samples": int(np.sum(np.abs(run.command) >= umax)),
        "saturation_fraction": float(np.mean(np.abs(run.command) >= umax)),
        "faults": int(faults.size),
        "first_fault_sample": int(faults[0]) if faults.size else None,
    }
    within = all(report[key] is None or report[key]["first_difference"] is None for key in COMPARISONS)
    report["ok"] = bool(within and not faults.size and code["matches"])
    return Replay(report, t, run.command, py, logged, tol)
