"""The figures of ``graindem verify``: theory as lines and graindem as markers (:func:`_plot`), and the
labels of a figure a test draws itself (:func:`_finish_figure`). pyplot, on the Agg backend, is imported
from here by the modules that draw.
"""

from __future__ import annotations

import itertools
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ...io import save_figure  # noqa: E402
from .checks import Record  # noqa: E402


def _plot(path: Path, title: str, xlabel: str, ylabel: str, theory: list[tuple], simulation: list[tuple],
          logx: bool = False) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    # when each series has its own theory line, the two share a colour
    paired = len(theory) == len(simulation)
    for k, (x, y, label) in enumerate(theory):
        ax.plot(x, y, "-", lw=1.5, label=label, color=f"C{k}" if paired else None)
    offset = 0 if paired else len(theory)
    for k, ((x, y, label), marker) in enumerate(zip(simulation, itertools.cycle("osd^v<>ph"), strict=False)):
        ax.plot(x, y, marker, mfc="none", ms=6, label=label, color=f"C{(k + offset) % 10}")
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(textwrap.fill(title, 70), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, path)
    plt.close(fig)


def _label_panel(ax, xlabel: str, ylabel: str, legend_size: float = 8) -> None:
    """Axis labels, a light grid and the legend of one panel."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=legend_size)


def _finish_figure(fig, ax, out: Path, rec: Record, xlabel: str, ylabel: str, title: str) -> None:
    """Label, grid and legend (:func:`_label_panel`) and title ``ax``; save as DIR/<test name>.png, the record's
    figure."""
    _label_panel(ax, xlabel, ylabel)
    ax.set_title(title, fontsize=10)
    rec.figure = f"{rec.name}.png"
    save_figure(fig, out / rec.figure)
    plt.close(fig)
