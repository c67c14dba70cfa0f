"""A half-filled rotating drum in the rolling regime: its dynamic angle of repose against the Froude number.

About 1,300 spheres (d = 1 mm +-10 %, 2500 kg/m^3; linear law, k_n = 200 N/m, gamma_n for e = 0.5 between two
mean spheres, k_t = 2/7 k_n, mu = 0.5 between spheres and 1.0 against the drum) fill half of a drum of radius
R = 12 d whose axis (z) is periodic over 5.5 d, so that no end plates hold the surface up. The bed settles in
the still drum until its kinetic energy is below SETTLED M g d (at most SETTLE_MAX), then the drum turns at
Omega = sqrt(Fr g / R) (Froude number Fr = Omega^2 R / g). After it has
turned 1 rad the flow is steady; from then to 2.4 rad the free surface (the mean of the three highest sphere
tops in bins one diameter wide, over the middle 1.2 R of the drum) is fitted with a line in each snapshot, and
its slope is the dynamic angle of repose.

Fr = 3e-3 and 1e-2 lie in the rolling regime, 3e-2 in the cascading one (Mellmann 2001, Powder Technol.
118:251, doi:10.1016/S0032-5910(00)00402-2). What is checked (``graindem verify``, T21): the bed turns with the
drum (no slip at the wall), the angle grows with Fr (Mellmann 2001; Yang, Zou and Yu 2003, Powder Technol.
130:138, doi:10.1016/S0032-5910(02)00257-7), and, where LAMMPS is installed, the angle LAMMPS finds for the same
drum from the same settled bed (``decks/drum.lammps``: gran/hooke/history and a turning wall/gran/region).
The surface moves in avalanches and the two codes' runs part ways chaotically, so each is a realisation: the
study (:func:`study`) fills SEEDS beds (seeds of the fill's radii and velocities) and compares the mean angle
over them, within the seed-to-seed scatter. No published angle for a drum like this one (its size, friction,
and no end walls) was found to compare with.
``python -m graindem.experiments.drum DIR`` writes ``drum.json`` and ``drum.png``.
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

from ..contact import ContactModel, contact_model
from ..io import atomic_write_text, save_figure, write_lammps_data
from ..particles import Particles
from ..simulation import Simulation
from ..walls import CYLINDER, Walls
from .lammps import find_lammps, run_deck
from .seeds import Spread, run_seeds

DIAMETER = 1.0e-3
DENSITY = 2500.0
GRAVITY = 9.81
DRUM_RADIUS = 12 * DIAMETER
LENGTH = 5.5 * DIAMETER
K_N = 200.0
MU, MU_WALL = 0.5, 1.0
FROUDE = (3e-3, 1e-2, 3e-2)
SEEDS = 3
"""Seeds of the fill (1, 2, ...) of the study."""
SETTLED = 1e-6
"""Kinetic energy of the bed as a fraction of M g d (M its mass, d the mean diameter) below which it is settled."""
SETTLE_MAX = 0.6  # [s]: the longest the bed is left to settle
ANGLE_SCATTER = 0.30
"""Sample standard deviation [deg] of one run's mean angle between realisations: measured on the 12 groups of 6
runs (seeds 1 to 3 under the host's and a generic x86-64 code generation; each Froude number, graindem and
LAMMPS) of docs/verification.md, pooled (30 degrees of freedom). The scatter within one run's 3 seeds came out
lower, 0.22-0.23 deg pooled, while the means of the same seeds under the two code generations differed by up
to 0.5 deg."""
STEADY_FROM, TURNED = 1.0, 2.4  # [rad]: the window of steady flow that is measured
_MEAN_MASS = DENSITY * math.pi / 6.0 * DIAMETER**3
GAMMA_N = (contact_model("linear", k_n=K_N, restitution=0.5).damping.coefficient(K_N, 0.5 * _MEAN_MASS)
           / (0.5 * _MEAN_MASS))
DT = math.pi * math.sqrt(0.5 * _MEAN_MASS / K_N) / 25.0  # t_c / 25 of two mean spheres [s]
SKIN = 0.2 * DIAMETER


def contact_law() -> ContactModel:
    """The law of the drum (material 0 the spheres, 1 the drum)."""
    return contact_model("linear", k_n=K_N, gamma_n=GAMMA_N, k_t=2.0 / 7.0 * K_N, mu=MU,
                         pair_overrides=((0, 1, (("mu", MU_WALL),)),))


def fill(seed: int = 1) -> Particles:
    """Spheres on the lowest sites of a lattice (spacing 1.15 d, five layers along the axis) inside the drum,
    as many as fill half of it at a solid fraction of 0.6, with small random velocities [m/s]."""
    rng = np.random.default_rng(seed)
    spacing = 1.15 * DIAMETER
    n = int(0.5 * math.pi * (DRUM_RADIUS - 0.5 * DIAMETER) ** 2 * LENGTH * 0.6 / (math.pi / 6.0 * DIAMETER**3))
    axis = np.arange(-DRUM_RADIUS + spacing, DRUM_RADIUS, spacing)
    x, y, z = np.meshgrid(axis, axis, (np.arange(5) + 0.5) * LENGTH / 5, indexing="ij")
    sites = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    sites = sites[np.hypot(sites[:, 0], sites[:, 1]) < DRUM_RADIUS - 0.8 * spacing]
    sites = sites[np.argsort(sites[:, 1], kind="stable")][:n]
    p = Particles.create(sites, 0.5 * rng.uniform(0.9, 1.1, n) * DIAMETER, density=DENSITY)
    p.velocity[:] = rng.normal(0.0, 0.01, (n, 3))
    return p


def simulation(particles: Particles, threads: int = 2, omega: float = 0.0) -> Simulation:
    """The drum, turning at ``omega`` [rad/s] about its axis z, with ``particles`` in it."""
    walls = Walls.create([[0, 0, 0]], [[0, 0, 1]], shape=CYLINDER, size=[[DRUM_RADIUS, 0]], material=1,
                         omega=[[0.0, 0.0, omega]])
    return Simulation(particles, walls, contact_law(), gravity=(0, -GRAVITY, 0), periodic=[None, None, (0.0, LENGTH)],
                      skin=SKIN, dt=DT, threads=threads)


def settled_bed(seed: int = 1, threads: int = 1) -> Particles:
    """The bed of ``fill(seed)`` once it is settled in the still drum (module docstring)."""
    sim = simulation(fill(seed), threads)
    scale = SETTLED * sim.particles.mass.sum() * GRAVITY * DIAMETER
    while sim.time < SETTLE_MAX:
        sim.run(int(round(0.02 / DT)))
        if sim.particles.kinetic_energy() < scale:
            break
    return sim.particles.copy()


def omega_for(froude: float) -> float:
    """The drum's angular velocity [rad/s] for a Froude number Omega^2 R / g."""
    return math.sqrt(froude * GRAVITY / DRUM_RADIUS)


def surface_angle(position: np.ndarray, radius: np.ndarray) -> float:
    """Angle of the free surface [deg] (rising towards +x: the drum turns anticlockwise about z)."""
    x, top = position[:, 0], position[:, 1] + radius
    edges = np.arange(-0.6 * DRUM_RADIUS, 0.6 * DRUM_RADIUS + 1e-12, DIAMETER)
    points = [(0.5 * (a + b), np.sort(top[(x >= a) & (x < b)])[-3:].mean())
              for a, b in zip(edges[:-1], edges[1:], strict=True) if np.count_nonzero((x >= a) & (x < b)) >= 3]
    xy = np.array(points)
    return math.degrees(math.atan(np.polyfit(xy[:, 0], xy[:, 1], 1)[0]))


def bed_spin(position: np.ndarray, velocity: np.ndarray) -> float:
    """Mean angular velocity about the axis [rad/s] of the spheres at the bottom of the drum (below -0.7 R, within
    0.5 R of the middle: under the flowing layer even at 35 deg): the drum's own when nothing slips."""
    r2 = position[:, 0] ** 2 + position[:, 1] ** 2
    deep = (np.abs(position[:, 0]) < 0.5 * DRUM_RADIUS) & (position[:, 1] < -0.7 * DRUM_RADIUS)
    return float(np.mean((position[deep, 0] * velocity[deep, 1] - position[deep, 1] * velocity[deep, 0]) / r2[deep]))


def _summary(snapshots: list[tuple[float, np.ndarray, np.ndarray]], radius: np.ndarray, omega: float) -> dict:
    steady = [s for s in snapshots if s[0] * omega >= STEADY_FROM]
    angles = [surface_angle(x, radius) for _, x, _ in steady]
    return {"angle_deg": float(np.mean(angles)), "angle_spread_deg": float(np.std(angles)),
            "bed_spin_ratio": float(np.mean([bed_spin(x, v) for _, x, v in steady]) / omega),
            "angle_series": [[t, a] for (t, _, _), a in zip(steady, angles, strict=True)]}


def turn(bed: Particles, froude: float, threads: int = 2, samples: int = 40) -> dict:
    """Turn the drum with the settled ``bed`` at Froude number ``froude`` to TURNED radians; the angle and the
    bed's spin over the steady window (with the angle's standard deviation over the snapshots)."""
    omega = omega_for(froude)
    sim = simulation(bed.copy(), threads, omega)
    steps = int(round(TURNED / omega / DT))
    chunk = max(steps // (2 * samples), 1)
    snapshots = []
    while sim.step_count < steps:
        sim.run(min(chunk, steps - sim.step_count))
        snapshots.append((sim.time, sim.particles.position.copy(), sim.particles.velocity.copy()))
    return {"froude": froude, "omega": omega, "particles": len(bed), **_summary(snapshots, bed.radius, omega)}


def _read_lammps_dump(path: Path) -> list[tuple[int, np.ndarray]]:
    """(step, rows id x y z vx vy vz radius sorted by id) of each snapshot of a LAMMPS text dump."""
    lines = path.read_text().splitlines()
    frames, k = [], 0
    while k < len(lines):
        step, n = int(lines[k + 1]), int(lines[k + 3])
        rows = np.array([row.split() for row in lines[k + 9:k + 9 + n]], dtype=float)
        frames.append((step, rows[np.argsort(rows[:, 0])]))
        k += 9 + n
    return frames


def lammps_turn(bed: Particles, froude: float, lmp: str, samples: int = 40) -> dict:
    """The same as :func:`turn`, run by LAMMPS (``lmp``) from the same settled bed."""
    omega = omega_for(froude)
    steps = int(round(TURNED / omega / DT))
    every = max(steps // (2 * samples), 1)
    with tempfile.TemporaryDirectory(prefix="graindem-drum-") as tmp:
        work = Path(tmp)
        bed = bed.copy()
        bed.position[:, 2] %= LENGTH  # LAMMPS wants the centres inside the periodic box
        edge = DRUM_RADIUS + DIAMETER
        write_lammps_data(work / "drum.data", bed, (-edge, -edge, 0.0), (edge, edge, LENGTH),
                          title="graindem drum: the settled bed")
        variables = {"case": work, "steps": steps, "every": every, "kn": K_N, "kt": 2.0 / 7.0 * K_N, "gn": GAMMA_N,
                     "mu": MU, "muw": MU_WALL, "skin": SKIN, "g": GRAVITY, "dt": DT, "R": DRUM_RADIUS, "omega": omega}
        run_deck(lmp, "drum.lammps", work, variables)
        frames = _read_lammps_dump(work / "drum.dump")
    snapshots = [(step * DT, rows[:, 1:4], rows[:, 4:7]) for step, rows in frames if step > 0]
    return {"froude": froude, "omega": omega, **_summary(snapshots, frames[0][1][:, 7], omega)}


def _turn(bed: Particles, froude: float, code: str, seed: int) -> dict:
    """One run of the study: graindem (on one thread) or LAMMPS turning ``bed`` at ``froude``."""
    if code == "graindem":
        row = turn(bed, froude, threads=1)
    else:
        lmp = find_lammps()
        if lmp is None:
            raise RuntimeError("LAMMPS (lmp or lmp_serial) is not on PATH")
        row = lammps_turn(bed, froude, lmp)
    return {**row, "code": code, "seed": seed}


def study(froudes=FROUDE, seeds: int = SEEDS, workers: int | None = None) -> list[dict]:
    """Turn the drum at each Froude number from the settled beds of seeds 1 to ``seeds``, in graindem and, where
    it is installed, LAMMPS (in ``workers`` processes). Per Froude number: the mean angle of each run, their mean
    and spread over the seeds (:class:`~graindem.experiments.seeds.Spread`) for each code, and the bed's spin."""
    numbers = range(1, seeds + 1)
    beds = run_seeds(settled_bed, [{"seed": k} for k in numbers], workers)
    codes = ("graindem", "lammps") if find_lammps() else ("graindem",)
    runs = run_seeds(_turn, [{"bed": bed, "froude": fr, "code": code, "seed": k} for fr in froudes
                             for k, bed in zip(numbers, beds, strict=True) for code in codes], workers)
    rows = []
    for froude in froudes:
        row = {"froude": froude, "omega": omega_for(froude), "particles": len(beds[0])}
        for code in codes:
            mine = [r for r in runs if r["froude"] == froude and r["code"] == code]
            row[code] = {"angle": Spread.of(r["angle_deg"] for r in mine).as_dict(),
                         "bed_spin_ratio": Spread.of(r["bed_spin_ratio"] for r in mine).as_dict(), "runs": mine}
        rows.append(row)
    return rows


def main(out_dir: str) -> list[dict]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = study()
    for row in rows:
        for code in ("graindem", "lammps"):
            if code in row:
                print(f"Fr = {row['froude']:g}, {code}: angle {Spread.of(row[code]['angle']['values']):.3g} deg, "
                      f"bed's spin / drum's {Spread.of(row[code]['bed_spin_ratio']['values']):.3g}")
    atomic_write_text(out / "drum.json", json.dumps(rows, indent=1))
    plot(rows, out / "drum.png")
    return rows


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    codes = [c for c in ("graindem", "lammps") if c in rows[0]]
    for k, row in enumerate(rows):
        for code, style in zip(codes, ("o-", "s--"), strict=False):
            first = np.array(row[code]["runs"][0]["angle_series"])
            axes[0].plot(first[:, 0] * row["omega"], first[:, 1], style, ms=3, mfc="none", color=f"C{k}",
                         label=f"{code}, Fr = {row['froude']:g}")
    axes[0].set(xlabel="angle the drum has turned [rad]", ylabel="free-surface angle [deg]",
                title="steady window of the rolling drum (first seed)")
    axes[0].legend(fontsize=8)
    fr = np.array([r["froude"] for r in rows])
    for code, style, shift in zip(codes, ("o-", "s--"), (0.97, 1.03), strict=False):
        for row in rows:
            axes[1].plot([row["froude"] * shift] * row[code]["angle"]["n"], row[code]["angle"]["values"], ".",
                         color="0.6")
        axes[1].errorbar(fr * shift, [r[code]["angle"]["mean"] for r in rows],
                         yerr=[r[code]["angle"]["std"] for r in rows], fmt=style, mfc="none", capsize=3,
                         label=f"{'graindem' if code == 'graindem' else 'LAMMPS'}: mean +- std over seeds")
    axes[1].set_xscale("log")
    axes[1].set(xlabel="Froude number Omega^2 R / g", ylabel="dynamic angle of repose [deg]",
                title="half-filled drum, R = 12 d, periodic axis")
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    save_figure(fig, path)
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "drum")
