"""The batched tuning problem: ``evaluate(X[n, k]) -> F[n, m], G[n, c]`` (G ≤ 0 feasible).

One call of :meth:`TuningProblem.evaluate` runs the whole batch of candidate gain sets
over every scenario instance in one simulator call.  Tuners only ever see this.

Diverged runs enter the aggregates at the worst-case bound of each metric (peak and RMSE
at the divergence threshold 10·max|F_r|, chattering at (2 u_max)² per sample, saturation
1), and make the candidate infeasible through the always-present ``diverged`` constraint.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...control import get_controller
from ...model.numba_cache import compile_in_background
from ...model.parameters import PAPER_PARAMETERS, PlantParameters
from ...model.scenarios import build_instances
from ...sim.simulate import SimulationResult, simulate
from ...stability.first_compile import compile_margins_kernel
from ..spec.labels import FREQUENCY_METRICS, METRIC_FIELDS
from ..spec.study_file import ObjectiveSpec, StudySpec
from .constraints import Batch, Constraint, study_constraints
from .search_space import SearchSpace

__all__ = ["aggregate", "score_diverged", "per_scenario_values", "Evaluation", "TuningProblem"]


def aggregate(values: np.ndarray, how: str, alpha: float = 0.9) -> np.ndarray:
    """Aggregate (n_cand, n_inst) values over instances: mean, worst (max) or CVaR_alpha
    (mean of the worst ⌈(1−alpha)·n⌉ instances)."""
    if how == "mean":
        return values.mean(axis=1)
    if how == "worst":
        return values.max(axis=1)
    n_tail = max(1, int(np.ceil((1 - alpha) * values.shape[1] - 1e-9)))
    return np.sort(values, axis=1)[:, -n_tail:].mean(axis=1)


def score_diverged(res: SimulationResult, worst: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Metric field → (n_cand, n_inst) values with diverged runs at their worst-case bound."""
    scored = {}
    for field in METRIC_FIELDS.values():
        v = res.metric(field).copy()
        v[res.diverged] = np.broadcast_to(worst[field], v.shape)[res.diverged]
        scored[field] = v
    return scored


def per_scenario_values(res: SimulationResult, scored: dict[str, np.ndarray], i: int) -> dict[str, float]:
    """Candidate i's scored metrics and diverged flags per instance, keys 'metric@label'."""
    labels = res.instances.labels
    out = {
        f"{field}@{lab}": float(arr[i, j]) for field, arr in scored.items() for j, lab in enumerate(labels)
    }
    out.update({f"diverged@{lab}": float(res.diverged[i, j]) for j, lab in enumerate(labels)})
    return out


@dataclass
class Evaluation:
    """Result of one batch: objectives F (n, m), constraints G (n, c), the simulation."""

    F: np.ndarray
    G: np.ndarray
    result: SimulationResult
    gains: list[dict[str, float]]
    scored: dict[str, np.ndarray]  # metric field → (n, n_inst) with worst-case for diverged

    @property
    def feasible(self) -> np.ndarray:
        return np.all(self.G <= 0, axis=1)

    def per_scenario(self, i: int) -> dict[str, float]:
        """Candidate i's metrics per instance, keys 'metric@label'."""
        return per_scenario_values(self.result, self.scored, i)


class TuningProblem:
    """A study's problem: tuned gains → objectives and constraints over all scenarios."""

    def __init__(
        self, spec: StudySpec, base_dir: Path = Path("."), nominal: PlantParameters | None = None
    ) -> None:
        if nominal is None:  # the study's plant file, else docs/model.md §1
            nominal = spec.nominal_plant(base_dir) if spec.plant else PAPER_PARAMETERS
        self.spec = spec
        self.controller = get_controller(spec.controller)
        self.options = self.controller.resolve_options(None, spec.options)
        self.space = SearchSpace.from_spec(spec)
        self.names = self.space.names
        self.bounds = self.space.bounds
        self.nominal = nominal
        self.base_dir = base_dir
        self.instances = build_instances(spec.build_scenarios(base_dir), nominal)
        self.worst = self.worst_case_bounds(self.instances, nominal)
        self.objectives: list[ObjectiveSpec] = list(spec.objectives)
        #: the study's loop timing: the largest computation delay of its scenarios
        self.delay_samples = int(self.instances.delay.max())
        self.constraints: list[Constraint] = study_constraints(spec)  # diverged first
        #: where :meth:`evaluate` runs its batches: a ``tuning/problem/cluster.py`` Cluster, None = here
        self.spread = None

    def __getstate__(self) -> dict:
        """Pickled (to cluster workers) without the driver's cluster session."""
        state = dict(self.__dict__)
        state["spread"] = None
        state.pop("_cluster_token", None)
        return state

    @staticmethod
    def worst_case_bounds(instances, nominal: PlantParameters) -> dict[str, np.ndarray]:
        """Per-instance value a diverged run is scored with, per metric field."""
        ref_peak = np.abs(instances.reference[:, 0, :]).max(axis=1)
        n_t = instances.n_samples
        umax = nominal.valve_max_input_V
        return {
            "rmse_N": 10 * ref_peak,
            "peak_error_N": 10 * ref_peak,
            "chattering_energy_V2": np.full_like(ref_peak, (2 * umax) ** 2 * n_t),
            "saturation_fraction": np.ones_like(ref_peak),
        }

    @property
    def objective_names(self) -> list[str]:
        return [o.label for o in self.objectives]

    @property
    def constraint_names(self) -> list[str]:
        return [c.name for c in self.constraints]

    def gains_of(self, x: np.ndarray | dict) -> dict[str, float]:
        tuned = dict(zip(self.names, map(float, x))) if not isinstance(x, dict) else dict(x)
        return self.controller.resolve(None, {**self.space.fixed, **tuned}, nominal=self.nominal)

    def compile_ahead(self) -> None:
        """Build the compiled engine and certificate kernels (first run: about a minute) by
        evaluating the centre of the search box once, before a search installs its Ctrl-C
        handler: an interrupt during compilation then ends the command at once.  The
        minimal part's kernels compile meanwhile in a second process, the margins' kernel
        here first (:mod:`~ehfls_tune.stability.first_compile`)."""
        compile_in_background("ehfls_tune.stability.first_compile:compile_minimal_part_kernels")
        compile_margins_kernel()
        self.evaluate(self.space.from_unit(np.full((1, self.space.d), 0.5)))

    def evaluate(self, X: np.ndarray | list[dict], traces: bool = False) -> Evaluation:
        """Evaluate candidates (rows of tuned-gain values, or dicts) in one simulator call —
        on the attached cluster's workers if there is one (no traces there)."""
        if self.spread is not None and not traces and len(X) > 0:
            return self.spread.evaluate(self, X)
        return self.evaluate_gains([self.gains_of(x) for x in X], traces=traces)

    def evaluate_gains(
        self, gains: list[dict[str, float]], options: dict[str, str] | None = None, traces: bool = False
    ) -> Evaluation:
        """Evaluate complete gain sets (e.g. a preset) on the study's scenarios."""
        res = simulate(
            self.controller,
            gains,
            self.instances,
            options=options or self.options,
            nominal=self.nominal,
            n_sub=self.spec.n_sub,
            traces=traces,
        )
        scored = score_diverged(res, self.worst)
        batch = Batch(
            gains,
            res.diverged,
            scored,
            self.controller.name,
            self.options,
            self.nominal,
            self.delay_samples,
        )
        F = np.column_stack(
            [
                -batch.frequency_metrics()[o.metric]  # maximised: the negative is minimised
                if o.metric in FREQUENCY_METRICS
                else aggregate(scored[METRIC_FIELDS[o.metric]], o.aggregate, o.alpha)
                for o in self.objectives
            ]
        )
        G = np.column_stack([c.evaluate(batch) for c in self.constraints])
        return Evaluation(F=F, G=G, result=res, gains=gains, scored=scored)

    def evaluate_preset(self, preset: str = "paper", traces: bool = False) -> Evaluation | None:
        """A gain preset (with its options) on the study's scenarios; None if the
        controller has no such preset."""
        ctrl = self.controller
        if preset not in ctrl.presets:
            return None
        return self.evaluate_gains(
            [ctrl.resolve(preset)], options=ctrl.resolve_options(preset), traces=traces
        )
