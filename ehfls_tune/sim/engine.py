"""The compiled hot path: many runs (candidate × scenario instance) in one call.

Runs are processed in blocks of ``LANES`` lanes (struct-of-arrays, inner loops over
lanes so LLVM can vectorise them) and blocks are spread over threads with ``prange``.
Compilation is cached on disk (numba ``cache=True``), so only the first run on a
machine pays for it.

Per sample k (t_k = k·T_s): check divergence, measure, score, run the controller law,
saturate and hold u (ZOH), then integrate plant + disturbance actuator with ``n_sub``
RK4 substeps to t_{k+1}.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..control.laws import abc_law, pi_law, rasmc_law
from ..model.ops import clip
from ..model.parameters import (DPR, KF, N_PARAMS, OMEGA_D, PS, QR, TH1, TH2, TH3, TH4, TH5,
                                TH6, TS, UMAX)
from ..model.plant import disturbance_accel, flow_to_voltage, rk4_substep

LANES = 16
N_GAINS_MAX = 12
N_CSTATE = 3
#: metric columns of the engine output
M_SSE, M_PEAK, M_CHATTER, M_SAT, M_DIVERGED, M_DIVERGED_K = range(6)
N_METRICS = 6
#: trace channels
T_FORCE, T_REF, T_U, T_UCMD, T_AUX, T_VEL, T_PRES, T_XD, T_VD, T_C0, T_C1, T_C2 = range(12)
N_TRACE = 12


# Rows of the flat work block W[row * LANES + lane].  One flat array with compile-time
# row offsets lets LLVM prove the lanes independent and vectorise the RK4 loop.
R_X1, R_X2, R_X3, R_XD, R_VD, R_U, R_XC = range(7)
R_P = 7
N_WORK = R_P + N_PARAMS


@njit(cache=True, error_model="numpy")
def _integrate_lanes(W, n_sub, dt):
    """Advance every lane of the block by n_sub RK4 substeps of dt [s]."""
    L = LANES
    for s in range(n_sub):
        for l in range(L):
            x1, x2, x3, xd, vd = rk4_substep(
                W[R_X1 * L + l], W[R_X2 * L + l], W[R_X3 * L + l], W[R_XD * L + l],
                W[R_VD * L + l], W[R_U * L + l], W[R_XC * L + l], dt,
                W[(R_P + KF) * L + l], W[(R_P + TH1) * L + l], W[(R_P + TH2) * L + l],
                W[(R_P + TH3) * L + l], W[(R_P + TH4) * L + l], W[(R_P + TH5) * L + l],
                W[(R_P + TH6) * L + l], W[(R_P + QR) * L + l], W[(R_P + UMAX) * L + l],
                W[(R_P + PS) * L + l], W[(R_P + DPR) * L + l], W[(R_P + OMEGA_D) * L + l])
            W[R_X1 * L + l] = x1
            W[R_X2 * L + l] = x2
            W[R_X3 * L + l] = x3
            W[R_XD * L + l] = xd
            W[R_VD * L + l] = vd


@njit(cache=True, error_model="numpy")
def _initial_cstate(kind, nominal, cs, l):
    if kind == 1:  # ABC: parameter estimates start at their nominal values
        cs[0, l] = nominal[TH2]
        cs[1, l] = nominal[TH4]
        cs[2, l] = nominal[TH5]
    else:
        cs[0, l] = 0.0
        cs[1, l] = 0.0
        cs[2, l] = 0.0


@njit(cache=True, error_model="numpy")
def _run_block(b, kind, gains, run_cand, run_inst, nominal, true_params, ref, xc, noise,
               quant, delay, thresh, n_sub, want_trace, metrics, trace):
    L = LANES
    n_runs = run_cand.size
    N = ref.shape[2]
    P = np.empty((N_PARAMS, L))
    G = np.zeros((N_GAINS_MAX, L))
    inst = np.empty(L, np.int64)
    x1 = np.empty(L); x2 = np.empty(L); x3 = np.empty(L); xd = np.empty(L); vd = np.empty(L)
    ua = np.zeros(L); upend = np.zeros(L); uprev = np.zeros(L); xck = np.zeros(L)
    cs = np.zeros((N_CSTATE, L))
    sse = np.zeros(L); peak = np.zeros(L); chat = np.zeros(L); nsat = np.zeros(L)
    div = np.zeros(L); divk = np.full(L, -1.0)
    ng = gains.shape[1]
    W = np.zeros(N_WORK * L)      # flat lane block: states, u, x_c, true parameters
    for l in range(L):
        r = min(b * L + l, n_runs - 1)
        i = run_inst[r]
        inst[l] = i
        for j in range(N_PARAMS):
            P[j, l] = true_params[i, j]
            W[(R_P + j) * L + l] = true_params[i, j]
        for j in range(ng):
            G[j, l] = gains[run_cand[r], j]
        x1[l] = ref[i, 0, 0]; x2[l] = 0.0; x3[l] = ref[i, 0, 0] / true_params[i, TH1] * true_params[i, TH3]
        xd[l] = 0.0; vd[l] = 0.0
        _initial_cstate(kind, nominal, cs, l)
    kf, th1, th2, th3 = nominal[KF], nominal[TH1], nominal[TH2], nominal[TH3]
    th4, th5, th6 = nominal[TH4], nominal[TH5], nominal[TH6]
    qr, umax, ps, dpr, ts = nominal[QR], nominal[UMAX], nominal[PS], nominal[DPR], nominal[TS]
    dt = ts / n_sub
    for k in range(N):
        for l in range(L):
            i = inst[l]
            # --- divergence (§4): non-finite state or |F| > 10× reference peak
            bad = not (math.isfinite(x1[l]) and math.isfinite(x2[l]) and math.isfinite(x3[l])
                       and math.isfinite(cs[0, l]) and math.isfinite(cs[1, l]) and math.isfinite(cs[2, l]))
            if bad or abs(x1[l]) > thresh[i]:
                if div[l] == 0.0:
                    div[l] = 1.0
                    divk[l] = k
                x1[l] = ref[i, 0, 0]; x2[l] = 0.0; x3[l] = ref[i, 0, 0] / P[TH1, l] * P[TH3, l]
                xd[l] = 0.0; vd[l] = 0.0; upend[l] = 0.0; uprev[l] = 0.0
                _initial_cstate(kind, nominal, cs, l)
            fr = ref[i, 0, k]; dfr = ref[i, 1, k]; ddfr = ref[i, 2, k]; dddfr = ref[i, 3, k]
            xck[l] = xc[i, k]
            # --- measurement (§3.3)
            adm = disturbance_accel(xd[l], vd[l], xck[l], P[OMEGA_D, l]) + noise[i, 4, k]
            f_m = x1[l] + noise[i, 0, k]
            q = quant[i]
            if q > 0.0:
                f_m = clip(math.floor(f_m / q + 0.5) * q, -q * 32768.0, q * 32767.0)
            p_m = x3[l] + noise[i, 1, k]
            v_m = x2[l] + noise[i, 2, k]
            vd_m = vd[l] + noise[i, 3, k]
            # --- score (true force)
            e = fr - x1[l]
            if div[l] == 0.0:
                sse[l] += e * e
                peak[l] = max(peak[l], abs(e))
            # --- controller law
            if want_trace:
                r = b * L + l
                if r < n_runs:   # state and controller memory the law sees at t_k
                    trace[r, T_VEL, k] = x2[l]
                    trace[r, T_PRES, k] = x3[l]
                    trace[r, T_XD, k] = xd[l]
                    trace[r, T_VD, k] = vd[l]
                    trace[r, T_C0, k] = cs[0, l]
                    trace[r, T_C1, k] = cs[1, l]
                    trace[r, T_C2, k] = cs[2, l]
            aux = 0.0
            if kind == 0:
                ucmd, cs[0, l] = pi_law(f_m, fr, cs[0, l], G[0, l], G[1, l])
                aux = cs[0, l]
            elif kind == 1:
                ql, cs[0, l], cs[1, l], cs[2, l], z1, z2, z3 = abc_law(
                    f_m, v_m, p_m, vd_m, adm, fr, dfr, ddfr, dddfr, cs[0, l], cs[1, l], cs[2, l],
                    G[0, l], G[1, l], G[2, l], G[3, l], G[4, l], G[5, l], G[6, l], G[7, l], G[8, l],
                    G[9, l], G[10, l], kf, th1, th3, th6, ts)
                ucmd = flow_to_voltage(ql, p_m, qr, umax, ps, dpr)
                aux = z3
            else:
                ql, cs[0, l], cs[1, l], cs[2, l], sigma = rasmc_law(
                    f_m, v_m, p_m, vd_m, adm, fr, dfr, ddfr, dddfr, cs[0, l], cs[1, l], cs[2, l],
                    G[0, l], G[1, l], G[2, l], G[3, l], G[4, l], G[5, l], G[6, l], G[7, l], G[8, l],
                    G[9, l], kf, th1, th2, th3, th4, th5, th6, ts)
                ucmd = flow_to_voltage(ql, p_m, qr, umax, ps, dpr)
                aux = sigma
            if not math.isfinite(ucmd):
                ucmd = 0.0
                if div[l] == 0.0:
                    div[l] = 1.0
                    divk[l] = k
            if div[l] == 0.0 and abs(ucmd) >= umax:
                nsat[l] += 1.0
            u = clip(ucmd, -umax, umax)
            if delay[i] == 1:           # one sample of computation delay
                u, upend[l] = upend[l], u
            if k > 0 and div[l] == 0.0:
                chat[l] += (u - uprev[l]) ** 2
            uprev[l] = u
            ua[l] = u
            if want_trace and div[l] != 0.0:   # a diverged lane only idles: no trace
                r = b * L + l
                if r < n_runs:
                    for c in range(N_TRACE):
                        trace[r, c, k] = np.nan
            elif want_trace:
                r = b * L + l
                if r < n_runs:
                    trace[r, T_FORCE, k] = x1[l]
                    trace[r, T_REF, k] = fr
                    trace[r, T_U, k] = u
                    trace[r, T_UCMD, k] = ucmd
                    trace[r, T_AUX, k] = aux
        # --- plant: n_sub RK4 substeps with u and x_c held (zero-order hold)
        for l in range(L):
            W[R_X1 * L + l] = x1[l]; W[R_X2 * L + l] = x2[l]; W[R_X3 * L + l] = x3[l]
            W[R_XD * L + l] = xd[l]; W[R_VD * L + l] = vd[l]
            W[R_U * L + l] = ua[l]; W[R_XC * L + l] = xck[l]
        _integrate_lanes(W, n_sub, dt)
        for l in range(L):
            x1[l] = W[R_X1 * L + l]; x2[l] = W[R_X2 * L + l]; x3[l] = W[R_X3 * L + l]
            xd[l] = W[R_XD * L + l]; vd[l] = W[R_VD * L + l]
    for l in range(L):
        r = b * L + l
        if r < n_runs:
            metrics[r, M_SSE] = sse[l]
            metrics[r, M_PEAK] = peak[l]
            metrics[r, M_CHATTER] = chat[l]
            metrics[r, M_SAT] = nsat[l]
            metrics[r, M_DIVERGED] = div[l]
            metrics[r, M_DIVERGED_K] = divk[l]


@njit(parallel=True, cache=True, error_model="numpy")
def run_kernel(kind, gains, run_cand, run_inst, nominal, true_params, ref, xc, noise, quant,
               delay, thresh, n_sub, want_trace, metrics, trace):
    """Simulate every run r = (candidate run_cand[r], instance run_inst[r]); fills
    ``metrics`` (n_runs, N_METRICS) and, if ``want_trace``, ``trace`` (n_runs, N_TRACE, N)."""
    n_blocks = (run_cand.size + LANES - 1) // LANES
    for b in prange(n_blocks):
        _run_block(b, kind, gains, run_cand, run_inst, nominal, true_params, ref, xc, noise,
                   quant, delay, thresh, n_sub, want_trace, metrics, trace)
