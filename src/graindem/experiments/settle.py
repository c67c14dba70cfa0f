"""The ``settle`` benchmark: a frictional bed of 1 mm spheres settling in an open box under gravity.

The same deterministic recipe as ``shared/bench/settle/gen.py`` (the benchmark's specification), so that
users need nothing from outside the package; a test checks the generated state against the canonical
``init.csv.gz``. N spheres (D = 1 mm, 2500 kg/m^3) on an nx x ny x 20 cubic lattice of spacing 1.1 D with
a uniform jitter of +-2.5e-5 m, velocities uniform in the ball |v| <= 0.1 m/s (numpy ``default_rng``
seed 20240601); five planes z = 0, x = 0, x = Lx, y = 0, y = Ly; linear spring-dashpot with k_n = 75 N/m,
gamma_n for e = 0.5 between particles (tension allowed), k_t = 2/7 k_n, mu = 0.5, no tangential dashpot;
dt = 1e-5 s, 6000 steps, skin 2e-4 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import analytic
from ..contact import contact_model
from ..observers import contact_statistics
from ..particles import Particles
from ..simulation import Simulation
from ..walls import Walls

DIAMETER = 1.0e-3  # [m]
DENSITY = 2500.0  # [kg/m^3]
GRAVITY = 9.81  # [m/s^2], along -z
K_N = 75.0  # [N/m]
RESTITUTION_PP = 0.5  # sets gamma_n from the particle-particle reduced mass
MU = 0.5
DT = 1.0e-5  # [s]
STEPS = 6000
SPACING = 1.1 * DIAMETER  # [m]
JITTER = 0.025e-3  # [m]
VMAX = 0.1  # [m/s]
SEED = 20240601
LAYERS = 20
SKIN = 0.2e-3  # [m]
LAYOUTS = {2000: (10, 10), 8000: (20, 20), 32000: (40, 40), 128000: (80, 80), 512000: (160, 160)}


def gamma_n() -> float:
    """gamma_n [1/s] that gives e = 0.5 between two particles (the benchmark's 4612.755... 1/s)."""
    mass = DENSITY * math.pi / 6.0 * DIAMETER**3
    zeta = analytic.damping_ratio_from_restitution(RESTITUTION_PP)
    return 2.0 * zeta * math.sqrt(K_N / (0.5 * mass))


@dataclass(frozen=True)
class SettleCase:
    """The initial state and box of one benchmark size."""

    n: int
    position: np.ndarray  # (n, 3) [m]
    velocity: np.ndarray  # (n, 3) [m/s]
    lx: float  # [m]
    ly: float  # [m]

    def particles(self) -> Particles:
        return Particles.create(self.position, 0.5 * DIAMETER, velocity=self.velocity, density=DENSITY)

    def walls(self) -> Walls:
        return Walls.create(
            [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [self.lx, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, self.ly, 0.0]],
            [[0, 0, 1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]],
        )

    def simulation(self, **kwargs) -> Simulation:
        """The benchmark's simulation (keyword arguments go to :class:`Simulation`)."""
        contact = contact_model("linear", k_n=K_N, gamma_n=gamma_n(), k_t=2.0 / 7.0 * K_N, mu=MU)
        return Simulation(self.particles(), self.walls(), contact, dt=DT, gravity=(0.0, 0.0, -GRAVITY),
                          skin=SKIN, **kwargs)


def generate(n: int) -> SettleCase:
    """The benchmark's initial state for n particles (a size of :data:`LAYOUTS`)."""
    if n not in LAYOUTS:
        raise ValueError(f"no settle layout for N = {n}; sizes: {', '.join(map(str, LAYOUTS))}")
    nx, ny = LAYOUTS[n]
    k, j, i = np.meshgrid(np.arange(LAYERS), np.arange(ny), np.arange(nx), indexing="ij")
    pos = np.stack([(i.ravel() + 0.5) * SPACING, (j.ravel() + 0.5) * SPACING, (k.ravel() + 0.5) * SPACING], axis=1)
    rng = np.random.default_rng(SEED)
    pos += rng.uniform(-JITTER, JITTER, size=pos.shape)
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    vel = direction * (VMAX * rng.uniform(0.0, 1.0, size=n) ** (1.0 / 3.0))[:, None]
    return SettleCase(n, pos, vel, nx * SPACING, ny * SPACING)


def coordination(sim: Simulation) -> tuple[float, int]:
    """(mean particle-particle coordination 2 P / N, number of particle-wall contacts), counting
    contacts with h > 0 as the benchmark specifies."""
    stats = contact_statistics(sim)
    return stats["mean_coordination"], stats["wall_contacts"]
