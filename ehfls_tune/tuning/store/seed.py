"""Rebuilding a study's storage from its results folder: committed results carry
``trials.csv`` but not their ``study.db``, so a run that finds the storage without the study
re-creates its trials (same numbering, values, constraints, per-scenario records and
completion times) and the local refinements already made, and resumes the evidence."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..spec.names import FolderError
from .trial_store import CONSTRAINTS_KEY, LOCAL_RUNS_ATTR, RECORD_ATTR
from .trials_csv import read_trials_csv

__all__ = ["seed_storage_from_folder"]


def _keep_times(trials: list, df) -> None:
    """Give the rebuilt trials the completion times recorded in trials.csv (so convergence
    against wall time and the folder's trials.csv stay what they were)."""
    import datetime as _dt

    if "datetime_complete" not in df.columns:
        return
    evals = df["duration_s"] if "duration_s" in df.columns else [0.0] * len(df)
    for t, stamp, eval_s in zip(trials, df["datetime_complete"], evals):
        try:
            when = _dt.datetime.fromisoformat(str(stamp))
            start = when - _dt.timedelta(seconds=float(eval_s) if math.isfinite(float(eval_s)) else 0.0)
        except (TypeError, ValueError):
            continue
        t.datetime_start, t.datetime_complete = start, when


def seed_storage_from_folder(study, out: Path, problem) -> int:
    """Rebuild a study's storage from the folder's ``trials.csv`` (same numbering, values,
    constraints, per-scenario records); returns the number of trials stored."""
    import numpy as np
    import optuna
    from optuna.trial import TrialState

    df = read_trials_csv(out / "trials.csv").sort_values("number")
    dists = problem.space.distributions()
    objectives, constraints = problem.objective_names, problem.constraint_names
    missing = [c for c in constraints if f"g_{c}" not in df.columns]
    if missing:  # e.g. tuned before the default margin requirements (docs/model.md §5)
        raise FolderError(
            f"{out / 'trials.csv'}: no column g_{missing[0]}: these results were tuned without the "
            f"constraint(s) {', '.join(missing)}; start again with --overwrite, or add "
            "'margins: none' to the study file to continue without the default margin requirements"
        )
    per_cols = [c for c in df.columns if "@" in str(c)]
    trials = []
    for _, row in df.iterrows():
        params = {n: float(row[n]) for n in problem.names if n in row and np.isfinite(row[n])}
        params = {n: min(max(v, dists[n].low), dists[n].high) for n, v in params.items()}
        complete = row["state"] == "COMPLETE" and all(np.isfinite(float(row[o])) for o in objectives)
        if complete:
            g = [float(row[f"g_{c}"]) for c in constraints]
            rec = {
                "constraints": g,
                "objectives": [float(row[o]) for o in objectives],
                "per_scenario": {c: float(row[c]) for c in per_cols if np.isfinite(row[c])},
                "origin": "" if not isinstance(row.get("origin"), str) else row["origin"],
                "eval_s": float(row["duration_s"]) if "duration_s" in row else math.nan,
                "imported_from": "trials.csv",
            }
            rec = json.loads(json.dumps(rec, default=float).replace("NaN", "null"))
            trials.append(
                optuna.trial.create_trial(
                    params=params,
                    distributions={n: dists[n] for n in params},
                    values=[float(row[o]) for o in objectives],
                    user_attrs={RECORD_ATTR: rec},
                    system_attrs={CONSTRAINTS_KEY: g},
                )
            )  # Optuna's (and optuna-dashboard's) list
        else:
            trials.append(
                optuna.trial.create_trial(
                    params=params,
                    distributions={n: dists[n] for n in params},
                    state=TrialState.FAIL,
                    user_attrs={
                        "error": str(row.get("error", "failed before the import")),
                        "imported_from": "trials.csv",
                    },
                )
            )
    _keep_times(trials, df)
    study.add_trials(trials)
    runs_csv = out / "local_runs.csv"
    if runs_csv.is_file():  # the local refinements already made (so they are not repeated)
        from ...safe_io import read_csv_file

        runs = read_csv_file(runs_csv, "local_runs.csv").to_dict(orient="records")
        study.set_user_attr(
            LOCAL_RUNS_ATTR, json.loads(json.dumps(runs, default=float).replace("NaN", "null"))
        )
    return len(trials)
