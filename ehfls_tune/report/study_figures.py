"""Study figures: Pareto front, convergence, best trial's traces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .figures import new_figure, plot_traces, save_figure

__all__ = ["pareto_figure", "convergence_figure", "trace_figure", "tornado_figure"]


def pareto_figure(
    df: pd.DataFrame, names: list[str], path: Path, paper=None, chosen: int | None = None
) -> Path:
    """First two objectives of every complete trial; feasible / infeasible / front marked,
    and the chosen trial (default: the knee of the feasible front, what best.yaml holds)."""
    from ..tuning.results.trials import best_trial_number, pareto_mask
    from ..tuning.spec.labels import objective_title

    fig = new_figure((6.5, 5))
    ax = fig.subplots()
    done = df[df.state == "COMPLETE"]
    feas, infeas = done[done.feasible], done[~done.feasible]
    ax.scatter(infeas[names[0]], infeas[names[1]], s=10, c="0.75", marker="x", label="infeasible")
    ax.scatter(feas[names[0]], feas[names[1]], s=12, c="tab:blue", alpha=0.6, label="feasible")
    if len(feas):
        front = feas[pareto_mask(feas[names].to_numpy(float))].sort_values(names[0])
        ax.plot(front[names[0]], front[names[1]], "o-", c="tab:red", ms=4, label="Pareto front")
        knee = best_trial_number(df, names) if chosen is None else chosen
        row = df[df.number == knee]
        if len(row):
            ax.scatter(
                row[names[0]],
                row[names[1]],
                marker="D",
                s=80,
                facecolors="none",
                edgecolors="k",
                linewidths=1.5,
                zorder=5,
                label=f"knee (trial {int(knee)}, best.yaml)",
            )
    if paper is not None:
        ax.scatter([paper[0]], [paper[1]], marker="*", s=150, c="k", label="paper gains")
    ax.set_xscale("log")
    ax.set_yscale("symlog" if (done[names[1]] <= 0).any() else "log")
    ax.set_xlabel(objective_title(names[0]))
    ax.set_ylabel(objective_title(names[1]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)


def convergence_figure(df: pd.DataFrame, name: str, path: Path) -> Path:
    """Every trial's value (feasible / infeasible) and the best feasible value so far,
    drawn on top, against the trial number."""
    from ..tuning.spec.labels import objective_title

    fig = new_figure((6.5, 4))
    ax = fig.subplots()
    d = df.sort_values("number")
    feas = d.feasible.to_numpy(bool)
    vals = np.where(feas, d[name].astype(float), np.nan)
    best = np.minimum.accumulate(np.where(np.isnan(vals), np.inf, vals))  # carried over infeasible trials
    best[np.isinf(best)] = np.nan
    ax.scatter(d.number[~feas], d[name][~feas], s=5, c="0.72", alpha=0.6, lw=0, label="infeasible trial")
    ax.scatter(d.number[feas], d[name][feas], s=6, c="tab:blue", alpha=0.45, lw=0, label="feasible trial")
    ax.step(d.number, best, where="post", c="tab:red", lw=2.2, zorder=4, label="best feasible so far")
    if len(d[name].dropna()) and np.all(d[name].dropna() > 0):
        ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel(objective_title(name))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)


def trace_figure(result, path: Path, title: str = "", max_instances: int = 4) -> Path:
    """Traces of candidate 0 on its first instances (one line per scenario)."""
    labels = result.instances.labels
    traces = {labels[j]: result.trace_frame(0, j) for j in range(min(len(labels), max_instances))}
    return plot_traces(traces, path, title=title)


def tornado_figure(data: dict, path: Path, title: str = "") -> Path:
    """Tornado plot of :func:`~ehfls_tune.tuning.results.sensitivity.sensitivity`: one panel per
    objective and constraint value g (``g_diverged`` left out: the text marks diverged points),
    a bar per tuned gain and side (−10 %, +10 %) of its change from the centre in the
    panel's unit, gains sorted by effect (largest on top).  Infeasible points are hatched,
    diverged or refused ones drawn as a grey × at 0 (their scores are worst-case bounds), a
    point outside the search box marked † on the gain's label."""
    from ..tuning.results.sensitivity import SIDES, ranked, shown_unit

    panels = [("delta_objectives", o, v["unit"], o, v["centre"]) for o, v in data["objectives"].items()]
    panels += [
        ("delta_constraints", c, v["unit"], c, v["centre"])
        for c, v in data["constraints"].items()
        if c != "g_diverged"
    ]
    n_g = len(data["gains"])
    ncol = 1 if len(panels) == 1 else 2
    nrow = (len(panels) + ncol - 1) // ncol
    fig = new_figure((5.2 * ncol, 0.9 + nrow * (0.45 * n_g + 1.1)))
    axes = np.atleast_1d(fig.subplots(nrow, ncol, squeeze=False).ravel())
    colours = {"minus_10": "tab:blue", "plus_10": "tab:orange"}
    labels = {"minus_10": "−10 %", "plus_10": "+10 %"}
    for ax, (key, col, unit, name, centre) in zip(axes, panels):
        unit = shown_unit(unit)
        order = ranked(data, key, col)[::-1]  # largest effect on top
        y = np.arange(len(order))
        for s, off in zip(SIDES, (-0.18, 0.18)):
            for j, n in enumerate(order):
                side = data["gains"][n][s]
                if "refused" in side or side["diverged"]:
                    ax.plot([0], [j + off], "x", c="0.4", ms=7)
                    continue
                d = side[key][col]
                ax.barh(
                    j + off,
                    d,
                    height=0.34,
                    color=colours[s],
                    hatch="//" if not side["feasible"] else None,
                    edgecolor="k" if not side["feasible"] else colours[s],
                    lw=0.5,
                )
        ax.axvline(0, c="k", lw=0.8)
        ax.set_yticks(y)
        ax.set_yticklabels(
            [n + (" †" if any(data["gains"][n][s].get("outside_box") for s in SIDES) else "") for n in order],
            fontsize=8,
        )
        u = f" [{unit}]" if unit else ""
        ax.set_xlabel(f"change of {name}{u}", fontsize=8)
        ax.set_title(f"{name}: centre {centre:.4g}" + (f" {unit}" if unit else ""), fontsize=9)
        ax.tick_params(axis="x", labelsize=7)
        ax.grid(True, axis="x", alpha=0.3)
    for ax in axes[len(panels) :]:
        ax.set_visible(False)
    from matplotlib.patches import Patch

    handles = [Patch(color=colours[s], label=labels[s]) for s in SIDES]
    extra = (
        "g ≤ 0 feasible (a margin's g = requirement − margin) · hatched: the point is infeasible · "
        "grey ×: diverged or refused · †: a side outside the search box"
    )
    fig.legend(handles=handles, loc="upper right", fontsize=8, frameon=False, ncol=2)
    fig.suptitle(
        title or f"sensitivity of trial {data['trial']}: ±10 % on each gain", fontsize=10, x=0.02, ha="left"
    )
    fig.text(0.01, 0.005, extra, fontsize=7, color="0.35")
    fig.tight_layout(rect=(0, 0.02, 1, 1 - 0.3 / fig.get_figheight()))
    return save_figure(fig, path)
