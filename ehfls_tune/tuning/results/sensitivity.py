"""One-at-a-time sensitivity of a chosen trial: every objective and constraint value g for
−10 % and +10 % on each tuned gain (``ehfls-tune sensitivity``, docs/sensitivity.md).

The centre and the 2·d moved points are one batched :meth:`TuningProblem.evaluate` call on
the study's own scenarios; the centre must reproduce the trial's trials.csv values
(:func:`~.evidence.compare_evaluation`), so every change is measured against numbers the
results folder vouches for.  A moved point may leave the search box (evaluated anyway,
flagged ``outside_box``), become infeasible or diverge (its objectives then hold the
worst-case scores of :mod:`.problem`; flagged ``diverged``, never an error).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..problem.constraints import constraint_unit
from ..spec.labels import objective_title, unit_of

__all__ = ["STEP", "SIDES", "sensitivity", "ranked", "shown_unit", "sensitivity_text"]

#: the relative step of each side [fraction of the gain's value]
STEP = 0.10
#: the JSON keys of the two sides, in the order they are evaluated
SIDES = {"minus_10": -STEP, "plus_10": +STEP}


def _point(centre: np.ndarray, i: int, factor: float) -> np.ndarray:
    x = centre.copy()
    x[i] = centre[i] * factor
    return x


def sensitivity(problem, row, results_dir: str | Path = ".", verify: bool = True) -> dict:
    """The JSON-ready sensitivity of the trials.csv ``row`` of ``problem``'s study.

    Keys: ``trial``, ``step`` (0.1), ``n_points`` (1 + 2·d, one batch), ``wall_s``;
    ``objectives`` and ``constraints``: name → ``{unit, centre}`` (constraints by their
    trials.csv column ``g_<type>``); ``gains``: tuned gain → ``{value, unit, low, high,
    log, effect, minus_10, plus_10}``, each side ``{value, outside_box, feasible, diverged,
    objectives, constraints, delta_objectives, delta_constraints}`` (values in the units
    above; delta = side − centre) or ``{value, outside_box, refused}`` when the controller
    refuses the moved gain set; ``effect``: the largest |delta| of the first objective.
    ``verify``: the centre must reproduce the row (an edited trials.csv is refused with an
    :class:`~.evidence.EvidenceError`)."""
    from ...control import GainError
    from .evidence import compare_evaluation

    names = list(problem.names)
    centre = np.array([float(row[n]) for n in names])
    units = {g.name: g.unit for g in problem.controller.gains}
    points, where, refused = [centre], [("centre", -1)], {}
    for i, n in enumerate(names):
        for side, step in SIDES.items():
            x = _point(centre, i, 1.0 + step)
            try:
                problem.gains_of(x)
            except GainError as exc:  # a moved gain set the controller does not take
                refused[(n, side)] = (x, str(exc))
                continue
            points.append(x)
            where.append((side, i))
    t0 = time.perf_counter()
    ev = problem.evaluate(np.array(points))
    wall = time.perf_counter() - t0
    if verify and str(row.get("state", "COMPLETE")) == "COMPLETE":
        compare_evaluation(Path(results_dir), problem, row, ev, 0)
    onames = problem.objective_names
    cnames = [f"g_{c}" for c in problem.constraint_names]
    div = problem.constraint_names.index("diverged")

    def values(k: int) -> tuple[dict, dict]:
        return (
            {o: float(ev.F[k, j]) for j, o in enumerate(onames)},
            {c: float(ev.G[k, j]) for j, c in enumerate(cnames)},
        )

    f0, g0 = values(0)
    out: dict = {
        "trial": int(row["number"]),
        "step": STEP,
        "n_points": len(points),
        "wall_s": wall,
        "objectives": {o: {"unit": unit_of(o), "title": objective_title(o), "centre": f0[o]} for o in onames},
        "constraints": {c: {"unit": constraint_unit(c[2:]), "centre": g0[c]} for c in cnames},
        "feasible": bool(np.all(ev.G[0] <= 0)),
        "gains": {},
    }
    for i, n in enumerate(names):
        lo, hi, log = problem.spec.bounds(n)
        out["gains"][n] = {
            "value": float(centre[i]),
            "unit": units.get(n, ""),
            "low": float(lo),
            "high": float(hi),
            "log": bool(log),
        }
    for k, (side, i) in enumerate(where):
        if side == "centre":
            continue
        n = names[i]
        f, g = values(k)
        x = float(points[k][i])
        lo, hi = out["gains"][n]["low"], out["gains"][n]["high"]
        out["gains"][n][side] = {
            "value": x,
            "outside_box": not lo <= x <= hi,
            "feasible": bool(np.all(ev.G[k] <= 0)),
            "diverged": bool(ev.G[k, div] > 0),
            "objectives": f,
            "constraints": g,
            "delta_objectives": {o: f[o] - f0[o] for o in onames},
            "delta_constraints": {c: g[c] - g0[c] for c in cnames},
        }
    for (n, side), (x, msg) in refused.items():
        lo, hi = out["gains"][n]["low"], out["gains"][n]["high"]
        xi = float(x[names.index(n)])
        out["gains"][n][side] = {"value": xi, "outside_box": not lo <= xi <= hi, "refused": msg}
    first = onames[0]
    for entry in out["gains"].values():
        deltas = [abs(entry[s]["delta_objectives"][first]) for s in SIDES if "delta_objectives" in entry[s]]
        entry["effect"] = max(deltas, default=0.0)
    return out


def ranked(data: dict, key: str, column: str) -> list[str]:
    """Tuned gains by their largest |delta| of ``column`` (``key``: ``delta_objectives`` or
    ``delta_constraints``), largest first; diverged or refused sides do not rank."""

    def effect(n):
        e = data["gains"][n]
        return max(
            (
                abs(e[s][key][column])
                for s in SIDES
                if key in e[s] and not e[s]["diverged"] and np.isfinite(e[s][key][column])
            ),
            default=0.0,
        )

    return sorted(data["gains"], key=effect, reverse=True)


def shown_unit(unit: str) -> str:
    """A unit as tables and figures print it: the dimensionless ``1`` as nothing."""
    return "" if unit == "1" else unit


def _side_text(side: dict, key: str, column: str) -> str:
    if "refused" in side:
        return "refused"
    if side["diverged"]:
        return "diverged"
    return f"{side[key][column]:+.4g}"


def _flags(side: dict) -> str:
    out = []
    if side.get("outside_box"):
        out.append("outside box")
    if "refused" in side:
        out.append("refused")
    elif side["diverged"]:
        out.append("diverged")
    elif not side["feasible"]:
        out.append("infeasible")
    return ", ".join(out)


def sensitivity_text(data: dict, folder: str | Path, kind: str) -> str:
    """The text of ``ehfls-tune sensitivity``: one table per objective and constraint, rows
    the tuned gains ranked by effect, columns the change for −10 % and +10 %."""
    lines = [
        f"{folder}: trial {data['trial']} ({kind}), "
        f"{'feasible' if data['feasible'] else 'INFEASIBLE'}; ±{100 * data['step']:g} % on each tuned gain "
        f"({data['n_points']} points in one batch, {data['wall_s']:.1f} s)",
    ]
    notes = []
    for n, e in data["gains"].items():
        for s, pct in (("minus_10", "−10 %"), ("plus_10", "+10 %")):
            f = _flags(e[s])
            if f:
                notes.append(f"  {n} {pct} = {e[s]['value']:.6g} {e['unit']}: {f}")
    lines += (
        ["points that leave the search box or are not feasible:"] + notes
        if notes
        else ["every point is inside the search box and feasible"]
    )
    width = max(len(n) for n in data["gains"])
    blocks = [
        ("delta_objectives", o, v["unit"], f"{o}: {v['title']}", v["centre"])
        for o, v in data["objectives"].items()
    ]
    blocks += [
        ("delta_constraints", c, v["unit"], f"{c} [{shown_unit(v['unit']) or 'dimensionless'}]", v["centre"])
        for c, v in data["constraints"].items()
        if c != "g_diverged"
    ]
    for key, col, unit, title, c0 in blocks:
        u = f" {shown_unit(unit)}" if shown_unit(unit) else ""
        lines += ["", f"{title} — centre {c0:.6g}{u}; change for:"]
        lines.append(f"  {'gain':<{width}}  {'value':>12}  {'−10 %':>11}  {'+10 %':>11}")
        for n in ranked(data, key, col):
            e = data["gains"][n]
            lines.append(
                f"  {n:<{width}}  {e['value']:>12.6g}  {_side_text(e['minus_10'], key, col):>11}  "
                f"{_side_text(e['plus_10'], key, col):>11}"
            )
    return "\n".join(lines)
