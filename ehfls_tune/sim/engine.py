"""The compiled hot path: many runs (candidate × scenario instance) in one call.

Runs are processed in blocks of ``LANES`` lanes (struct-of-arrays, inner loops over
lanes so LLVM can vectorise them) and blocks are spread over threads with ``prange``.
Compilation is cached on disk (numba ``cache=True``), so only the first run on a
machine pays for it.

Per sample k (t_k = k·T_s): check divergence and gather the lane's inputs (scalar
loop), then measure, score, run the controller law, saturate and hold u (ZOH), then
integrate plant + disturbance actuator with ``n_sub`` RK4 substeps to t_{k+1} (both
branch-free lane loops, vectorised).  The pieces of the sample and the initial state are
the registered functions of :mod:`.sample`, shared with every other backend.

The kernel is built per controller by :func:`kernel_for`, as closures over the
controller's law and initial memory: a controller registered at runtime runs without
an edit here.  numba caches closures on disk under a hash of the pickled closure
variables; every dispatcher involved has a deterministic uuid
(:func:`~ehfls_tune.model.ops.stable_dispatcher`), so a second process loads the machine
code instead of compiling it.
"""

from __future__ import annotations

import math
import re

import numpy as np
from numba import prange

from ..model.ops import clip
from ..model.ops import stable_njit as _compiled
from ..model.parameters import DPR, N_PARAMS, PS, QR, TH1, TH3, TS, UMAX
from ..model.plant import flow_to_voltage
from ..model.scenarios import MAX_DELAY_SAMPLES
from ..model.symbolic import registered_name
from .lanes import (  # noqa: F401  (the layout is re-exported: simulate, codegen.loop, tests)
    LANES,
    M_CHATTER,
    M_DIVERGED,
    M_DIVERGED_K,
    M_PEAK,
    M_SAT,
    M_SSE,
    N_CSTATE,
    N_GAINS_MAX,
    N_METRICS,
    N_TRACE,
    N_WORK,
    R_AUX,
    R_CHAT,
    R_CS,
    R_DELAY,
    R_DIV,
    R_DIVK,
    R_FR,
    R_G,
    R_LGAIN,
    R_NOISE,
    R_NSAT,
    R_P,
    R_PEAK,
    R_PM,
    R_QL,
    R_QUANT,
    R_SSE,
    R_U,
    R_UCMD,
    R_UPEND,
    R_UPREV,
    R_VD,
    R_X1,
    R_X2,
    R_X3,
    R_XC,
    R_XD,
    T_AUX,
    T_C0,
    T_C1,
    T_C2,
    T_FORCE,
    T_PRES,
    T_REF,
    T_U,
    T_UCMD,
    T_VD,
    T_VEL,
    T_XD,
    integrate_lanes,
    lane_gains,
    measure_lane,
    parameter_tuple,
)
from .sample import delay_line, finite_command, initial_plant_state

__all__ = ["EngineKernel", "kernel_for", "needs_compiling"]


class EngineKernel:
    """The compiled kernel of one controller: ``kernel(gains, run_cand, …)`` is
    :func:`run_kernel`'s signature; ``run_kernel`` the numba dispatcher."""

    def __init__(self, name: str, run_kernel):
        self.name = name
        self.run_kernel = run_kernel

    def __call__(self, *args):
        return self.run_kernel(*args)


_KERNELS: dict[tuple, EngineKernel] = {}


def _file_tag(tag: str) -> str:
    """The controller part of a kernel tag, safe in a cache file name."""
    return re.sub(r"\W", "_", tag.split("|", 1)[0])


def _kernel_tag(controller) -> str:
    law = registered_name(controller.law) or controller.law.__qualname__
    init = registered_name(controller.initial_memory) or controller.initial_memory.__qualname__
    return f"{controller.name}|{law}|{init}|{controller.output}"


def kernel_for(controller) -> EngineKernel:
    """The engine kernel of ``controller`` (built once per process; machine code cached
    on disk, keyed by the controller's law and initial-memory functions)."""
    key = (controller.name, id(controller.law), id(controller.initial_memory), controller.output)
    kernel = _KERNELS.get(key)
    if kernel is None:
        kernel = _KERNELS[key] = EngineKernel(
            controller.name,
            _build_kernel(
                controller.law, controller.initial_memory, controller.inverts_valve, _kernel_tag(controller)
            ),
        )
    return kernel


def _build_kernel(law, initial_memory, flow_output: bool, tag: str):
    """numba closures of the lane functions over one controller's law and initial memory."""
    file_tag = _file_tag(tag)

    def compiled(func, **options):
        # one cache index per controller (qualname → file name): processes compiling different
        # controllers at once never share an index, whose data-file numbering would race
        func.__qualname__ = f"{func.__qualname__}__{file_tag}"
        return _compiled(f"ehfls_tune.sim.engine.kernel_for[{tag}].{func.__name__}", **options)(func)

    def _control_lanes(W, k, nom):
        """Sample k for every lane of the block: measure, controller law, score, saturate
        and hold u.  The lane loops have no control flow that LLVM cannot turn into
        selects, so they vectorise like the RK4 loop."""
        L = LANES
        C0, C1, C2 = R_CS * L, (R_CS + 1) * L, (R_CS + 2) * L
        umax = nom[UMAX]
        for l in range(L):
            f_m, p_m, v_m, vd_m, adm = measure_lane(W, l)
            out, W[C0 + l], W[C1 + l], W[C2 + l], W[R_AUX * L + l] = law(
                f_m,
                v_m,
                p_m,
                vd_m,
                adm,
                W[R_FR * L + l],
                W[(R_FR + 1) * L + l],
                W[(R_FR + 2) * L + l],
                W[(R_FR + 3) * L + l],
                W[C0 + l],
                W[C1 + l],
                W[C2 + l],
                lane_gains(W, l),
                nom,
            )
            if flow_output:
                W[R_QL * L + l] = out
                W[R_PM * L + l] = p_m
            else:
                W[R_UCMD * L + l] = out
        if flow_output:
            # Valve inversion in its own loop: its sqrt(max(x, floor)) stays a libm call
            # (errno) that LLVM cannot vectorise, and would stop the law loop vectorising.
            for l in range(L):
                W[R_UCMD * L + l] = flow_to_voltage(
                    W[R_QL * L + l], W[R_PM * L + l], nom[QR], umax, nom[PS], nom[DPR]
                )
        for l in range(L):
            alive = W[R_DIV * L + l] == 0.0
            # --- score (true force at t_k)
            e = W[R_FR * L + l] - W[R_X1 * L + l]
            sse, peak = W[R_SSE * L + l], W[R_PEAK * L + l]
            W[R_SSE * L + l] = sse + e * e if alive else sse
            W[R_PEAK * L + l] = max(peak, abs(e)) if alive else peak
            # --- extra loop gain (1.0 unless asked for), then a non-finite command diverges the run
            ucmd, bad = finite_command(W[R_UCMD * L + l] * W[R_LGAIN * L + l])
            W[R_UCMD * L + l] = ucmd
            W[R_DIVK * L + l] = float(k) if (bad and alive) else W[R_DIVK * L + l]
            alive = alive and not bad
            W[R_DIV * L + l] = 0.0 if alive else 1.0
            nsat = W[R_NSAT * L + l]
            W[R_NSAT * L + l] = nsat + 1.0 if (alive and abs(ucmd) >= umax) else nsat
            # --- saturate, computation delay of R_DELAY samples, chattering energy of the valve input
            (
                u,
                W[R_UPEND * L + l],
                W[(R_UPEND + 1) * L + l],
                W[(R_UPEND + 2) * L + l],
                W[(R_UPEND + 3) * L + l],
            ) = delay_line(
                clip(ucmd, -umax, umax),
                W[R_UPEND * L + l],
                W[(R_UPEND + 1) * L + l],
                W[(R_UPEND + 2) * L + l],
                W[(R_UPEND + 3) * L + l],
                W[R_DELAY * L + l],
            )
            du = u - W[R_UPREV * L + l]
            chat = W[R_CHAT * L + l]
            W[R_CHAT * L + l] = chat + du * du if (k > 0 and alive) else chat
            W[R_UPREV * L + l] = u
            W[R_U * L + l] = u

    def _reset_lane(nom, W, l, f0):
        """Initial state of lane l (force f0 at rest, the pressure that balances it) and
        initial controller memory."""
        L = LANES
        (W[R_X1 * L + l], W[R_X2 * L + l], W[R_X3 * L + l], W[R_XD * L + l], W[R_VD * L + l]) = (
            initial_plant_state(f0, W[(R_P + TH1) * L + l], W[(R_P + TH3) * L + l])
        )
        W[R_CS * L + l], W[(R_CS + 1) * L + l], W[(R_CS + 2) * L + l] = initial_memory(nom)

    control_lanes = compiled(_control_lanes)
    reset_lane = compiled(_reset_lane)

    def _run_block(
        b,
        gains,
        run_cand,
        run_inst,
        nominal,
        true_params,
        ref,
        xc,
        noise,
        quant,
        delay,
        loop_gain,
        thresh,
        n_sub,
        want_trace,
        metrics,
        trace,
        state,
        k0,
        k1,
    ):
        L = LANES
        n_runs = run_cand.size
        inst = np.empty(L, np.int64)
        ng = gains.shape[1]
        nom = parameter_tuple(nominal)
        W = np.zeros(N_WORK * L)  # the lane block, rows R_* above
        for l in range(L):
            r = min(b * L + l, n_runs - 1)  # a partial block repeats its last run
            i = run_inst[r]
            inst[l] = i
            if k0 > 0:  # resumed: the block's state is restored below
                continue
            for j in range(N_PARAMS):
                W[(R_P + j) * L + l] = true_params[i, j]
            for j in range(ng):
                W[(R_G + j) * L + l] = gains[run_cand[r], j]
            W[R_QUANT * L + l] = quant[i]
            W[R_DELAY * L + l] = float(delay[i])
            W[R_LGAIN * L + l] = loop_gain[i]
            W[R_DIVK * L + l] = -1.0
            reset_lane(nom, W, l, ref[i, 0, 0])
        if k0 > 0:
            for j in range(N_WORK * L):
                W[j] = state[b, j]
        dt = nom[TS] / n_sub
        for k in range(k0, k1):
            kt = k - k0  # column of this sample in the trace chunk
            for l in range(L):
                i = inst[l]
                # --- divergence (docs/model.md §4): non-finite state or |F| > 10× reference peak
                x1 = W[R_X1 * L + l]
                bad = not (
                    math.isfinite(x1)
                    and math.isfinite(W[R_X2 * L + l])
                    and math.isfinite(W[R_X3 * L + l])
                    and math.isfinite(W[R_CS * L + l])
                    and math.isfinite(W[(R_CS + 1) * L + l])
                    and math.isfinite(W[(R_CS + 2) * L + l])
                )
                if bad or abs(x1) > thresh[i]:
                    if W[R_DIV * L + l] == 0.0:
                        W[R_DIV * L + l] = 1.0
                        W[R_DIVK * L + l] = k
                    reset_lane(nom, W, l, ref[i, 0, 0])
                    for j in range(MAX_DELAY_SAMPLES):
                        W[(R_UPEND + j) * L + l] = 0.0
                    W[R_UPREV * L + l] = 0.0
                # --- this sample's inputs from the lane's scenario instance
                for j in range(4):
                    W[(R_FR + j) * L + l] = ref[i, j, k]
                W[R_XC * L + l] = xc[i, k]
                for j in range(5):
                    W[(R_NOISE + j) * L + l] = noise[i, j, k]
                if want_trace:
                    r = b * L + l
                    if r < n_runs:  # state and controller memory the law sees at t_k
                        trace[r, T_VEL, kt] = W[R_X2 * L + l]
                        trace[r, T_PRES, kt] = W[R_X3 * L + l]
                        trace[r, T_XD, kt] = W[R_XD * L + l]
                        trace[r, T_VD, kt] = W[R_VD * L + l]
                        trace[r, T_C0, kt] = W[R_CS * L + l]
                        trace[r, T_C1, kt] = W[(R_CS + 1) * L + l]
                        trace[r, T_C2, kt] = W[(R_CS + 2) * L + l]
            # --- measure, score, controller law, saturate and hold u
            control_lanes(W, k, nom)
            if want_trace:
                for l in range(L):
                    r = b * L + l
                    if r >= n_runs:
                        continue
                    if W[R_DIV * L + l] != 0.0:  # a diverged lane only idles: no trace
                        for c in range(N_TRACE):
                            trace[r, c, kt] = np.nan
                    else:
                        trace[r, T_FORCE, kt] = W[R_X1 * L + l]
                        trace[r, T_REF, kt] = W[R_FR * L + l]
                        trace[r, T_U, kt] = W[R_U * L + l]
                        trace[r, T_UCMD, kt] = W[R_UCMD * L + l]
                        trace[r, T_AUX, kt] = W[R_AUX * L + l]
            # --- plant: n_sub RK4 substeps with u and x_c held (zero-order hold)
            integrate_lanes(W, n_sub, dt)
        for j in range(N_WORK * L):
            state[b, j] = W[j]
        for l in range(L):
            r = b * L + l
            if r < n_runs:
                metrics[r, M_SSE] = W[R_SSE * L + l]
                metrics[r, M_PEAK] = W[R_PEAK * L + l]
                metrics[r, M_CHATTER] = W[R_CHAT * L + l]
                metrics[r, M_SAT] = W[R_NSAT * L + l]
                metrics[r, M_DIVERGED] = W[R_DIV * L + l]
                metrics[r, M_DIVERGED_K] = W[R_DIVK * L + l]

    run_block = compiled(_run_block)

    def run_kernel(
        gains,
        run_cand,
        run_inst,
        nominal,
        true_params,
        ref,
        xc,
        noise,
        quant,
        delay,
        loop_gain,
        thresh,
        n_sub,
        want_trace,
        metrics,
        trace,
        state,
        k0,
        k1,
    ):
        """Simulate every run r = (candidate run_cand[r], instance run_inst[r]) over the samples
        k0 ≤ k < k1; fills ``metrics`` (n_runs, N_METRICS) and, if ``want_trace``, ``trace``
        (n_runs, N_TRACE, k1 − k0).  ``state`` (n_blocks, N_WORK·LANES) carries the lane blocks
        from one call to the next: k0 = 0 starts the runs, k0 > 0 resumes them (time chunks)."""
        n_blocks = (run_cand.size + LANES - 1) // LANES
        for b in prange(n_blocks):
            run_block(
                b,
                gains,
                run_cand,
                run_inst,
                nominal,
                true_params,
                ref,
                xc,
                noise,
                quant,
                delay,
                loop_gain,
                thresh,
                n_sub,
                want_trace,
                metrics,
                trace,
                state,
                k0,
                k1,
            )

    # nogil: Ctrl-C stays responsive
    return compiled(run_kernel, parallel=True, nogil=True)


def needs_compiling(controller=None) -> bool:
    """True when neither this process nor the on-disk cache holds machine code for the
    engine kernel of ``controller`` (name or object; None: of any controller) — the
    first run after an install or a model edit: about a minute."""
    from pathlib import Path

    from ..model.numba_cache import cache_dir, cached_for_this_closure

    index = list(Path(cache_dir()).rglob(f"engine.{_build_kernel.__name__}.locals.run_kernel__*.nbi"))
    if controller is None:
        return not (index or any(k.run_kernel.signatures for k in _KERNELS.values()))
    from ..control import get_controller

    kernel = kernel_for(get_controller(controller)).run_kernel
    if kernel.signatures:
        return False
    # entries of the on-disk index are keyed by the hash of the closure variables
    cached = cached_for_this_closure(kernel)
    return not index if cached is None else not cached  # None: numba changed, "some kernel is cached"
