"""``ehfls-tune export``, ``check``, ``codegen``: what goes to the rig — gain files, their
certificates, the controller law as C."""

from __future__ import annotations

import json
import sys

import click

from ..control import GainError, get_controller
from ..model.scenarios import ScenarioError
from ..safe_io import check_writable_target
from .cli_support import CONTROLLER_NAMES, UserError, _parse_assignments, _parse_gains


@click.command()
@click.argument("results_folder", metavar="results/<study>")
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
def export(results_folder, trial, pick_best, knee, output, fmt, force):
    """Export a trial's gains for the rig controller (YAML, MATLAB script or C header).

    The extension of -o decides the format (.yaml or .yml: YAML, .m: MATLAB script, .h:
    C header); --format, if given, must agree with it.
    """
    from ..rig.export import ExportError, export_format
    from ..rig.export import export as do_export

    if sum([trial is not None, pick_best, knee]) > 1:
        raise UserError("give at most one of --trial N, --best, --knee")
    check_writable_target(output, "export")  # before the certificates are computed
    try:
        doc = do_export(results_folder, output, trial=trial, knee=knee, fmt=fmt, force=force)
    except (ExportError, GainError, ScenarioError) as exc:
        raise UserError(str(exc)) from None
    viol = doc["certificates"]["violations"]
    click.echo(
        f"wrote {output} ({export_format(output, fmt)}): {doc['controller']} trial {doc['provenance']['trial']} of "
        f"{doc['provenance']['study']}, {doc['checksum'][:19]}…"
        + (f"; FORCED with {len(viol)} violation(s)" if viol else "")
    )


@click.command()
@click.argument("gain_file", required=False, metavar="[FILE.yaml]")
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
def check(gain_file, controller, preset, gain_items, option_items, as_json, code_dir, delay_samples):
    """Stability certificates and margins of a gain set, or validate + re-check an exported
    FILE.yaml.

    Exit status: 0 all checks pass, 1 a check fails (drift, Q not positive definite,
    sampled-data loop not certified, stability margins below the file's requirements or
    the defaults of docs/model.md §5, --code DIR generated from another law or options or
    not byte for byte the code generated from the law), 2 bad input (also: a plant file
    named by the file's provenance changed or moved).
    """
    if gain_file is not None:
        from ..codegen.verify import CodeStampError
        from ..rig.export import check_file
        from ..rig.gainfile import GainFileError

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
        try:
            rep = check_file(gain_file, code_dir, delay_samples)
        except (GainFileError, CodeStampError) as exc:
            raise UserError(str(exc)) from None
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

    try:
        spec = get_controller(controller)
        gains = spec.resolve(preset, _parse_gains(controller, gain_items))
        opts = spec.resolve_options(preset, _parse_assignments(option_items, "option"))
    except GainError as exc:
        raise UserError(str(exc)) from None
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
def codegen(controller, option_items, out_dir, force):
    """Write the controller law as C99 (ehfls_NAME.h, ehfls_NAME.c) for the rig's real-time loop."""
    from ..codegen import CodegenError, write_code
    from ..safe_io import OutputError

    try:
        code, paths = write_code(controller, _parse_assignments(option_items, "option"), out_dir, force=force)
    except (GainError, CodegenError, OutputError) as exc:
        raise UserError(str(exc)) from None
    opts = ", ".join(f"{k}={v}" for k, v in code.options.items())
    click.echo(
        f"wrote {paths[0]} and {paths[1]}: {code.controller}"
        + (f" ({opts})" if opts else "")
        + f", {code.n_instructions} instructions, law {code.law_hash[:19]}…"
    )


#: the commands of this module, registered on ``ehfls-tune`` by cli.py
COMMANDS = (export, check, codegen)
