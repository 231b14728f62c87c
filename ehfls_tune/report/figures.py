"""Matplotlib figures: time traces (paper Figs 5–10 style)."""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = [
    "SPLIT_RATIO",
    "new_figure",
    "plot_traces",
    "figure_format",
    "save_figure",
    "plot_bode",
    "plot_replay",
]

#: traces whose error peaks differ by more than this factor get one error axis each
SPLIT_RATIO = 10.0


def new_figure(figsize: tuple[float, float]) -> Figure:
    """A figure on its own Agg canvas [figsize in inches]: no pyplot, no backend switch,
    so importing or plotting leaves matplotlib's global backend as the caller set it."""
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


def _peak(df: pd.DataFrame) -> float:
    v = np.abs(df.error_N.to_numpy(float))
    v = v[np.isfinite(v)]
    return float(v.max()) if v.size else 0.0


def plot_traces(traces: dict[str, pd.DataFrame], path: str | Path, title: str = "") -> Path:
    """Force and reference, tracking error and valve voltage against time.

    ``traces`` maps a legend label to a frame of :meth:`SimulationResult.trace_frame`.
    When the error peaks differ by more than :data:`SPLIT_RATIO` (PI's kN beside ABC's
    and RASMC's N), every trace gets its own error axis so that none is flattened.
    The legend sits above the plots, never on the data.
    """
    peaks = [_peak(df) for df in traces.values()]
    split = len(traces) > 1 and max(peaks) > SPLIT_RATIO * max(min(peaks), 1e-12)
    n_err = len(traces) if split else 1
    fig = new_figure((8, 5.2 + 2.3 * n_err))
    axes = fig.subplots(2 + n_err, 1, sharex=True, gridspec_kw={"height_ratios": [1.3] + [1] * (n_err + 1)})
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    refs: list[np.ndarray] = []  # every distinct reference once (several scenarios overlaid)
    for i, (label, df) in enumerate(traces.items()):
        c = colours[i % len(colours)]
        ref = df.reference_N.to_numpy(float)
        if not any(r.shape == ref.shape and np.array_equal(r, ref) for r in refs):
            styles = ("k--", "k:", "k-.")
            axes[0].plot(
                df.t_s,
                ref / 1e3,
                styles[len(refs) % 3],
                lw=1.2,
                label="reference" if not refs else f"reference ({label})",
            )
            refs.append(ref)
        axes[0].plot(df.t_s, df.force_N / 1e3, lw=1, c=c, label=label)
        err_ax = axes[1 + i] if split else axes[1]
        err_ax.plot(df.t_s, df.error_N, lw=0.8, c=c, label=label)
        if split:
            err_ax.set_ylabel(f"error [N]\n{label}", fontsize=8)
        axes[-1].plot(df.t_s, df.valve_V, lw=0.6, c=c, label=label)
    axes[0].set_ylabel("force [kN]")
    if not split:
        axes[1].set_ylabel("error F_r − F [N]")
    axes[-1].set_ylabel("valve input u [V]")
    axes[-1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    height = fig.get_figheight()
    title_in, row_in = (0.35 if title else 0.05), 0.22  # inches above the axes
    ncol = min(len(labels), 4 if max(map(len, labels)) <= 30 else 2)  # long labels: two columns
    rows = (len(labels) + ncol - 1) // ncol
    fig.legend(
        handles,
        labels,
        loc="upper center",
        ncol=ncol,
        fontsize=8,
        frameon=False,
        bbox_to_anchor=(0.5, 1 - title_in / height),
    )
    if title:
        fig.suptitle(title, y=1 - 0.08 / height, va="top")
    fig.tight_layout(rect=(0, 0, 1, 1 - (title_in + row_in * rows - 0.1) / height))
    if split:
        fig.text(0.01, 0.005, "error F_r − F, one axis per trace (scales differ)", fontsize=7, color="0.35")
    return save_figure(fig, path)


def figure_format(path: str | Path, option: str = "figure") -> str:
    """The image format of ``path`` from its extension (png, pdf, svg); another one or none →
    :class:`~ehfls_tune.safe_io.OutputError` (checked before anything is computed)."""
    from ..safe_io import figure_format as fmt_of

    return fmt_of(path, option)


def save_figure(fig, path: str | Path, dpi: int = 110) -> Path:
    """``fig.savefig`` through an atomic write (one-line OutputError; old file kept on
    failure); closes the figure if pyplot manages it."""
    from ..safe_io import atomic_write_with, figure_metadata

    try:
        fmt = figure_format(path)
        meta = figure_metadata(fmt)  # the mark that tells the toolkit's own figures (safe_io)
        atomic_write_with(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt, metadata=meta), "figure")
    finally:
        pyplot = sys.modules.get("matplotlib.pyplot")  # loaded by the caller, if at all
        if pyplot is not None:
            pyplot.close(fig)
    return Path(path)


def plot_bode(report: dict, path: str | Path, title: str = "") -> Path:
    """Bode plot of ``frequency`` (:meth:`~ehfls_tune.stability.frequency.FrequencyResponse.to_dict`):
    |F/F_r| [dB] with the −3 dB and ±10 % lines, phase [deg] with the −10° line, and the
    surplus-force magnitude [dB re 1 N/mm]; sine dwells (``report["verify"]``) as markers."""
    f = np.asarray(report["frequencies_Hz"], float)

    def arr(key):
        return np.asarray([np.nan if v is None else v for v in report[key]], float)

    fig = new_figure((8, 8))
    ax = fig.subplots(3, 1, sharex=True)
    ax[0].semilogx(f, arr("magnitude_dB"), lw=1.2, label="linearised loop")
    ax[0].axhline(-3, c="0.4", ls=":", lw=0.8, label="−3 dB")
    for lvl in (20 * np.log10(0.9), 20 * np.log10(1.1)):
        ax[0].axhline(lvl, c="0.6", ls="--", lw=0.7)
    ax[1].semilogx(f, arr("phase_deg"), lw=1.2)
    ax[1].axhline(-10, c="0.6", ls="--", lw=0.7, label="−10°")
    ax[2].semilogx(f, arr("surplus_magnitude_dB_N_per_mm"), lw=1.2, c="C2")
    dwells = (report.get("verify") or {}).get("dwells") or []
    if dwells:
        fd = [d["frequency_Hz"] for d in dwells]
        ok = ["C0" if d["linear"] else "0.6" for d in dwells]
        mag = [np.nan if d["magnitude_dB"] is None else d["magnitude_dB"] for d in dwells]
        ph = [np.nan if d["phase_deg"] is None else d["phase_deg"] for d in dwells]
        ax[0].scatter(fd, mag, c=ok, marker="o", zorder=3, label="sine dwells (grey: not linear)")
        # the dwell phase is wrapped: put it on the branch of the unwrapped curve
        cur = np.interp(np.log(fd), np.log(f), arr("phase_deg"))
        ph = np.asarray(ph) + 360.0 * np.round((cur - np.asarray(ph)) / 360.0)
        ax[1].scatter(fd, ph, c=ok, marker="o", zorder=3)
    for key, label in (("bandwidth_Hz", "bandwidth"), ("double_ten_Hz", "double-ten")):
        v = report.get(key)
        if v:
            for a in ax[:2]:
                a.axvline(v, c="C3" if key == "bandwidth_Hz" else "C1", lw=0.8, alpha=0.7)
            ax[0].text(v, ax[0].get_ylim()[0], f" {label} {v:.3g} Hz", fontsize=7, va="bottom", rotation=90)
    ax[0].set_ylabel("|F/F_r| [dB]")
    ax[1].set_ylabel("phase F/F_r [deg]")
    ax[2].set_ylabel("surplus |(F_r − F)/x_d|\n[dB re 1 N/mm]")
    ax[2].set_xlabel("frequency [Hz]")
    ax[0].legend(fontsize=7, loc="lower left")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_replay(result, path: str | Path, title: str = "") -> Path:
    """``replay`` (:class:`~ehfls_tune.rig.replay.Replay`): the valve commands u_cmd [V] of the
    generated C, the toolkit's law and the log against time, and |Δ| [V] of the C command to
    each on a log scale with the tolerance."""
    t = result.time_s
    fig = new_figure((9, 6))
    ax = fig.subplots(2, 1, sharex=True)
    ax[0].plot(t, result.c_command, lw=1.0, label="generated C")
    ax[0].plot(t, result.python_command, lw=0.8, ls="--", label="toolkit law")
    series = [("toolkit law", result.python_command)]
    if result.logged_command is not None:
        ax[0].plot(t, result.logged_command, lw=0.8, ls=":", label="logged valve_command_V")
        series.append(("logged command", result.logged_command))
    floor = result.tolerance_V * 1e-6 if result.tolerance_V > 0 else 1e-18
    for label, other in series:
        d = np.abs(result.c_command - other)
        ax[1].semilogy(
            t, np.maximum(np.where(np.isfinite(d), d, np.nan), floor), lw=0.8, label=f"C − {label}"
        )
    ax[1].axhline(max(result.tolerance_V, floor), c="C3", ls="--", lw=0.8, label="tolerance")
    ax[0].set_ylabel("u_cmd [V]")
    ax[1].set_ylabel("|Δ u_cmd| [V]\n(0 drawn at the floor)")
    ax[1].set_xlabel("time [s]")
    for a in ax:
        a.legend(fontsize=7, loc="upper right")
        a.grid(True, which="both", alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
