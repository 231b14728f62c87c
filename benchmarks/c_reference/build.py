"""Build and call the hand-written C reference simulator (benchmarks only).

``build()`` compiles ``rasmc_ref.c`` into a shared library under
``~/.cache/ehfls_tune/c_reference/`` (only when the source or the flags are
newer than the cached library), ``run()`` calls it through ctypes, and
``run_numpy()`` is a pure-numpy transcription of the same algorithm
(vectorised over runs, Python loop over time) used to cross-check the C code.

All quantities are SI: force N, velocity m/s, pressure Pa, flow m^3/s,
valve command V, time s.

Run ``python -m benchmarks.c_reference.build`` (from the project root) for the
C-vs-numpy cross-check and a throughput table.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import pathlib
import shutil
import subprocess
import time

import numpy as np

__all__ = ["build", "run", "run_numpy", "sine_step_scenario", "random_gains", "validation_gains"]

SRC = pathlib.Path(__file__).with_name("rasmc_ref.c")
CACHE_DIR = pathlib.Path.home() / ".cache" / "ehfls_tune" / "c_reference"
# -ffp-contract=off: no FMA contraction, so results match numpy/numba to
# rounding.  -fno-math-errno: lets sqrt() vectorise; every argument is >= 0.
CFLAGS = ["-O3", "-march=native", "-fopenmp", "-ffp-contract=off", "-fno-math-errno", "-shared", "-fPIC"]

# ---------------------------------------------------------------------------
# Model constants (must equal the #defines in rasmc_ref.c)
# ---------------------------------------------------------------------------
BETA_E = 1e9  # Pa
VT = 3.8e-4  # m^3
AP = 1.88e-3  # m^2
MP = 530.0  # kg
BP = 7000.0  # N s/m
KF = 1.9e7  # N/m
UMAX = 10.0  # V
QR = 38.0 / 60000.0  # m^3/s
DPR = 7e6  # Pa
CIP = 6.9e-13  # m^3/(s Pa)
PS = 9e6  # Pa
TS = 1e-3  # s
OMEGA_D = 100.0  # rad/s

TH1 = AP / MP
TH2 = BP / MP
TH3 = 1.0 / MP
TH4 = 4.0 * BETA_E * AP / VT
TH5 = 4.0 * BETA_E * CIP / VT
TH6 = 4.0 * BETA_E / VT
WD2 = OMEGA_D * OMEGA_D
TWD = 2.0 * OMEGA_D
QK = QR / UMAX
PMIN = 0.01 * PS
DBL_MAX = np.finfo(np.float64).max

_LIB: ctypes.CDLL | None = None


# ---------------------------------------------------------------------------
# Build
# ---------------------------------------------------------------------------
def _lib_path() -> pathlib.Path:
    # The flags are part of the name so changing them forces a rebuild.
    tag = hashlib.sha1(" ".join(CFLAGS).encode()).hexdigest()[:10]
    return CACHE_DIR / f"librasmc_ref_{tag}.so"


def build() -> pathlib.Path:
    """Compile rasmc_ref.c if the cached library is missing or older."""
    out = _lib_path()
    if out.exists() and out.stat().st_mtime >= SRC.stat().st_mtime:
        return out
    gcc = shutil.which(os.environ.get("CC", "gcc"))
    if gcc is None:
        raise RuntimeError(
            "benchmarks.c_reference: no C compiler found ('gcc' not on PATH, "
            "or $CC not found). Install gcc (with OpenMP) to build the C "
            "reference simulator."
        )
    CACHE_DIR.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(f".{os.getpid()}.tmp")
    cmd = [gcc, *CFLAGS, str(SRC), "-o", str(tmp), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(
            "benchmarks.c_reference: compilation failed:\n" + " ".join(cmd) + "\n" + proc.stderr
        )
    os.replace(tmp, out)  # atomic, safe against concurrent builds
    return out


def _load() -> ctypes.CDLL:
    global _LIB
    if _LIB is None:
        lib = ctypes.CDLL(str(build()))
        dp = ctypes.POINTER(ctypes.c_double)
        ci = ctypes.c_int
        lib.rasmc_ref_run.restype = ci
        lib.rasmc_ref_run.argtypes = [ci, dp, ci, dp, dp, ci, ci, dp, dp, dp, dp, dp]
        lib.rasmc_ref_lanes.restype = ci
        lib.rasmc_ref_lanes.argtypes = [ci]
        _LIB = lib
    return _LIB


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _check_inputs(gains, ref, xc):
    gains = np.ascontiguousarray(np.atleast_2d(gains), dtype=np.float64)
    ref = np.ascontiguousarray(ref, dtype=np.float64)
    xc = np.ascontiguousarray(xc, dtype=np.float64)
    if gains.ndim != 2 or gains.shape[1] != 9:
        raise ValueError(f"gains must be (n, 9), got {gains.shape}")
    if ref.ndim != 2 or ref.shape[0] != 4:
        raise ValueError(f"ref must be (4, N), got {ref.shape}")
    if xc.shape != (ref.shape[1],):
        raise ValueError(f"xc must be ({ref.shape[1]},), got {xc.shape}")
    return gains, ref, xc


# ---------------------------------------------------------------------------
# C entry point
# ---------------------------------------------------------------------------
def run(
    gains: np.ndarray, ref: np.ndarray, xc: np.ndarray, n_sub: int = 10, n_threads: int = 2
) -> dict[str, np.ndarray]:
    """Simulate every gain set with the C reference.

    gains: (n, 9) = (h, beta, c1, c2, k1b, k2b, eps1, eps2, eps3)
    ref:   (4, N) = F_r [N], dF_r [N/s], ddF_r [N/s^2], dddF_r [N/s^3]
           at the sample instants t_k = k*Ts
    xc:    (N,) disturbance-cylinder position command [m]
    Returns dict of (n,) arrays: rmse [N], peak [N], chatter [V^2],
    satfrac [-], diverged (bool).
    """
    gains, ref, xc = _check_inputs(gains, ref, xc)
    lib = _load()
    n, N = gains.shape[0], ref.shape[1]
    out = {k: np.empty(n) for k in ("rmse", "peak", "chatter", "satfrac", "diverged")}
    rc = lib.rasmc_ref_run(
        n,
        _ptr(gains),
        N,
        _ptr(ref),
        _ptr(xc),
        int(n_sub),
        int(n_threads),
        _ptr(out["rmse"]),
        _ptr(out["peak"]),
        _ptr(out["chatter"]),
        _ptr(out["satfrac"]),
        _ptr(out["diverged"]),
    )
    if rc != 0:
        raise ValueError(f"rasmc_ref_run rejected its arguments (rc={rc})")
    out["diverged"] = out["diverged"] != 0.0
    return out


# ---------------------------------------------------------------------------
# Pure-numpy transcription (same operation order as the C code)
# ---------------------------------------------------------------------------
def _sgn(x):
    """sgn with sgn(0) = sgn(NaN) = 0, like the C helper."""
    return (x > 0.0).astype(np.float64) - (x < 0.0)


def _rhs(x1, x2, x3, xd, vd, qu, su, xck):
    QL = qu * np.sqrt(np.where(PS - su * x3 > 0.0, PS - su * x3, 0.0) / DPR)
    d1 = KF * (x2 + vd)
    d2 = TH1 * x3 - TH2 * x2 - TH3 * x1
    d3 = -TH4 * x2 - TH5 * x3 + TH6 * QL
    dd = vd
    dv = WD2 * (xck - xd) - TWD * vd
    return d1, d2, d3, dd, dv


def _finite_ok(x1, x2, x3, xd, vd, Y1, Y2, Y3, lim):
    ok = np.abs(x1) <= lim
    for v in (x2, x3, xd, vd, Y1, Y2, Y3):
        ok &= np.abs(v) <= DBL_MAX
    return ok


def run_numpy(gains: np.ndarray, ref: np.ndarray, xc: np.ndarray, n_sub: int = 10) -> dict[str, np.ndarray]:
    """Same algorithm and outputs as :func:`run`, in numpy (for checking)."""
    gains, ref, xc = _check_inputs(gains, ref, xc)
    with np.errstate(all="ignore"):  # overflow/NaN are legitimate here
        return _run_numpy(gains, ref, xc, n_sub)


def _run_numpy(gains, ref, xc, n_sub):
    n, N = gains.shape[0], ref.shape[1]
    h, beta, c1, c2, k1b, k2b, eps1, eps2, eps3 = gains.T.copy()
    a1 = c1 + c2 + k2b
    a0 = k1b + k2b * c1 + c1 * c2
    kap1 = a0 - KF * TH3
    kap2 = KF * (a1 - TH2)
    kap3 = KF * TH1
    gy1 = TS * eps1 * kap1
    gy2 = TS * eps2 * kap2
    gy3 = TS * eps3 * kap3
    k0 = KF * TH1 * TH6
    hs = TS / n_sub
    hh = 0.5 * hs
    h6 = hs / 6.0
    lim = 10.0 * np.max(np.abs(ref[0]))

    x1_0, x3_0 = ref[0, 0], ref[0, 0] / AP
    x1 = np.full(n, x1_0)
    x2 = np.zeros(n)
    x3 = np.full(n, x3_0)
    xd = np.zeros(n)
    vd = np.zeros(n)
    Y1 = np.zeros(n)
    Y2 = np.zeros(n)
    Y3 = np.zeros(n)
    up = np.zeros(n)
    se = np.zeros(n)
    pk = np.zeros(n)
    ch = np.zeros(n)
    sat = np.zeros(n)
    dead = np.zeros(n, dtype=bool)

    for k in range(N):
        Fr, dFr, ddFr, dddFr = ref[:, k]
        xck = xc[k]
        dead |= ~_finite_ok(x1, x2, x3, xd, vd, Y1, Y2, Y3, lim)
        alive = ~dead
        x1 = np.where(alive, x1, x1_0)
        x2 = np.where(alive, x2, 0.0)
        x3 = np.where(alive, x3, x3_0)
        xd = np.where(alive, xd, 0.0)
        vd = np.where(alive, vd, 0.0)
        Y1 = np.where(alive, Y1, 0.0)
        Y2 = np.where(alive, Y2, 0.0)
        Y3 = np.where(alive, Y3, 0.0)

        e = Fr - x1
        ae = np.abs(e)
        se += np.where(alive, e * e, 0.0)
        pk = np.where(alive & (ae > pk), ae, pk)

        a = TH1 * x3 - TH2 * x2 - TH3 * x1
        add = WD2 * (xck - xd) - TWD * vd
        e1 = x1 - Fr
        e1d = KF * (x2 + vd) - dFr
        e1dd = KF * (a + add) - ddFr
        sigma = e1dd + a1 * e1d + a0 * e1
        f = (
            KF * (TH1 * (-TH4 * x2 - TH5 * x3) - TH2 * a - TH3 * KF * (x2 + vd))
            - dddFr
            + a1 * e1dd
            + a0 * e1d
        )
        QLc = (-h * (sigma + beta * _sgn(sigma)) - f - (kap1 * Y1 + kap2 * Y2 + kap3 * Y3)) / k0
        Y1 = Y1 + gy1 * sigma
        Y2 = Y2 + gy2 * sigma
        Y3 = Y3 + gy3 * sigma
        p = PS - _sgn(QLc) * x3
        den = QR * np.sqrt(np.where(p > PMIN, p, PMIN) / DPR)
        ucmd = UMAX * QLc / den
        sat += alive & (np.abs(ucmd) >= UMAX)
        u = np.where(ucmd > UMAX, UMAX, np.where(ucmd < -UMAX, -UMAX, ucmd))
        u = np.where(alive, u, 0.0)
        if k >= 1:
            du = u - up
            ch += np.where(alive, du * du, 0.0)
        up = u

        qu = QK * u
        su = _sgn(u)
        for _ in range(n_sub):
            k1 = _rhs(x1, x2, x3, xd, vd, qu, su, xck)
            k2 = _rhs(
                x1 + hh * k1[0],
                x2 + hh * k1[1],
                x3 + hh * k1[2],
                xd + hh * k1[3],
                vd + hh * k1[4],
                qu,
                su,
                xck,
            )
            k3 = _rhs(
                x1 + hh * k2[0],
                x2 + hh * k2[1],
                x3 + hh * k2[2],
                xd + hh * k2[3],
                vd + hh * k2[4],
                qu,
                su,
                xck,
            )
            k4 = _rhs(
                x1 + hs * k3[0],
                x2 + hs * k3[1],
                x3 + hs * k3[2],
                xd + hs * k3[3],
                vd + hs * k3[4],
                qu,
                su,
                xck,
            )
            x1, x2, x3, xd, vd = (
                x + h6 * (a_ + 2.0 * b_ + 2.0 * c_ + d_)
                for x, a_, b_, c_, d_ in zip((x1, x2, x3, xd, vd), k1, k2, k3, k4)
            )

    ok = _finite_ok(x1, x2, x3, xd, vd, Y1, Y2, Y3, lim)
    return {"rmse": np.sqrt(se / N), "peak": pk, "chatter": ch, "satfrac": sat / N, "diverged": dead | ~ok}


# ---------------------------------------------------------------------------
# Benchmark scenario and self-check
# ---------------------------------------------------------------------------
def sine_step_scenario(N: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """Reference 'sine' (5000 + 5000 sin(2 pi 2 t) N, analytic derivatives)
    and disturbance 'step' (xc = 0.5 mm square wave at 2 Hz)."""
    t = np.arange(N) * TS
    w = 2.0 * np.pi * 2.0
    ref = np.stack(
        [
            5000.0 + 5000.0 * np.sin(w * t),
            5000.0 * w * np.cos(w * t),
            -5000.0 * w**2 * np.sin(w * t),
            -5000.0 * w**3 * np.cos(w * t),
        ]
    )
    xc = 0.5e-3 * (1.0 + np.sign(np.sin(w * t))) / 2.0
    return ref, xc


def random_gains(n: int, rng: np.random.Generator) -> np.ndarray:
    """Log-uniform gains: h [1,1e3], beta [1,1e4], c1,c2,k1b,k2b [10,1e4],
    eps_i [1e-12,1e-6]."""
    lo = np.log10([1, 1, 10, 10, 10, 10, 1e-12, 1e-12, 1e-12])
    hi = np.log10([1e3, 1e4, 1e4, 1e4, 1e4, 1e4, 1e-6, 1e-6, 1e-6])
    return 10.0 ** rng.uniform(lo, hi, size=(n, 9))


def validation_gains(rng: np.random.Generator) -> np.ndarray:
    """16 gain sets: 12 drawn from :func:`random_gains` plus 4 whose eps_i are
    pushed far out of range (1e288 .. 1e292) so that the adaptive estimates
    overflow and the run diverges part-way.  In-range gains never diverge in
    this scenario: u is clipped to +-umax and the nominal plant is stable, so
    out-of-range adaptation rates are the way to exercise the divergence
    path (mask, reset, frozen metrics)."""
    g = random_gains(16, rng)
    g[12:, 6:9] = np.array([6e288, 1e289, 1e290, 1e292])[:, None]
    return g


def _best_time(fn, reps: int) -> float:
    """Best wall time of ``reps`` calls (the VM is shared and noisy)."""
    best = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _main() -> None:
    ref, xc = sine_step_scenario(2000)
    rng = np.random.default_rng(12345)
    g = validation_gains(rng)
    lib = _load()
    print(f"library: {build()}  (lane blocks: {lib.rasmc_ref_lanes(0)} / {lib.rasmc_ref_lanes(1)} doubles)")

    rc, rn = run(g, ref, xc), run_numpy(g, ref, xc)
    print("\nC vs numpy, 16 gain sets (12-15: eps forced out of range):")
    print(
        f"{'i':>2} {'rmse_C [N]':>14} {'rmse_np [N]':>14} {'rel':>8} "
        f"{'peak_C [N]':>11} {'chatter':>9} {'satfrac':>7} div"
    )
    for i in range(len(g)):
        rel = abs(rc["rmse"][i] - rn["rmse"][i]) / max(abs(rn["rmse"][i]), 1e-300)
        print(
            f"{i:2d} {rc['rmse'][i]:14.6f} {rn['rmse'][i]:14.6f} {rel:8.1e} "
            f"{rc['peak'][i]:11.3f} {rc['chatter'][i]:9.3g} "
            f"{rc['satfrac'][i]:7.4f} {int(rc['diverged'][i])}"
        )
    worst = 0.0
    for key in ("rmse", "peak", "chatter", "satfrac"):
        d = np.abs(rc[key] - rn[key]) / np.maximum(np.abs(rn[key]), 1e-300)
        worst = max(worst, d.max())
        print(f"max rel diff {key:8s}: {d.max():.2e}")
    same_div = bool(np.all(rc["diverged"] == rn["diverged"]))
    print(f"diverged flags equal: {same_div} ({int(rc['diverged'].sum())}/16 diverged)")
    ok = worst <= 1e-9 and same_div
    print("CROSS-CHECK", "PASS" if ok else "FAIL", "(tolerance 1e-9 relative)")

    T_sim = ref.shape[1] * TS
    print(f"\nThroughput = n_runs * {T_sim:g} s / wall s, 2 threads (best of repeats, after warm-up):")
    big = random_gains(8192, rng)
    run(big[:64], ref, xc)  # warm-up (library load, thread pool)
    for n in (1, 64, 1024, 8192):
        reps = 3 if n >= 1024 else 10
        dt = _best_time(lambda: run(big[:n], ref, xc, n_threads=2), reps)  # noqa: B023 - called at once
        print(f"  C     batch {n:5d}: {n * T_sim / dt:10.4g} sim-s/s ({dt * 1e3:9.2f} ms per batch)")
    dt = _best_time(lambda: run_numpy(big[:1024], ref, xc), 1)
    print(f"  numpy batch  1024: {1024 * T_sim / dt:10.4g} sim-s/s ({dt * 1e3:9.2f} ms per batch)")
    if not ok:
        raise SystemExit(1)


if __name__ == "__main__":
    _main()
