"""Study figures: Pareto front, convergence, best trial's traces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .figures import new_figure, plot_traces, save_figure


def pareto_figure(
    df: pd.DataFrame, names: list[str], path: Path, paper=None, chosen: int | None = None
) -> Path:
    """First two objectives of every complete trial; feasible / infeasible / front marked,
    and the chosen trial (default: the knee of the feasible front, what best.yaml holds)."""
    from ..tuning.labels import objective_title
    from ..tuning.results import best_trial_number, pareto_mask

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
    from ..tuning.labels import objective_title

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
