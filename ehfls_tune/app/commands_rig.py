"""``ehfls-tune export``, ``check``, ``frequency``, ``codegen``: what goes to the rig — gain
files, their certificates and frequency response, the controller law as C."""

from __future__ import annotations

import json
import sys

import click

from ..control import GainError, get_controller
from ..safe_io import check_writable_target
from .cli_support import CONTROLLER_NAMES, UserError, parse_assignments, parse_gains

__all__ = ["export", "check", "codegen", "frequency", "replay", "COMMANDS"]


@click.command()
@click.argument("results_folder", required=False, metavar="[results/<study>]")
@click.option(
    "--from",
    "from_file",
    default=None,
    metavar="APPROVED.yaml",
    help="derive the .h / .m of an approved YAML gain file (verified: schema and checksum) "
    "instead of exporting a trial of a results folder",
)
@click.option("--trial", type=int, default=None, help="trial number to export")
@click.option("--best", "pick_best", is_flag=True, help="the best feasible trial (default)")
@click.option("--knee", is_flag=True, help="the knee of the Pareto front (multi-objective)")
@click.option(
    "-o",
    "--output",
    required=True,
    metavar="FILE",
    help="file to write: FILE.yaml / .yml (YAML), FILE.m (MATLAB) or FILE.h (C header)",
)
@click.option(
    "--format",
    "fmt",
    default=None,
    metavar="FORMAT",
    help="yaml, matlab or c-header; default: the format of the -o extension (.yaml/.yml, .m, .h); "
    "a FILE with another extension is refused",
)
@click.option("--force", is_flag=True, help="export despite violations (written into the file)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object (file, format, trial, checksum)")
def export(results_folder, from_file, trial, pick_best, knee, output, fmt, force, as_json):
    """Export a trial's gains for the rig controller (YAML, MATLAB script or C header), or
    derive the C header / MATLAB script of an approved gain file (--from APPROVED.yaml).

    The extension of -o decides the format (.yaml or .yml: YAML, .m: MATLAB script, .h:
    C header); --format, if given, must agree with it.  A .h / .m names the YAML gain file
    it comes from and carries its checksum (check FILE.h compares them).
    """
    from ..rig.export import export as do_export
    from ..rig.export import export_format

    if (results_folder is None) == (from_file is None):
        raise UserError(
            "give either a results folder (export a trial) or --from APPROVED.yaml (derive its .h / .m), "
            f"not {'both' if from_file else 'neither'}"
        )
    if from_file is not None and (trial is not None or pick_best or knee or force):
        raise UserError(
            "--trial, --best, --knee and --force choose a trial of a results folder; --from "
            f"{from_file} exports the gains of that file as they are"
        )
    if sum([trial is not None, pick_best, knee]) > 1:
        raise UserError("give at most one of --trial N, --best, --knee")
    check_writable_target(output, "export")  # before the certificates are computed
    if from_file is not None:
        from ..rig.derived import export_from

        doc = export_from(from_file, output, fmt)
    else:
        doc = do_export(results_folder, output, trial=trial, knee=knee, fmt=fmt, force=force)
    viol = doc["certificates"]["violations"]
    if as_json:
        from .cli_support import echo_json

        echo_json(
            {
                "file": str(output),
                "format": export_format(output, fmt),
                "from": str(from_file) if from_file is not None else None,
                "controller": doc["controller"],
                "study": doc["provenance"]["study"],
                "trial": doc["provenance"]["trial"],
                "checksum": doc["checksum"],
                "violations": viol,
            }
        )
        return
    source = f"{from_file}, " if from_file is not None else ""
    click.echo(
        f"wrote {output} ({export_format(output, fmt)}): {source}{doc['controller']} trial "
        f"{doc['provenance']['trial']} of {doc['provenance']['study']}, {doc['checksum'][:19]}…"
        + (f"; FORCED with {len(viol)} violation(s)" if viol else "")
    )


@click.command()
@click.argument("gain_file", required=False, metavar="[FILE.yaml | FILE.h | FILE.m]")
@click.option(
    "--against",
    default=None,
    metavar="FILE.yaml",
    help="with FILE.h / FILE.m: the YAML gain file to compare it with (default: the one it names)",
)
@click.option("--controller", default=None, help=f"{CONTROLLER_NAMES} (without FILE)")
@click.option("--preset", default=None, help="gain preset, e.g. 'paper'")
@click.option("--gain", "gain_items", multiple=True, metavar="NAME=VALUE")
@click.option("--option", "option_items", multiple=True, metavar="NAME=VALUE")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option(
    "--code",
    "code_dir",
    default=None,
    metavar="DIR",
    help="with FILE: also check generated code in DIR: law hash, options, and every byte "
    "against the code generated again from the law",
)
@click.option(
    "--delay-samples",
    "delay_samples",
    type=click.IntRange(0, 4),
    default=None,
    metavar="K",
    help="check the loop with K samples of computation delay (default: the gain file's timing; "
    "without FILE 0)",
)
def check(gain_file, against, controller, preset, gain_items, option_items, as_json, code_dir, delay_samples):
    """Stability certificates and margins of a gain set, or validate + re-check an exported
    FILE.yaml, or compare an exported FILE.h / FILE.m with the YAML gain file it names.

    Exit status: 0 all checks pass, 1 a check fails (drift, Q not positive definite,
    sampled-data loop not certified, stability margins below the file's requirements or
    the defaults of docs/model.md §5, --code DIR generated from another law or options or
    not byte for byte the code generated from the law, FILE.h / FILE.m differs from its
    YAML), 2 bad input (also: a plant file named by the file's provenance changed or moved).
    """
    if gain_file is not None and gain_file.lower().endswith((".h", ".m")):
        _check_derived(
            gain_file,
            against,
            as_json,
            (controller, preset, gain_items, option_items, code_dir, delay_samples),
        )
    if against is not None:
        raise UserError("--against FILE.yaml compares a .h / .m export with it; give FILE.h or FILE.m")
    if gain_file is not None:
        from ..rig.export import check_file

        if controller or preset or gain_items or option_items:
            given = [
                f
                for f, v in (
                    ("--controller", controller),
                    ("--preset", preset),
                    ("--gain", gain_items),
                    ("--option", option_items),
                )
                if v
            ]
            raise UserError(
                f"{gain_file}: give either FILE.yaml or --controller/--preset/--gain/--option, "
                f"not both (got {', '.join(given)}); the file holds its own gains and options"
            )
        rep = check_file(gain_file, code_dir, delay_samples)
        if as_json:
            click.echo(json.dumps({k: v for k, v in rep.items() if k != "simulated"}, default=str))
        else:
            click.echo(f"{gain_file}: schema and checksum ok ({rep['controller']})")
            if not rep["provenance_checksummed"]:
                click.echo(
                    "  note: schema 1 file — its provenance is not covered by the checksum; "
                    "re-export it for a schema 2 file"
                )
            if rep.get("timing_warning"):
                click.echo(f"  warning: {rep['timing_warning']}")
            click.echo("  recorded objective values: " + ("reproduce" if rep["reproduces"] else "DRIFT"))
            for d in rep["drift"]:
                click.echo(
                    f"    {d['metric']} on {d['scenario']}: recorded {d['recorded']:.6g}, now {d['now']}"
                )
            _echo_margins(rep, rep["requirements"])
            certs = [p for p in rep["certificate_problems"] if p not in rep["margin_problems"]]
            q = rep["certificates"].get("q_margin_lmi") or {}
            if q and q.get("required") is False:
                click.echo(
                    f"  Q > 0 (paper eq. 49-51, continuous time): not required by the study; "
                    f"{'holds' if q.get('positive_definite') else 'does not hold'} (LMI margin {q.get('margin'):.4g})"
                )
            click.echo("  certificates: " + ("hold" if not certs else "FAIL — " + "; ".join(certs)))
            if "code" in rep:
                click.echo(
                    f"  generated code in {rep['code']['dir']}/ ({', '.join(rep['code']['files'])}): "
                    + (
                        "identical to the code generated from the law (law hash and options match)"
                        if rep["code"]["matches"]
                        else "MISMATCH — " + "; ".join(rep["code"]["problems"])
                    )
                )
        sys.exit(0 if rep["ok"] else 1)
    if controller is None:
        raise UserError("give FILE.yaml or --controller; allowed controllers: pi, abc, rasmc")
    if code_dir is not None:
        raise UserError("--code DIR needs a gain FILE.yaml to compare the code with")
    from ..stability.check import check_gains

    spec = get_controller(controller)
    gains = spec.resolve(preset, parse_gains(controller, gain_items))
    opts = spec.resolve_options(preset, parse_assignments(option_items, "option"))
    from ..stability.margins import DEFAULT_REQUIREMENTS, margin_problems

    rep = check_gains(controller, gains, opts, delay_samples=delay_samples or 0)
    rep["requirements"] = dict(DEFAULT_REQUIREMENTS)
    rep["margin_problems"] = margin_problems(rep, DEFAULT_REQUIREMENTS)
    ok = rep["sampled_data_certified"] and (rep.get("q_positive_definite") is not False)
    ok = ok and not rep["margin_problems"]
    if as_json:
        click.echo(json.dumps(rep, default=str))
        sys.exit(0 if ok else 1)
    click.echo(f"controller {controller}: " + ", ".join(f"{k}={v:g}" for k, v in gains.items()))
    if spec.normalised:
        click.echo(
            "  normalised: " + ", ".join(f"{k}={v:.4g}" for k, v in spec.normalised_values(gains).items())
        )
    if rep.get("q_margin") is not None:
        click.echo(
            f"  Q margin  eig {rep['q_margin']:.6g}   LMI {rep['q_margin_lmi']:.6g}   "
            f"positive definite: {'yes' if rep['q_positive_definite'] else 'NO'}"
        )
    click.echo(
        f"  sampled-data (1 kHz, ZOH) spectral radius max {rep['spectral_radius_max']:.6g} — "
        + (
            "certified"
            if rep["sampled_data_certified"]
            else f"NOT certified ({rep.get('reason') or 'worst ' + str(rep.get('worst_vertex'))})"
        )
    )
    if rep.get("neutral_modes"):
        click.echo(f"  neutral modes (adaptive integrators outside the loop): {rep['neutral_modes']}")
    if rep.get("lmi_certified") is not None:
        click.echo(
            "  common quadratic Lyapunov function over the vertices: "
            + (f"found (rate {rep.get('rho_lmi'):.6g})" if rep["lmi_certified"] else "not found")
        )
    _echo_margins(rep, rep["requirements"])
    sys.exit(0 if ok else 1)


def _check_derived(path: str, against: str | None, as_json: bool, others: tuple) -> None:
    """``check FILE.h`` / ``check FILE.m``: its values and bytes against its YAML (exits)."""
    from ..rig.derived import check_derived

    if any(v not in (None, ()) for v in others):
        raise UserError(
            f"{path}: a .h / .m is checked against its YAML gain file only (--against FILE.yaml); "
            "--controller, --preset, --gain, --option, --code and --delay-samples apply to gain "
            "sets and YAML files"
        )
    rep = check_derived(path, against)
    if as_json:
        click.echo(json.dumps(rep))
        sys.exit(0 if rep["ok"] else 1)
    if rep["ok"]:
        click.echo(
            f"{path}: equal to {rep['gain_file']} ({rep['controller']}, {rep['checksum'][:19]}…): "
            f"{rep['values_compared']} values, every byte as export --from writes it"
        )
        sys.exit(0)
    d = rep["first_difference"]
    n = len(rep["differences"])
    more = f" ({n} differences)" if n > 1 else ""
    if d["key"] is not None:
        click.echo(
            f"{path}: DIFFERS from {rep['gain_file']}{more}: first {d['key']} = {d['in_file']} in the "
            f"file, {d['in_yaml']} from the YAML"
        )
    else:
        click.echo(
            f"{path}: DIFFERS from {rep['gain_file']}: values equal, but line {d['line']} is "
            f"{d['in_file']!r} (export --from writes {d['in_yaml']!r})"
        )
    sys.exit(1)


def _fmt(v, unit: str) -> str:
    return "unlimited" if v is None else f"{v:.3g} {unit}"


def _echo_margins(rep: dict, requirements: dict) -> None:
    """The timing, the margins and their verdict against ``requirements`` (two or three lines)."""
    t = rep["timing"]
    click.echo(f"  timing: {t['description']} at {1.0 / t['sample_period_s']:g} Hz")
    if (
        rep.get("gain_margin_dB") is None
        and rep.get("phase_margin_deg") is None
        and not rep.get("margins_valid", rep.get("delay_margin_samples") is not None)
    ):
        click.echo("  margins: none (the linearised loop is not stable or not linearisable)")
    else:
        low = rep.get("gain_margin_low_dB")
        click.echo(
            f"  margins (loop broken at the valve): gain {_fmt(rep.get('gain_margin_dB'), 'dB')}"
            + (f" / lower {low:.3g} dB" if low is not None else "")
            + f", phase {_fmt(rep.get('phase_margin_deg'), 'deg')}"
            + f", delay {_fmt(rep.get('delay_margin_samples'), 'samples')}"
            + f", spectral radius {rep.get('spectral_radius_max'):.6g}"
        )
    req = ", ".join(
        f"{k} {'<=' if k == 'spectral_radius_max' else '>='} {v:g}" for k, v in requirements.items()
    )
    problems = rep.get("margin_problems") or []
    click.echo(
        f"  margin requirements ({req or 'none'}): "
        + (
            "met"
            if not problems
            else "NOT met — " + "; ".join(p.removeprefix("margin below requirement: ") for p in problems)
        )
    )


@click.command()
@click.option("--controller", required=True, help=CONTROLLER_NAMES)
@click.option(
    "--option",
    "option_items",
    multiple=True,
    metavar="NAME=VALUE",
    help="controller option, e.g. scaling=paper (ABC)",
)
@click.option("-o", "--output", "out_dir", required=True, metavar="DIR", help="folder for the .h and .c")
@click.option("--force", is_flag=True, help="replace .h/.c that an earlier codegen wrote there")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object (files, law hash, options)")
def codegen(controller, option_items, out_dir, force, as_json):
    """Write the controller law as C99 (ehfls_NAME.h, ehfls_NAME.c) for the rig's real-time loop."""
    from ..codegen import write_code

    code, paths = write_code(controller, parse_assignments(option_items, "option"), out_dir, force=force)
    if as_json:
        from .cli_support import echo_json

        echo_json(
            {
                "files": [str(p) for p in paths],
                "controller": code.controller,
                "options": dict(code.options),
                "law_hash": code.law_hash,
                "n_instructions": code.n_instructions,
            }
        )
        return
    opts = ", ".join(f"{k}={v}" for k, v in code.options.items())
    click.echo(
        f"wrote {paths[0]} and {paths[1]}: {code.controller}"
        + (f" ({opts})" if opts else "")
        + f", {code.n_instructions} instructions, law {code.law_hash[:19]}…"
    )


@click.command()
@click.argument("gain_file", metavar="GAINS.yaml")
@click.option(
    "--plant",
    "plant_file",
    default=None,
    metavar="PLANT.yaml",
    help="true plant from a plant file (default: the gain file's nominal model)",
)
@click.option(
    "--delay-samples",
    "delay",
    default=None,
    metavar="K",
    help="computation delay [samples] (default: the gain file's timing, else 0)",
)
@click.option("--operating-force", "force_n", default="5000", metavar="N", help="operating force F0 [N]")
@click.option("--verify", "do_verify", is_flag=True, help="confirm the curve by simulated sine dwells")
@click.option("--amplitude", default="20", metavar="N", help="sine-dwell amplitude [N] (--verify)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--plot", default=None, metavar="FILE.png", help="draw the Bode plot (.png, .pdf, .svg)")
@click.option("--force", is_flag=True, help="replace an earlier --plot of ehfls_tune")
def frequency(gain_file, plant_file, delay, force_n, do_verify, amplitude, as_json, plot, force):
    """Frequency response of a gain file's loop: F/F_r, surplus force, bandwidth, double-ten, margins.

    The 1 kHz loop linearised at the operating force (docs/model.md §6).  Exit status: 0 the
    linearised loop is stable (and --verify agrees), 1 it is unstable, saturated at the
    operating point, or a linear sine dwell disagrees with the curve by > 1 dB / 5°, 2 bad input.
    """
    from ..calibration.plantfile import load_plant_file
    from ..rig.gainfile import load_gain_file
    from ..safe_io import guard_figure
    from ..stability.frequency import MAX_DELAY_SAMPLES, frequency_response, verify
    from .cli_support import parse_number

    inputs = [("the gain file", gain_file), ("the --plant file", plant_file)]
    if plot:
        guard_figure(plot, force=force, inputs=inputs)
    loaded = load_gain_file(gain_file)
    plant = load_plant_file(plant_file).plant if plant_file is not None else None
    k = (
        loaded.delay_samples
        if delay is None
        else int(parse_number("--delay-samples", delay, 0, MAX_DELAY_SAMPLES, integer=True))
    )
    f0 = parse_number("--operating-force", force_n, -1e6, 1e6)
    amp = parse_number("--amplitude", amplitude, 1e-3, 1e5)
    try:
        fr = frequency_response(
            loaded.controller,
            loaded.gains,
            loaded.options,
            loaded.nominal,
            plant=plant,
            delay_samples=k,
            force_N=f0,
        )
    except GainError as exc:
        raise UserError(f"{gain_file}: {exc}") from None
    rep = {
        "gain_file": str(gain_file),
        "controller": loaded.controller,
        **({"plant": str(plant_file)} if plant_file else {}),
        **fr.to_dict(),
    }
    ok = rep["stable"]
    if do_verify and not ok:  # no steady state to dwell on
        rep["verify"] = {"dwells": [], "passed": False, "reason": "the linearised loop is not stable"}
    elif do_verify:
        rep["verify"] = verify(
            fr, loaded.controller, loaded.gains, loaded.options, loaded.nominal, plant=plant, amplitude_N=amp
        )
        ok = ok and rep["verify"]["passed"]
    if plot:
        from ..report.figures import plot_bode

        plot_bode(rep, plot, title=f"{gain_file} ({loaded.controller}), {rep['timing']['description']}")
    if as_json:
        click.echo(json.dumps(rep, allow_nan=False))
        sys.exit(0 if ok else 1)
    _print_frequency(rep)
    sys.exit(0 if ok else 1)


def _print_frequency(rep: dict) -> None:
    """The human summary of ``frequency``."""

    def num(key, fmt, unit="", none="none on the grid"):
        v = rep.get(key)
        return none if v is None else f"{v:{fmt}}{unit}"

    nyq = rep["frequencies_Hz"][-1]
    plant = f", plant {rep['plant']}" if rep.get("plant") else ", the gain file's nominal plant"
    click.echo(
        f"{rep['gain_file']}: {rep['controller']} at F0 = {rep['operating_force_N']:g} N{plant}; "
        f"{rep['timing']['description']} at {1 / rep['timing']['sample_period_s']:g} Hz"
    )
    rho = num("spectral_radius", ".4g")
    if not rep["stable"]:
        why = "valve saturated at the operating point" if rep["saturated"] else f"spectral radius {rho}"
        click.echo(f"  closed loop          UNSTABLE ({why}): no bandwidth, no margins")
    else:
        click.echo(f"  closed loop          stable (spectral radius {rho})")
        bw = rep["bandwidth_Hz"]
        click.echo(
            "  bandwidth (−3 dB)    "
            + (f"≥ {nyq:g} Hz (Nyquist; never below −3 dB)" if bw >= nyq else f"{bw:.4g} Hz")
        )
        click.echo(
            f"  double-ten           {num('double_ten_Hz', '.4g', ' Hz')} (|amplitude error| ≤ 10 %, lag ≤ 10°)"
        )
        click.echo(
            f"  gain margin          {num('gain_margin_dB', '.3g', ' dB')} (loop broken at the valve command)"
        )
        pm = num("phase_margin_deg", ".3g", "°")
        click.echo(
            f"  phase margin         {pm}"
            + (f" at {rep['crossover_Hz']:.4g} Hz" if rep.get("crossover_Hz") else "")
        )
        click.echo(f"  delay margin         {num('delay_margin_samples', '.3g', ' samples')} of extra delay")
        for fq in (1.0, 10.0, 100.0):
            i = min(range(len(rep["frequencies_Hz"])), key=lambda j: abs(rep["frequencies_Hz"][j] - fq))
            s = rep["surplus_magnitude_dB_N_per_mm"][i]
            if s is not None:
                click.echo(f"  surplus force {fq:>5g} Hz {10 ** (s / 20):.4g} N/mm ({s:.1f} dB)")
    v = rep.get("verify")
    if v and v["dwells"]:
        click.echo("  sine dwells (amplitude ratio / phase: dwell vs linear; tolerance 1 dB / 5°):")
        for d in v["dwells"]:
            state = "ok" if d["ok"] else "FAIL" if d["ok"] is False else "not linear (not checked)"
            if d["magnitude_dB"] is None:
                state, pair = "diverged", ""
            else:
                pair = (
                    f"{d['magnitude_dB']:+.2f} dB / {d['phase_deg']:+.1f}°  vs  "
                    f"{d['linear_magnitude_dB']:+.2f} dB / {d['linear_phase_deg']:+.1f}°"
                )
            click.echo(f"    {d['frequency_Hz']:7.3g} Hz  {pair}  {state}")
    if v:
        click.echo(
            "  verify: "
            + ("passed" if v["passed"] else "FAILED")
            + (f" ({v['reason']})" if v.get("reason") else "")
        )


@click.command()
@click.argument("log_file", metavar="LOG.csv")
@click.option("--gains", "gain_file", required=True, metavar="FILE.yaml", help="the gain file the rig runs")
@click.option(
    "--code",
    "code_dir",
    required=True,
    metavar="DIR",
    help="folder of the generated C (ehfls-tune codegen -o DIR); missing or empty: generated "
    "there from the gain file's controller and options",
)
@click.option(
    "--tol",
    default="1e-9",
    metavar="V",
    help="largest |difference of command| [V] that counts as equal (default 1e-9)",
)
@click.option(
    "--delay-samples",
    "delay_samples",
    type=click.IntRange(0, 4),
    default=None,
    metavar="K",
    help="samples from measurement to valve write (default: the gain file's timing)",
)
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--plot", default=None, metavar="FILE.png", help="draw the commands and their differences")
@click.option("--force", is_flag=True, help="replace an earlier --plot of ehfls_tune")
def replay(log_file, gain_file, code_dir, tol, delay_samples, as_json, plot, force):
    """Software in the loop: the generated C driven by a rig log's sensor columns.

    Builds DIR's ehfls_NAME.c with gcc (-O2 -ffp-contract=off), steps it over the log in the
    rig loop's order with the gain file's gains, nominal model and timing, and compares its
    command with the toolkit's law on the same inputs, with the log's valve_command_V (when
    logged) and its valve input with the log's valve_input_V (docs/rig-code.md, "Replay").
    Exit status: 0 every comparison within --tol, no fault, and DIR holds the law's code for
    the gain file; 1 otherwise; 2 bad input.
    """
    from ..rig.gainfile import load_gain_file
    from ..rig.replay import replay as do_replay
    from ..safe_io import guard_figure
    from .cli_support import parse_number

    tolerance = parse_number("--tol", tol, 0.0, 10.0)
    if plot:
        guard_figure(plot, force=force, inputs=[("the log", log_file), ("the gain file", gain_file)])
    loaded = load_gain_file(gain_file)
    result = do_replay(log_file, loaded, code_dir, tolerance, delay_samples)
    rep = result.to_dict()
    if plot:
        from ..report.figures import plot_replay

        plot_replay(result, plot, title=f"{log_file} through {code_dir} ({rep['controller']})")
    if as_json:
        click.echo(json.dumps(rep, allow_nan=False))
        sys.exit(0 if rep["ok"] else 1)
    _print_replay(rep)
    sys.exit(0 if rep["ok"] else 1)


def _print_replay(rep: dict) -> None:
    """The human summary of ``replay``."""
    from ..rig.replay import COMPARISONS

    code = rep["code"]
    click.echo(
        f"{rep['log']}: {rep['samples']} samples ({rep['duration_s']:g} s) through "
        f"{code['dir']}/ehfls_{rep['controller']}.c"
        + (" (generated now)" if code["generated"] else "")
        + f", gains {rep['gain_file']}; {rep['timing']['description']}"
    )
    for key, what in COMPARISONS.items():
        c = rep[key]
        if c is None:
            click.echo(f"  vs {what}: not logged")
            continue
        peak = "not finite" if c["max_abs_diff_V"] is None else f"{c['max_abs_diff_V']:.3g} V"
        d = c["first_difference"]
        click.echo(
            f"  vs {what}: max |Δ| {peak} — "
            + (
                f"within {rep['tolerance_V']:g} V"
                if d is None
                else f"DIFFERS from sample {d['sample']} (t = {d['time_s']:.6g} s: C {d['c_V']}, "
                f"{'law' if key == 'vs_python_law' else 'log'} {d['other_V']}); "
                f"{c['samples_over_tolerance']} sample(s) over {rep['tolerance_V']:g} V"
            )
        )
    click.echo(
        f"  saturated (|u_cmd| >= u_max): {rep['saturated_samples']} sample(s) "
        f"({rep['saturation_fraction']:.1%}); faults: {rep['faults']}"
    )
    if not code["matches"]:
        click.echo("  code: MISMATCH — " + "; ".join(code["problems"]))


#: the commands of this module, registered on ``ehfls-tune`` by cli.py
COMMANDS = (export, check, frequency, codegen, replay)
