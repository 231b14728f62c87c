"""The table of ``ehfls-tune show results/<study>``: best feasible trials with units, the
chosen trial (best, or the knee of a Pareto front: what best.yaml and ``export --best``
hold) marked and always listed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..spec.labels import objective_title, unit_of, with_unit
from .trials import best_trial_number

__all__ = ["AT_BOUND_RTOL", "gains_at_bound", "gain_units", "show_data", "show_text"]

#: a tuned gain within this fraction of its search box (the unit box of
#: :class:`~.search_space.SearchSpace`: log10 of a log-scaled gain) of a bound is flagged
AT_BOUND_RTOL = 0.01


def gains_at_bound(spec, gains: dict[str, float], rtol: float = AT_BOUND_RTOL) -> dict[str, str]:
    """Tuned gains of ``gains`` within ``rtol`` of a bound, measured in the search box (the
    unit box the searches move in: 1 % of the range, of its decades for a log-scaled gain;
    a bound of 0 or a narrow range are measured the same way): name → ``"low"`` /
    ``"high"`` (the search may have wanted to go further)."""
    from ..problem.search_space import SearchSpace

    space = SearchSpace.from_spec(spec)
    x = np.array([[float(gains[n]) for n in space.names]])
    with np.errstate(divide="ignore", invalid="ignore"):  # log10(0) of a value outside a log box
        u = space.to_unit(x)[0]
    out = {}
    for name, ui in zip(space.names, u):
        if ui >= 1.0 - rtol:
            out[name] = "high"
        elif ui <= rtol:
            out[name] = "low"
    return out


def gain_units(spec) -> dict[str, str]:
    """Tuned gain → its unit (the controller's gain table)."""
    from ...control import get_controller

    units = {g.name: g.unit for g in get_controller(spec.controller).gains}
    return {n: units.get(n, "") for n in spec.tune}


def show_data(spec, df: pd.DataFrame, folder: str | Path, top: int = 10) -> dict:
    """What ``show --json`` prints: counts, objectives with units, the chosen trial, the gains
    it has at a bound of the search range, and the ``top`` feasible trials (plus the chosen)."""
    objs = [o.label for o in spec.objectives]
    feas = df[df.feasible].sort_values(objs[0])
    chosen = best_trial_number(df, objs) if not feas.empty else None
    rows = feas.head(top)
    if chosen is not None and chosen not in set(rows.number):
        rows = pd.concat([rows, feas[feas.number == chosen]])
    at_bound = {}
    if chosen is not None:
        row = df[df.number == chosen].iloc[0]
        at_bound = gains_at_bound(spec, {g: row[g] for g in spec.tune})
    return {
        "results_folder": str(folder),
        "n_trials": int(len(df)),
        "n_feasible": int(df.feasible.sum()),
        "objectives": {o: unit_of(o) for o in objs},
        "gain_units": gain_units(spec),
        "chosen_trial": chosen,
        "chosen_kind": "knee" if len(objs) > 1 else "best",
        "at_bound": at_bound,
        "trials": [
            {
                "number": int(r.number),
                "objectives": {o: float(r[o]) for o in objs},
                "gains": {g: float(r[g]) for g in spec.tune},
            }
            for _, r in rows.iterrows()
        ],
    }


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
    units = gain_units(spec)
    table.columns = [" ", "number"] + [with_unit(o) for o in objs] + [f"{g} [{units[g]}]" for g in gains]
    with pd.option_context("display.width", 250, "display.max_columns", 60):
        lines.append(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    best = df[df.number == chosen].iloc[0]
    for name, side in gains_at_bound(spec, {g: best[g] for g in gains}).items():
        low, high, log = spec.bounds(name)
        lines.append(
            f"  note: trial {chosen} has {name} = {best[name]:.6g} {units[name]} at the {side} bound "
            f"{high if side == 'high' else low:g} of the search box (within 1 % of its range"
            f"{', in decades' if log else ''}): the optimum may lie beyond it (widen the range)"
        )
    return "\n".join(lines)
