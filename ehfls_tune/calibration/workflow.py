"""``ehfls-tune calibrate``: log(s) in → estimates, report, plant file, figure."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from ..model.parameters import PAPER_PARAMETERS
from .fit import (
    PARAMETERS,
    CalibrationError,
    CalibrationResult,
    PoorFitError,
    calibrate,
    parse_parameter_names,
    validate,
)
from .log import RigLog, load_log


def run_calibration(
    log_path: str | Path,
    params: str | None = None,
    validate_path: str | Path | None = None,
    plant_out: str | Path | None = None,
    plot: str | Path | None = None,
    force: bool = False,
) -> tuple[CalibrationResult, RigLog]:
    """Calibrate on ``log_path``; optionally validate on a held-out log, write the plant
    file and the figure.  Errors are one-line ValueErrors (LogError, CalibrationError, …).
    The outputs follow the toolkit's output rule (:func:`~ehfls_tune.safe_io.guard_output`):
    never the logs, a results folder's or a foreign file; an earlier output only with ``force``."""
    from ..safe_io import guard_figure, guard_output, own_text

    names = parse_parameter_names(params)
    inputs = [("the log", log_path), ("the --validate log", validate_path)]
    if plant_out is not None:  # fail before minutes of fitting
        guard_output(
            plant_out,
            "--plant-out",
            own=own_text("plant file"),
            what="plant file",
            force=force,
            inputs=inputs,
            extensions=("yaml", "yml"),
        )
    if plot is not None:
        guard_figure(plot, force=force, inputs=inputs)
    log = load_log(log_path)
    vlog = load_log(validate_path) if validate_path is not None else None
    try:
        result = calibrate(log, names, nominal=PAPER_PARAMETERS)
    except PoorFitError as exc:  # the refused fit's figure, to look at: still no plant file
        if plot is None:
            raise
        refused = SimpleNamespace(channels=tuple(exc.simulated), simulated=exc.simulated)
        plot_fit(refused, log, plot, titles=("refused fit",))
        raise CalibrationError(f"{exc}; the refused fit's figure was written to {plot}") from None
    vsim = None
    if vlog is not None:
        try:
            vfit, vsim = validate(vlog, result.plant, result.force_offset_N, n_sub=result.n_sub)
        except PoorFitError as exc:
            if plot is None:
                raise
            plot_fit(result, log, plot, vlog, exc.simulated, titles=("fit", "refused validation"))
            raise CalibrationError(f"{exc}; the refused fit's figure was written to {plot}") from None
        result.validation = {"log": str(vlog.path), "log_sha256": vlog.sha256, "fit_percent": vfit}
    if plant_out is not None:
        from .plantfile import plant_document, write_plant_file

        write_plant_file(plant_document(result, log, vlog), plant_out)
    if plot is not None:
        plot_fit(result, log, plot, vlog, vsim)
    return result, log


def format_text(result: CalibrationResult, log: RigLog) -> str:
    """The human-readable calibration report."""
    t0, t1 = log.time_range_s
    lines = [
        f"log         {log.path}: {log.n_samples} samples, {t0:g}..{t1:g} s at "
        f"{1 / log.sample_period_s:.6g} Hz, sha256 {log.sha256[:16]}…",
        f"channels    {', '.join(result.channels)}; disturbance input: {result.disturbance_source}",
        f"method      {result.method}, {result.n_starts} starts, {result.wall_s:.1f} s",
        "",
        f"  {'parameter':<28} {'nominal':>12} {'estimate':>12} {'95 % interval':>28}  unit",
    ]
    for n in result.names:
        ci = result.ci95[n]
        nominal = 0.0 if not PARAMETERS[n].plant_field else getattr(result.nominal, n)
        ci_txt = "unidentifiable (nominal)" if ci is None else f"[{ci[0]:.5g}, {ci[1]:.5g}]"
        lines.append(
            f"  {n:<28} {nominal:>12.5g} {result.estimates[n]:>12.5g} {ci_txt:>28}  {PARAMETERS[n].unit}"
        )
    lines.append("")
    lines.append(f"intervals   {result.ci95_method}")
    lines.append(
        "whiteness   Ljung-Box p " + ", ".join(f"{c} {p:.3g}" for c, p in result.residual_whiteness.items())
    )
    lines.append(
        "fit %       "
        + ", ".join(f"{c} {v:.2f}" for c, v in result.fit_percent.items())
        + "  (residual RMS "
        + ", ".join(f"{c} {v:.4g}" for c, v in result.residual_std.items())
        + ")"
    )
    if result.validation is not None:
        lines.append(
            "validation  "
            + ", ".join(f"{c} {v:.2f}" for c, v in result.validation["fit_percent"].items())
            + f"  on {result.validation['log']}"
        )
    warning = result.whiteness_warning()
    if warning is not None:
        lines.append(warning)
    if result.unidentifiable:
        lines.append(
            f"unidentifiable from this log: {', '.join(result.unidentifiable)} "
            "(held at the nominal value; excite them or fix them)"
        )
    strong = [
        (a, b, r) for a, row in result.correlation.items() for b, r in row.items() if a < b and abs(r) > 0.9
    ]
    for a, b, r in strong:
        lines.append(f"correlated  {a} ~ {b}: {r:+.3f}")
    return "\n".join(lines)


def plot_fit(
    result: CalibrationResult,
    log: RigLog,
    path,
    vlog: RigLog | None = None,
    vsim: dict | None = None,
    titles: tuple[str, ...] = ("fit", "validation"),
) -> None:
    """Measured vs simulated channels and residuals (fitting log; held-out log if given);
    ``titles`` of the columns (a refused fit's figure says so)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # object API: no backend switch
    from matplotlib.figure import Figure

    from ..safe_io import atomic_write_with, figure_format, figure_metadata

    fmt = figure_format(path, "--plot")
    logs = [(log, result.simulated, titles[0])] + ([(vlog, vsim, titles[1])] if vlog is not None else [])
    chans = list(result.channels)
    fig = Figure(figsize=(7 * len(logs), 3.2 * len(chans)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2 * len(chans), len(logs), squeeze=False, sharex="col")
    for j, (lg, sim, title) in enumerate(logs):
        t = lg.time_s
        for i, c in enumerate(chans):
            ax, axr = axes[2 * i, j], axes[2 * i + 1, j]
            ax.plot(t, lg.columns[c], lw=0.6, label="measured")
            ax.plot(t, sim[c], lw=0.8, label="simulated")
            ax.set_ylabel(c)
            ax.set_title(f"{title}: {Path(lg.path).name}" if i == 0 else "")
            ax.legend(loc="upper right", fontsize=8)
            axr.plot(t, lg.columns[c] - sim[c], lw=0.5, color="C3")
            axr.set_ylabel(f"residual {c}")
        axes[-1, j].set_xlabel("time [s]")
    fig.tight_layout()
    meta = figure_metadata(fmt)
    atomic_write_with(path, lambda p: fig.savefig(p, dpi=110, format=fmt, metadata=meta), "figure")


__all__ = ["run_calibration", "format_text", "plot_fit"]
