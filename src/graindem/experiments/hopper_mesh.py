"""A conical hopper read from STL, discharging: graindem and LIGGGHTS side by side, each against Beverloo.

The hopper is ``examples/meshes/hopper.stl`` (:mod:`graindem.experiments.shapes`: outlet D0 = 12 mm, cone
half-angle 30 degrees, a 60 mm cylinder on top; 3,648 triangles). LIGGGHTS (``decks/hopper_mesh.liggghts``,
:mod:`graindem.experiments.liggghts_hopper`) fills it with N spheres of d = 2 mm (2500 kg/m^3), lets them
settle for 0.4 s on a plane closing the outlet, removes the plane and discharges for DURATION. graindem
starts from LIGGGHTS's settled bed (the same spheres in the same places, at rest) and discharges it through
the same mesh read from the same file. Both use Hertz-Mindlin from E = 5 MPa, nu = 0.3 (the spheres' and the
wall's), e = 0.5 (Tsuji damping: graindem's alpha equals LIGGGHTS's formula with tension allowed), mu = 0.5
for sphere-sphere and sphere-wall contacts, no rolling friction, dt = 1e-5 s (t_c / 25 at the fastest impact,
as the deck's header derives). E = 5 MPa is soft for glass (63 GPa), as DEM runs of discharge usually are: the
flow rate does not depend on the stiffness once overlaps are small (the largest here is about 8 % of R).
Grains that leave land on a catch plane 50 mm below the outlet and stay (graindem has no sink; LIGGGHTS is
given the same plane).

The rate is the slope of the discharged mass while 15 % to 50 % of the spheres have passed z = 0, and each
code's rate is compared with Beverloo's for a conical hopper (:func:`graindem.experiments.liggghts_hopper.
beverloo_conical`: C = 0.58, k = 1.5, Rose and Tanaka's factor with phi_d = 45 degrees) at the settled bed's
bulk density. The wall clock of the discharge is each code's own loop time on one core.

``python -m graindem.experiments.hopper_mesh DIR [--n N] [--duration S] [--repeats K]`` writes
``hopper_mesh.json`` and ``hopper_mesh.png``.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path

import numpy as np

from ..contact import contact_model
from ..io import atomic_write_text, save_figure
from ..materials import Material
from ..mesh import MeshWall, read_mesh
from ..particles import Particles
from ..simulation import Simulation
from ..walls import Walls
from . import shapes
from .liggghts_hopper import HALF_ANGLE, OUTLET, bed_solid_fraction, beverloo_conical, find_liggghts, run_liggghts

DIAMETER = 0.002  # [m]
DENSITY = 2500.0  # [kg/m^3]
YOUNGS_MODULUS, POISSON_RATIO = 5.0e6, 0.3
RESTITUTION, MU = 0.5, 0.5
DT = 1.0e-5  # [s]
DURATION = 1.5  # [s] of discharge
CATCH = -0.05  # [m]: the catch plane
COUNT_EVERY = 1000  # steps between counts (0.01 s)


def contact_law():
    """Hertz-Mindlin of the spheres and the hopper, one material (module docstring)."""
    glass = Material("beads", density=DENSITY, youngs_modulus=YOUNGS_MODULUS, poisson_ratio=POISSON_RATIO)
    return contact_model("hertz_mindlin", materials=(glass,), restitution=RESTITUTION, mu=MU)


def discharge(centres: np.ndarray, stl: str | Path, duration: float = DURATION, threads: int = 1) -> dict:
    """graindem's discharge of spheres at rest at ``centres`` (n, 3) [m] through the hopper of ``stl``: the
    counts above z = 0 every COUNT_EVERY steps, the rate (:func:`rate`) and the wall clock of the steps."""
    p = Particles.create(centres, 0.5 * DIAMETER, density=DENSITY)
    catch = Walls.create([[0.0, 0.0, CATCH]], [[0.0, 0.0, 1.0]])
    # without the energy ledger, as LIGGGHTS books no energy (graindem bench's rule: docs/performance.md)
    sim = Simulation(p, catch, contact_law(), meshes=[MeshWall(read_mesh(stl))], dt=DT, gravity=(0.0, 0.0, -9.81),
                     threads=threads, skin=0.25 * DIAMETER, energy_ledger=False)
    times, remaining = [0.0], [int(np.count_nonzero(centres[:, 2] > 0.0))]
    sim.run(1)  # compiled and started outside the clock, as LIGGGHTS's set-up is outside its loop time
    start = time.perf_counter()
    for _ in range(int(round(duration / DT)) // COUNT_EVERY):
        sim.run(COUNT_EVERY)
        times.append(sim.time)
        remaining.append(int(np.count_nonzero(sim.particles.position[:, 2] > 0.0)))
    wall = time.perf_counter() - start
    return {"time_s": times, "remaining": remaining, **rate(np.array(times), np.array(remaining), len(centres)),
            "discharge_wall_s": wall, "steps": sim.step_count}


def rate(t: np.ndarray, remaining: np.ndarray, n0: int) -> dict:
    """The discharge rate [kg/s]: the slope of the mass passed while 15 % to 50 % of the n0 spheres have."""
    mass = DENSITY * math.pi / 6.0 * DIAMETER**3
    passed = n0 - remaining
    window = (passed >= 0.15 * n0) & (passed <= 0.5 * n0)
    if window.sum() < 3:
        raise ValueError("the run is too short: fewer than three counts while 15 to 50 % of the spheres passed")
    slope = float(np.polyfit(t[window], passed[window] * mass, 1)[0])
    return {"rate_kg_per_s": slope, "window_s": [float(t[window][0]), float(t[window][-1])]}


def compare(workdir: str | Path, n: int = 3000, duration: float = DURATION, repeats: int = 3) -> dict:
    """LIGGGHTS fills, settles and discharges; graindem discharges LIGGGHTS's settled bed; ``repeats`` times
    each, alternating (module docstring). Rates, their ratio, Beverloo's and the wall-clock ratio (medians)."""
    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    stl = shapes.write_stl(work / "hopper.stl", *shapes.hopper())
    runs: dict[str, list[dict]] = {"liggghts": [], "graindem": []}
    for k in range(repeats):
        peer = run_liggghts(work / f"liggghts-{k}", stl, n, duration=duration, dt=DT)
        runs["liggghts"].append(peer)
        settled = np.loadtxt(work / f"liggghts-{k}" / "settled.txt", skiprows=9, ndmin=2)
        runs["graindem"].append(discharge(settled[:, 1:4], stl, duration))
    settled = np.loadtxt(work / "liggghts-0" / "settled.txt", skiprows=9, ndmin=2)
    phi = bed_solid_fraction(settled[:, 1:4], 0.5 * DIAMETER)
    prediction = beverloo_conical(phi * DENSITY, OUTLET, DIAMETER, HALF_ANGLE)
    rates = {code: statistics.median(r["rate_kg_per_s"] for r in results) for code, results in runs.items()}
    walls = {code: statistics.median(r["discharge_wall_s"] for r in results) for code, results in runs.items()}
    return {"n_particles": len(settled), "duration_s": duration, "dt_s": DT, "solid_fraction": phi,
            "beverloo": prediction, "rate_kg_per_s": rates,
            "rate_ratio_graindem_to_liggghts": rates["graindem"] / rates["liggghts"],
            "rate_over_beverloo": {c: r / prediction["conical_kg_per_s"] for c, r in rates.items()},
            "discharge_wall_s": walls, "wall_ratio_graindem_to_liggghts": walls["graindem"] / walls["liggghts"],
            "repeats": repeats, "runs": runs}


def format_result(result: dict) -> str:
    """The comparison in a few lines."""
    rates, walls = result["rate_kg_per_s"], result["discharge_wall_s"]
    bev, over = result["beverloo"], result["rate_over_beverloo"]
    return "\n".join([
        f"STL hopper, {result['n_particles']} spheres, {result['duration_s']:g} s of discharge at dt = "
        f"{result['dt_s']:g} s, one core each, medians of {result['repeats']}:",
        f"  rate [g/s]      graindem {rates['graindem'] * 1e3:.2f}   LIGGGHTS {rates['liggghts'] * 1e3:.2f}   "
        f"ratio {result['rate_ratio_graindem_to_liggghts']:.3f}",
        f"  Beverloo [g/s]  {bev['conical_kg_per_s'] * 1e3:.2f} (flat {bev['flat_kg_per_s'] * 1e3:.2f}, factor "
        f"{bev['factor']:.3f}, solid fraction {result['solid_fraction']:.3f}); graindem / Beverloo "
        f"{over['graindem']:.3f}, LIGGGHTS / Beverloo {over['liggghts']:.3f}",
        f"  wall clock [s]  graindem {walls['graindem']:.1f}   LIGGGHTS {walls['liggghts']:.1f}   graindem / LIGGGHTS "
        f"{result['wall_ratio_graindem_to_liggghts']:.3f}"])


def plot(result: dict, path: str | Path) -> None:
    """The mass discharged against time, both codes, with Beverloo's slope."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mass = DENSITY * math.pi / 6.0 * DIAMETER**3
    n0 = result["n_particles"]
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    for code, style in (("liggghts", "s"), ("graindem", "o")):
        run = result["runs"][code][0]
        t = np.array(run["time_s"])
        ax.plot(t, (n0 - np.array(run["remaining"])) * mass * 1e3, style, ms=3,
                label=f"{code}: {result['rate_kg_per_s'][code] * 1e3:.1f} g/s")
    bev = result["beverloo"]["conical_kg_per_s"]
    t0 = result["runs"]["graindem"][0]["window_s"][0]
    ax.plot([t0, t0 + 0.5], [0.15 * n0 * mass * 1e3, (0.15 * n0 * mass + 0.5 * bev) * 1e3], "k--",
            label=f"Beverloo (conical): {bev * 1e3:.1f} g/s")
    ax.set_xlabel("time since the outlet opened [s]")
    ax.set_ylabel("mass discharged [g]")
    ax.legend(fontsize=8)
    ax.set_title(f"STL hopper, {n0} spheres of {DIAMETER * 1e3:.0f} mm")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="the STL hopper in graindem and LIGGGHTS")
    parser.add_argument("workdir", type=Path)
    parser.add_argument("--n", type=int, default=3000)
    parser.add_argument("--duration", type=float, default=DURATION)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if find_liggghts() is None:
        raise SystemExit("LIGGGHTS is not installed: apt-get install -y liggghts")
    args.workdir.mkdir(parents=True, exist_ok=True)
    result = compare(args.workdir, args.n, args.duration, args.repeats)
    atomic_write_text(args.workdir / "hopper_mesh.json", json.dumps(result, indent=1) + "\n")
    plot(result, args.workdir / "hopper_mesh.png")
    print(format_result(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
