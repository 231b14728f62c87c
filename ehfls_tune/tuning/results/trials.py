"""Reading a study's trials and choosing one: the trials table (feasibility), the Pareto
mask, the knee, the best trial — what the results folder, ``show``, ``export`` and the API
share.  Writing the results folder is ``app/results_writer.py``.
"""

from __future__ import annotations

import numpy as np
import optuna
import pandas as pd

from ..problem.tuning_problem import TuningProblem
from ..store.trial_store import CONSTRAINT_NAMES_ATTR, constraints_of, trial_record

__all__ = ["STATE_NAMES", "trials_frame", "pareto_mask", "knee_index", "best_trial_number"]

STATE_NAMES = {s: s.name for s in optuna.trial.TrialState}


def trials_frame(study: optuna.Study, problem: TuningProblem) -> pd.DataFrame:
    """One row per trial: number, state, origin, gains, objectives, constraints,
    feasibility, per-scenario metrics, duration."""
    rows = []
    cnames = study.user_attrs.get(CONSTRAINT_NAMES_ATTR) or problem.constraint_names
    for t in study.get_trials(deepcopy=False):
        rec = trial_record(t)
        row = {"number": t.number, "state": STATE_NAMES[t.state], "origin": rec.get("origin", "")}
        for n in problem.names:
            row[n] = t.params.get(n, np.nan)
        objs = rec.get("objectives", [np.nan] * len(problem.objectives))
        for name, v in zip(problem.objective_names, objs):
            row[name] = v
        done = "objectives" in rec
        cons = constraints_of(t) if done else [np.nan] * len(cnames)
        for name, v in zip(cnames, cons):
            row[f"g_{name}"] = v
        row["feasible"] = bool(
            t.state == optuna.trial.TrialState.COMPLETE and all(g <= 0 for g in constraints_of(t))
        )
        row["diverged"] = bool(cons and cons[0] > 0)
        row.update(rec.get("per_scenario", {}))
        row["duration_s"] = rec.get("eval_s", np.nan)
        row["datetime_complete"] = t.datetime_complete.isoformat() if t.datetime_complete else ""
        if "error" in t.user_attrs or "ehfls_error" in t.system_attrs:
            row["error"] = t.user_attrs.get("error", t.system_attrs.get("ehfls_error"))
        rows.append(row)
    return pd.DataFrame(rows)


def pareto_mask(F: np.ndarray) -> np.ndarray:
    """Non-dominated rows of F (minimisation)."""
    n = len(F)
    mask = np.ones(n, bool)
    for i in range(n):
        if mask[i]:
            dominated = np.all(F[i] <= F, axis=1) & np.any(F[i] < F, axis=1)
            mask &= ~dominated
    return mask


def knee_index(F: np.ndarray) -> int:
    """Knee of a front: the point closest to the utopia point after normalising each
    objective to [0, 1] over the front (log-scaled for positive objectives spanning decades)."""
    G = np.log10(np.maximum(F, 1e-300)) if np.all(F > 0) else F.copy()
    lo, hi = G.min(axis=0), G.max(axis=0)
    Z = (G - lo) / np.where(hi > lo, hi - lo, 1.0)
    return int(np.argmin(np.linalg.norm(Z, axis=1)))


def best_trial_number(df: pd.DataFrame, objective_names: list[str]) -> int | None:
    """Single objective: the best feasible trial; several: the knee of the feasible front."""
    feas = df[df.feasible]
    if feas.empty:
        return None
    F = feas[objective_names].to_numpy(float)
    if len(objective_names) == 1:
        return int(feas.number.iloc[int(np.argmin(F[:, 0]))])
    front = feas[pareto_mask(F)]
    return int(front.number.iloc[knee_index(front[objective_names].to_numpy(float))])
