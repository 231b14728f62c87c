"""The tuned gains of a study as one object: names, bounds, log flags and fixed gains,
and their forms for every search engine.

Three coordinates (``z`` is what SciPy and IPOPT move, ``u`` what CMA-ES moves):

* gain values ``x`` (the controller's units), within ``[low, high]``;
* search coordinates ``z``: log10(x) for a log-scaled gain, x otherwise;
* the unit box ``u`` ∈ [0, 1]^d, affine in z.

Batches (SciPy, CMA-ES, bisection) map through numpy's vectorised power; one point of
the CasADi path (:meth:`SearchSpace.casadi_gains`, :meth:`SearchSpace.gains_of_point`)
maps element by element (scalar ``10 ** z``, which can differ from the vectorised power
in the last bit: each engine keeps the arithmetic its committed studies were run with).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["SearchSpace"]


class SearchSpace:
    """Map between gain values, search coordinates (log10 for log gains) and the unit box.

    Parameters
    ----------
    names : tuned gain names, in the order of a candidate row
    bounds : (low, high, log) per tuned gain [gain units]
    fixed : gains held at a value, name → value [gain units]
    """

    def __init__(
        self, names: list[str], bounds: list[tuple[float, float, bool]], fixed: dict[str, float] | None = None
    ):
        self.names = list(names)
        self.bounds = list(bounds)
        self.fixed = dict(fixed or {})
        self.log = np.array([lg for _, _, lg in self.bounds])
        lo = np.array([a for a, _, _ in self.bounds], float)
        hi = np.array([b for _, b, _ in self.bounds], float)
        self.lo = np.where(self.log, np.log10(lo), lo)
        self.hi = np.where(self.log, np.log10(hi), hi)

    @classmethod
    def from_spec(cls, spec) -> SearchSpace:
        """The search space of a :class:`~.spec.StudySpec` (its ``tune`` and ``fixed``)."""
        names = list(spec.tune)
        return cls(names, [spec.bounds(n) for n in names], spec.fixed)

    @property
    def d(self) -> int:
        """Number of tuned gains."""
        return len(self.names)

    # ------------------------------------------------------------ batches (numpy)
    def to_gains(self, Z: np.ndarray) -> np.ndarray:
        """Search coordinates (n, d) → gain values (n, d), clipped to the box."""
        Z = np.clip(np.atleast_2d(Z), self.lo, self.hi)
        with np.errstate(over="ignore"):  # 10 ** z of linear gains, not taken
            return np.where(self.log, 10.0**Z, Z)

    def to_search(self, X: np.ndarray) -> np.ndarray:
        """Gain values (n, d) → search coordinates (n, d)."""
        X = np.atleast_2d(X)
        return np.where(self.log, np.log10(X), X)

    def from_unit(self, U: np.ndarray) -> np.ndarray:
        """Unit-box points (n, d) → gain values (n, d), clipped to the box."""
        U = np.clip(np.atleast_2d(U), 0.0, 1.0)
        return self.to_gains(self.lo + U * (self.hi - self.lo))

    def to_unit(self, X: np.ndarray) -> np.ndarray:
        """Gain values (n, d) → unit-box points (n, d)."""
        return (self.to_search(X) - self.lo) / (self.hi - self.lo)

    # ------------------------------------------------------------ engines
    def scipy_bounds(self) -> list[tuple[float, float]]:
        """Bounds of the search coordinates, as ``scipy.optimize`` takes them."""
        return list(zip(self.lo, self.hi))

    def distributions(self) -> dict:
        """Optuna's distribution of every tuned gain."""
        import optuna

        return {
            n: optuna.distributions.FloatDistribution(lo, hi, log=log)
            for n, (lo, hi, log) in zip(self.names, self.bounds)
        }

    def suggest(self, trial) -> np.ndarray:
        """The gain values an Optuna trial suggests, in the order of :attr:`names`."""
        return np.array(
            [trial.suggest_float(n, lo, hi, log=log) for n, (lo, hi, log) in zip(self.names, self.bounds)]
        )

    def clip_params(self, values, dists: dict) -> dict[str, float]:
        """Gain values as Optuna parameters: name → value clamped into its distribution."""
        return {n: float(min(max(v, dists[n].low), dists[n].high)) for n, v in zip(self.names, values)}

    # ------------------------------------------------------------ one point (CasADi path)
    def trust_box(self, start: dict, decades: float) -> tuple[list, list, list]:
        """(lower, upper, start) search coordinates of a local search from the gain values
        ``start``: within the bounds and ±``decades`` around the start (log gains), ±
        ``decades``/4 of the range (linear gains)."""
        lo, hi, z0 = [], [], []
        for n, (a, b, log) in zip(self.names, self.bounds):
            s0 = min(max(float(start[n]), a), b)
            if log:
                l0 = math.log10(s0)
                lo.append(max(math.log10(a), l0 - decades))
                hi.append(min(math.log10(b), l0 + decades))
                z0.append(l0)
            else:
                span = (b - a) * decades / 4
                lo.append(max(a, s0 - span))
                hi.append(min(b, s0 + span))
                z0.append(s0)
        return lo, hi, z0

    def casadi_gains(self, z) -> dict:
        """Tuned gain name → expression of the CasADi search coordinates ``z``."""
        return {
            n: (10 ** z[k] if log else z[k])
            for k, (n, (_, _, log)) in enumerate(zip(self.names, self.bounds))
        }

    def gains_of_point(self, z) -> dict[str, float]:
        """Tuned gain name → value of one point of search coordinates, clipped to the bounds."""
        end = {n: float(10**v if log else v) for n, v, (_, _, log) in zip(self.names, z, self.bounds)}
        return {n: min(max(v, a), b) for (n, v), (a, b, _) in zip(end.items(), self.bounds)}
