"""Software in the loop: the generated C step, compiled and called from Python.

:func:`build_library` compiles ``ehfls_<controller>.c`` into a shared library and returns
a :class:`CController` (ctypes mirrors of the generated structs).  :func:`run_closed_loop`
closes the loop of one scenario instance with it: the engine's own measurement model
(noise, 16-bit force ADC) samples the plant at t_k, the C step computes the command,
saturation and the instance's computation delay (k = 0…4 samples) apply it, and ``n_sub`` RK4
substeps advance plant and disturbance actuator — the initial state, delay and substeps are
the engine's own pieces (:mod:`ehfls_tune.sim.sample`), sample for sample what the engine does, so its traces can be compared with
the simulator's (tests/codegen/test_codegen_loop.py).  :func:`replay_measurements` is the open-loop
variant: the C step fed with the measurements of a simulator run.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ComputeFailure
from ..model.ops import clip
from ..model.parameters import TH1, TH3, PlantParameters
from ..model.scenarios import MAX_DELAY_SAMPLES, Instances
from ..safe_io import atomic_write_text
from ..sim import engine
from ..sim.sample import delay_line, initial_plant_state, plant_substeps
from . import interface as itf
from .generate import GeneratedCode, generate_code

__all__ = [
    "CFLAGS",
    "BuildError",
    "StepResult",
    "CController",
    "compiler",
    "build_library",
    "compile_library",
    "LoopTraces",
    "run_closed_loop",
    "trace_measurements",
    "replay_measurements",
]

#: flags of the in-the-loop build: no FMA contraction, so the C arithmetic is the simulator's
CFLAGS = ("-std=c99", "-O2", "-ffp-contract=off", "-fPIC", "-shared")


class BuildError(ComputeFailure):
    """No C compiler, or the generated code did not compile."""


def _struct(name: str, fields) -> type[ctypes.Structure]:
    return type(name, (ctypes.Structure,), {"_fields_": [(f.name, ctypes.c_double) for f in fields]})


@dataclass
class StepResult:
    status: int  # 0 = EHFLS_OK, 1 = EHFLS_FAULT
    valve_command: float  # u_cmd [V]
    valve: float  # saturated command [V]
    memory: tuple[float, ...]


class CController:
    """The compiled step of one controller, called through ctypes (``code``: what it was
    generated from, None for code compiled from a folder: :func:`compile_library`)."""

    def __init__(self, lib: ctypes.CDLL, controller: str, path: Path, code: GeneratedCode | None = None):
        c = self.controller = controller
        self.code, self.path, self._lib = code, path, lib
        self.Gains = _struct("Gains", itf.gain_fields(c))
        self.Model = _struct("Model", itf.MODEL_FIELDS)
        self.Memory = _struct("Memory", itf.memory_fields(c))
        self.Input = _struct("Input", itf.INPUT_FIELDS)
        self.Output = _struct("Output", itf.OUTPUT_FIELDS)
        self._step = getattr(lib, f"ehfls_{c}_step")
        self._step.restype = ctypes.c_int
        self._step.argtypes = [
            ctypes.POINTER(t)
            for t in (self.Gains, self.Model, self.Memory, self.Input, self.Output, self.Memory)
        ]
        self._init = getattr(lib, f"ehfls_{c}_init")
        self._init.restype = None
        self._init.argtypes = [ctypes.POINTER(self.Model), ctypes.POINTER(self.Memory)]
        self._mem_names = [f.name for f in itf.memory_fields(c)]

    def gains(self, values: Mapping[str, float]):
        return self.Gains(**{f.name: float(values[f.name]) for f in itf.gain_fields(self.controller)})

    def model(self, nominal: PlantParameters):
        return self.Model(**itf.model_values(nominal))

    def init(self, model) -> tuple[float, ...]:
        mem = self.Memory()
        self._init(ctypes.byref(model), ctypes.byref(mem))
        return tuple(getattr(mem, n) for n in self._mem_names)

    def step(self, gains, model, memory, measured, reference) -> StepResult:
        """One sample: ``measured`` = (F, ẋ_p, P_L, ẋ_d, ẍ_d), ``reference`` = (F_r … F_r''')."""
        mem = self.Memory(*memory)
        inp = self.Input(*measured, *reference)
        out, nxt = self.Output(), self.Memory()
        status = self._step(
            ctypes.byref(gains),
            ctypes.byref(model),
            ctypes.byref(mem),
            ctypes.byref(inp),
            ctypes.byref(out),
            ctypes.byref(nxt),
        )
        return StepResult(
            status, out.valve_command, out.valve, tuple(getattr(nxt, n) for n in self._mem_names)
        )


def compiler() -> str | None:
    """The C compiler used for in-the-loop builds (``$CC``-free: gcc, else cc), or None."""
    return shutil.which("gcc") or shutil.which("cc")


def build_library(
    controller: str,
    options: Mapping[str, str] | None = None,
    out_dir: str | Path | None = None,
    extra_flags: tuple[str, ...] = (),
) -> CController:
    """Generate, compile (``CFLAGS``) and load the step of ``controller``."""
    if compiler() is None:
        raise BuildError("no C compiler (gcc or cc) on PATH")
    code = generate_code(controller, options)
    d = Path(out_dir) if out_dir is not None else Path(tempfile.mkdtemp(prefix="ehfls_codegen_"))
    d.mkdir(parents=True, exist_ok=True)
    atomic_write_text(d / code.header_name, code.header)
    atomic_write_text(d / code.source_name, code.source)
    ctrl = compile_library(d / code.source_name, code.controller, d, extra_flags)
    ctrl.code = code
    return ctrl


def compile_library(
    source: str | Path, controller: str, lib_dir: str | Path, extra_flags: tuple[str, ...] = ()
) -> CController:
    """Compile the generated ``source`` (``ehfls_<controller>.c``, its header beside it) as it
    is, with ``CFLAGS``, into a shared library in ``lib_dir`` and load it."""
    cc = compiler()
    if cc is None:
        raise BuildError("no C compiler (gcc or cc) on PATH")
    src = Path(source)
    lib = Path(lib_dir) / f"libehfls_{controller}.so"
    proc = subprocess.run(
        [cc, *CFLAGS, *extra_flags, "-I", str(src.parent), str(src), "-o", str(lib), "-lm"],
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0:
        raise BuildError(f"{cc} failed on {src}: {proc.stderr.strip().splitlines()[:3]}")
    return CController(ctypes.CDLL(str(lib)), controller, lib)


# ------------------------------------------------------------ engine measurement model


def _work_block(inst: Instances, i: int) -> np.ndarray:
    """An engine work block whose lane 0 carries instance i's plant and sensor set-up."""
    L = engine.LANES
    W = np.zeros(engine.N_WORK * L)
    for j in range(inst.true_params.shape[1]):
        W[(engine.R_P + j) * L] = inst.true_params[i, j]
    W[engine.R_QUANT * L] = inst.quant_step[i]
    W[engine.R_DELAY * L] = float(inst.delay[i])
    W[engine.R_LGAIN * L] = inst.loop_gain[i]
    return W


def _measure(W: np.ndarray, state, xc: float, noise) -> tuple[float, ...]:
    """The engine's measurement of lane 0 (``sim.lanes.measure_lane``) for a plant state."""
    L = engine.LANES
    for row, v in zip((engine.R_X1, engine.R_X2, engine.R_X3, engine.R_XD, engine.R_VD), state):
        W[row * L] = v
    W[engine.R_XC * L] = xc
    for j in range(5):
        W[(engine.R_NOISE + j) * L] = noise[j]
    f_m, p_m, v_m, vd_m, adm = engine.measure_lane(W, 0)
    return f_m, v_m, p_m, vd_m, adm


@dataclass
class LoopTraces:
    """Per-sample traces at t_k: force [N], command u_cmd [V], applied valve input [V],
    memory before and after the step (N, n_memory); NaN from ``diverged_at`` (the first
    sample not simulated, None if the run completed)."""

    force: np.ndarray
    valve_command: np.ndarray
    valve: np.ndarray
    memory: np.ndarray
    memory_next: np.ndarray
    diverged_at: int | None = None

    @classmethod
    def empty(cls, n: int, n_memory: int) -> LoopTraces:
        return cls(
            np.full(n, np.nan),
            np.full(n, np.nan),
            np.full(n, np.nan),
            np.full((n, n_memory), np.nan),
            np.full((n, n_memory), np.nan),
        )


def run_closed_loop(
    ctrl: CController,
    gains: Mapping[str, float],
    nominal: PlantParameters,
    inst: Instances,
    i: int = 0,
    n_sub: int = 10,
    n_samples: int | None = None,
) -> LoopTraces:
    """Close the loop of instance ``i`` with the compiled C step (engine order per sample).

    Divergence as in the engine: a non-finite state or memory, |F| > 10 × max|F_r| or a
    faulted step (non-finite command) ends the run at that sample.
    """
    N = inst.n_samples if n_samples is None else min(n_samples, inst.n_samples)
    p = inst.true_params[i]
    ref, xcs, noise = inst.reference[i], inst.disturbance[i], inst.noise[i]
    thresh = 10.0 * np.abs(inst.reference[i, 0, :]).max()
    W = _work_block(inst, i)
    g, m = ctrl.gains(gains), ctrl.model(nominal)
    f0 = ref[0, 0]
    x = list(initial_plant_state(f0, p[TH1], p[TH3]))
    mem = ctrl.init(m)
    delay, gain, umax = int(inst.delay[i]), float(inst.loop_gain[i]), nominal.valve_max_input_V
    pending = (0.0,) * MAX_DELAY_SAMPLES
    dt = nominal.sample_period_s / n_sub
    out = LoopTraces.empty(N, len(mem))
    for k in range(N):
        if not (np.all(np.isfinite(x[:3])) and np.all(np.isfinite(mem))) or abs(x[0]) > thresh:
            out.diverged_at = k
            break
        out.force[k] = x[0]
        out.memory[k] = mem
        r = ctrl.step(g, m, mem, _measure(W, x, xcs[k], noise[:, k]), ref[:, k])
        if r.status != 0:
            out.diverged_at = k
            break
        out.valve_command[k] = r.valve_command * gain
        u = r.valve if gain == 1.0 else clip(r.valve_command * gain, -umax, umax)
        u, *pending = delay_line(u, *pending, delay)
        out.valve[k] = u
        out.memory_next[k] = mem = r.memory
        x = list(plant_substeps(*x, u, xcs[k], n_sub, dt, p))
    return out


def trace_measurements(inst: Instances, trace: np.ndarray, i: int = 0) -> np.ndarray:
    """(N, 5) measurements (F, ẋ_p, P_L, ẋ_d, ẍ_d) the engine's controller saw in a run
    (one ``simulate(..., traces=True)`` trace of instance ``i``); NaN after divergence."""
    W = _work_block(inst, i)
    out = np.full((trace.shape[1], 5), np.nan)
    for k in range(trace.shape[1]):
        col = trace[:, k]
        if not np.isfinite(col[engine.T_FORCE]):
            break
        state = (
            col[engine.T_FORCE],
            col[engine.T_VEL],
            col[engine.T_PRES],
            col[engine.T_XD],
            col[engine.T_VD],
        )
        out[k] = _measure(W, state, inst.disturbance[i, k], inst.noise[i, :, k])
    return out


def replay_measurements(
    ctrl: CController,
    gains: Mapping[str, float],
    nominal: PlantParameters,
    inst: Instances,
    trace: np.ndarray,
    i: int = 0,
) -> LoopTraces:
    """Open loop: the C step fed with the measurements and memory of a simulator run.

    ``trace`` is one run of ``simulate(..., traces=True).traces`` (N_TRACE, N); at every
    sample the plant state and the memory come from the trace, so each command and
    memory update is compared on exactly the simulator's inputs.  Samples after the
    run's divergence (NaN trace) are skipped.
    """
    N = trace.shape[1]
    measured = trace_measurements(inst, trace, i)
    g, m = ctrl.gains(gains), ctrl.model(nominal)
    n_mem = len(itf.memory_fields(ctrl.controller))
    out = LoopTraces.empty(N, n_mem)
    pending = (0.0,) * MAX_DELAY_SAMPLES
    for k in range(N):
        col = trace[:, k]
        if not np.isfinite(col[engine.T_FORCE]):
            out.diverged_at = k
            break
        mem = tuple(col[[engine.T_C0, engine.T_C1, engine.T_C2][:n_mem]])
        r = ctrl.step(g, m, mem, measured[k], inst.reference[i, :, k])
        out.force[k] = col[engine.T_FORCE]
        out.valve_command[k] = r.valve_command if r.status == 0 else np.nan
        u = r.valve if r.status == 0 else np.nan
        u, *pending = delay_line(u, *pending, int(inst.delay[i]))
        out.valve[k] = u
        out.memory[k] = mem
        out.memory_next[k] = r.memory  # compare with the trace's memory at k + 1
    return out
