"""A flat-bottomed silo from STL: the weight of the bed carried by the floor and by wall friction, and the
wall pressure against Janssen's.

About 4,700 spheres (d = 3 mm +-2 %, 2500 kg/m^3; linear law, k_n = 2000 N/m, e = 0.5, k_t = 2/7 k_n,
mu = 0.5 between spheres and MU_WALL = 0.3 against the silo) are dropped from a loose lattice into the
silo of ``examples/meshes/silo.stl`` (diameter D = 40 mm, height 120 mm, 4,800 triangles, read from the STL
file :mod:`graindem.experiments.shapes` writes). Once the bed's kinetic energy is below SETTLED M g d, the
loads on the mesh (:func:`graindem.mesh_loads.mesh_loads`) are averaged over SAMPLES samples SAMPLE_EVERY
steps apart.

What is checked:

* **The balance.** At rest the floor and the wall carry the weight: F_floor,z + F_wall,z = M g. The
  time-averaged sum differs from M g by the change of the bed's momentum over the window, which is what the
  settling leaves; it must be below 1e-3 of the weight.
* **Janssen (1895).** In a silo of diameter D whose wall friction mu_w is fully mobilised and whose
  horizontal stress is K times the vertical one, the wall's normal stress at depth z below the bed's surface is

      sigma_w(z) = rho_b g D / (4 mu_w) (1 - exp(-4 mu_w K z / D))

  (Nedderman, *Statics and Kinematics of Granular Materials*, 1992, eq. 3.22), rho_b the bulk density.
  mu_w here is measured, as the mobilised ratio of the wall's shear to its normal load over the bed's lower
  three quarters (it is below the contact mu where the bed has not slid on the wall); K is fitted. The
  report gives both, the rms deviation of the measured profile from the fitted curve, and the fraction of
  the weight the wall carries.

``python -m graindem.experiments.silo DIR`` writes ``silo.json`` and ``silo.png``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from ..contact import contact_model
from ..io import save_figure
from ..mesh import MeshWall, read_mesh
from ..mesh_loads import mesh_loads
from ..particles import Particles
from ..simulation import Simulation
from . import results, shapes

DIAMETER = 3.0e-3  # [m]
DENSITY = 2500.0  # [kg/m^3]
GRAVITY = 9.81
K_N = 2000.0  # [N/m]
MU, MU_WALL = 0.5, 0.3
SETTLED = 1e-7
"""Kinetic energy of the bed as a fraction of M g d below which it is settled."""
SETTLE_MAX = 1.5  # [s]
CHECK_EVERY = 0.01  # [s]: how often the kinetic energy is looked at while settling
SAMPLES, SAMPLE_EVERY = 40, 50
BAND = 2.0
"""Height of the bands of the wall's stress profile, in diameters."""
FILL = 0.115
"""[m]: the top of the loose lattice the spheres start from, below the silo's rim (from higher up, grains that
splash on landing leave the silo and fall for ever)."""
SPACING = 1.05  # of the lattice, in diameters


def contact_law():
    """Material 0 the spheres, 1 the silo."""
    return contact_model("linear", k_n=K_N, restitution=0.5, k_t=2.0 / 7.0 * K_N, mu=MU,
                         pair_overrides=((0, 1, (("mu", MU_WALL),)),))


def fill(height: float, seed: int = 1) -> Particles:
    """Spheres on a lattice (spacing SPACING d) inside the silo up to ``height`` [m], with radii within 2 % of
    d/2 and small random velocities."""
    rng = np.random.default_rng(seed)
    radius = 0.5 * shapes.SILO_DIAMETER
    spacing = SPACING * DIAMETER
    axis = np.arange(-radius + spacing, radius - 0.5 * spacing, spacing)
    x, y, z = np.meshgrid(axis, axis, np.arange(DIAMETER, height, spacing), indexing="ij")
    sites = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    sites = sites[np.hypot(sites[:, 0], sites[:, 1]) < radius - 0.8 * DIAMETER]
    p = Particles.create(sites, 0.5 * DIAMETER * rng.uniform(0.98, 1.02, len(sites)), density=DENSITY)
    p.velocity[:] = rng.normal(0.0, 0.01, (len(sites), 3))
    return p


@dataclass
class SiloResult:
    """What :func:`run` measured (module docstring); forces [N], stresses [Pa], lengths [m]."""

    particles: int
    weight: float
    floor_force: float  # upward force of the floor on the bed, time-averaged
    wall_force: float  # upward friction of the wall on the bed
    balance: float  # (floor + wall - weight) / weight
    bed_height: float
    bulk_density: float  # [kg/m^3]
    mu_mobilised: float
    janssen_k: float
    janssen_rms: float  # rms of (measured - fitted) / the largest measured wall stress
    depth: list[float]  # the profile: depth below the surface of each band [m]
    wall_stress: list[float]  # its mean normal stress [Pa]
    settle_time: float  # [s]
    seconds: float  # wall clock


def run(height: float = FILL, seed: int = 1, threads: int = 2, workdir: str | Path | None = None,
        settled: float = SETTLED) -> SiloResult:
    """Fill, settle (until the kinetic energy is below ``settled`` M g d) and measure the silo (module
    docstring); the mesh is read from the STL file written into ``workdir`` (a temporary folder by default)."""
    import tempfile
    import time

    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(workdir or scratch)
        stl = shapes.write_stl(folder / "silo.stl", *shapes.open_cylinder(shapes.SILO_DIAMETER, shapes.SILO_HEIGHT))
        mesh = read_mesh(stl)
    p = fill(height, seed)
    sim = Simulation(p, None, contact_law(), meshes=[MeshWall(mesh, material=1)], dt="auto",
                     gravity=(0.0, 0.0, -GRAVITY), threads=threads)
    weight = float(p.mass.sum()) * GRAVITY
    limit = settled * weight * DIAMETER
    while sim.time < SETTLE_MAX and (sim.time < 0.1 or sim.particles.kinetic_energy() > limit):
        sim.run(max(1, round(CHECK_EVERY / sim.dt)))
    settle_time = sim.time
    wl = sim.walls
    rows = sim.mesh_rows[0]
    normal = wl.normal[rows.start:rows.stop]
    floor = np.abs(normal[:, 2]) > 0.99
    area = 0.5 * np.linalg.norm(np.cross(wl.edge[rows.start:rows.stop], wl.span[rows.start:rows.stop]), axis=1)
    centroid_z = (wl.point[rows.start:rows.stop, 2] + wl.edge[rows.start:rows.stop, 2] / 3.0
                  + wl.span[rows.start:rows.stop, 2] / 3.0)
    force = np.zeros((len(area), 3))
    pressure = np.zeros(len(area))
    shear = np.zeros(len(area))
    for _ in range(SAMPLES):
        sim.run(SAMPLE_EVERY)
        load = mesh_loads(sim)[0]
        force += load.triangle_force / SAMPLES
        pressure += load.normal_stress / SAMPLES
        shear += load.shear_stress / SAMPLES
    # the forces of the mesh on the bed are the opposite of the bed's on the mesh
    floor_force = -float(force[floor, 2].sum())
    wall_force = -float(force[~floor, 2].sum())
    bed_height = _surface(sim.particles)
    cross_section = math.pi * 0.25 * shapes.SILO_DIAMETER ** 2
    bulk = float(sim.particles.mass.sum()) / (cross_section * bed_height)
    # the wall's profile in bands BAND d high, from a diameter above the floor (the corner) to a diameter below
    # the surface: each band's mean normal stress over its triangles' area
    edges = np.arange(DIAMETER, bed_height - DIAMETER, BAND * DIAMETER)
    depth, stress, mobilised = [], [], []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        band = ~floor & (centroid_z >= lo) & (centroid_z < hi)
        depth.append(bed_height - 0.5 * float(lo + hi))
        stress.append(float(np.sum(pressure[band] * area[band]) / np.sum(area[band])))
        mobilised.append((float(np.sum(shear[band] * area[band])), float(np.sum(pressure[band] * area[band]))))
    depth_a, stress_a = np.array(depth), np.array(stress)
    lower = depth_a > 0.25 * bed_height
    mu_w = float(sum(s for (s, _), ok in zip(mobilised, lower, strict=True) if ok)
                 / sum(n for (_, n), ok in zip(mobilised, lower, strict=True) if ok))
    fit = least_squares(lambda k: janssen(depth_a, bulk, mu_w, k[0]) - stress_a, x0=[0.5], bounds=(1e-3, 10.0))
    k_fit = float(fit.x[0])
    rms = float(np.sqrt(np.mean(fit.fun ** 2)) / stress_a.max())
    return SiloResult(len(p), weight, floor_force, wall_force, (floor_force + wall_force - weight) / weight,
                      bed_height, bulk, mu_w, k_fit, rms, depth, stress, settle_time, time.perf_counter() - start)


def janssen(depth, bulk_density: float, mu_w: float, k: float, diameter: float = shapes.SILO_DIAMETER,
            g: float = GRAVITY):
    """Janssen's wall normal stress [Pa] at ``depth`` [m] below the surface (module docstring)."""
    return bulk_density * g * diameter / (4.0 * mu_w) * (1.0 - np.exp(-4.0 * mu_w * k * np.asarray(depth) / diameter))


def _surface(p: Particles) -> float:
    """The bed's height [m]: the mean top of the highest sphere in each of the cells of a 4 d grid across."""
    cell = 4.0 * DIAMETER
    keys = np.floor(p.position[:, :2] / cell).astype(np.int64)
    tops = p.position[:, 2] + p.radius
    _, which = np.unique(keys, axis=0, return_inverse=True)
    highest = np.full(which.max() + 1, -np.inf)
    np.maximum.at(highest, which.ravel(), tops)
    return float(np.mean(highest))


def plot(result: SiloResult, path: str | Path) -> None:
    """The wall's normal stress against depth, with the fitted Janssen curve and the hydrostatic line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.0, 4.0))
    z = np.linspace(0.0, max(result.depth), 100)
    ax.plot(result.wall_stress, result.depth, "o", label=f"graindem, wall bands {BAND:g} d high")
    ax.plot(janssen(z, result.bulk_density, result.mu_mobilised, result.janssen_k), z, "-",
            label=f"Janssen, K = {result.janssen_k:.2f}, mu_w = {result.mu_mobilised:.2f} (measured)")
    ax.plot(result.janssen_k * result.bulk_density * GRAVITY * z, z, ":", label="K rho_b g z (no wall friction)")
    ax.invert_yaxis()
    ax.set_xlabel("wall normal stress [Pa]")
    ax.set_ylabel("depth below the surface [m]")
    ax.set_xlim(0.0, 1.3 * max(result.wall_stress))
    ax.legend(fontsize=7)
    ax.set_title(f"silo D = {shapes.SILO_DIAMETER * 1e3:.0f} mm, {result.particles} spheres of {DIAMETER * 1e3:.0f} mm")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    results.main("silo", run, plot, argv)


if __name__ == "__main__":
    main()
