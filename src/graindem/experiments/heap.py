"""A 2D heap poured onto a finite base: its angle of repose against the rolling resistance.

Discs (d = 1 mm +-10 %, 2500 kg/m^3; linear law, k_n = 200 N/m, e = 0.3, k_t = 2/7 k_n, mu = 0.5, constant
rolling torque mu_r) fall from a small inlet above the middle of a base 30 d wide (a rectangle: in 2D a
segment, so that discs roll off its ends onto a floor below) and build a heap. Once it is at rest the
surface (the highest disc in each of 30 bins) is fitted on both flanks, between 0.2 and 0.85 of the half
width, and its slope gives the angle of repose.

Ai, Chen, Rotter and Ooi (2011, Powder Technol. 206:269, doi:10.1016/j.powtec.2010.09.030) report that the
angle of repose of a heap grows with the rolling resistance coefficient, and that without rolling
resistance round particles hardly form a heap. ``python -m graindem.experiments.heap DIR`` runs
mu_r = 0, 0.1 and 0.3 and writes ``heap.json`` and ``heap.png``. The angle of such a small heap depends
on how it is poured by a few degrees (17.6 to 23.0 deg at mu_r = 0.1, 29.2 to 32.7 at 0.3, over three inlet
boxes and rates tried), so only the trend is checked.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from ..contact import LinearContact
from ..inlet import Inlet
from ..io import atomic_write_text, save_figure
from ..particles import Particles
from ..simulation import Simulation
from ..walls import PLANE, RECTANGLE, Walls

DIAMETER = 1.0e-3
DENSITY = 2500.0
HALF_WIDTH = 15 * DIAMETER
GRAVITY = 9.81
COEFFICIENTS = (0.0, 0.1, 0.3)


def pour(mu_roll: float, duration: float = 1.8, mass_rate: float = 6e-4) -> Simulation:
    """Pour for one second at ``mass_rate`` [kg/s] and let the heap come to rest until ``duration`` [s]."""
    walls = Walls.create([[0, 0, 0], [0, -0.03, 0]], [[0, 1, 0], [0, 1, 0]], shape=[RECTANGLE, PLANE],
                         size=[[HALF_WIDTH, 1.0], [0, 0]], edge=[[1, 0, 0], [0, 0, 0]])
    contact = LinearContact(k_n=200.0, restitution=0.3, k_t=200.0 * 2 / 7, mu=0.5, mu_roll=mu_roll)
    inlet = Inlet("inlet", [-3 * DIAMETER, 0.022, 0], [3 * DIAMETER, 0.03, 0], mass_rate=mass_rate,
                  distribution="uniform", mean=DIAMETER, std=0.1 * DIAMETER / math.sqrt(3.0),
                  bounds=(0.9 * DIAMETER, 1.1 * DIAMETER), density=DENSITY, every=200, dimension=2, stop=1.0)
    first = Particles.create([[0, 0.5 * DIAMETER, 0]], 0.5 * DIAMETER, density=DENSITY)  # on the base
    sim = Simulation(first, walls, contact, gravity=(0, -GRAVITY, 0), dimension=2, skin=0.2 * DIAMETER,
                     expected=inlet.template())
    while sim.time < duration:
        sim.run(2000, [inlet])
    return sim


def on_base(sim: Simulation) -> np.ndarray:
    """(n,) True for the discs on the base (the others have rolled off onto the floor below)."""
    p = sim.particles
    return (p.position[:, 1] > 0.0) & (np.abs(p.position[:, 0]) < HALF_WIDTH + DIAMETER)


def heap_kinetic_energy(sim: Simulation) -> float:
    """Kinetic energy of the discs on the base [J]."""
    p, on = sim.particles, on_base(sim)
    return float(0.5 * np.sum(p.mass[on] * np.sum(p.velocity[on] ** 2, axis=1)))


def angle_of_repose(sim: Simulation) -> tuple[float, np.ndarray]:
    """(angle [deg], the surface points (x, height) [m]) of the heap on the base."""
    p, on = sim.particles, on_base(sim)
    x, y = p.position[on, 0], p.position[on, 1] + p.radius[on]
    edges = np.linspace(-HALF_WIDTH, HALF_WIDTH, 31)
    surface = np.array([(0.5 * (a + b), y[(x >= a) & (x < b)].max()) for a, b in zip(edges[:-1], edges[1:],
                                                                                       strict=True)
                        if np.any((x >= a) & (x < b))])
    flank = (np.abs(surface[:, 0]) > 0.2 * HALF_WIDTH) & (np.abs(surface[:, 0]) < 0.85 * HALF_WIDTH)
    slope = np.polyfit(np.abs(surface[flank, 0]), surface[flank, 1], 1)[0]
    return math.degrees(math.atan(-slope)), surface


def main(out_dir: str, coefficients=COEFFICIENTS) -> list[dict]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for mu_roll in coefficients:
        sim = pour(mu_roll)
        angle, surface = angle_of_repose(sim)
        rows.append({"mu_roll": mu_roll, "angle_deg": angle, "particles": len(sim.particles),
                     "on_base": int(on_base(sim).sum()), "heap_kinetic_energy": heap_kinetic_energy(sim),
                     "surface": surface.tolist()})
        print(json.dumps({k: v for k, v in rows[-1].items() if k != "surface"}))
    atomic_write_text(out / "heap.json", json.dumps(rows, indent=1))
    plot(rows, out / "heap.png")
    return rows


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for row in rows:
        s = np.array(row["surface"])
        axes[0].plot(s[:, 0] * 1e3, s[:, 1] * 1e3, "o-", ms=3, label=f"mu_r = {row['mu_roll']:g}")
    axes[0].set(xlabel="x [mm]", ylabel="surface height [mm]", title="heaps on a base 30 d wide")
    axes[0].set_aspect("equal")
    axes[0].legend(fontsize=8)
    axes[1].plot([r["mu_roll"] for r in rows], [r["angle_deg"] for r in rows], "o-")
    axes[1].set(xlabel="rolling resistance mu_r", ylabel="angle of repose [deg]",
                title="angle of repose against mu_r (2D, mu = 0.5)")
    for ax in axes:
        ax.grid(alpha=0.3)
    save_figure(fig, path)
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "heap")
