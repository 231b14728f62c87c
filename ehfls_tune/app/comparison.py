"""Comparison studies: the Tables 2–3 analogue with tuned gains, beside the paper's gains."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..model.paper_tables import PAPER_TABLES
from ..report.figures import plot_traces
from ..safe_io import atomic_write_text, atomic_write_with, has_text_marker
from ..tuning.problem.tuning_problem import TuningProblem
from ..tuning.spec.names import FolderError
from ..tuning.spec.study_file import ComparisonSpec

__all__ = ["MD_MARK", "ROOT_TABLES", "check_comparison_root", "write_comparison"]

#: the first line of every comparison.md the toolkit writes (after "# <name>"): its marker
MD_MARK = ": controllers tuned on the same scenarios"
#: what a comparison run writes at the root of its results folder (beside <controller>/)
ROOT_TABLES = ("comparison.csv", "comparison.md")
_WAY_OUT = (
    "nothing written — use --results-dir DIR (or --study-name NEW) for a new folder, "
    "or --overwrite to replace them"
)


def _first_line(path: Path) -> str:
    try:
        with open(path, "rb") as fh:
            return fh.read(4096).split(b"\n", 1)[0].decode("utf-8", "replace").rstrip("\r")
    except OSError:
        return ""


def _is_png(path: Path) -> bool:
    try:
        with open(path, "rb") as fh:
            return fh.read(8) == b"\x89PNG\r\n\x1a\n"
    except OSError:
        return False


def check_comparison_root(spec: ComparisonSpec, root: Path, overwrite: bool = False) -> None:
    """The output rule for a comparison's root folder, checked before any sub-study runs.

    ``run`` writes ``comparison.csv``, ``comparison.md`` and ``traces_<scenario>.png`` at
    the root (beside one ``<controller>/`` results folder per controller).  As for a single
    study's folder (:func:`~ehfls_tune.tuning.store.ownership.check_folder_owner`) it replaces them
    only when they are its own: the root holds a ``comparison.csv`` that ``run`` wrote (its
    header line), a ``comparison.md`` with its first-line marker, PNG trace figures, and no
    results of a single-controller study nor of controllers this comparison does not tune.
    Anything else → one-line :class:`FolderError` with the way out; ``--overwrite`` replaces
    them.  Files that are not regular files (FIFOs, devices, folders) are refused always.
    """
    from ..api import COMPARISON_COLUMNS, read_comparison
    from ..rig.export import ExportError

    if not root.is_dir():
        return
    traces = sorted(root.glob("traces_*.png"))
    for p in [root / n for n in ROOT_TABLES] + traces:
        if (p.exists() or p.is_symlink()) and not p.is_file():
            raise FolderError(f"{p} is not a regular file; a comparison writes its table there — remove it")
    if overwrite:
        return
    single = [n for n in ("study.json", "trials.csv") if (root / n).exists()]
    if single:
        raise FolderError(
            f"{root} holds the results of a single-controller study ({', '.join(single)}); a comparison "
            f"is not written into it — {_WAY_OUT}"
        )
    csv, md = root / "comparison.csv", root / "comparison.md"
    if not csv.is_file():
        present = [p.name for p in [md, *traces] if p.is_file()]
        if present:
            raise FolderError(
                f"{root} holds {', '.join(present)} but no comparison results (no comparison.csv); "
                f"not replaced — {_WAY_OUT}"
            )
        return
    if _first_line(csv) != ",".join(COMPARISON_COLUMNS):
        raise FolderError(
            f"{csv} is not a comparison table written by ehfls_tune (its first line is not the "
            f"header run writes); not replaced — {_WAY_OUT}"
        )
    if md.is_file() and not has_text_marker(md, (MD_MARK,), lines=1):
        raise FolderError(
            f"{md} is not a comparison summary written by ehfls_tune (its first line is not "
            f"'# <name>{MD_MARK}'); not replaced — {_WAY_OUT}"
        )
    foreign = [p.name for p in traces if not _is_png(p)]
    if foreign:
        raise FolderError(
            f"{root} holds {', '.join(foreign)}, not a figure written by ehfls_tune; not replaced — {_WAY_OUT}"
        )
    tuned = set(spec.controllers)
    others = sorted(p.name for p in root.iterdir() if (p / "study.json").is_file() and p.name not in tuned)
    try:
        listed = set(read_comparison(csv).controller)
    except ExportError:
        listed = tuned  # a damaged table of its own: written anew from the sub-studies
    others = sorted(set(others) | (listed - tuned))
    if others:
        raise FolderError(
            f"{root} holds results of controller(s) {', '.join(others)} that this comparison "
            f"({', '.join(spec.controllers)}) does not tune (another comparison of that name?); {_WAY_OUT}"
        )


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
        f"# {spec.name}{MD_MARK}",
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
