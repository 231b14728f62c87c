"""The engine's lane block: the flat work-array layout ``W[row * LANES + lane]`` (row
constants ``R_*``), the output columns (``M_*`` metrics, ``T_*`` trace channels) and the
lane loops every controller's kernel shares (RK4 substeps, measurement, gain and
parameter gathering).  One flat array with compile-time row offsets lets LLVM prove the
lanes independent and vectorise the lane loops (:mod:`.engine` builds the kernels).
"""

from __future__ import annotations

import math

from ..model.ops import stable_njit as _compiled
from ..model.parameters import DPR, KF, N_PARAMS, OMEGA_D, PS, QR, TH1, TH2, TH3, TH4, TH5, TH6, TS, UMAX
from ..model.plant import disturbance_accel, rk4_substep
from ..model.scenarios import MAX_DELAY_SAMPLES

__all__ = [
    "LANES",
    "N_GAINS_MAX",
    "N_CSTATE",
    "N_METRICS",
    "N_TRACE",
    "R_P",
    "R_CS",
    "R_G",
    "R_FR",
    "R_NOISE",
    "R_UPEND",
    "N_WORK",
    "integrate_lanes",
    "measure_lane",
    "lane_gains",
    "parameter_tuple",
]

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
# row offsets lets LLVM prove the lanes independent and vectorise the lane loops.
# Plant rows (read and written by integrate_lanes): state, held u and x_c, true parameters.
R_X1, R_X2, R_X3, R_XD, R_VD, R_U, R_XC = range(7)
R_P = 7  # N_PARAMS rows
# Controller rows: memory, gains, this sample's reference and sensor noise.
R_CS = R_P + N_PARAMS  # N_CSTATE rows
R_G = R_CS + N_CSTATE  # N_GAINS_MAX rows
R_FR = R_G + N_GAINS_MAX  # 4 rows: F_r and its first three derivatives
R_NOISE = R_FR + 4  # 5 rows, channels as in Instances.noise
# Per-lane scalars: sensor set-up, loop timing and extra loop gain, previous valve input,
# law output, metrics; then the pending commands of the computation delay.
(
    R_QUANT,
    R_DELAY,
    R_LGAIN,
    R_UPREV,
    R_QL,
    R_PM,
    R_UCMD,
    R_AUX,
    R_SSE,
    R_PEAK,
    R_CHAT,
    R_NSAT,
    R_DIV,
    R_DIVK,
) = range(R_NOISE + 5, R_NOISE + 19)
R_UPEND = R_NOISE + 19  # MAX_DELAY_SAMPLES rows: commands computed 1, 2, … samples ago
N_WORK = R_UPEND + MAX_DELAY_SAMPLES


@_compiled("ehfls_tune.sim.lanes.integrate_lanes")
def integrate_lanes(W, n_sub, dt):
    """Advance every lane of the block by n_sub RK4 substeps of dt [s]."""
    L = LANES
    for _ in range(n_sub):
        for l in range(L):
            x1, x2, x3, xd, vd = rk4_substep(
                W[R_X1 * L + l],
                W[R_X2 * L + l],
                W[R_X3 * L + l],
                W[R_XD * L + l],
                W[R_VD * L + l],
                W[R_U * L + l],
                W[R_XC * L + l],
                dt,
                W[(R_P + KF) * L + l],
                W[(R_P + TH1) * L + l],
                W[(R_P + TH2) * L + l],
                W[(R_P + TH3) * L + l],
                W[(R_P + TH4) * L + l],
                W[(R_P + TH5) * L + l],
                W[(R_P + TH6) * L + l],
                W[(R_P + QR) * L + l],
                W[(R_P + UMAX) * L + l],
                W[(R_P + PS) * L + l],
                W[(R_P + DPR) * L + l],
                W[(R_P + OMEGA_D) * L + l],
            )
            W[R_X1 * L + l] = x1
            W[R_X2 * L + l] = x2
            W[R_X3 * L + l] = x3
            W[R_XD * L + l] = xd
            W[R_VD * L + l] = vd


@_compiled("ehfls_tune.sim.lanes.measure_lane", inline="always")
def measure_lane(W, l):
    """Measured signals of lane l (docs/model.md §2.3): F (quantised if the ADC step is > 0), P_L,
    ẋ_p, ẋ_d and ẍ_d, each plus its noise sample."""
    L = LANES
    adm = (
        disturbance_accel(W[R_XD * L + l], W[R_VD * L + l], W[R_XC * L + l], W[(R_P + OMEGA_D) * L + l])
        + W[(R_NOISE + 4) * L + l]
    )
    f_m = W[R_X1 * L + l] + W[R_NOISE * L + l]
    q = W[R_QUANT * L + l]
    # 16-bit ADC: computed for every lane and selected, so the lane loop stays
    # branch-free; the clip is written out because min()/max() of two lane values
    # are calls that only get inlined after LLVM has given up vectorising the loop.
    f_q = math.floor(f_m / q + 0.5) * q
    lo, hi = -q * 32768.0, q * 32767.0
    f_q = lo if lo > f_q else f_q  # == clip(f_q, lo, hi)
    f_q = hi if hi < f_q else f_q
    f_m = f_q if q > 0.0 else f_m
    p_m = W[R_X3 * L + l] + W[(R_NOISE + 1) * L + l]
    v_m = W[R_X2 * L + l] + W[(R_NOISE + 2) * L + l]
    vd_m = W[R_VD * L + l] + W[(R_NOISE + 3) * L + l]
    return f_m, p_m, v_m, vd_m, adm


@_compiled("ehfls_tune.sim.lanes.lane_gains", inline="always")
def lane_gains(W, l):
    """The engine gain vector of lane l (N_GAINS_MAX entries; a law reads its own)."""
    L = LANES
    return (
        W[R_G * L + l],
        W[(R_G + 1) * L + l],
        W[(R_G + 2) * L + l],
        W[(R_G + 3) * L + l],
        W[(R_G + 4) * L + l],
        W[(R_G + 5) * L + l],
        W[(R_G + 6) * L + l],
        W[(R_G + 7) * L + l],
        W[(R_G + 8) * L + l],
        W[(R_G + 9) * L + l],
        W[(R_G + 10) * L + l],
        W[(R_G + 11) * L + l],
    )


@_compiled("ehfls_tune.sim.lanes.parameter_tuple", inline="always")
def parameter_tuple(p):
    """The nominal parameter vector as a tuple (passed by value: no aliasing with W)."""
    return (
        p[KF],
        p[TH1],
        p[TH2],
        p[TH3],
        p[TH4],
        p[TH5],
        p[TH6],
        p[QR],
        p[UMAX],
        p[PS],
        p[DPR],
        p[OMEGA_D],
        p[TS],
    )
