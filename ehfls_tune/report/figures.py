"""Matplotlib figures: time traces (paper Figs 5–10 style)."""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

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
    for i, (label, df) in enumerate(traces.items()):
        c = colours[i % len(colours)]
        if i == 0:
            axes[0].plot(df.t_s, df.reference_N / 1e3, "k--", lw=1.2, label="reference")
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
    rows = (len(labels) + 3) // 4
    fig.legend(
        handles,
        labels,
        loc="upper center",
        ncol=min(len(labels), 4),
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
