"""The table of ``ehfls-tune show results/<study>``: best feasible trials with units, the
chosen trial (best, or the knee of a Pareto front: what best.yaml and ``export --best``
hold) marked and always listed."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from .labels import objective_title, with_unit
from .results import best_trial_number


def show_text(spec, df: pd.DataFrame, folder: str | Path, top: int = 10) -> str:
    """The text of ``show``: header, objective legend with units, table of the ``top``
    feasible trials sorted by the first objective (plus the chosen trial)."""
    objs = [o.label for o in spec.objectives]
    gains = list(spec.tune)
    feas = df[df.feasible].sort_values(objs[0])
    lines = [f"{folder}: {len(df)} trials, {int(df.feasible.sum())} feasible"]
    if feas.empty:
        return "\n".join(lines + ["no feasible trial"])
    chosen = best_trial_number(df, objs)
    kind = "knee of the feasible Pareto front" if len(objs) > 1 else "best feasible trial"
    lines += [f"  {o}: {objective_title(o)}" for o in objs]
    lines.append(f"  * = trial {chosen}, the {kind} (best.yaml, export --best)")
    rows = feas.head(top)
    if chosen not in set(rows.number):
        rows = pd.concat([rows, feas[feas.number == chosen]])
    table = rows[["number"] + objs + gains].copy()
    table.insert(0, " ", ["*" if n == chosen else "" for n in table.number])
    table.columns = [" ", "number"] + [with_unit(o) for o in objs] + gains
    with pd.option_context("display.width", 250, "display.max_columns", 60):
        lines.append(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    return "\n".join(lines)
