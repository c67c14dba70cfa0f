"""A bowl mixer whose paddle, read from STL, turns: the torque on the paddle against the power drawn from the
energy ledger.

About 3,600 spheres (d = 3 mm +-5 %, 2500 kg/m^3; linear law, k_n = 2000 N/m, e = 0.5, k_t = 2/7 k_n,
mu = 0.5) settle in the bowl of ``examples/meshes/bowl.stl`` (diameter 80 mm, a flat floor), around the
two-blade paddle of ``examples/meshes/paddle.stl`` (60 mm across, 8 mm high, its blades 2 mm to 10 mm above
the floor). Then the paddle turns at OMEGA about the bowl's axis (z) through its centre.

The paddle is a body of infinite mass turned by a motor: what the motor supplies is what the paddle does on
the grains, P = -T . omega, with T the torque of the grains' forces on the paddle about its axis
(:func:`graindem.mesh_loads.mesh_loads`). The energy ledger books the same work contact by contact, as the
paddle's surface velocity at each contact point times the force there (``wall_work``). The two must balance:
the integral of P over the steps (by the trapezoidal rule, as the ledger integrates every step's work) against
the ledger's wall work, to rounding. The ledger must also close: the
kinetic, potential and elastic energy gained plus what was dissipated equal the paddle's work.

``python -m graindem.experiments.mixer DIR`` writes ``mixer.json`` and ``mixer.png``.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..contact import contact_model
from ..io import save_figure
from ..mesh import MeshWall, read_mesh
from ..mesh_loads import mesh_loads
from ..particles import Particles
from ..simulation import Simulation
from . import results, shapes

DIAMETER = 3.0e-3  # [m]
DENSITY = 2500.0  # [kg/m^3]
K_N = 2000.0  # [N/m]
OMEGA = 2.0 * np.pi  # [rad/s]: one turn a second
PADDLE_HEIGHT = 0.006  # [m]: the paddle's centre above the floor
FILL_HEIGHT = 0.03  # [m]: the top of the loose lattice the grains start from
SETTLE = 0.25  # [s]


def contact_law():
    return contact_model("linear", k_n=K_N, restitution=0.5, k_t=2.0 / 7.0 * K_N, mu=0.5)


def fill(height: float = FILL_HEIGHT, seed: int = 1) -> Particles:
    """Spheres on a lattice (spacing 1.1 d) in the bowl, clear of the paddle's blades, up to ``height`` [m]."""
    rng = np.random.default_rng(seed)
    radius = 0.5 * shapes.BOWL_DIAMETER
    spacing = 1.1 * DIAMETER
    axis = np.arange(-radius + spacing, radius - 0.5 * spacing, spacing)
    x, y, z = np.meshgrid(axis, axis, np.arange(DIAMETER, height, spacing), indexing="ij")
    sites = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    inside = np.hypot(sites[:, 0], sites[:, 1]) < radius - 0.8 * DIAMETER
    reach = 0.5 * shapes.BLADE_THICKNESS + 0.6 * DIAMETER  # clear of both blades, in x-y
    clear = (np.minimum(np.abs(sites[:, 0]), np.abs(sites[:, 1])) > reach) | (
        sites[:, 2] > PADDLE_HEIGHT + 0.5 * shapes.BLADE_HEIGHT + 0.6 * DIAMETER)
    sites = sites[inside & clear]
    p = Particles.create(sites, 0.5 * DIAMETER * rng.uniform(0.95, 1.05, len(sites)), density=DENSITY)
    p.velocity[:] = rng.normal(0.0, 0.01, (len(sites), 3))
    return p


@dataclass
class MixerResult:
    """What :func:`run` measured: energies [J], torques [N m], powers [W]."""

    particles: int
    turned_s: float
    mean_torque: float  # the grains' torque on the paddle about z, time-averaged
    motor_work: float  # integral of -T . omega over the steps (trapezoidal)
    ledger_wall_work: float
    balance: float  # (motor work - ledger wall work) / ledger wall work
    ledger_drift: float  # the ledger's total, end less start, over the paddle's work
    time_s: list[float]
    torque: list[float]
    seconds: float


def run(turn: float = 0.5, threads: int = 2, seed: int = 1, settle: float = SETTLE,
        height: float = FILL_HEIGHT) -> MixerResult:
    """Fill to ``height`` [m] (:func:`fill`), settle for ``settle`` [s], then turn the paddle for ``turn`` [s],
    reading the torque after every step."""
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as scratch:
        bowl = read_mesh(shapes.write_stl(Path(scratch) / "bowl.stl", *shapes.open_cylinder(
            shapes.BOWL_DIAMETER, shapes.BOWL_HEIGHT)))
        paddle = read_mesh(shapes.write_stl(Path(scratch) / "paddle.stl", *shapes.paddle())).placed(
            offset=(0.0, 0.0, PADDLE_HEIGHT))
    p = fill(height, seed)
    centre = (0.0, 0.0, PADDLE_HEIGHT)
    # the paddle turns from the start; it is held still while the bed settles (omega set to zero below)
    turning = MeshWall(paddle, omega=(0.0, 0.0, OMEGA), centre=centre)
    sim = Simulation(p, None, contact_law(), meshes=[MeshWall(bowl), turning], dt="auto",
                     gravity=(0.0, 0.0, -9.81), threads=threads)
    rows = sim.mesh_rows[1]
    sim.walls.omega[rows.start:rows.stop] = 0.0
    sim.wall_motion.changed(sim.particles)
    sim.run(int(round(settle / sim.dt)))
    sim.walls.omega[rows.start:rows.stop] = (0.0, 0.0, OMEGA)
    sim.wall_motion.changed(sim.particles)
    before = sim.energy_ledger()
    times, torques = [], []
    powers = [0.0]  # [W]: the motor's power in each step, from the last one of the settling (the paddle still)
    for _ in range(int(round(turn / sim.dt))):
        sim.step()
        torque = mesh_loads(sim)[1].torque[2]
        powers.append(-torque * OMEGA)
        times.append(sim.time)
        torques.append(float(torque))
    after = sim.energy_ledger()
    # the ledger integrates each step's work by the trapezoidal rule (graindem.ledger): so does the motor's here
    work = (sum(powers[1:]) - 0.5 * (powers[-1] - powers[0])) * sim.dt
    wall_work = after["wall_work"] - before["wall_work"]
    drift = (after["total"] - before["total"]) / wall_work
    return MixerResult(len(p), turn, float(np.mean(torques)), work, wall_work, (work - wall_work) / wall_work,
                       drift, times[::20], torques[::20], time.perf_counter() - start)


def plot(result: MixerResult, path: str | Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    ax.plot(result.time_s, -np.array(result.torque) * 1e3, lw=0.8)
    ax.axhline(-result.mean_torque * 1e3, color="k", ls="--", label=f"mean {-result.mean_torque * 1e3:.2f} mN m")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("motor torque on the paddle [mN m]")
    ax.set_title(f"paddle at {OMEGA / (2 * np.pi):.0f} turn/s: motor work {result.motor_work * 1e3:.3f} mJ, "
                 f"ledger {result.ledger_wall_work * 1e3:.3f} mJ", fontsize=8)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    results.main("mixer", run, plot, argv)


if __name__ == "__main__":
    main()
