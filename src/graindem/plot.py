"""``graindem plot DIR``: PNG figures of a run's thermo log (``thermo.csv``).

``energies.png``: kinetic, rotational, elastic and potential energy (relative to its start) and the
energy dissipated so far, with their total, against time (kinetic and rotational alone for a run without the
energy ledger); ``coordination.png``: mean coordination and
the largest overlap over radius against time.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .errors import InputError  # noqa: E402
from .io import save_figure  # noqa: E402

__all__ = ["plot_run", "read_series"]


def read_series(path: str | Path) -> np.ndarray:
    """A graindem CSV series as a numpy structured array (one field per column)."""
    path = Path(path)
    if not path.exists():
        part = path.with_name(path.name + ".part")
        if not part.exists():
            raise InputError(f"no {path.name} in {str(path.parent)!r}; run with [output] thermo = true",
                             key="DIR")
        path = part  # a run that is still going
    with open(path, encoding="utf-8") as f:
        lines = [line for line in f if not line.startswith("#")]
    names = lines[0].strip().split(",")
    values = np.loadtxt(lines[1:], delimiter=",", ndmin=2) if len(lines) > 1 else np.zeros((0, len(names)))
    # formats=None is the default (each field's type from its column); saying it picks numpy's typed overload
    return np.rec.fromarrays(values.T, formats=None, names=names)


def plot_run(directory: str | Path) -> list[Path]:
    """Write energies.png and coordination.png into ``directory`` from its thermo.csv; returns the paths."""
    directory = Path(directory)
    d = read_series(directory / "thermo.csv")
    t = d["time"]
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    parts: list[Any] = [d[name] for name in d.dtype.names or () if name.startswith("dissipated_")]
    dissipated = sum(parts)
    curves = {"kinetic": d["kinetic"], "rotational": d["rotational"], "elastic": d["elastic"],
              "potential - initial": d["potential"] - d["potential"][0], "dissipated": dissipated,
              "total - initial potential": d["total"] - d["potential"][0]}
    ledger = not np.all(np.isnan(d["total"]))  # a run without the ledger logs only the energy in motion
    for label, values in curves.items():
        if ledger or label in ("kinetic", "rotational"):
            ax.plot(t, values, "k--" if label.startswith("total") else "-", label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("energy [J]")
    ax.set_title("energy ledger" if ledger else "energy in motion (the run kept no energy ledger)", fontsize=10)
    ax.legend(fontsize=8)
    energies = directory / "energies.png"
    save_figure(fig, energies)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    ax.plot(t, d["mean_coordination"], "-", color="C0")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("mean coordination 2P/N [-]", color="C0")
    right = ax.twinx()
    right.plot(t, d["max_overlap_ratio"], "-", color="C3")
    right.set_ylabel("largest overlap / radius [-]", color="C3")
    ax.set_title("contacts", fontsize=10)
    coordination = directory / "coordination.png"
    save_figure(fig, coordination)
    plt.close(fig)
    return [energies, coordination]


def plot_snapshot(position: np.ndarray, radius: np.ndarray, colour: np.ndarray, path: str | Path, *,
                  title: str, colour_label: str, slab: float | None = None) -> Path:
    """Side view (x against z) of the spheres whose centres lie within ``slab`` [m] of the middle plane
    y = mean(y) (all of them in 2D or without ``slab``), drawn to scale and coloured by ``colour``."""
    from matplotlib.collections import EllipseCollection

    keep = np.ones(len(radius), bool)
    if slab is not None:
        keep = np.abs(position[:, 1] - position[:, 1].mean()) < slab
    x, z = position[keep, 0], position[keep, 2] if np.any(position[:, 2] != 0.0) else position[keep, 1]
    d = 2.0 * radius[keep]
    width = float(np.ptp(x) / max(np.ptp(z), 1e-30))
    fig, ax = plt.subplots(figsize=(max(3.5, min(9.0, 1.8 + 4.5 * width)), 5.0), constrained_layout=True)
    circles = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=np.stack([x, z], axis=1),
                                offset_transform=ax.transData, cmap="viridis")
    circles.set_array(colour[keep])
    ax.add_collection(circles)
    ax.set_xlim(x.min() - d.max(), x.max() + d.max())
    ax.set_ylim(z.min() - d.max(), z.max() + d.max())
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("height [m]")
    ax.set_title(title, fontsize=10)
    fig.colorbar(circles, ax=ax, label=colour_label, shrink=0.8)
    save_figure(fig, path)
    plt.close(fig)
    return Path(path)
