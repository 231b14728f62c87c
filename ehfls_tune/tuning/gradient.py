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
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np

from ..control.command import valve_command
from ..model.parameters import OMEGA_D, TH1, TH3, TS, UMAX
from ..model.plant import disturbance_accel
from ..model.scenarios import MAX_DELAY_SAMPLES
from ..model.symbolic import symbolic
from ..sim.sample import delay_line, initial_plant_state, plant_substeps
from .problem import TuningProblem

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

    def as_row(self) -> dict:
        d = {"method": "ipopt", **asdict(self)}
        for k in ("start_gains", "end_gains"):
            d.update({f"{k[:-6]}_{n}": v for n, v in d.pop(k).items()})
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


def refine_ipopt(
    problem: TuningProblem,
    start: dict,
    *,
    widths: dict | None = None,
    max_iter: int = 60,
    start_trial: int | None = None,
    tol: float = 1e-6,
    trust_decades: float = 0.5,
) -> LocalResult:
    """IPOPT on the smoothed rollout from ``start`` (tuned gains), over log-parametrised
    gains within the study bounds and a trust box of ±``trust_decades`` around the start
    (a local method: far steps leave the region where the smoothed loop is stable and
    the rollout overflows); objective = the study's first objective (smoothed);
    constraints: Q ≻ 0 when the study asks for q_margin.  Re-scored on the exact simulator."""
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
    cons = (
        _q_pd_constraints(problem.controller, gsym)
        if any(c.type == "q_margin" for c in spec.constraints)
        else []
    )
    f_start = float(ca.Function("f", [z], [f])(z0))
    nlp = {"x": z, "f": f / max(abs(f_start), 1e-12), "g": ca.vertcat(*cons) if cons else ca.MX(0, 1)}
    solver = ca.nlpsol(
        "local",
        "ipopt",
        nlp,
        {
            "ipopt.max_iter": max_iter,
            "ipopt.tol": tol,
            "ipopt.print_level": 0,
            "print_time": False,
            "ipopt.sb": "yes",
            "ipopt.hessian_approximation": "limited-memory",
        },
    )
    sol = solver(x0=z0, lbx=lo, ubx=hi, lbg=[1e-9] * len(cons), ubg=[ca.inf] * len(cons))
    stats = solver.stats()
    z_end = np.array(sol["x"]).ravel()
    end = problem.space.gains_of_point(z_end)
    exact = problem.evaluate(np.array([[start[n] for n in names], [end[n] for n in names]]))
    iters = stats.get("iterations", {})
    inf_du = iters.get("inf_du", [None])[-1] if isinstance(iters, dict) and iters.get("inf_du") else None
    e0, e1 = float(exact.F[0, 0]), float(exact.F[1, 0])
    return LocalResult(
        start_trial,
        {n: float(start[n]) for n in names},
        end,
        f_start,
        float(sol["f"]) * max(abs(f_start), 1e-12),
        e0,
        e1,
        int(stats.get("iter_count", 0)),
        None if inf_du is None else float(inf_du),
        str(stats.get("return_status")),
        time.perf_counter() - t0,
        worse_than_start=e1 > e0,
        feasible_end=bool(exact.feasible[1]),
    )
