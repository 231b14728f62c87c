"""``ehfls-tune run``, ``worker``, ``show``, ``report``, ``paper-comparison``: studies and their
results folders."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..safe_io import check_regular_file
from .cli_support import (
    UserError,
    abandoned,
    interrupted_outside_batch,
    results_interrupted,
)

__all__ = ["run", "worker", "show", "sensitivity", "report", "paper_comparison_cmd", "COMMANDS"]


@click.command()
@click.argument("study_file", metavar="STUDY.yaml")
@click.option(
    "--n-trials",
    type=click.IntRange(1, 10_000_000),
    default=None,
    help="total complete trials (default: the study file's)",
)
@click.option("--storage", default=None, help="Optuna storage URL (default: SQLite in results/<study>/)")
@click.option("--study-name", default=None, help="store under another name (a new study)")
@click.option("--results-dir", default="results", show_default=True, help="root of results folders")
@click.option("--quiet", is_flag=True, help="no progress bar")
@click.option(
    "--workers",
    type=click.IntRange(1, 256),
    default=1,
    help="local worker processes on the same storage (needs PostgreSQL for > 1)",
)
@click.option(
    "--cluster",
    default=None,
    metavar="ADDRESS",
    help="evaluate every batch on a Dask distributed cluster: its scheduler tcp://HOST:PORT, or local:N "
    "(N local worker processes); the search stays here, same trials (docs/distributed.md)",
)
@click.option(
    "--overwrite", is_flag=True, help="replace a results folder that holds results this run does not continue"
)
@click.option("--json", "as_json", is_flag=True, help="print one JSON object (the run summary) on stdout")
@click.option(
    "-v", "--verbose", is_flag=True, help="also print the storage, the optimiser and the files written"
)
def run(
    study_file,
    n_trials,
    storage,
    study_name,
    results_dir,
    quiet,
    workers,
    cluster,
    overwrite,
    as_json,
    verbose,
):
    """Run or resume a tuning study and write results/<study>/."""
    from ..tuning.search.interrupt import Abandoned
    from .run import ResultsInterrupted, run_study

    try:
        r = run_study(
            study_file,
            n_trials=n_trials,
            storage=storage,
            study_name=study_name,
            results_root=results_dir,
            progress=not quiet,
            workers=workers,
            overwrite=overwrite,
            cluster=cluster,
        )
    except ResultsInterrupted as exc:  # a signal while the results folder was written
        results_interrupted(exc)
    except Abandoned:  # the second signal of a search: its batch abandoned
        abandoned()
    except KeyboardInterrupt:  # a first signal outside the search loop
        interrupted_outside_batch()
    from .run import run_summary

    summary = run_summary(r)
    if as_json:
        from .cli_support import echo_json

        echo_json(summary)
        if r.interrupted:
            sys.exit(130)
        return
    if r.interrupted:
        click.echo(
            f"{r.study_name}: interrupted after finishing the current batch: {r.n_new} new trials kept; "
            f"{summary['n_complete']} complete — results in {r.results_dir}/ (rerun to continue)",
            err=True,
        )
        sys.exit(130)
    if r.up_to_date:
        click.echo(f"{r.results_dir}/ is up to date: nothing new to compute, files left as they are")
    click.echo(f"{r.study_name}: {r.n_new} new trials in {r.wall_s:.1f} s; {summary['best_line']}")
    if summary.get("at_bound"):
        click.echo(
            "note: "
            + ", ".join(f"{g} at its {side} bound" for g, side in summary["at_bound"].items())
            + " of the search box (within 1 %): the optimum may lie beyond (widen the range; show)"
        )
    if verbose:
        click.echo(f"storage: {summary['storage']}")
        for sub in summary.get("runs", []):
            click.echo(f"  {sub['controller']}: {sub['best_line']}")
        click.echo(f"files: {', '.join(summary['files'])}")
    click.echo(f"results in {r.results_dir}/")


@click.command()
@click.argument("study_file", metavar="STUDY.yaml")
@click.option("--storage", required=True, help="Optuna storage URL shared by all workers (PostgreSQL)")
@click.option("--study-name", default=None, help="study to join (default: the file's name)")
@click.option("--n-trials", type=click.IntRange(1, 10_000_000), default=None, help="total complete trials")
@click.option(
    "--rank",
    type=click.IntRange(0, 1_000_000),
    default=None,
    help="worker index: its own sampler seed stream (default: from the process id)",
)
@click.option("--quiet", is_flag=True, help="no progress bar")
def worker(study_file, storage, study_name, n_trials, rank, quiet):
    """Join a study on a shared storage and evaluate batches until its total is reached."""
    import os

    from ..tuning.search.interrupt import Abandoned
    from ..tuning.search.runner import run_worker

    try:
        rep = run_worker(
            study_file,
            storage=storage,
            study_name=study_name,
            n_trials=n_trials,
            rank=rank if rank is not None else os.getpid() % 100_000 + 1,
            progress=not quiet,
        )
    except Abandoned:
        abandoned()
    except KeyboardInterrupt:
        interrupted_outside_batch()
    if rep.interrupted:
        click.echo(f"interrupted after finishing the current batch: {rep.n_new} trials told", err=True)
        sys.exit(130)
    if not quiet:
        click.echo(f"worker done: {rep.n_new} trials in {rep.wall_s:.1f} s")


@click.command()
@click.argument("results_folder", metavar="results/<study>")
@click.option("--top", default=10, type=click.IntRange(1, 10_000), help="rows to show")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object instead of the table")
def show(results_folder, top, as_json):
    """Print the best trials of a results folder as a table (units, chosen trial marked)."""
    from ..rig.export import load_results
    from ..tuning.results.show import show_data, show_text

    spec, _, df = load_results(results_folder)
    if as_json:
        from .cli_support import echo_json

        echo_json(show_data(spec, df, results_folder, top))
        return
    click.echo(show_text(spec, df, results_folder, top))


@click.command()
@click.argument("results_folder", metavar="results/<study>")
@click.option(
    "--trial",
    type=click.IntRange(0, None),
    default=None,
    help="trial number (default: the best feasible trial, or the knee of a Pareto front: export's)",
)
@click.option("--json", "as_json", is_flag=True, help="print one JSON object instead of the tables")
@click.option("--plot", default=None, metavar="FILE.png", help="tornado plot (.png, .pdf, .svg)")
@click.option("--force", is_flag=True, help="replace an earlier --plot of ehfls_tune")
def sensitivity(results_folder, trial, as_json, plot, force):
    """Change of each objective and constraint value g for -10 % and +10 % on each tuned gain
    around a trial (one batched evaluation on the study's scenarios).

    Points that leave the search box, are infeasible or diverge are named (never an error).
    Exit status: 0, 2 bad input or a results folder whose evidence does not hold.
    """
    from ..rig.export import load_results, pick_trial, study_problem
    from ..safe_io import guard_figure
    from ..tuning.results.sensitivity import sensitivity as compute
    from ..tuning.results.sensitivity import sensitivity_text

    if plot:
        guard_figure(plot, force=force)
    spec, base, df = load_results(results_folder)
    problem = study_problem(spec, base, results_folder)
    row = pick_trial(df, spec, trial, False)
    data = compute(problem, row, results_folder)
    kind = (
        "given with --trial"
        if trial is not None
        else "knee of the feasible Pareto front"
        if len(spec.objectives) > 1
        else "best feasible trial"
    )
    data = {"results_folder": str(results_folder), "trial_kind": kind, **data}
    if plot:
        from ..report.study_figures import tornado_figure

        tornado_figure(
            data,
            plot,
            title=f"{Path(results_folder).name}: trial {data['trial']} ({kind}), ±10 % per gain",
        )
        data["plot"] = str(plot)
    if as_json:
        from .cli_support import echo_json

        echo_json(data)
        return
    click.echo(sensitivity_text(data, results_folder, kind))
    if plot:
        click.echo(f"wrote {plot}")


@click.command()
@click.argument("results_folder", metavar="results/<study>")
@click.option(
    "-o", "--output", default=None, metavar="FILE.html", help="default: results/<study>/report.html"
)
@click.option(
    "--gain-file",
    "gain_files",
    multiple=True,
    metavar="FILE.yaml",
    help="gain file exported from the study: its checksum goes into the report (repeatable)",
)
@click.option("--force", is_flag=True, help="replace an earlier report of ehfls_tune")
@click.option(
    "--json", "as_json", is_flag=True, help="print one JSON object (report path, sha256, gain files)"
)
def report(results_folder, output, gain_files, force, as_json):
    """One self-contained HTML report of a study (for a rig change request)."""
    from .html_report import write_report

    if (
        not (Path(results_folder) / "trials.csv").is_file()
        and not (Path(results_folder) / "comparison.csv").is_file()
    ):
        raise UserError(f"{results_folder}: not a results folder (no trials.csv); run the study first")
    for g in gain_files:  # a regular file (a FIFO would block, a device never end)
        check_regular_file(g, "--gain-file")
    written = write_report(results_folder, output, gain_files=gain_files, force=force)
    if as_json:
        import hashlib

        from .cli_support import echo_json

        echo_json(
            {
                "report": str(written),
                "sha256": hashlib.sha256(Path(written).read_bytes()).hexdigest(),
                "results_folder": str(results_folder),
                "gain_files": [str(g) for g in gain_files],
            }
        )
        return
    click.echo(f"wrote {written}")


@click.command("paper-comparison")
@click.option("-o", "--out", default="results/paper_gains", show_default=True, help="output folder")
@click.option("--n-sub", "n_sub", default=10, type=click.IntRange(1, 1000), help="RK4 substeps per sample")
@click.option("--force", is_flag=True, help="replace the files of an earlier paper-comparison")
def paper_comparison_cmd(out, n_sub, force):
    """PI, ABC and RASMC with the paper's gains (Tables 2–3, Figs 5–10 analogue)."""
    from ..report.paper import paper_comparison

    table = paper_comparison(out, n_sub=n_sub, force=force)
    click.echo((Path(out) / "table.md").read_text())
    click.echo(f"wrote {out}/table.csv, table.md, traces_step.png, traces_random.png ({len(table)} runs)")


#: the commands of this module, registered on ``ehfls-tune`` by cli.py
COMMANDS = (run, worker, show, sensitivity, report, paper_comparison_cmd)
