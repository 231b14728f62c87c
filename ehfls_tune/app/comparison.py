"""Comparison studies: the Tables 2–3 analogue with tuned gains, beside the paper's gains."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..model.paper_tables import PAPER_TABLES
from ..report.figures import plot_traces
from ..safe_io import atomic_write_text, atomic_write_with
from ..tuning.problem import TuningProblem
from ..tuning.spec import ComparisonSpec


def write_comparison(spec: ComparisonSpec, base: Path, runs: list, root: Path) -> pd.DataFrame:
    """Per controller and scenario instance: peak and RMSE of the best tuned trial and of the
    paper gains; writes comparison.csv, comparison.md and one trace figure per scenario."""
    rows, traces = [], {}
    for run in runs:
        problem = TuningProblem(run.spec, base)
        ctrl = problem.controller
        evals = []
        best = run.info.get("best_trial")
        if best is not None:
            df = pd.read_csv(run.results_dir / "trials.csv")
            r = df[df.number == best].iloc[0]
            evals.append(
                (
                    "tuned",
                    problem.evaluate_gains(
                        [problem.gains_of({n: float(r[n]) for n in problem.names})], traces=True
                    ),
                )
            )
        paper = problem.evaluate_preset("paper")
        if paper is not None:
            evals.append(("paper", paper))
        for label, ev in evals:
            res = ev.result
            for j, inst in enumerate(res.instances.labels):
                s = res.run_summary(0, j)
                rows.append(
                    {
                        "controller": ctrl.name,
                        "gains": label,
                        "scenario": inst,
                        "peak_error_N": s["peak_error_N"],
                        "rmse_N": s["rmse_N"],
                        "chattering_energy_V2": s["chattering_energy_V2"],
                        "saturation_fraction": s["saturation_fraction"],
                        "diverged": s["diverged"],
                    }
                )
                if label == "tuned":
                    traces.setdefault(inst, {})[f"{ctrl.name} (tuned)"] = res.trace_frame(0, j)
    table = pd.DataFrame(rows)
    atomic_write_with(root / "comparison.csv", lambda tmp: table.to_csv(tmp, index=False))
    for inst, tr in traces.items():
        atomic_write_with(
            root / f"traces_{inst.replace('/', '_')}.png",
            lambda tmp, tr=tr, inst=inst: plot_traces(tr, tmp, title=f"tuned gains on {inst}"),
        )
    atomic_write_text(root / "comparison.md", _markdown(spec, table))
    return table


def _markdown(spec: ComparisonSpec, table: pd.DataFrame) -> str:
    lines = [
        f"# {spec.name}: controllers tuned on the same scenarios",
        "",
        spec.description,
        "",
        "Regenerate with `ehfls-tune run studies/compare_controllers.yaml`.  Paper columns: the "
        "experimental Tables 2–3 (rig, not this model).",
        "",
        "| controller | gains | scenario | peak [N] | RMSE [N] | chattering [V²] | saturated | paper peak | paper RMSE |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table.itertuples():
        dist = r.scenario.split("/")[1] if "/" in r.scenario else ""
        paper = PAPER_TABLES.get((r.controller, dist), ("—", "—"))
        if r.diverged:
            lines.append(
                f"| {r.controller} | {r.gains} | {r.scenario} | diverged | — | — | — | {paper[0]} | {paper[1]} |"
            )
            continue
        lines.append(
            f"| {r.controller} | {r.gains} | {r.scenario} | {r.peak_error_N:.1f} | {r.rmse_N:.2f} | "
            f"{r.chattering_energy_V2:.3g} | {100 * r.saturation_fraction:.1f} % | {paper[0]} | {paper[1]} |"
        )
    return "\n".join(lines) + "\n"
