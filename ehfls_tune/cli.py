"""Command line interface: thin commands that parse, call the package, set the exit status.

Every user error ends in one line on stderr and exit status 2 (no traceback).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import click

from .control import GainError, get_controller
from .model.scenarios import DISTURBANCES, SENSORS, Scenario, ScenarioError
from .rig.gainfile import GainFileError, load_gain_file
from .safe_io import InputError, OutputError, check_writable_target


class UserError(click.ClickException):
    """One-line error, exit status 2."""

    exit_code = 2

    def show(self, file=None) -> None:  # noqa: D102 - one line, no "Error:" banner noise
        line = "".join(repr(c)[1:-1] if len(c.splitlines()) != 1 or c.splitlines()[0] != c else c
                       for c in self.format_message())   # line breaks inside keys or values escaped
        click.echo(f"ehfls-tune: error: {line}", err=True)


def _parse_assignments(items: tuple[str, ...], what: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items:
        if "=" not in item:
            raise UserError(f"--{what} {item!r}: expected NAME=VALUE")
        name, value = item.split("=", 1)
        out[name.strip()] = value.strip()
    return out


def _parse_gains(controller: str, items: tuple[str, ...]) -> dict[str, float]:
    spec = get_controller(controller)
    gains: dict[str, float] = {}
    for name, text in _parse_assignments(items, "gain").items():
        spec.gain(name)
        try:
            value = float(text)
        except ValueError:
            raise UserError(f"--gain {name}={text!r} is not a number; allowed: finite values >= 0") from None
        if not math.isfinite(value) or value < 0:
            raise UserError(f"--gain {name}={text!r} is out of domain; allowed: finite values >= 0")
        gains[name] = value
    return gains


class _OneLineErrors(click.Group):
    """Click's usage errors (unknown flag, missing argument, bad type) as one line, exit 2."""

    def main(self, *args, **kwargs):
        kwargs["standalone_mode"] = False
        try:
            return super().main(*args, **kwargs)
        except click.UsageError as exc:
            where = f" ({exc.ctx.command_path})" if exc.ctx is not None else ""
            click.echo(f"ehfls-tune: error{where}: {exc.format_message()}", err=True)
            sys.exit(2)
        except click.ClickException as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except (OutputError, InputError) as exc:   # safe_io: unwritable output, unreadable input
            UserError(str(exc)).show()
            sys.exit(UserError.exit_code)
        except click.Abort:
            click.echo("ehfls-tune: interrupted", err=True)
            sys.exit(130)

    def format_commands(self, ctx, formatter):
        """The command list with each command's full first sentence (wrapped, never cut off)."""
        rows = [(name, cmd.get_short_help_str(limit=10_000)) for name in self.list_commands(ctx)
                if (cmd := self.get_command(ctx, name)) is not None and not cmd.hidden]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


#: outputs larger than this announce their size on stderr before they are written
LARGE_OUTPUT_BYTES = 50_000_000


@click.group(cls=_OneLineErrors, context_settings={"help_option_names": ["-h", "--help"], "show_default": True,
                                                   "max_content_width": 100})
@click.version_option(package_name="ehfls_tune")
def main() -> None:
    """Gain tuning and optimisation for electro-hydraulic force loading systems."""


@main.command()
@click.option("--controller", required=False, help="pi, abc or rasmc")
@click.option("--preset", default=None, help="gain preset, e.g. 'paper'")
@click.option("--gain", "gain_items", multiple=True, metavar="NAME=VALUE", help="override one gain")
@click.option("--gains", "gains_file", default=None, metavar="FILE.yaml", help="exported gain file")
@click.option("--option", "option_items", multiple=True, metavar="NAME=VALUE",
              help="controller option, e.g. scaling=paper (ABC)")
@click.option("--reference", default="sine", help="sine, multisine or file")
@click.option("--reference-file", default=None, help="CSV with columns t, F_ref")
@click.option("--disturbance", default="none", help=f"{', '.join(DISTURBANCES)}")
@click.option("--disturbance-file", default=None, help="CSV with columns t, x_d")
@click.option("--sensors", default="ideal", help=f"{', '.join(SENSORS)}")
@click.option("--duration", default="2", help="simulated time [s]")
@click.option("--n-sub", "n_sub", default="10", help="RK4 substeps per 1 ms sample")
@click.option("--seed", default="0", help="seed of the scenario's random parts")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--plot", default=None, metavar="FILE.png", help="draw force, error and valve voltage")
@click.option("--trace", default=None, metavar="FILE.csv", help="write the time traces (a valid rig log)")
@click.option("--plant", "plant_file", default=None, metavar="PLANT.yaml",
              help="simulated plant from a plant file (calibrate --plant-out)")
def simulate(controller, preset, gain_items, gains_file, option_items, reference, reference_file,
             disturbance, disturbance_file, sensors, duration, n_sub, seed, as_json, plot, trace, plant_file):
    """Simulate one controller on one scenario and print its metrics.

    Exit status: 0 the run stayed bounded, 1 it diverged (text, JSON and plot title say
    when), 2 bad input or an unwritable --plot/--trace (checked before simulating).
    """
    from .calibration.log import log_table
    from .calibration.plantfile import PlantFileError, load_plant_file
    from .model.parameters import PAPER_PARAMETERS
    from .model.scenarios import build_instances
    from .sim.simulate import simulate as run_simulation

    if trace:
        check_writable_target(trace, "trace")
    if plot:
        from .report.figures import figure_format
        check_writable_target(plot, "figure")
        figure_format(plot)
    loaded = None
    try:
        options = _parse_assignments(option_items, "option")
        if gains_file is not None:
            loaded = load_gain_file(gains_file)
            if controller is not None and controller != loaded.controller:
                raise UserError(f"{gains_file}: holds gains for {loaded.controller!r}, "
                                f"not --controller {controller!r}")
            controller = loaded.controller
            base = dict(loaded.gains)
            options = {**loaded.options, **options}
        elif controller is None:
            raise UserError("--controller is required; allowed: pi, abc, rasmc")
        else:
            base = {}
        spec = get_controller(controller)
        gains = spec.resolve(preset, spec.merge(base, _parse_gains(controller, gain_items)))
        opts = spec.resolve_options(preset, options)
        duration_s = _number("--duration", duration, 0.01, 3600.0)
        n_sub_i = int(_number("--n-sub", n_sub, 1, 1000, integer=True))
        seed_i = int(_number("--seed", seed, 0, 2**31 - 1, integer=True))
        scenario = Scenario(reference=reference, disturbance=disturbance, sensors=sensors,
                            duration_s=duration_s, seed=seed_i, reference_file=reference_file,
                            disturbance_file=disturbance_file)
        # the controller's model: the gain file's nominal model, else the plant file's, else
        # the paper's (docs/model.md §1); the simulated plant: the plant file's, else that model
        plant = load_plant_file(plant_file).plant if plant_file is not None else None
        nominal = loaded.nominal if loaded is not None else plant if plant is not None else PAPER_PARAMETERS
        instances = build_instances([scenario], plant if plant is not None else nominal)
        kwargs = dict(options=opts, n_sub=n_sub_i, nominal=nominal)
        if trace and not plot:   # streamed in time chunks: memory independent of the duration
            from .sim.simulate import simulate_to_csv
            result = simulate_to_csv(trace, spec, gains, instances, on_size=_announce(trace),
                                     table=log_table, **kwargs)
        else:
            result = run_simulation(spec, gains, instances, traces=bool(plot or trace), **kwargs)
    except (GainError, ScenarioError, GainFileError, PlantFileError) as exc:
        raise UserError(str(exc)) from None
    summary = result.run_summary()
    label = result.instances.labels[0]
    diverged = f"DIVERGED at t = {summary['diverged_at_s']:.3f} s" if summary["diverged"] else ""
    if trace and plot:
        _announce(trace)(result.trace_csv_size(table=log_table))
        result.write_trace_csv(trace, table=log_table)
    if plot:
        from .report.figures import plot_traces
        plot_traces({f"{controller} ({preset or 'custom'})": result.trace_frame()}, plot,
                    title=f"{controller} on {label}" + (f" — {diverged}" if diverged else ""))
    if as_json:
        payload = {**summary, "controller": controller, "scenario": label,
                   "gains": gains, "options": opts, "n_sub": n_sub_i, "duration_s": duration_s,
                   **({"plant": plant_file} if plant_file else {})}
        click.echo(json.dumps(payload))
        sys.exit(1 if summary["diverged"] else 0)
    click.echo(f"controller  {controller}  gains: "
               + ", ".join(f"{k}={v:g}" for k, v in gains.items()))
    if spec.normalised:
        click.echo("            normalised: " + ", ".join(f"{k}={v:.4g}" for k, v in spec.normalised_values(gains).items()))
    click.echo(f"scenario    {label}, {duration_s:g} s, n_sub={n_sub_i}"
               + (f", plant {plant_file}" if plant_file else ""))
    upto = " (up to the divergence)" if diverged else ""
    rows = [("diverged", f"YES, at t = {summary['diverged_at_s']:.3f} s of {duration_s:g} s" if diverged else "no"),
            ("RMSE", f"{summary['rmse_N']:.2f} N{upto}"),
            ("peak error", f"{summary['peak_error_N']:.2f} N{upto}"),
            ("chattering energy", f"{summary['chattering_energy_V2']:.4g} V²"),
            ("saturation fraction", f"{summary['saturation_fraction']:.3f}")]
    for k, v in rows:
        click.echo(f"  {k:<20} {v}")
    sys.exit(1 if summary["diverged"] else 0)


@main.command("gains")
@click.option("--controller", default=None, help="pi, abc or rasmc (default: all)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON list of gain records")
def gains_cmd(controller, as_json):
    """List every gain: unit, meaning, search bounds, scale, paper value, what 0 means."""
    from .control.listing import format_gain_table, gain_records

    try:
        records = gain_records(controller)
    except GainError as exc:
        raise UserError(str(exc)) from None
    click.echo(json.dumps(records) if as_json else format_gain_table(records))


@main.command()
@click.argument("log_file", metavar="LOG.csv")
@click.option("--params", default=None, metavar="NAME,…",
              help="parameters to estimate (default: the four uncertain ones)")
@click.option("--validate", "validate_file", default=None, metavar="LOG2.csv", help="held-out log: fit % on it")
@click.option("--plant-out", default=None, metavar="PLANT.yaml", help="write the identified plant file")
@click.option("--plot", default=None, metavar="FIG.png", help="measured vs simulated channels and residuals")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def calibrate(log_file, params, validate_file, plant_out, plot, as_json):
    """Estimate plant parameters from a rig log (replay of the logged valve input)."""
    from .calibration.fit import CalibrationError
    from .calibration.log import LogError
    from .calibration.workflow import format_text, run_calibration
    from .safe_io import OutputError

    try:
        result, log = run_calibration(log_file, params, validate_file, plant_out, plot)
    except (LogError, CalibrationError, OutputError) as exc:
        raise UserError(str(exc)) from None
    if as_json:
        click.echo(json.dumps({**result.to_json(), "log": str(log.path), "log_sha256": log.sha256,
                               "time_range_s": list(log.time_range_s),
                               "sample_rate_hz": 1.0 / log.sample_period_s,
                               **({"plant_out": plant_out} if plant_out else {})}))
        return
    click.echo(format_text(result, log))
    if plant_out:
        click.echo(f"wrote {plant_out}")


@main.command("paper-comparison")
@click.option("-o", "--out", default="results/paper_gains", show_default=True, help="output folder")
@click.option("--n-sub", "n_sub", default=10, type=click.IntRange(1, 1000), help="RK4 substeps per sample")
def paper_comparison_cmd(out, n_sub):
    """PI, ABC and RASMC with the paper's gains (Tables 2–3, Figs 5–10 analogue)."""
    from .report.paper import output_folder, paper_comparison

    output_folder(out)
    table = paper_comparison(out, n_sub=n_sub)
    click.echo((Path(out) / "table.md").read_text())
    click.echo(f"wrote {out}/table.csv, table.md, traces_step.png, traces_random.png ({len(table)} runs)")


@main.command()
@click.argument("study_file", metavar="STUDY.yaml")
@click.option("--n-trials", type=click.IntRange(1, 10_000_000), default=None,
              help="total complete trials (default: the study file's)")
@click.option("--storage", default=None, help="Optuna storage URL (default: SQLite in results/<study>/)")
@click.option("--study-name", default=None, help="store under another name (a new study)")
@click.option("--results-dir", default="results", show_default=True, help="root of results folders")
@click.option("--quiet", is_flag=True, help="no progress bar")
@click.option("--workers", type=click.IntRange(1, 256), default=1,
              help="local worker processes on the same storage (needs PostgreSQL for > 1)")
@click.option("--overwrite", is_flag=True,
              help="replace a results folder that holds results this run does not continue")
def run(study_file, n_trials, storage, study_name, results_dir, quiet, workers, overwrite):
    """Run or resume a tuning study and write results/<study>/."""
    from .tuning.runner import run_study

    try:
        r = run_study(study_file, n_trials=n_trials, storage=storage, study_name=study_name,
                      results_root=results_dir, progress=not quiet, workers=workers, overwrite=overwrite)
    except _study_errors() as exc:
        raise UserError(str(exc)) from None
    except KeyboardInterrupt:
        _abandoned()
    info = r.info
    if r.interrupted:
        click.echo(f"{r.study_name}: interrupted after finishing the current batch: {r.n_new} new trials kept; "
                   f"{info['n_complete']} complete — results in {r.results_dir}/ (rerun to continue)", err=True)
        sys.exit(130)
    if r.up_to_date:
        click.echo(f"{r.results_dir}/ is up to date: nothing new to compute, files left as they are")
    click.echo(f"{r.study_name}: {r.n_new} new trials in {r.wall_s:.1f} s; {info['n_complete']} complete, "
               f"{info['n_feasible']} feasible; best trial {info['best_trial']}"
               + (f" {info['best']}" if info.get("best") else ""))
    click.echo(f"results in {r.results_dir}/")


@main.command()
@click.argument("study_file", metavar="STUDY.yaml")
@click.option("--storage", required=True, help="Optuna storage URL shared by all workers (PostgreSQL)")
@click.option("--study-name", default=None, help="study to join (default: the file's name)")
@click.option("--n-trials", type=click.IntRange(1, 10_000_000), default=None, help="total complete trials")
@click.option("--rank", type=click.IntRange(0, 1_000_000), default=None,
              help="worker index: its own sampler seed stream (default: from the process id)")
@click.option("--quiet", is_flag=True, help="no progress bar")
def worker(study_file, storage, study_name, n_trials, rank, quiet):
    """Join a study on a shared storage and evaluate batches until its total is reached."""
    import os

    from .tuning.runner import run_worker

    try:
        rep = run_worker(study_file, storage=storage, study_name=study_name, n_trials=n_trials,
                         rank=rank if rank is not None else os.getpid() % 100_000 + 1, progress=not quiet)
    except _study_errors() as exc:
        raise UserError(str(exc)) from None
    except KeyboardInterrupt:
        _abandoned()
    if rep.interrupted:
        click.echo(f"interrupted after finishing the current batch: {rep.n_new} trials told", err=True)
        sys.exit(130)
    if not quiet:
        click.echo(f"worker done: {rep.n_new} trials in {rep.wall_s:.1f} s")


@main.command()
@click.argument("results_folder", metavar="results/<study>")
@click.option("--top", default=10, type=click.IntRange(1, 10_000), help="rows to show")
def show(results_folder, top):
    """Print the best trials of a results folder as a table (units, chosen trial marked)."""
    from .rig.export import ExportError, load_results
    from .tuning.show import show_text

    try:
        spec, _, df = load_results(results_folder)
    except ExportError as exc:
        raise UserError(str(exc)) from None
    click.echo(show_text(spec, df, results_folder, top))


@main.command()
@click.argument("results_folder", metavar="results/<study>")
@click.option("--trial", type=int, default=None, help="trial number to export")
@click.option("--best", "pick_best", is_flag=True, help="the best feasible trial (default)")
@click.option("--knee", is_flag=True, help="the knee of the Pareto front (multi-objective)")
@click.option("-o", "--output", required=True, metavar="FILE", help="file to write")
@click.option("--format", "fmt", default="yaml", show_default=True, help="yaml, matlab or c-header")
@click.option("--force", is_flag=True, help="export despite violations (written into the file)")
def export(results_folder, trial, pick_best, knee, output, fmt, force):
    """Export a trial's gains for the rig controller (YAML, MATLAB script or C header)."""
    from .rig.export import ExportError, export as do_export

    if sum([trial is not None, pick_best, knee]) > 1:
        raise UserError("give at most one of --trial N, --best, --knee")
    check_writable_target(output, "export")    # before the certificates are computed
    try:
        doc = do_export(results_folder, output, trial=trial, knee=knee, fmt=fmt, force=force)
    except (ExportError, GainError, ScenarioError) as exc:
        raise UserError(str(exc)) from None
    viol = doc["certificates"]["violations"]
    click.echo(f"wrote {output} ({fmt}): {doc['controller']} trial {doc['provenance']['trial']} of "
               f"{doc['provenance']['study']}, {doc['checksum'][:19]}…"
               + (f"; FORCED with {len(viol)} violation(s)" if viol else ""))


@main.command()
@click.argument("gain_file", required=False, metavar="[FILE.yaml]")
@click.option("--controller", default=None, help="pi, abc or rasmc (without FILE)")
@click.option("--preset", default=None, help="gain preset, e.g. 'paper'")
@click.option("--gain", "gain_items", multiple=True, metavar="NAME=VALUE")
@click.option("--option", "option_items", multiple=True, metavar="NAME=VALUE")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--code", "code_dir", default=None, metavar="DIR",
              help="with FILE: also compare the law hash and options of generated code in DIR")
def check(gain_file, controller, preset, gain_items, option_items, as_json, code_dir):
    """Stability certificates of a gain set, or validate + re-check an exported FILE.yaml.

    Exit status: 0 all checks pass, 1 a check fails (drift, Q not positive definite,
    sampled-data loop not certified, --code DIR generated from another law or options),
    2 bad input.
    """
    if gain_file is not None:
        from .codegen.verify import CodeStampError
        from .rig.export import check_file
        from .rig.gainfile import GainFileError

        if controller or preset or gain_items or option_items:
            given = [f for f, v in (("--controller", controller), ("--preset", preset), ("--gain", gain_items),
                                    ("--option", option_items)) if v]
            raise UserError(f"{gain_file}: give either FILE.yaml or --controller/--preset/--gain/--option, "
                            f"not both (got {', '.join(given)}); the file holds its own gains and options")
        try:
            rep = check_file(gain_file, code_dir)
        except (GainFileError, CodeStampError) as exc:
            raise UserError(str(exc)) from None
        if as_json:
            click.echo(json.dumps({k: v for k, v in rep.items() if k != "simulated"}, default=str))
        else:
            click.echo(f"{gain_file}: schema and checksum ok ({rep['controller']})")
            if not rep["provenance_checksummed"]:
                click.echo("  note: schema 1 file — its provenance is not covered by the checksum; "
                           "re-export it for a schema 2 file")
            click.echo("  recorded objective values: " + ("reproduce" if rep["reproduces"] else "DRIFT"))
            for d in rep["drift"]:
                click.echo(f"    {d['metric']} on {d['scenario']}: recorded {d['recorded']:.6g}, now {d['now']}")
            click.echo("  certificates: " + ("hold" if not rep["certificate_problems"]
                                             else "FAIL — " + "; ".join(rep["certificate_problems"])))
            if "code" in rep:
                click.echo(f"  generated code {rep['code']['header']}: "
                           + ("law hash and options match" if rep["code"]["matches"]
                              else "MISMATCH — " + "; ".join(rep["code"]["problems"])))
        sys.exit(0 if rep["ok"] else 1)
    if controller is None:
        raise UserError("give FILE.yaml or --controller; allowed controllers: pi, abc, rasmc")
    if code_dir is not None:
        raise UserError("--code DIR needs a gain FILE.yaml to compare the code with")
    from .stability.check import check_gains

    try:
        spec = get_controller(controller)
        gains = spec.resolve(preset, _parse_gains(controller, gain_items))
        opts = spec.resolve_options(preset, _parse_assignments(option_items, "option"))
    except GainError as exc:
        raise UserError(str(exc)) from None
    rep = check_gains(controller, gains, opts)
    if as_json:
        click.echo(json.dumps(rep, default=str))
        sys.exit(0 if rep["sampled_data_certified"] and rep.get("q_positive_definite") is not False else 1)
    click.echo(f"controller {controller}: " + ", ".join(f"{k}={v:g}" for k, v in gains.items()))
    if spec.normalised:
        click.echo("  normalised: " + ", ".join(f"{k}={v:.4g}" for k, v in spec.normalised_values(gains).items()))
    if rep.get("q_margin") is not None:
        click.echo(f"  Q margin  eig {rep['q_margin']:.6g}   LMI {rep['q_margin_lmi']:.6g}   "
                   f"positive definite: {'yes' if rep['q_positive_definite'] else 'NO'}")
    click.echo(f"  sampled-data (1 kHz, ZOH) spectral radius max {rep['spectral_radius_max']:.6g} — "
               + ("certified" if rep["sampled_data_certified"]
                  else f"NOT certified ({rep.get('reason') or 'worst ' + str(rep.get('worst_vertex'))})"))
    if rep.get("neutral_modes"):
        click.echo(f"  neutral modes (adaptive integrators outside the loop): {rep['neutral_modes']}")
    if rep.get("lmi_certified") is not None:
        click.echo("  common quadratic Lyapunov function over the vertices: "
                   + (f"found (rate {rep.get('rho_lmi'):.6g})" if rep["lmi_certified"] else "not found"))
    ok = rep["sampled_data_certified"] and (rep.get("q_positive_definite") is not False)
    sys.exit(0 if ok else 1)


@main.command()
@click.option("--controller", required=True, help="pi, abc or rasmc")
@click.option("--option", "option_items", multiple=True, metavar="NAME=VALUE",
              help="controller option, e.g. scaling=paper (ABC)")
@click.option("-o", "--output", "out_dir", required=True, metavar="DIR", help="folder for the .h and .c")
def codegen(controller, option_items, out_dir):
    """Write the controller law as C99 (ehfls_NAME.h, ehfls_NAME.c) for the rig's real-time loop."""
    from .codegen import CodegenError, write_code
    from .safe_io import OutputError

    try:
        code, paths = write_code(controller, _parse_assignments(option_items, "option"), out_dir)
    except (GainError, CodegenError, OutputError) as exc:
        raise UserError(str(exc)) from None
    opts = ", ".join(f"{k}={v}" for k, v in code.options.items())
    click.echo(f"wrote {paths[0]} and {paths[1]}: {code.controller}" + (f" ({opts})" if opts else "")
               + f", {code.n_instructions} instructions, law {code.law_hash[:19]}…")


@main.command()
@click.argument("results_folder", metavar="results/<study>")
@click.option("-o", "--output", default=None, metavar="FILE.html", help="default: results/<study>/report.html")
@click.option("--gain-file", "gain_files", multiple=True, metavar="FILE.yaml",
              help="gain file exported from the study: its checksum goes into the report (repeatable)")
def report(results_folder, output, gain_files):
    """One self-contained HTML report of a study (for a rig change request)."""
    from .report.html import write_report

    from .rig.export import ExportError

    if not (Path(results_folder) / "trials.csv").is_file() and not (Path(results_folder) / "comparison.csv").is_file():
        raise UserError(f"{results_folder}: not a results folder (no trials.csv); run the study first")
    missing = [g for g in gain_files if not Path(g).is_file()]
    if missing:
        raise UserError(f"--gain-file {missing[0]}: no such file")
    if output is not None:
        check_writable_target(output, "report")
    try:
        click.echo(f"wrote {write_report(results_folder, output, gain_files=gain_files)}")
    except (ExportError, GainError, ScenarioError) as exc:
        raise UserError(str(exc)) from None


def _announce(path):
    """Callback printing an output's estimated size on stderr when it is large."""
    def say(size: int) -> None:
        if size > LARGE_OUTPUT_BYTES:
            click.echo(f"writing {path}: about {size / 1e6:.0f} MB", err=True)
    return say


def _abandoned() -> None:
    click.echo("ehfls-tune: interrupted twice: abandoned the batch in progress (its trials are marked FAIL); "
               "finished trials are kept in the storage — rerun to continue", err=True)
    sys.exit(130)


def _study_errors() -> tuple[type[Exception], ...]:
    """Errors of run / worker that are the user's to fix: one line, exit 2."""
    from .safe_io import InputError, OutputError
    from .tuning.folder import FolderError
    from .tuning.runner import WorkerError
    from .tuning.spec import StudyError
    from .tuning.storage import StorageError
    from .tuning.study import StorageLost, StudyMismatch

    return (StudyError, StudyMismatch, GainError, ScenarioError, WorkerError, StorageLost, StorageError, FolderError,
            InputError, OutputError)


def _number(flag: str, text: str, lo: float, hi: float, integer: bool = False) -> float:
    try:
        value = float(text)
    except ValueError:
        raise UserError(f"{flag} {text!r} is not a number; allowed: {lo:g}..{hi:g}") from None
    if not math.isfinite(value) or not lo <= value <= hi or (integer and value != int(value)):
        kind = "integers" if integer else "values"
        raise UserError(f"{flag} {text!r} is out of range; allowed: {kind} {lo:g}..{hi:g}")
    return value


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
