"""Write the results folder ``results/<study>/``: study.json, trials.csv, pareto.csv, best.yaml,
summary.md, figures.

Everything is regenerated from the study storage, so an interrupted or resumed study
always writes complete, consistent files.  Reading the trials and choosing one
(feasibility, Pareto front, knee, best) is ``tuning/results/trials.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import optuna
import pandas as pd

from ..safe_io import atomic_write_text, atomic_write_with
from ..schema import numeric_stack
from ..tuning.problem.tuning_problem import TuningProblem
from ..tuning.results.trials import best_trial_number, pareto_mask, trials_frame
from ..tuning.search.searches import search_of
from ..tuning.spec.labels import objective_title
from ..tuning.store.storage import safe_url

__all__ = ["write_results", "write_best_yaml", "portable_base_dir"]


def write_results(
    study: optuna.Study, problem: TuningProblem, out: Path, study_name: str, storage: str
) -> dict:
    """Write every output file; returns a small summary dict."""
    from ..report.study_figures import convergence_figure, pareto_figure, trace_figure

    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(
        out / "study.json",
        json.dumps(
            {
                "spec": problem.spec.model_dump(mode="json"),
                "base_dir": portable_base_dir(problem.base_dir, out),
                "study_name": study_name,
                "problem_hash": problem.spec.problem_hash(problem.base_dir),
                "versions": numeric_stack(),
                **_file_record(problem),
            },
            indent=1,
        ),
    )
    df = trials_frame(study, problem)
    atomic_write_with(out / "trials.csv", lambda tmp: df.to_csv(tmp, index=False))
    names = problem.objective_names
    info: dict = {
        "n_trials": int(len(df)),
        "n_complete": int((df.state == "COMPLETE").sum()),
        "n_feasible": int(df.feasible.sum()),
    }
    paper = problem.evaluate_preset("paper")
    if len(names) > 1:
        feas = df[df.feasible]
        front = feas[pareto_mask(feas[names].to_numpy(float))] if len(feas) else feas
        atomic_write_with(
            out / "pareto.csv", lambda tmp: front.sort_values(names[0]).to_csv(tmp, index=False)
        )
        atomic_write_with(
            out / "pareto.png",
            lambda tmp: pareto_figure(df, names, tmp, paper=None if paper is None else paper.F[0]),
        )
        info["n_pareto"] = int(len(front))
    best = best_trial_number(df, names)
    info["best_trial"] = best
    atomic_write_with(out / "convergence.png", lambda tmp: convergence_figure(df, names[0], tmp))
    if best is not None:
        row = df[df.number == best].iloc[0]
        gains = problem.gains_of({n: float(row[n]) for n in problem.names})
        ev = problem.evaluate_gains([gains], traces=True)
        atomic_write_with(
            out / "best_traces.png",
            lambda tmp: trace_figure(ev.result, tmp, title=f"{study_name}: trial {best}"),
        )
        write_best_yaml(out / "best.yaml", problem, study_name, int(best), gains, row)
        info["best"] = {n: float(row[n]) for n in names}
        from ..tuning.results.show import gains_at_bound

        info["at_bound"] = gains_at_bound(problem.spec, {g: float(row[g]) for g in problem.names})
    from ..tuning.store.trial_store import LOCAL_RUNS_ATTR

    local_runs = study.user_attrs.get(LOCAL_RUNS_ATTR, [])
    atomic_write_text(
        out / "summary.md",
        _summary(problem, df, info, paper, study_name, storage)
        + _local_summary(local_runs, problem.objective_names[0]),
    )
    return info


def _file_record(problem: TuningProblem) -> dict:
    """sha256 of the study's recorded signal files and of its plant file (none: no key,
    study.json unchanged); what ``export``/``report``/``show`` re-check (tuning/results/evidence.py)."""
    from ..tuning.spec.checks import file_digests

    d = file_digests(problem.spec, Path(problem.base_dir))
    rec: dict = {"file_sha256": d} if d else {}
    plant = problem.spec.plant_model(Path(problem.base_dir)) if problem.spec.plant else None
    if plant is not None:
        rec["plant_sha256"] = plant.sha256
    return rec


def write_best_yaml(
    path: Path, problem: TuningProblem, study_name: str, trial: int, gains: dict, row: pd.Series
) -> None:
    """best.yaml in the rig export format (docs/export-files.md), violations written in."""
    from ..rig.export import export_trial_file

    export_trial_file(path, problem, study_name, trial, gains, row)


def _summary(
    problem: TuningProblem, df: pd.DataFrame, info: dict, paper, study_name: str, storage: str
) -> str:
    spec = problem.spec
    names = problem.objective_names
    lines = [
        f"# Study `{study_name}`",
        "",
        spec.description or "",
        "",
        f"* controller: **{spec.controller}** {problem.options or ''}",
        f"* tuned gains: {', '.join(problem.names)}; fixed: "
        + (", ".join(f"{k}={v:g}" for k, v in spec.fixed.items()) or "none"),
        f"* scenarios: {_scenario_count(spec, problem)}, {spec.duration_s:g} s, n_sub={spec.n_sub}",
        f"* objectives: {'; '.join(f'`{n}` = {objective_title(n)}' for n in names)}; "
        f"constraints: {', '.join(problem.constraint_names)}",
        f"* optimiser: {search_of(spec).describe(spec.optimizer)}",
        f"* storage: `{safe_url(storage)}`; problem hash `{spec.problem_hash()}`",
        f"* trials: {info['n_trials']} ({info['n_complete']} complete, {info['n_feasible']} feasible)",
        "",
    ]
    if info.get("best_trial") is None:
        lines += ["**No feasible trial.**", ""]
    else:
        best = df[df.number == info["best_trial"]].iloc[0]
        lines += [
            f"## Best trial: {info['best_trial']}"
            + (" (knee of the Pareto front)" if len(names) > 1 else ""),
            "",
            "| objective | best trial | paper gains |",
            "|---|---|---|",
        ]
        for i, n in enumerate(names):
            pv = (
                "—"
                if paper is None
                else (f"{paper.F[0, i]:.4g}" + (" (diverged)" if paper.G[0, 0] > 0 else ""))
            )
            lines.append(f"| {objective_title(n)} | {best[n]:.4g} | {pv} |")
        lines += ["", "| gain | value | unit |", "|---|---|---|"]
        lines += [f"| {n} | {best[n]:.6g} | {problem.controller.gain(n).unit} |" for n in problem.names]
        for n, side in info.get("at_bound", {}).items():
            low, high, _ = spec.bounds(n)
            lines += [
                "",
                f"Note: {n} = {best[n]:.6g} {problem.controller.gain(n).unit} is at the {side} bound "
                f"{high if side == 'high' else low:g} of the search box (within 1 % of its range): "
                "the optimum may lie beyond it (widen the range).",
            ]
        lines += [
            "",
            "Files: `trials.csv`, `best.yaml`, `convergence.png`, `best_traces.png`"
            + (", `pareto.csv`, `pareto.png`" if len(names) > 1 else "")
            + ".",
        ]
    return "\n".join(lines) + "\n"


def _scenario_count(spec, problem: TuningProblem) -> str:
    """'2' or '2 (130 instances: scenario × sampled plant)' when plants are sampled."""
    n_inst = len(problem.instances.labels)
    if n_inst == len(spec.scenarios):
        return str(len(spec.scenarios))
    return f"{len(spec.scenarios)} ({n_inst} instances: scenario × sampled plant)"


def portable_base_dir(base: Path, out: Path) -> str:
    """The study file's folder relative to the results folder (no machine path in study.json)."""
    import os

    try:
        return Path(os.path.relpath(Path(base).resolve(), Path(out).resolve())).as_posix()
    except ValueError:  # another drive (Windows): nothing relative exists
        return str(Path(base).resolve())


def _local_summary(runs: list[dict], objective: str) -> str:
    """Local refinements: start → end on the exact simulator, flagged when worse."""
    if not runs:
        return ""
    lines = [
        "",
        "## Local refinement (exact simulator)",
        "",
        f"| start trial | method | {objective} start | {objective} end | iterations | "
        "first-order optimality | wall [s] | note |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        note = (
            "WORSE than its warm start (kept the start as best)" if r.get("worse_than_start") else "improved"
        )
        if not r.get("feasible_end", True):
            note += "; end point infeasible"
        opt = r.get("first_order_optimality")
        lines.append(
            f"| {r['start_trial']} | {r.get('method', 'ipopt')} | {r['exact_start']:.6g} | "
            f"{r['exact_end']:.6g} | {r.get('iterations')} | "
            f"{'—' if opt is None else f'{opt:.3g}'} | {r['wall_s']:.1f} | {note} |"
        )
    return "\n".join(lines) + "\n"
