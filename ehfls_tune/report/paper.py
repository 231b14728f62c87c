"""Paper comparison: the paper's gains in this model (analogue of Tables 2–3, Figs 5–10).

``ehfls-tune paper-comparison`` regenerates ``results/paper_gains/`` (``--force``: the folder
holds an earlier run's files) or writes another folder (``-o``).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..control import get_controller
from ..model.paper_tables import PAPER_TABLES
from ..model.scenarios import Scenario
from ..safe_io import OutputError, atomic_write_text, atomic_write_with
from ..sim.simulate import simulate
from .figures import plot_traces

__all__ = [
    "PAPER_SCENARIOS",
    "PAPER_FILES",
    "PAPER_MARKER",
    "check_paper_outputs",
    "paper_comparison",
    "output_folder",
]

#: the paper's scenarios: random (multisine) force reference, step / random disturbance
PAPER_SCENARIOS = {
    d: Scenario(reference="multisine", disturbance=d, name=f"multisine/{d}") for d in ("step", "random")
}


#: the files ``paper-comparison`` writes into its folder
PAPER_FILES = ("table.csv", "table.md", "traces_step.png", "traces_random.png")

#: first line of ``table.md``: marks a folder written by ``paper-comparison``
PAPER_MARKER = "# Paper gains in the canonical model"


def _own_paper_file(p: Path) -> bool:
    """A file of a folder ``paper-comparison`` wrote: its name is one of :data:`PAPER_FILES`
    and the folder's ``table.md`` starts with :data:`PAPER_MARKER` (figures: or their mark)."""
    from ..safe_io import has_text_marker, is_own_figure

    if p.name not in PAPER_FILES:
        return False
    return has_text_marker(p.parent / "table.md", (PAPER_MARKER,), lines=1) or (
        p.suffix == ".png" and is_own_figure(p)
    )


def check_paper_outputs(out_dir: str | Path, force: bool = False) -> Path:
    """The output folder (created if missing) after checking every file to be written against
    the output rule (:func:`~ehfls_tune.safe_io.guard_output`): an existing one is replaced only
    if ``paper-comparison`` wrote it, and only with ``force``."""
    from ..safe_io import guard_output

    out = output_folder(out_dir)
    for name in PAPER_FILES:
        guard_output(out / name, "-o", own=_own_paper_file, what="paper-comparison file", force=force)
    return out


def paper_comparison(
    out_dir: str | Path = "results/paper_gains", n_sub: int = 10, force: bool = False
) -> pd.DataFrame:
    """Simulate PI, ABC and RASMC with the paper's gains on the paper's two scenarios;
    write ``table.csv``, ``table.md`` and one trace figure per disturbance (an existing
    folder of an earlier run is replaced only with ``force``; see :func:`check_paper_outputs`)."""
    out = check_paper_outputs(out_dir, force)
    scenarios = list(PAPER_SCENARIOS.values())
    rows, traces = [], {d: {} for d in PAPER_SCENARIOS}
    variants = [
        ("pi", "pi", {}),
        ("abc", "abc", {}),
        ("rasmc", "rasmc", {}),
        # the non-adaptive part of RASMC alone: shows the saturation comes from ε
        ("rasmc", "rasmc (ε = 0)", {"eps1": 0.0, "eps2": 0.0, "eps3": 0.0}),
    ]
    for name, label, override in variants:
        spec = get_controller(name)
        res = simulate(
            spec,
            spec.resolve("paper", override),
            scenarios,
            options=spec.resolve_options("paper"),
            n_sub=n_sub,
            traces=True,
        )
        for j, dist in enumerate(PAPER_SCENARIOS):
            s = res.run_summary(0, j)
            peak, rmse = PAPER_TABLES[(name, dist)]
            rows.append(
                {
                    "controller": label,
                    "disturbance": dist,
                    "peak_error_N": s["peak_error_N"],
                    "rmse_N": s["rmse_N"],
                    "chattering_energy_V2": s["chattering_energy_V2"],
                    "saturation_fraction": s["saturation_fraction"],
                    "diverged": s["diverged"],
                    "diverged_at_s": s["diverged_at_s"],
                    "paper_peak_N": peak,
                    "paper_rmse_N": rmse,
                }
            )
            traces[dist][f"{label}, paper gains"] = res.trace_frame(0, j)
    table = pd.DataFrame(rows)
    atomic_write_with(out / "table.csv", lambda tmp: table.to_csv(tmp, index=False), "table")
    atomic_write_text(out / "table.md", _markdown(table), "table")
    for dist, tr in traces.items():
        plot_traces(
            tr, out / f"traces_{dist}.png", title=f"paper gains, multisine reference, {dist} disturbance"
        )
    return table


def output_folder(path: str | Path) -> Path:
    """Create (with parents) or reuse an output folder that can be written; else a
    one-line :class:`OutputError` — checked before anything is simulated."""
    import os

    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputError(f"output folder {str(out)!r} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(
            f"cannot create output folder {str(out)!r}: {exc.strerror or type(exc).__name__}"
        ) from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write into output folder {str(out)!r}: permission denied")
    return out


def _markdown(table: pd.DataFrame) -> str:
    lines = [
        PAPER_MARKER,
        "",
        "Regenerate with `ehfls-tune paper-comparison` (writes this folder).",
        "Scenarios: multisine ('random force') reference, step / random disturbance, ideal sensors, "
        "2 s, n_sub = 10.  Paper values are the experimental Tables 2–3.",
        "",
        "| controller | disturbance | peak [N] | RMSE [N] | chattering [V²] | saturated | diverged | "
        "paper peak [N] | paper RMSE [N] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table.itertuples():
        if r.diverged:  # metrics up to the divergence would flatter the run
            lines.append(
                f"| {r.controller} | {r.disturbance} | — | — | — | — | "
                f"yes (t = {r.diverged_at_s:.3f} s) | {r.paper_peak_N} | {r.paper_rmse_N} |"
            )
            continue
        lines.append(
            f"| {r.controller} | {r.disturbance} | {r.peak_error_N:.1f} | {r.rmse_N:.1f} | "
            f"{r.chattering_energy_V2:.4g} | {100 * r.saturation_fraction:.1f} % | no | "
            f"{r.paper_peak_N} | {r.paper_rmse_N} |"
        )
    lines += [
        "",
        "What the paper's gains do in this model: PI (K_I = 0.025 V/N per sample) and RASMC "
        "(ε on the printed scale, far above the scale of the κ-consistent law) drive the valve into "
        "saturation for most of the run — a bang-bang limit cycle with errors of tens of kN; the "
        "printed ABC design (`scaling: paper`, k2 = 2.5e8) has closed-loop eigenvalues far beyond "
        "the 1 kHz sample rate and diverges within milliseconds.  With ε = 0 the paper's RASMC gains "
        "stay bounded but chatter between the valve limits (c1, c2 lie above the Nyquist rate of the 1 kHz loop).  None of them reproduces the "
        "paper's experimental numbers; the tuned gains of `results/compare_controllers/` do the "
        "comparison the paper intended.",
        "",
    ]
    return "\n".join(lines)
