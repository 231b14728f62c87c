/*
 * rasmc_ref.c -- hand-written C reference of the batched EHFLS simulator
 * (electro-hydraulic force loading system) closed with the RASMC controller
 * (robust adaptive sliding-mode control).
 *
 * BENCHMARK USE ONLY.  This file exists so that the throughput of the
 * project's numba engine can be compared with a plain, SIMD-friendly,
 * OpenMP-parallel C implementation of the same algorithm.  It is not part of
 * the ehfls_tune package and nothing in the package depends on it.
 *
 * Build (see build.py):
 *   gcc -O3 -march=native -fopenmp -ffp-contract=off -fno-math-errno \
 *       -shared -fPIC rasmc_ref.c -o librasmc_ref.so -lm
 * -ffp-contract=off forbids FMA contraction so that results match a non-FMA
 * (numpy / numba) implementation to rounding.  -fno-math-errno only lets
 * sqrt() become a single vector instruction; every sqrt argument here is
 * >= 0, so it changes no result.
 *
 * Layout: runs are processed in blocks of 8 or 16 runs (see LANES_*).
 * Inside a block every quantity is a struct-of-arrays row double[LANES],
 * and all arithmetic sits
 * in innermost loops over the lanes, which gcc auto-vectorises (check with
 * -fopt-info-vec).  Blocks are distributed over threads with
 * "omp parallel for schedule(dynamic)".  The computation is branch-free per
 * lane (divergence is handled with masks/selects), so all lanes of a block
 * always do the same work.
 *
 * Units: SI throughout -- force N, velocity m/s, pressure Pa, flow m^3/s,
 * valve command V (|u| <= umax = 10 V), time s.
 */
#include <math.h>
#include <stddef.h>

/*
 * Runs per SIMD block.  The block kernel is instantiated for two widths:
 * LANES_WIDE (16: four 256-bit vectors per lane loop, enough independent
 * work to hide the sqrt/div latency of the RK4 stages; best throughput) and
 * LANES_NARROW (8: less padding waste for tiny batches such as n = 1).
 * Arrays are sized for the wide kernel; the narrow one uses the first 8.
 */
#define LANES_WIDE 16
#define LANES_NARROW 8
#define LANES LANES_WIDE

/* ------------------------------------------------------------------ */
/* Plant parameters (nominal model == true plant for the benchmark).   */
/* ------------------------------------------------------------------ */
#define BETA_E 1e9               /* oil bulk modulus, Pa                  */
#define VT 3.8e-4                /* total actuator chamber volume, m^3    */
#define AP 1.88e-3               /* piston area, m^2                      */
#define MP 530.0                 /* piston + load mass, kg                */
#define BP 7000.0                /* viscous damping, N s/m                */
#define KF 1.9e7                 /* force sensor / load stiffness, N/m    */
#define UMAX 10.0                /* valve command limit, V                */
#define QR (38.0 / 60000.0)      /* rated flow (38 L/min), m^3/s          */
#define DPR 7e6                  /* rated valve pressure drop, Pa         */
#define CIP 6.9e-13              /* internal leakage coeff., m^3/(s Pa)   */
#define PS 9e6                   /* supply pressure, Pa                   */
#define TS 1e-3                  /* controller sample time, s             */
#define OMEGA_D 100.0            /* disturbance-cylinder bandwidth, rad/s */

/* Lumped parameters (evaluated in double, identically to Python). */
static const double th1 = AP / MP;                   /* m^2/kg           */
static const double th2 = BP / MP;                   /* 1/s               */
static const double th3 = 1.0 / MP;                  /* 1/kg              */
static const double th4 = 4.0 * BETA_E * AP / VT;    /* Pa/m              */
static const double th5 = 4.0 * BETA_E * CIP / VT;   /* 1/s               */
static const double th6 = 4.0 * BETA_E / VT;         /* Pa/m^3            */
static const double wd2 = OMEGA_D * OMEGA_D;         /* rad^2/s^2         */
static const double twd = 2.0 * OMEGA_D;             /* rad/s             */
static const double qk = QR / UMAX;                  /* m^3/(s V)         */
static const double pmin = 0.01 * PS;                /* Pa, u-inversion floor */

/* Branch-free helpers (compile to compares + blends). */
static inline double sgn(double x) /* sgn(0) = 0, sgn(NaN) = 0 */
{
    return (x > 0.0 ? 1.0 : 0.0) - (x < 0.0 ? 1.0 : 0.0);
}
static inline double pos_or(double x, double lo) /* x if x > lo else lo */
{
    return x > lo ? x : lo;
}

/*
 * 1 iff x1 is within the runaway limit (|x1| <= lim, false for NaN) and all
 * other states / adaptive estimates are finite.  z is exactly 0 iff every
 * term is finite (0*inf and 0*NaN are NaN); written this way, rather than as
 * a chain of fabs(.) <= DBL_MAX tests, gcc vectorises the control loop.
 */
static inline int state_ok(double x1, double x2, double x3, double xd,
                           double vd, double Y1, double Y2, double Y3,
                           double lim)
{
    const double z = 0.0 * x2 + 0.0 * x3 + 0.0 * xd + 0.0 * vd + 0.0 * Y1 +
                     0.0 * Y2 + 0.0 * Y3;
    return (fabs(x1) <= lim) & (z == 0.0);
}

/*
 * Right-hand side of the plant for one lane.
 * qu = (Qr/umax)*u [m^3/s], su = sgn(u), xck = disturbance command [m].
 */
#define PLANT_RHS(x1, x2, x3, xd, vd, d1, d2, d3, dd, dv)                   \
    do {                                                                     \
        double QL_ = qu * sqrt(pos_or(PS - su * (x3), 0.0) / DPR);           \
        d1 = KF * ((x2) + (vd));                       /* N/s     */         \
        d2 = th1 * (x3) - th2 * (x2) - th3 * (x1);     /* m/s^2   */         \
        d3 = -th4 * (x2) - th5 * (x3) + th6 * QL_;     /* Pa/s    */         \
        dd = (vd);                                     /* m/s     */         \
        dv = wd2 * (xck - (xd)) - twd * (vd);          /* m/s^2   */         \
    } while (0)

/*
 * Simulate one block of W <= LANES runs.  All arrays are per-lane rows.
 * g[9][LANES]: gains (h, beta, c1, c2, k1b, k2b, eps1, eps2, eps3).
 */
static inline __attribute__((always_inline)) void
sim_block_w(const int W, const double g[9][LANES], int N, const double *ref,
            const double *xcs, int n_sub, double lim,
            double *o_rmse, double *o_peak, double *o_chat,
            double *o_sat, double *o_div)
{
    const double *Fr_ = ref, *dFr_ = ref + N, *ddFr_ = ref + 2 * (size_t)N,
                 *dddFr_ = ref + 3 * (size_t)N;
    const double hs = TS / n_sub;  /* RK4 substep, s */
    const double hh = 0.5 * hs;
    const double h6 = hs / 6.0;
    /* input gain of sigma-dot, (N/s^3) / (m^3/s) */
    const double k0 = KF * th1 * th6;
    const double kap3c = KF * th1;

    /* plant state */
    double x1[LANES], x2[LANES], x3[LANES], xd[LANES], vd[LANES];
    /* adaptive estimates and controller memory */
    double Y1[LANES], Y2[LANES], Y3[LANES], up[LANES], u[LANES];
    /* per-lane controller constants */
    double a1[LANES], a0[LANES], kap1[LANES], kap2[LANES];
    double gy1[LANES], gy2[LANES], gy3[LANES];
    /* metrics; dead = diverged mask (0/1) */
    double se[LANES], pk[LANES], ch[LANES], sat[LANES], dead[LANES];

    const double x1_0 = Fr_[0], x3_0 = Fr_[0] / AP; /* initial state */

#pragma omp simd
    for (int l = 0; l < W; l++) {
        const double c1 = g[2][l], c2 = g[3][l], k1b = g[4][l], k2b = g[5][l];
        a1[l] = c1 + c2 + k2b;
        a0[l] = k1b + k2b * c1 + c1 * c2;
        kap1[l] = a0[l] - KF * th3;
        kap2[l] = KF * (a1[l] - th2);
        gy1[l] = TS * g[6][l] * kap1[l];
        gy2[l] = TS * g[7][l] * kap2[l];
        gy3[l] = TS * g[8][l] * kap3c;
        x1[l] = x1_0; x2[l] = 0.0; x3[l] = x3_0; xd[l] = 0.0; vd[l] = 0.0;
        Y1[l] = 0.0; Y2[l] = 0.0; Y3[l] = 0.0; up[l] = 0.0; u[l] = 0.0;
        se[l] = 0.0; pk[l] = 0.0; ch[l] = 0.0; sat[l] = 0.0; dead[l] = 0.0;
    }

    for (int k = 0; k < N; k++) {
        const double Fr = Fr_[k], dFr = dFr_[k], ddFr = ddFr_[k],
                     dddFr = dddFr_[k], xck = xcs[k];
        const int chat_on = (k >= 1); /* chatter counts from k = 1 */

        /* ---- divergence check, metrics and RASMC control law ---- */
#pragma omp simd
        for (int l = 0; l < W; l++) {
            /* non-finite or runaway state -> dead (sticky) */
            const int alive = state_ok(x1[l], x2[l], x3[l], xd[l], vd[l],
                                       Y1[l], Y2[l], Y3[l], lim) &
                              (dead[l] == 0.0);
            dead[l] = alive ? 0.0 : 1.0;
            /* dead lanes are held at the initial state with u = 0 */
            double X1 = alive ? x1[l] : x1_0;
            double X2 = alive ? x2[l] : 0.0;
            double X3 = alive ? x3[l] : x3_0;
            double XD = alive ? xd[l] : 0.0;
            double VD = alive ? vd[l] : 0.0;
            double y1 = alive ? Y1[l] : 0.0;
            double y2 = alive ? Y2[l] : 0.0;
            double y3 = alive ? Y3[l] : 0.0;
            x1[l] = X1; x2[l] = X2; x3[l] = X3; xd[l] = XD; vd[l] = VD;

            /* tracking metrics (N) */
            double e = Fr - X1, ae = fabs(e);
            se[l] += alive ? e * e : 0.0;
            pk[l] = (alive && ae > pk[l]) ? ae : pk[l];

            /* RASMC */
            double a = th1 * X3 - th2 * X2 - th3 * X1;  /* piston acc., m/s^2 */
            double add = wd2 * (xck - XD) - twd * VD;   /* dist. acc., m/s^2 */
            double e1 = X1 - Fr;                              /* N      */
            double e1d = KF * (X2 + VD) - dFr;                /* N/s    */
            double e1dd = KF * (a + add) - ddFr;              /* N/s^2  */
            double sigma = e1dd + a1[l] * e1d + a0[l] * e1;   /* N/s^2  */
            double f = KF * (th1 * (-th4 * X2 - th5 * X3) - th2 * a -
                             th3 * KF * (X2 + VD)) -
                       dddFr + a1[l] * e1dd + a0[l] * e1d;    /* N/s^3  */
            double ssg = sgn(sigma);
            /* commanded load flow, m^3/s */
            double QLc = (-g[0][l] * (sigma + g[1][l] * ssg) - f -
                          (kap1[l] * y1 + kap2[l] * y2 + kap3c * y3)) / k0;
            Y1[l] = y1 + gy1[l] * sigma;
            Y2[l] = y2 + gy2[l] * sigma;
            Y3[l] = y3 + gy3[l] * sigma;
            /* invert the valve flow equation (V) */
            double den = QR * sqrt(pos_or(PS - sgn(QLc) * X3, pmin) / DPR);
            double ucmd = UMAX * QLc / den;
            sat[l] += (alive && fabs(ucmd) >= UMAX) ? 1.0 : 0.0;
            double uu = ucmd > UMAX ? UMAX : (ucmd < -UMAX ? -UMAX : ucmd);
            uu = alive ? uu : 0.0;
            double du = uu - up[l];
            ch[l] += (alive && chat_on) ? du * du : 0.0; /* V^2 */
            up[l] = uu;
            u[l] = uu;
        }

        /* ---- plant: n_sub classic RK4 substeps, u and xc held ---- */
        for (int s = 0; s < n_sub; s++) {
#pragma omp simd
            for (int l = 0; l < W; l++) {
                const double qu = qk * u[l], su = sgn(u[l]);
                double X1 = x1[l], X2 = x2[l], X3 = x3[l];
                double XD = xd[l], VD = vd[l];
                double k1a, k1b_, k1c, k1d, k1e;
                double k2a, k2b_, k2c, k2d, k2e;
                double k3a, k3b_, k3c, k3d, k3e;
                double k4a, k4b_, k4c, k4d, k4e;
                PLANT_RHS(X1, X2, X3, XD, VD, k1a, k1b_, k1c, k1d, k1e);
                PLANT_RHS(X1 + hh * k1a, X2 + hh * k1b_, X3 + hh * k1c,
                          XD + hh * k1d, VD + hh * k1e,
                          k2a, k2b_, k2c, k2d, k2e);
                PLANT_RHS(X1 + hh * k2a, X2 + hh * k2b_, X3 + hh * k2c,
                          XD + hh * k2d, VD + hh * k2e,
                          k3a, k3b_, k3c, k3d, k3e);
                PLANT_RHS(X1 + hs * k3a, X2 + hs * k3b_, X3 + hs * k3c,
                          XD + hs * k3d, VD + hs * k3e,
                          k4a, k4b_, k4c, k4d, k4e);
                x1[l] = X1 + h6 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
                x2[l] = X2 + h6 * (k1b_ + 2.0 * k2b_ + 2.0 * k3b_ + k4b_);
                x3[l] = X3 + h6 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c);
                xd[l] = XD + h6 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
                vd[l] = VD + h6 * (k1e + 2.0 * k2e + 2.0 * k3e + k4e);
            }
        }
    }

    /* final state at t_N also counts for the diverged flag */
    for (int l = 0; l < W; l++) {
        const int ok = state_ok(x1[l], x2[l], x3[l], xd[l], vd[l],
                                Y1[l], Y2[l], Y3[l], lim);
        o_rmse[l] = sqrt(se[l] / N);
        o_peak[l] = pk[l];
        o_chat[l] = ch[l];
        o_sat[l] = sat[l] / N;
        o_div[l] = (ok & (dead[l] == 0.0)) ? 0.0 : 1.0;
    }
}

/* Concrete kernels: W is a compile-time constant after inlining. */
static void sim_block_wide(const double g[9][LANES], int N, const double *ref,
                           const double *xcs, int n_sub, double lim,
                           double *r, double *p, double *c, double *sa,
                           double *d)
{
    sim_block_w(LANES_WIDE, g, N, ref, xcs, n_sub, lim, r, p, c, sa, d);
}
static void sim_block_narrow(const double g[9][LANES], int N, const double *ref,
                             const double *xcs, int n_sub, double lim,
                             double *r, double *p, double *c, double *sa,
                             double *d)
{
    sim_block_w(LANES_NARROW, g, N, ref, xcs, n_sub, lim, r, p, c, sa, d);
}

/*
 * Exported entry point.
 *   gains : n_runs x 9, row-major (h, beta, c1, c2, k1b, k2b, eps1, eps2, eps3)
 *   ref   : 4 x N, row-major:
 *           F_r [N], dF_r [N/s], ddF_r [N/s^2], dddF_r [N/s^3]
 *   xc    : N, disturbance-cylinder position command at the sample instants [m]
 *   out_* : n_runs each; out_div is 0.0 / 1.0
 * Returns 0 on success, -1 on bad arguments.
 */
int rasmc_ref_run(int n_runs, const double *gains, int N, const double *ref,
                  const double *xc, int n_sub, int n_threads,
                  double *out_rmse, double *out_peak, double *out_chatter,
                  double *out_satfrac, double *out_diverged)
{
    if (n_runs < 0 || N < 1 || n_sub < 1 || !gains || !ref || !xc)
        return -1;
    if (n_runs == 0)
        return 0;
    if (n_threads < 1)
        n_threads = 1;

    double maxF = 0.0;
    for (int k = 0; k < N; k++)
        maxF = fabs(ref[k]) > maxF ? fabs(ref[k]) : maxF;
    const double lim = 10.0 * maxF; /* runaway-force threshold, N */

    /* wide blocks once every thread gets at least one full wide block */
    const int W =
        (n_runs >= LANES_WIDE * n_threads) ? LANES_WIDE : LANES_NARROW;
    const int n_blocks = (n_runs + W - 1) / W;

#pragma omp parallel for schedule(dynamic) num_threads(n_threads)
    for (int b = 0; b < n_blocks; b++) {
        double g[9][LANES];
        double r[LANES], p[LANES], c[LANES], s[LANES], d[LANES];
        const int base = b * W;
        /* transpose gains into lane rows; pad a partial block with the
         * last run (padding lanes are computed and discarded) */
        for (int l = 0; l < W; l++) {
            int i = base + l < n_runs ? base + l : n_runs - 1;
            for (int j = 0; j < 9; j++)
                g[j][l] = gains[(size_t)i * 9 + j];
        }
        if (W == LANES_WIDE)
            sim_block_wide((const double(*)[LANES])g, N, ref, xc, n_sub, lim,
                           r, p, c, s, d);
        else
            sim_block_narrow((const double(*)[LANES])g, N, ref, xc, n_sub,
                             lim, r, p, c, s, d);
        for (int l = 0; l < W && base + l < n_runs; l++) {
            out_rmse[base + l] = r[l];
            out_peak[base + l] = p[l];
            out_chatter[base + l] = c[l];
            out_satfrac[base + l] = s[l];
            out_diverged[base + l] = d[l];
        }
    }
    return 0;
}

/* Lane-block widths (narrow, wide), so Python can report the layout. */
int rasmc_ref_lanes(int wide) { return wide ? LANES_WIDE : LANES_NARROW; }
