"""``ehfls-tune simulate --gains A.yaml [--gains B.yaml …]``: gain files side by side on the
same scenarios — the ones the files record (``provenance.scenarios``, their union: every file
runs every scenario) unless scenario flags describe one — with one entry per file in the
text and JSON output and all files overlaid in one ``--plot`` (legend: the file names).

Without ``--plant`` each file's loop runs on its own nominal model (as one ``--gains`` run
does); ``--plant`` puts every file on the same plant.  Recorded scenarios keep their own
loop timing (what ``check`` re-simulates; ``--delay-samples`` overrides every instance)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from ..control import get_controller
from ..model.scenarios import MAX_DELAY_SAMPLES, SENSORS, default_delay_samples, timing_dict
from ..rig.gainfile import load_gain_file
from .cli_support import UserError, parse_assignments, parse_gains, parse_number

__all__ = ["MAX_PLOTTED_INSTANCES", "load_files", "simulate_files", "simulate_timing"]

#: traces per file drawn by --plot (the first instances; a sampled plant box has many)
MAX_PLOTTED_INSTANCES = 4


def load_files(paths, scenario_flags: dict) -> tuple[list, tuple | None]:
    """The gain files (one-line error naming a bad one) and, when no scenario flag is given,
    the union of the scenarios they record (:func:`~ehfls_tune.rig.export.recorded_scenarios`:
    scenarios, duration, n_sub) — None when a flag is given or no file records any."""
    from ..rig.export import recorded_scenarios

    files = [load_gain_file(p) for p in paths]
    if any(v is not None for v in scenario_flags.values()):
        return files, None
    rec = recorded_scenarios(files)
    return files, rec if rec[0] else None


def _flag_scenario(flags: dict, delay: int):
    """The one scenario of the flags (their defaults: sine, none, ideal, 2 s, seed 0)."""
    from ..model.scenarios import Scenario

    return Scenario(
        reference="sine" if flags["--reference"] is None else flags["--reference"],
        disturbance="none" if flags["--disturbance"] is None else flags["--disturbance"],
        sensors="ideal" if flags["--sensors"] is None else flags["--sensors"],
        delay_samples=delay,
        duration_s=parse_number(
            "--duration", "2" if flags["--duration"] is None else flags["--duration"], 0.01, 3600.0
        ),
        seed=int(
            parse_number(
                "--seed", "0" if flags["--seed"] is None else flags["--seed"], 0, 2**31 - 1, integer=True
            )
        ),
        reference_file=flags["--reference-file"],
        disturbance_file=flags["--disturbance-file"],
    )


def simulate_files(
    files,
    recorded,
    flags: dict,
    *,
    controller,
    preset,
    gain_items,
    option_items,
    delay_samples,
    extra_gain_db,
    n_sub,
    as_json: bool,
    plot,
    trace,
    plant_file,
) -> None:
    """Run every gain file of ``files`` (:class:`~ehfls_tune.rig.gainfile.LoadedGains`) on
    ``recorded`` (scenarios, duration, n_sub of :func:`load_files`) or on the one scenario
    of ``flags``; print one entry per file and exit (1 when a run diverged)."""
    from ..calibration.plantfile import load_plant_file
    from ..model.scenarios import build_instances
    from ..sim.simulate import simulate as run_simulation

    if trace:
        raise UserError(
            "--trace writes the run of one gain file on one scenario: give one --gains and the "
            "scenario flags (e.g. --reference sine --disturbance step)"
        )
    entries, frames = [], {}
    plant = load_plant_file(plant_file).plant if plant_file is not None else None
    options_flag = parse_assignments(option_items, "option")
    if recorded is not None:
        scenarios, _, rec_n_sub = recorded
        n_sub_i = int(
            parse_number("--n-sub", str(rec_n_sub) if n_sub is None else n_sub, 1, 1000, integer=True)
        )
    else:
        n_sub_i = int(parse_number("--n-sub", "10" if n_sub is None else n_sub, 1, 1000, integer=True))
    override = (
        None
        if delay_samples is None
        else int(parse_number("--delay-samples", delay_samples, 0, MAX_DELAY_SAMPLES, integer=True))
    )
    gain_db = 0.0 if extra_gain_db is None else parse_number("--extra-gain-dB", extra_gain_db, -60.0, 60.0)
    for g in files:
        if controller is not None and controller != g.controller:
            raise UserError(f"{g.path}: holds gains for {g.controller!r}, not --controller {controller!r}")
        spec = get_controller(g.controller)
        gains = spec.resolve(preset, spec.merge(dict(g.gains), parse_gains(g.controller, gain_items)))
        opts = spec.resolve_options(preset, {**g.options, **options_flag})
        if recorded is None:
            sensors = "ideal" if flags["--sensors"] is None else flags["--sensors"]
            delay_i, timing_from = simulate_timing(sensors, delay_samples, g)
            scen = [_flag_scenario(flags, delay_i)]
            timing = timing_dict(delay_i)
        else:
            scen, timing_from = (
                scenarios,
                "--delay-samples" if override is not None else "each scenario's own",
            )
            timing = None if override is None else timing_dict(override)
        nominal = g.nominal
        instances = build_instances(scen, plant if plant is not None else nominal)
        res = run_simulation(
            spec,
            gains,
            instances,
            options=opts,
            nominal=nominal,
            n_sub=n_sub_i,
            traces=bool(plot),
            delay_samples=override if recorded is not None else None,
            extra_gain=10.0 ** (gain_db / 20.0),
        )
        labels = res.instances.labels
        per = {lab: res.run_summary(0, j) for j, lab in enumerate(labels)}
        entries.append(
            {
                "gains_file": str(g.path),
                "controller": g.controller,
                "gains": gains,
                "options": opts,
                "timing": {
                    lab: timing if timing is not None else timing_dict(int(d))
                    for lab, d in zip(labels, res.instances.delay)
                },
                "timing_from": timing_from,
                "diverged": any(v["diverged"] for v in per.values()),
                "scenarios": per,
            }
        )
        if plot:
            for j, lab in enumerate(labels[:MAX_PLOTTED_INSTANCES]):
                name = str(g.path) if len(labels) == 1 else f"{g.path}: {lab}"
                frames[name] = res.trace_frame(0, j)
    diverged = any(e["diverged"] for e in entries)
    scen_labels = list(entries[0]["scenarios"]) if entries else []
    if plot:
        from ..report.figures import plot_traces

        n = len(scen_labels)
        title = " vs ".join(Path(e["gains_file"]).name for e in entries) + (
            f" on {scen_labels[0]}"
            if n == 1
            else f" on {n} scenarios"
            if n <= MAX_PLOTTED_INSTANCES
            else f" on the first {MAX_PLOTTED_INSTANCES} of {n} scenario runs"
        )
        plot_traces(frames, plot, title=title + (" — a run DIVERGED" if diverged else ""))
    payload = {
        "scenario_source": "recorded" if recorded is not None else "flags",
        "scenarios": scen_labels,
        "duration_s": float(instances.n_samples * nominal.sample_period_s),
        "n_sub": n_sub_i,
        "extra_gain_dB": gain_db,
        **({"plant": plant_file} if plant_file else {}),
        "diverged": diverged,
        "files": entries,
        **({"plot": str(plot)} if plot else {}),
    }
    if as_json:
        click.echo(json.dumps(payload))
        sys.exit(1 if diverged else 0)
    click.echo(_text(payload))
    sys.exit(1 if diverged else 0)


def _text(p: dict) -> str:
    """One block per file (controller, gains, timing) and one table of every run."""
    source = (
        "the scenarios the files record"
        if p["scenario_source"] == "recorded"
        else "the scenario of the flags"
    )
    lines = [
        f"{len(p['files'])} gain file(s) on {source}: {', '.join(p['scenarios'])}; "
        f"{p['duration_s']:g} s, n_sub={p['n_sub']}" + (f", plant {p['plant']}" if "plant" in p else "")
    ]
    for e in p["files"]:
        lines.append(
            f"  {e['gains_file']}: {e['controller']}  "
            + ", ".join(f"{k}={v:g}" for k, v in e["gains"].items())
        )
        t = e["timing"]
        desc = (
            t["description"]
            if "description" in t
            else "; ".join(f"{k}: {v['description']}" for k, v in t.items())
        )
        lines.append(f"    timing {desc} ({e['timing_from']})")
    width = max([len("gain file")] + [len(e["gains_file"]) for e in p["files"]])
    swidth = max([len("scenario")] + [len(s) for s in p["scenarios"]])
    lines.append("")
    lines.append(
        f"  {'gain file':<{width}}  {'scenario':<{swidth}}  {'RMSE [N]':>10}  {'peak [N]':>10}  "
        f"{'chatter [V²]':>12}  {'saturation':>10}  diverged"
    )
    for e in p["files"]:
        for lab, v in e["scenarios"].items():
            div = f"YES at {v['diverged_at_s']:.3f} s" if v["diverged"] else "no"
            lines.append(
                f"  {e['gains_file']:<{width}}  {lab:<{swidth}}  {v['rmse_N']:>10.2f}  {v['peak_error_N']:>10.2f}  "
                f"{v['chattering_energy_V2']:>12.4g}  {v['saturation_fraction']:>10.3f}  {div}"
            )
    if "plot" in p:
        lines.append(f"wrote {p['plot']}")
    return "\n".join(lines)


def simulate_timing(sensors: str, delay_samples: str | None, loaded) -> tuple[int, str]:
    """The computation delay [samples] ``simulate`` runs with and where it comes from:
    ``--delay-samples``, else the slower of the gain file's recorded timing (the loop the gains
    were certified for; 0 for files without one) and the sensors' own (rig: the rig code's
    one sample) — never a faster loop than either declares."""
    if delay_samples is not None:
        return int(parse_number("--delay-samples", delay_samples, 0, MAX_DELAY_SAMPLES, integer=True)), (
            "--delay-samples"
        )
    own = default_delay_samples(sensors) if sensors in SENSORS else 0
    if loaded is not None and loaded.delay_samples > own:
        return loaded.delay_samples, f"the gain file's timing, {loaded.path.name}"
    return own, f"sensors {sensors}" if own else "no delay: ideal loop"
