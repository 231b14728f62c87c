"""A study's stability requirements as NLP constraints with derivatives (IPOPT refinement).

The constraints that need no simulation — ``q_margin`` (λ_min of the paper's Q),
``sampled_data`` (spectral radius of the linearised one-sample map with the study's delay)
and the margins (gain, phase, delay; docs/model.md §5) — are taken *per certificate point*
(gain set × true plant × operating force: each point's radius and margins are smooth where
the aggregate max/min over the points has kinks), in the same units and with the same
bounds as the study's constraints (:mod:`.constraints`), divided by :data:`SCALES`.
Values come from the batched certificate and margins (:func:`~ehfls_tune.stability.margins.loop_margins`);
the Jacobian with respect to the search coordinates is by central finite differences of
the same batched pass (all 2d + 1 points in one call; one-sided where a neighbour is
not certifiable).  :class:`StabilityBlock.casadi` wraps both as a CasADi function with its
Jacobian for IPOPT.  Points whose margins are not defined (saturated, no equilibrium,
unstable) give NaN, so IPOPT cuts its step back; an unlimited margin (no crossover) counts
as :data:`FLOOR` (far inside the feasible side).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..problem.constraints import Batch, FrequencyBound, Margin, QMargin, SampledData
from ..problem.tuning_problem import TuningProblem

__all__ = ["SCALES", "FLOOR", "FD_STEP", "StabilityBlock", "jacobian_check"]

#: divisor per constraint kind, so that one unit of scaled g means about the same to IPOPT:
#: 0.01 of spectral radius, 1 dB, 10 deg, 0.1 sample, λ_min(Q) itself, 1 Hz
SCALES = {
    "sampled_data": 0.01,
    "gain_margin": 1.0,
    "phase_margin": 10.0,
    "delay_margin": 0.1,
    "q_margin": 1.0,
}
#: scaled g is clipped below here (a margin without crossover, a lower gain margin that
#: does not exist): such a point never binds
FLOOR = -5.0
#: finite-difference step in search coordinates (decades of a log gain; share of the range
#: of a linear gain)
FD_STEP = 1e-4


class StabilityBlock:
    """The simulation-free constraints of ``problem`` per certificate point, g ≤ 0 feasible."""

    def __init__(self, problem: TuningProblem, step: float = FD_STEP):
        self.problem = problem
        self.step = float(step)
        self.kinds = [c for c in problem.constraints if isinstance(c, QMargin | SampledData | Margin)]
        self.frequency = [c for c in problem.constraints if isinstance(c, FrequencyBound)]
        self.d = problem.space.d
        self._log = np.array([log for _, _, log in problem.space.bounds])
        self._span = np.array([b - a for a, b, _ in problem.space.bounds])
        self._cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}
        self.n_calls = 0  # batched certificate passes (values and Jacobians)
        self.labels = self._labels()
        self.m = len(self.labels)

    # ------------------------------------------------------------ values
    def _labels(self) -> list[str]:
        """One name per constraint entry, ``kind@vertex/F0`` for per-point ones."""
        pts = None
        out = []
        for c in self.kinds:
            if isinstance(c, QMargin):
                out.append("q_margin")
                continue
            if pts is None:
                g = self.problem.gains_of(self.problem.space.from_unit(np.full((1, self.d), 0.5))[0])
                from ...stability.batch_certificate import certificate_points

                p = self.problem
                pts = certificate_points(
                    p.controller, [g], p.options, p.nominal, full_radius=False, delay_samples=p.delay_samples
                )
            where = [f"{v}/{f:g}N" for v in pts["vertices"] for f in pts["forces"]]
            kinds = ["upper", "lower"] if c.name == "gain_margin" else [""]
            out += [f"{c.name}{('_' + k) if k else ''}@{w}" for k in kinds for w in where]
        out += [c.name for c in self.frequency]
        return out

    def gains_at(self, Z: np.ndarray) -> list[dict[str, float]]:
        """Complete gain sets of search-coordinate rows ``Z`` (clipped to the box; the same
        element-wise map as the exact re-check, :meth:`~.search_space.SearchSpace.gains_of_point`)."""
        return [self.problem.gains_of(self.problem.space.gains_of_point(z)) for z in np.atleast_2d(Z)]

    def values(self, Z: np.ndarray) -> np.ndarray:
        """Scaled g (n, m) of search-coordinate rows ``Z`` in one batched pass; a row is NaN
        where the loop is not certifiable (any point)."""
        from ...stability.margins import loop_margins

        p = self.problem
        gains = self.gains_at(Z)
        n = len(gains)
        self.n_calls += 1
        cols = []
        r = None
        if any(isinstance(c, SampledData | Margin) for c in self.kinds):
            with np.errstate(all="ignore"):
                r = loop_margins(p.controller, gains, p.options, p.nominal, delay_samples=p.delay_samples)
        bad = np.zeros(n, dtype=bool)
        for c in self.kinds:
            s = SCALES[c.name]
            if isinstance(c, QMargin):
                g = c.evaluate(self._batch(gains))[:, None]
            elif isinstance(c, SampledData):
                cert = r["certificate"]
                ok = cert["in_range"] & cert["converged"] & ~cert["saturated"]
                bad |= ~np.all(ok.reshape(n, -1), axis=1)
                bound = (1.0 - 1e-9) if c.max_radius is None else c.max_radius
                g = cert["rho"].reshape(n, -1) - bound
            else:
                pt = r["points"]
                bad |= ~r["valid"]
                if c.name == "gain_margin":
                    up = c.minimum - pt["gain_margin_dB"].reshape(n, -1)
                    low = c.minimum + pt["gain_margin_low_dB"].reshape(n, -1)  # the lower is negative
                    g = np.hstack([np.where(np.isnan(up) & r["valid"][:, None], -np.inf, up), low])
                else:
                    key = "phase_margin_deg" if c.name == "phase_margin" else "delay_margin_samples"
                    g = c.minimum - pt[key].reshape(n, -1)
                g = np.where(np.isnan(g) & r["valid"][:, None], -np.inf, g)
            cols.append(np.maximum(g / s, FLOOR))
        if self.frequency:
            b = self._batch(gains)
            cols += [np.maximum(c.evaluate(b)[:, None], FLOOR) for c in self.frequency]
        G = np.hstack(cols) if cols else np.zeros((n, 0))
        G[bad] = np.nan
        return G

    def _batch(self, gains: list[dict]) -> Batch:
        """A batch without simulation results (what the simulation-free constraints read)."""
        p = self.problem
        return Batch(
            gains,
            np.zeros((len(gains), 1), dtype=bool),
            {},
            p.controller.name,
            p.options,
            p.nominal,
            p.delay_samples,
        )

    # ------------------------------------------------------------ derivatives
    def steps(self) -> np.ndarray:
        """Finite-difference step per search coordinate."""
        return np.where(self._log, self.step, self.step * self._span)

    def value_and_jacobian(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(g (m,), ∂g/∂z (m, d)) at search coordinates ``z``: central differences of one
        batched pass of 2d + 1 points, one-sided where a neighbour is NaN, 0 where both are."""
        z = np.asarray(z, float).ravel()
        key = z.tobytes()
        if key in self._cache:
            return self._cache[key]
        h = self.steps()
        E = np.diag(h)
        G = self.values(np.vstack([z, z + E, z - E]))
        g0, gp, gm = G[0], G[1 : self.d + 1], G[self.d + 1 :]
        central = (gp - gm) / (2 * h[:, None])
        fwd, bwd = (gp - g0) / h[:, None], (g0 - gm) / h[:, None]
        J = np.where(np.isnan(gp), bwd, np.where(np.isnan(gm), fwd, central))
        J = np.where(np.isnan(J), 0.0, J).T
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[key] = (g0, J)
        return g0, J

    def restore(self, z: np.ndarray, margin: float, lo, hi, max_steps: int = 5) -> np.ndarray | None:
        """A point near ``z`` with every scaled g ≤ −``margin``: least-norm Newton steps on
        the most violated row (linearised at the current point, aiming at −2·``margin``),
        within the box [``lo``, ``hi``]; None when ``max_steps`` steps do not get there or the
        loop is not certifiable on the way."""
        z = np.asarray(z, float).ravel()
        for _ in range(max_steps + 1):
            g, J = self.value_and_jacobian(z)
            if np.isnan(g).any():
                return None
            w = int(np.argmax(g))
            if g[w] <= -margin:
                return z
            norm = float(J[w] @ J[w])
            if norm == 0.0:
                return None
            z = np.clip(z + (-2.0 * margin - g[w]) / norm * J[w], lo, hi)
        return None

    def casadi(self) -> ca.Function:
        """g(z) as a CasADi function whose Jacobian is :meth:`value_and_jacobian`'s (the
        callback lives as long as this block: keep the block while the function is used)."""
        if getattr(self, "_function", None) is None:
            self._function = _Values(self)
        return self._function


class _Jacobian(ca.Callback):
    def __init__(self, block: StabilityBlock, name: str = "stability_jacobian"):
        ca.Callback.__init__(self)
        self.block = block
        self.construct(name, {})

    def get_n_in(self):
        return 2

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.block.d, 1) if i == 0 else ca.Sparsity.dense(self.block.m, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.block.m, self.block.d)

    def eval(self, arg):
        return [ca.DM(self.block.value_and_jacobian(np.array(arg[0]).ravel())[1])]


class _Values(ca.Callback):
    def __init__(self, block: StabilityBlock):
        ca.Callback.__init__(self)
        self.block = block
        self._jac = None
        self.construct("stability", {"enable_fd": False})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.block.d, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.block.m, 1)

    def eval(self, arg):
        z = np.array(arg[0]).ravel()
        key = z.tobytes()
        hit = self.block._cache.get(key)
        g = hit[0] if hit is not None else self.block.values(z[None, :])[0]
        return [ca.DM(g)]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _Jacobian(self.block, name)  # kept alive with this callback
        return self._jac


def jacobian_check(block: StabilityBlock, z: np.ndarray, step: float = 1e-3) -> dict[str, dict]:
    """The NLP's derivative against an independent one, per constraint kind: the row of the
    kind's worst point in CasADi's Jacobian of :meth:`StabilityBlock.casadi` at ``z``
    against central differences (``step``, search coordinates) of the study's own aggregate
    constraint (:meth:`~.constraints.Constraint.evaluate`, the worst point).  Returns
    kind → ``{"nlp": row, "fd": row, "rel_error": ‖nlp − fd‖∞ / ‖fd‖∞}`` (scaled units per
    search coordinate); kinds clipped at :data:`FLOOR` (no derivative) are left out."""
    z = np.asarray(z, float).ravel()
    zs = ca.MX.sym("z", block.d)
    J = np.array(ca.Function("nlp_jacobian", [zs], [ca.jacobian(block.casadi()(zs), zs)])(z))
    g0 = block.values(z[None, :])[0]

    def study(zz):
        b = block._batch(block.gains_at(zz[None, :]))
        return {c.name: float(c.evaluate(b)[0]) for c in block.kinds}

    base = study(z)
    E = np.eye(block.d) * np.where(block._log, step, step * block._span)
    up = [study(z + e) for e in E]
    down = [study(z - e) for e in E]
    out = {}
    for c in block.kinds:
        name = c.name
        if base[name] / SCALES[name] <= FLOOR:
            continue
        rows = [i for i, lab in enumerate(block.labels) if lab.split("@")[0].split("_upper")[0] == name]
        rows = [i for i in rows if not block.labels[i].startswith("gain_margin_lower")]
        worst = rows[int(np.nanargmax(g0[rows]))]
        fd = np.array([(u[name] - d[name]) / (2 * E[k, k]) for k, (u, d) in enumerate(zip(up, down))])
        fd /= SCALES[name]
        scale = np.abs(fd).max()
        out[name] = {
            "nlp": J[worst],
            "fd": fd,
            "rel_error": float(np.abs(J[worst] - fd).max() / scale) if scale > 0 else float("nan"),
        }
    return out
