"""``ehfls-tune simulate``, ``gains``, ``calibrate``: one controller on one scenario, the gain
reference, plant identification from a rig log."""

from __future__ import annotations

import json
import sys

import click

from ..control import get_controller
from ..model.scenarios import (
    DISTURBANCES,
    MAX_DELAY_SAMPLES,
    SENSORS,
    Scenario,
    timing_dict,
)
from ..rig.gainfile import load_gain_file
from .cli_support import CONTROLLER_NAMES, UserError, announce, parse_assignments, parse_gains, parse_number
from .simulate_files import simulate_timing

__all__ = ["simulate", "gains_cmd", "calibrate", "COMMANDS"]


@click.command()
@click.option("--controller", required=False, help=CONTROLLER_NAMES)
@click.option("--preset", default=None, help="gain preset, e.g. 'paper'")
@click.option("--gain", "gain_items", multiple=True, metavar="NAME=VALUE", help="override one gain")
@click.option(
    "--gains",
    "gains_files",
    multiple=True,
    metavar="FILE.yaml",
    help="exported gain file (repeatable: several files on the same scenarios, overlaid by --plot); "
    "without scenario flags the scenarios the files record",
)
@click.option(
    "--option",
    "option_items",
    multiple=True,
    metavar="NAME=VALUE",
    help="controller option, e.g. scaling=paper (ABC)",
)
@click.option("--reference", default=None, help="sine (default), multisine or file")
@click.option("--reference-file", default=None, help="CSV with columns t, F_ref")
@click.option("--disturbance", default=None, help=f"{', '.join(DISTURBANCES)} (default none)")
@click.option("--disturbance-file", default=None, help="CSV with columns t, x_d")
@click.option("--sensors", default=None, help=f"{', '.join(SENSORS)} (default ideal)")
@click.option(
    "--delay-samples",
    "delay_samples",
    default=None,
    metavar="K",
    help=f"computation delay 0..{MAX_DELAY_SAMPLES} samples (default: the slower of the gain "
    "file's timing and the sensors' own: rig 1, ideal 0)",
)
@click.option(
    "--extra-gain-dB",
    "extra_gain_db",
    default=None,
    metavar="X",
    help="extra loop gain 10^(X/20) at the valve command, -60..60 dB (e.g. a gain margin to verify)",
)
@click.option("--duration", default=None, help="simulated time [s] (default 2)")
@click.option(
    "--n-sub", "n_sub", default=None, help="RK4 substeps per 1 ms sample (default 10, or the files' recorded)"
)
@click.option("--seed", default=None, help="seed of the scenario's random parts (default 0)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option(
    "--plot", default=None, metavar="FILE.png", help="draw force, error and valve voltage (.png, .pdf, .svg)"
)
@click.option("--trace", default=None, metavar="FILE.csv", help="write the time traces (a valid rig log)")
@click.option(
    "--plant",
    "plant_file",
    default=None,
    metavar="PLANT.yaml",
    help="simulated plant from a plant file (calibrate --plant-out)",
)
@click.option("--force", is_flag=True, help="replace an earlier --trace / --plot of ehfls_tune")
def simulate(
    controller,
    preset,
    gain_items,
    gains_files,
    option_items,
    reference,
    reference_file,
    disturbance,
    disturbance_file,
    sensors,
    delay_samples,
    extra_gain_db,
    duration,
    n_sub,
    seed,
    as_json,
    plot,
    trace,
    plant_file,
    force,
):
    """Simulate one controller on one scenario and print its metrics; or gain files on the
    scenarios they record.

    With --gains FILE (repeatable) and none of --reference, --reference-file, --disturbance,
    --disturbance-file, --sensors, --seed, --duration, every file runs on the union of the
    scenarios the files record (their duration and n_sub); --plot overlays all files.  With
    those flags, the one scenario they describe.

    Exit status: 0 the run stayed bounded, 1 it diverged (text, JSON and plot title say
    when), 2 bad input or an unwritable --plot/--trace (checked before simulating).
    """
    from ..calibration.log import log_table
    from ..calibration.plantfile import load_plant_file
    from ..model.parameters import PAPER_PARAMETERS
    from ..model.scenarios import build_instances
    from ..safe_io import TEXT_MARKERS, guard_figure, guard_output, own_text
    from ..sim.simulate import simulate as run_simulation

    scenario_flags = {
        "--reference": reference,
        "--reference-file": reference_file,
        "--disturbance": disturbance,
        "--disturbance-file": disturbance_file,
        "--sensors": sensors,
        "--seed": seed,
        "--duration": duration,
    }
    gains_file = gains_files[0] if gains_files else None
    inputs = [
        *(("the --gains file", g) for g in gains_files),
        ("the --plant file", plant_file),
        ("the --reference-file", reference_file),
        ("the --disturbance-file", disturbance_file),
    ]
    # the output rule (safe_io.guard_output), checked before simulating
    if trace:
        guard_output(
            trace,
            "--trace",
            own=own_text("trace"),
            what="trace",
            force=force,
            inputs=inputs,
            extensions=("csv",),
        )
    if plot:
        guard_figure(plot, force=force, inputs=inputs)
    preamble = f"{TEXT_MARKERS['trace'][0]} (ehfls-tune simulate --trace; a rig log: docs/calibration.md)\n"
    if gains_files:
        from .simulate_files import load_files, simulate_files

        files, recorded = load_files(gains_files, scenario_flags)
        if recorded is not None or len(files) > 1:  # the files' scenarios, or several files
            simulate_files(
                files,
                recorded,
                scenario_flags,
                controller=controller,
                preset=preset,
                gain_items=gain_items,
                option_items=option_items,
                delay_samples=delay_samples,
                extra_gain_db=extra_gain_db,
                n_sub=n_sub,
                as_json=as_json,
                plot=plot,
                trace=trace,
                plant_file=plant_file,
            )
            return
    reference = "sine" if reference is None else reference
    disturbance = "none" if disturbance is None else disturbance
    sensors = "ideal" if sensors is None else sensors
    duration = "2" if duration is None else duration
    n_sub = "10" if n_sub is None else n_sub
    seed = "0" if seed is None else seed
    loaded = None
    options = parse_assignments(option_items, "option")
    if gains_file is not None:
        loaded = load_gain_file(gains_file)
        if controller is not None and controller != loaded.controller:
            raise UserError(
                f"{gains_file}: holds gains for {loaded.controller!r}, not --controller {controller!r}"
            )
        controller = loaded.controller
        base = dict(loaded.gains)
        options = {**loaded.options, **options}
    elif controller is None:
        raise UserError("--controller is required; allowed: pi, abc, rasmc")
    else:
        base = {}
    spec = get_controller(controller)
    gains = spec.resolve(preset, spec.merge(base, parse_gains(controller, gain_items)))
    opts = spec.resolve_options(preset, options)
    duration_s = parse_number("--duration", duration, 0.01, 3600.0)
    n_sub_i = int(parse_number("--n-sub", n_sub, 1, 1000, integer=True))
    seed_i = int(parse_number("--seed", seed, 0, 2**31 - 1, integer=True))
    delay_i, timing_from = simulate_timing(sensors, delay_samples, loaded)
    gain_db = 0.0 if extra_gain_db is None else parse_number("--extra-gain-dB", extra_gain_db, -60.0, 60.0)
    scenario = Scenario(
        reference=reference,
        disturbance=disturbance,
        sensors=sensors,
        delay_samples=delay_i,
        duration_s=duration_s,
        seed=seed_i,
        reference_file=reference_file,
        disturbance_file=disturbance_file,
    )
    # the controller's model: the gain file's nominal model, else the plant file's, else
    # the paper's (docs/model.md §1); the simulated plant: the plant file's, else that model
    plant = load_plant_file(plant_file).plant if plant_file is not None else None
    nominal = loaded.nominal if loaded is not None else plant if plant is not None else PAPER_PARAMETERS
    instances = build_instances([scenario], plant if plant is not None else nominal)
    kwargs = dict(options=opts, n_sub=n_sub_i, nominal=nominal, extra_gain=10.0 ** (gain_db / 20.0))
    if trace and not plot:  # streamed in time chunks: memory independent of the duration
        from ..sim.simulate import simulate_to_csv

        result = simulate_to_csv(
            trace,
            spec,
            gains,
            instances,
            on_size=announce(trace),
            table=log_table,
            preamble=preamble,
            **kwargs,
        )
    else:
        result = run_simulation(spec, gains, instances, traces=bool(plot or trace), **kwargs)
    summary = result.run_summary()
    label = result.instances.labels[0]
    diverged = f"DIVERGED at t = {summary['diverged_at_s']:.3f} s" if summary["diverged"] else ""
    if trace and plot:
        announce(trace)(result.trace_csv_size(table=log_table))
        result.write_trace_csv(trace, table=log_table, preamble=preamble)
    if plot:
        from ..report.figures import plot_traces

        plot_traces(
            {f"{controller} ({preset or 'custom'})": result.trace_frame()},
            plot,
            title=f"{controller} on {label}" + (f" — {diverged}" if diverged else ""),
        )
    if as_json:
        payload = {
            **summary,
            "controller": controller,
            "scenario": label,
            "gains": gains,
            "options": opts,
            "n_sub": n_sub_i,
            "duration_s": duration_s,
            "timing": timing_dict(delay_i),
            "extra_gain_dB": gain_db,
            **({"plant": plant_file} if plant_file else {}),
        }
        click.echo(json.dumps(payload))
        sys.exit(1 if summary["diverged"] else 0)
    click.echo(f"controller  {controller}  gains: " + ", ".join(f"{k}={v:g}" for k, v in gains.items()))
    if spec.normalised:
        click.echo(
            "            normalised: "
            + ", ".join(f"{k}={v:.4g}" for k, v in spec.normalised_values(gains).items())
        )
    click.echo(
        f"scenario    {label}, {duration_s:g} s, n_sub={n_sub_i}"
        + (f", plant {plant_file}" if plant_file else "")
    )
    click.echo(
        f"timing      {timing_dict(delay_i)['description']} ({timing_from})"
        + (f", extra loop gain {gain_db:+g} dB" if gain_db else "")
    )
    upto = " (up to the divergence)" if diverged else ""
    rows = [
        (
            "diverged",
            f"YES, at t = {summary['diverged_at_s']:.3f} s of {duration_s:g} s" if diverged else "no",
        ),
        ("RMSE", f"{summary['rmse_N']:.2f} N{upto}"),
        ("peak error", f"{summary['peak_error_N']:.2f} N{upto}"),
        ("chattering energy", f"{summary['chattering_energy_V2']:.4g} V²"),
        ("saturation fraction", f"{summary['saturation_fraction']:.3f}"),
    ]
    for k, v in rows:
        click.echo(f"  {k:<20} {v}")
    sys.exit(1 if summary["diverged"] else 0)


@click.command("gains")
@click.option("--controller", default=None, help=f"{CONTROLLER_NAMES} (default: all)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON list of gain records")
def gains_cmd(controller, as_json):
    """List every gain: unit, meaning, search bounds, scale, paper value, what 0 means."""
    from ..control.listing import format_gain_table, gain_records

    records = gain_records(controller)
    click.echo(json.dumps(records) if as_json else format_gain_table(records))


@click.command()
@click.argument("log_file", metavar="LOG.csv")
@click.option(
    "--params",
    default=None,
    metavar="NAME,…",
    help="parameters to estimate (default: the four uncertain ones)",
)
@click.option(
    "--validate", "validate_file", default=None, metavar="LOG2.csv", help="held-out log: fit % on it"
)
@click.option("--plant-out", default=None, metavar="PLANT.yaml", help="write the identified plant file")
@click.option("--plot", default=None, metavar="FIG.png", help="measured vs simulated channels and residuals")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--force", is_flag=True, help="replace an earlier --plant-out / --plot of ehfls_tune")
def calibrate(log_file, params, validate_file, plant_out, plot, as_json, force):
    """Estimate plant parameters from a rig log (replay of the logged valve input)."""
    from ..calibration.workflow import format_text, run_calibration

    result, log = run_calibration(log_file, params, validate_file, plant_out, plot, force=force)
    if as_json:
        click.echo(
            json.dumps(
                {
                    **result.to_json(),
                    "log": str(log.path),
                    "log_sha256": log.sha256,
                    "time_range_s": list(log.time_range_s),
                    "sample_rate_hz": 1.0 / log.sample_period_s,
                    **({"plant_out": plant_out} if plant_out else {}),
                }
            )
        )
        return
    click.echo(format_text(result, log))
    if plant_out:
        click.echo(f"wrote {plant_out}")


#: the commands of this module, registered on ``ehfls-tune`` by cli.py
COMMANDS = (simulate, gains_cmd, calibrate)
