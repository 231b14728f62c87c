"""Matplotlib figures: time traces (paper Figs 5–10 style)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402


def plot_traces(traces: dict[str, pd.DataFrame], path: str | Path, title: str = "") -> Path:
    """Force and reference, tracking error and valve voltage against time.

    ``traces`` maps a legend label to a frame of :meth:`SimulationResult.trace_frame`.
    """
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    for i, (label, df) in enumerate(traces.items()):
        if i == 0:
            axes[0].plot(df.t_s, df.reference_N / 1e3, "k--", lw=1.2, label="reference")
        axes[0].plot(df.t_s, df.force_N / 1e3, lw=1, label=label)
        axes[1].plot(df.t_s, df.error_N, lw=0.8, label=label)
        axes[2].plot(df.t_s, df.valve_V, lw=0.6, label=label)
    axes[0].set_ylabel("force [kN]")
    axes[1].set_ylabel("error F_r − F [N]")
    axes[2].set_ylabel("valve input u [V]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    if title:
        axes[0].set_title(title)
    fig.tight_layout()
    return save_figure(fig, path)


def figure_format(path: str | Path) -> str:
    """The image format of ``path`` from its suffix (png without one); an unknown one →
    :class:`~ehfls_tune.safe_io.OutputError` (checked before anything is computed)."""
    from ..safe_io import OutputError

    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    from matplotlib.backend_bases import FigureCanvasBase

    allowed = FigureCanvasBase.get_supported_filetypes()
    if fmt not in allowed:
        raise OutputError(f"figure {str(path)!r}: format {fmt!r} not supported; allowed: {', '.join(sorted(allowed))}")
    return fmt


def save_figure(fig, path: str | Path, dpi: int = 110) -> Path:
    """``fig.savefig`` through an atomic write (one-line OutputError; old file kept on
    failure); closes the figure."""
    from ..safe_io import atomic_write_with

    try:
        fmt = figure_format(path)
        atomic_write_with(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt), "figure")
    finally:
        plt.close(fig)
    return Path(path)
