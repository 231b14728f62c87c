"""Gradient-based tuning: CasADi + IPOPT through a smoothed rollout of the same model.

The rollout is built from the registered equation functions themselves, re-bound to
CasADi symbols by :func:`ehfls_tune.model.symbolic.symbolic` (no second copy of the
equations).  Non-smooth primitives get documented surrogates whose widths the study sets
(``optimizer.smoothing``): sgn(x) → tanh(x/w) with a width per call site (valve input,
commanded flow, sliding variable σ / z3), |x| → x·tanh(x/w).  Saturation, √max(·, 0) and
the flow floor stay as CasADi ``fmin``/``fmax`` (Lipschitz; their one-sided derivatives are
finite, which is all IPOPT needs).  One sample (law + ZOH + n_sub RK4 substeps) is one
CasADi function; ``Function.mapaccum`` chains it over the samples, so the graph stays
compact for thousands of samples, and every scenario instance is one call of it.

Sensors and timing: noise and each instance's computation delay (``Instances.delay``, 0…4
samples; the engine's own :func:`~ehfls_tune.sim.sample.delay_line`, one step function per
delay in the study) are reproduced; the 16-bit quantisation is not (it has zero derivative almost everywhere) — the exact re-scoring
includes it.

:func:`refine_ipopt` minimises the smoothed objective from an incumbent with the study's
stability requirements in the NLP (:mod:`.stability_nlp`) and keeps only what the exact
simulator and certificate confirm.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np

from ...control.command import valve_command
from ...model.parameters import OMEGA_D, TH1, TH3, TS, UMAX
from ...model.plant import disturbance_accel
from ...model.scenarios import MAX_DELAY_SAMPLES
from ...model.symbolic import symbolic
from ...sim.sample import delay_line, initial_plant_state, plant_substeps
from ..problem.tuning_problem import TuningProblem

__all__ = [
    "DEFAULT_WIDTHS",
    "N_STATE",
    "LocalResult",
    "SmoothedRollout",
    "BACKOFF_SHARES",
    "N_ITERATE_CANDIDATES",
    "IPOPT_WARM",
    "refine_ipopt",
]

#: default smoothing widths of the plant, per calling function (units of the primitive's
#: argument); each controller adds its own (``Controller.smoothing``, e.g. σ [N/s²] in rasmc_law)
DEFAULT_WIDTHS = {
    "valve_flow": 1e-3,  # valve input [V]
    "flow_to_voltage": 1e-8,
}  # commanded flow [m³/s]

#: x1, x2, x3, xd, vd, memory0..2, u_prev, the MAX_DELAY_SAMPLES pending commands
N_STATE = 9 + MAX_DELAY_SAMPLES


@dataclass
class LocalResult:
    """One local refinement: start and end gains, smoothed and exact objectives."""

    start_trial: int | None
    start_gains: dict
    end_gains: dict
    smoothed_start: float
    smoothed_end: float
    exact_start: float
    exact_end: float
    iterations: int
    first_order_optimality: float | None
    status: str
    wall_s: float
    worse_than_start: bool
    feasible_end: bool = True
    feasible_start: bool = True
    #: t of the returned point start + t·(IPOPT's end − start) (1: IPOPT's end; 0: the
    #: start); None: an earlier IPOPT iterate that met the NLP's constraints
    backoff_share: float | None = 1.0
    exact_ipopt_end: float | None = None  # exact objective at IPOPT's own end
    feasible_ipopt_end: bool | None = None  # IPOPT's own end feasible (exact simulator and certificate)
    certificate_in_nlp: bool = False
    certificate_passes: int = 0  # batched certificate + margin passes (values and Jacobians)
    ipopt_gains: dict | None = None  # IPOPT's own end (before the back-off)

    def as_row(self) -> dict:
        d = {"method": "ipopt", **asdict(self)}
        for k in ("start_gains", "end_gains", "ipopt_gains"):
            d.update({f"{k[:-6]}_{n}": v for n, v in (d.pop(k) or {}).items()})
        return d


class SmoothedRollout:
    """Smoothed rollout of a tuning problem's scenarios as CasADi functions of the gains."""

    def __init__(self, problem: TuningProblem, widths: dict | None = None):
        self.problem = problem
        spec = problem.controller
        self.widths = {**DEFAULT_WIDTHS, **spec.smoothing, **(widths or {})}
        self.controller = spec
        self.n_gains = len(spec.gains)
        tail = spec.vector(spec.resolve(None, dict.fromkeys(spec.gain_names, 1.0)), problem.options)[
            self.n_gains :
        ]
        self.option_values = [float(v) for v in tail]
        self.nominal = problem.nominal.vector()
        self.inst = problem.instances
        self.n_samples = self.inst.n_samples
        #: one rollout per computation delay [samples] of the study's instances
        self._rolls = {
            k: self._build_step(problem.spec.n_sub, k).mapaccum("rollout", self.n_samples)
            for k in sorted({int(d) for d in self.inst.delay})
        }

    # ---------------------------------------------------------------- one sample
    def _build_step(self, n_sub: int, delay: int) -> ca.Function:
        """One sample with ``delay`` samples of computation delay as a CasADi function."""
        w = self.widths
        acc = symbolic(disturbance_accel, w)
        x = ca.SX.sym("x", N_STATE)
        inp = ca.SX.sym("inp", 10)  # fr, dfr, ddfr, dddfr, xc, noise F, P, v, vd, ad
        g = ca.SX.sym("g", self.n_gains)
        p = ca.SX.sym("p", len(self.nominal))
        gain = ca.SX.sym("loop_gain")  # the instance's extra loop gain (1: x·1 = x exactly)
        nm = self.nominal
        x1, x2, x3, xd, vd, c0, c1, c2, uprev = [x[i] for i in range(9)]
        pending = [x[i] for i in range(9, N_STATE)]
        fr, dfr, ddfr, dddfr, xc = [inp[i] for i in range(5)]
        ad_m = acc(xd, vd, xc, p[OMEGA_D]) + inp[9]
        f_m, p_m, v_m, vd_m = x1 + inp[5], x3 + inp[6], x2 + inp[7], vd + inp[8]
        G = [g[i] for i in range(self.n_gains)] + self.option_values
        ucmd, mem = valve_command(
            self.controller,
            lambda f: symbolic(f, w),
            f_m,
            v_m,
            p_m,
            vd_m,
            ad_m,
            (fr, dfr, ddfr, dddfr),
            (c0, c1, c2),
            G,
            nm,
        )
        umax = nm[UMAX]
        u_now = ca.fmin(ca.fmax(ucmd * gain, -umax), umax)
        u, *pending_next = delay_line.py_func(u_now, *pending, delay)
        e = fr - x1
        s = symbolic(plant_substeps, w)(x1, x2, x3, xd, vd, u, xc, n_sub, nm[TS] / n_sub, p)
        x_next = ca.vertcat(*s, *mem, u, *pending_next)
        y = ca.vertcat(e * e, (u - uprev) ** 2)
        return ca.Function("sample", [x, inp, g, p, gain], [x_next, y])

    # ---------------------------------------------------------------- rollouts
    def initial_state(self, j: int) -> np.ndarray:
        i = self.inst
        x0 = np.zeros(N_STATE)
        x0[:5] = initial_plant_state.py_func(
            i.reference[j, 0, 0], i.true_params[j, TH1], i.true_params[j, TH3]
        )
        x0[5:8] = self.controller.initial_memory.py_func(self.nominal)
        return x0

    def inputs(self, j: int) -> np.ndarray:
        i = self.inst
        return np.vstack([i.reference[j], i.disturbance[j][None, :], i.noise[j]])

    def trajectory(self, j: int, g):
        """States after each sample (N_STATE × N) and per-sample costs (2 × N) of instance j."""
        return self._rolls[int(self.inst.delay[j])](
            self.initial_state(j), self.inputs(j), g, self.inst.true_params[j], float(self.inst.loop_gain[j])
        )

    def metrics(self, g: ca.MX | ca.SX | np.ndarray):
        """(rmse per instance, chattering per instance) as CasADi expressions of g."""
        rmse, chat = [], []
        for j in range(len(self.inst.labels)):
            _, Y = self.trajectory(j, g)
            rmse.append(ca.sqrt(ca.sum2(Y[0, :]) / self.n_samples + 1e-12))
            chat.append(ca.sum2(Y[1, 1:]))
        return rmse, chat

    def evaluate(self, gains: dict) -> dict:
        """Numeric smoothed metrics of a complete gain dict."""
        gains = self.problem.controller.resolve(None, gains)
        g = np.array([gains[n] for n in self.problem.controller.gain_names])
        rmse, chat = self.metrics(ca.DM(g))
        return {
            "rmse_N": np.array([float(r) for r in rmse]),
            "chattering_energy_V2": np.array([float(c) for c in chat]),
        }


def _aggregate(values: list, how: str, alpha: float):
    """Smooth stand-ins of the study's aggregates: mean exactly; worst and CVaR by a
    p-norm (p = 16 and p = 4), which upper-bounds the mean and tends to the max."""
    v = ca.vertcat(*values)
    if how == "mean":
        return ca.sum1(v) / v.shape[0]
    p = 16.0 if how == "worst" else 4.0
    return (ca.sum1(v**p) / v.shape[0]) ** (1.0 / p)


def _q_pd_constraints(controller, gains: dict) -> list:
    """Q ≻ 0 (the controller's Q-matrix gains h, c1, c2, k̄1, k̄2) by Sylvester's criterion on
    the unimodular congruence of Q (ehfls_tune.stability.q_matrix.positive_definite_sylvester):
    both must be > 0."""
    h, c1, c2, k1, k2 = controller.q_gains(gains)
    m2 = c1 * (c2 + k2) - (k1 - 1) ** 2 / 4
    return [m2 / (c1 * (c2 + k2)), (h * m2 - c1 / 4) / (h * c1 * (c2 + k2))]


#: points of the exact back-off: shares t of the step start → IPOPT's end (t = 0 is the
#: start itself, so the best feasible candidate is never worse than a feasible start)
BACKOFF_SHARES = (1.0, 0.8, 0.6, 0.4, 0.3, 0.2, 0.1, 0.05, 0.0)
#: IPOPT's iterates that meet the NLP's constraints, lowest smoothed objective first, also
#: re-checked (with the back-off shares: 32 candidates, two SIMD blocks of the engine)
N_ITERATE_CANDIDATES = 23


#: IPOPT started as a warm start from a feasible incumbent: the monotone barrier strategy
#: from a small barrier parameter (with the limited-memory Hessian IPOPT's default is the
#: adaptive strategy, which raised μ to ≈ 0.25 and walked rasmc_step's incumbent, whose
#: delay margin binds, uphill into the interior: 49.7 → 72 N in 60 iterations)
IPOPT_WARM = {"ipopt.mu_strategy": "monotone", "ipopt.mu_init": 1e-4}


class _Iterates(ca.Callback):
    """IPOPT's iteration callback: keeps (z, scaled f, g) of every accepted iterate."""

    def __init__(self, nx: int, ng: int):
        ca.Callback.__init__(self)
        self.nx, self.ng = nx, ng
        self.seen: list[tuple[np.ndarray, float, np.ndarray]] = []
        self.construct("iterates", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = {"x": self.nx, "f": 1, "g": self.ng, "lam_x": self.nx, "lam_g": self.ng, "lam_p": 0}
        return ca.Sparsity.dense(n[ca.nlpsol_out(i)], 1)

    def eval(self, arg):
        self.seen.append((np.array(arg[0]).ravel(), float(arg[1]), np.array(arg[2]).ravel()))
        return [0]

    def candidates(self, ubg: np.ndarray, n: int) -> list[np.ndarray]:
        """Up to ``n`` distinct iterates with g ≤ ``ubg``, lowest f first."""
        ok = [(f, z.tobytes(), z) for z, f, g in self.seen if np.all(g <= ubg + 1e-12)]
        out, keys = [], set()
        for _, k, z in sorted(ok, key=lambda t: t[0]):
            if k not in keys:
                keys.add(k)
                out.append(z)
        return out[:n]


def refine_ipopt(
    problem: TuningProblem,
    start: dict,
    *,
    widths: dict | None = None,
    max_iter: int = 60,
    start_trial: int | None = None,
    tol: float = 1e-6,
    trust_decades: float = 0.5,
    certificate: bool = True,
    certificate_margin: float = 1e-3,
) -> LocalResult:
    """IPOPT on the smoothed rollout from ``start`` (tuned gains), over log-parametrised
    gains within the study bounds and a trust box of ±``trust_decades`` around the start
    (a local method: far steps leave the region where the smoothed loop is stable and
    the rollout overflows); objective = the study's first objective (smoothed).

    Constraints: ``certificate`` True — the study's simulation-free constraints (Q ≻ 0
    margin, the spectral radius and the margins per certificate point, with the study's
    delay; :class:`~.stability_nlp.StabilityBlock`) at ``certificate_margin`` (scaled
    units) inside their bounds; False — only Q ≻ 0 (Sylvester form) when the study asks
    for q_margin.  IPOPT starts warm (:data:`IPOPT_WARM`).  The end is re-checked on the
    exact simulator and certificate (never the smoothed model): the candidates — the points
    start + t·(end − start), t in :data:`BACKOFF_SHARES`, and with the certificate a point
    restored onto the NLP's constraints near IPOPT's end
    (:meth:`~.stability_nlp.StabilityBlock.restore`) and IPOPT's iterates that met them —
    are scored in one batched call and the feasible one with the lowest exact objective is
    returned: the start itself (t = 0) when none is better, so a feasible start always gives
    a feasible end no worse than it."""
    t0 = time.perf_counter()
    roll = SmoothedRollout(problem, widths)
    spec = problem.spec
    names = problem.names
    z = ca.MX.sym("z", len(names))
    lo, hi, z0 = problem.space.trust_box(start, trust_decades)
    tuned = problem.space.casadi_gains(z)
    full = problem.gains_of({n: float(start[n]) for n in names})
    gsym = {n: (tuned[n] if n in tuned else full[n]) for n in problem.controller.gain_names}
    gvec = ca.vertcat(*[gsym[n] for n in problem.controller.gain_names])
    rmse, chat = roll.metrics(gvec)
    obj = spec.objectives[0]
    per = {"rmse": rmse, "chattering_energy": chat}
    if obj.metric not in per:
        raise ValueError(f"local refinement supports objectives rmse and chattering_energy, not {obj.metric}")
    f = _aggregate(per[obj.metric], obj.aggregate, obj.alpha)
    block = None
    if certificate:
        from .stability_nlp import StabilityBlock

        block = StabilityBlock(problem)
        cons = [block.casadi()(z)] if block.m else []
        ubg = [-certificate_margin] * block.m
    else:
        cons = (
            _q_pd_constraints(problem.controller, gsym)
            if any(c.type == "q_margin" for c in spec.constraints)
            else []
        )
        ubg = [ca.inf] * len(cons)
    lbg = [-ca.inf] * len(ubg) if certificate else [1e-9] * len(cons)
    f_fn = ca.Function("f", [z], [f])
    f_start = float(f_fn(z0))
    nlp = {"x": z, "f": f / max(abs(f_start), 1e-12), "g": ca.vertcat(*cons) if cons else ca.MX(0, 1)}
    log = _Iterates(len(names), int(nlp["g"].shape[0]))
    solver = ca.nlpsol(
        "local",
        "ipopt",
        nlp,
        {
            "iteration_callback": log,
            "ipopt.max_iter": max_iter,
            "ipopt.tol": tol,
            "ipopt.print_level": 0,
            "print_time": False,
            "ipopt.sb": "yes",
            "ipopt.hessian_approximation": "limited-memory",
            **(IPOPT_WARM if certificate else {}),
        },
    )
    z_start = np.asarray(z0, float)
    if block is not None and block.m and np.isnan(block.values(z_start[None, :])).any():
        # the start's loop is not certifiable (saturated, unstable): no constraint values to
        # start from; the start is returned as it is
        stats, z_ipopt = {"return_status": "start_not_certifiable", "iter_count": 0}, z_start
    else:
        sol = solver(x0=z0, lbx=lo, ubx=hi, lbg=lbg, ubg=ubg)
        stats = solver.stats()
        z_ipopt = np.array(sol["x"]).ravel()
    shares = np.array(BACKOFF_SHARES)
    Z = z_start + shares[:, None] * (z_ipopt - z_start)
    extra = []
    if block is not None and block.m:
        # IPOPT's end may miss its own constraints (iteration limit): a restored point near it
        restored = block.restore(z_ipopt, certificate_margin, lo, hi)
        extra = ([] if restored is None else [restored]) + log.candidates(
            np.array(ubg, float), N_ITERATE_CANDIDATES - 1
        )
    Z = np.vstack([Z, *extra]) if extra else Z
    X = np.array([[problem.space.gains_of_point(zz)[n] for n in names] for zz in Z])
    i_start = len(shares) - 1
    X[i_start] = [float(start[n]) for n in names]  # t = 0: the start exactly
    exact = problem.evaluate(X)
    F = exact.F[:, 0]
    ok = exact.feasible
    pick = int(np.flatnonzero(ok)[np.argmin(F[ok])]) if ok.any() else i_start
    end = dict(zip(names, map(float, X[pick])))
    iters = stats.get("iterations", {})
    inf_du = iters.get("inf_du", [None])[-1] if isinstance(iters, dict) and iters.get("inf_du") else None
    e0, e1 = float(F[i_start]), float(F[pick])
    return LocalResult(
        start_trial,
        {n: float(start[n]) for n in names},
        end,
        f_start,
        float(f_fn(Z[pick])),
        e0,
        e1,
        int(stats.get("iter_count", 0)),
        None if inf_du is None else float(inf_du),
        str(stats.get("return_status")),
        time.perf_counter() - t0,
        worse_than_start=e1 > e0,
        feasible_end=bool(ok[pick]),
        feasible_start=bool(ok[i_start]),
        backoff_share=float(shares[pick]) if pick < len(shares) else None,
        exact_ipopt_end=float(F[0]),
        feasible_ipopt_end=bool(ok[0]),
        certificate_in_nlp=certificate,
        certificate_passes=0 if block is None else block.n_calls,
        ipopt_gains=dict(zip(names, map(float, X[0]))),
    )
