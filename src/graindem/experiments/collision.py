"""Binary normal collisions through the public API, and how their outcome is measured.

Shared by the paper reproduction, the tests and (later) ``graindem verify``. Measurements follow the
verification rules of the core issue: the restitution from the velocities after separation, the contact
time from linearly interpolated zero crossings of the overlap computed from the positions, peak forces
from the sampled point forces of the contact.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from ..contact import ContactModel
from ..observers import Recorder
from ..particles import Particles
from ..simulation import Simulation
from ..walls import Walls

__all__ = ["Collision", "CollisionResult", "crossings"]


@dataclass
class CollisionResult:
    """What a collision run measured, with the recorded series."""

    restitution: float  # separation speed / approach speed along the line of centres [-]
    contact_time: float  # from interpolated zero crossings of the overlap [s]
    touch_time: float  # first zero crossing [s]
    max_overlap: float  # largest sampled overlap [m]
    peak_elastic_force: float  # largest sampled k_n h [N]
    peak_damping_force: float  # largest sampled |c_n hdot| [N]
    time: np.ndarray  # (T,) [s]
    overlap: np.ndarray  # (T,) from the positions [m]
    recorder: Recorder
    simulation: Simulation


def crossings(t: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Times [s] where the sampled overlap h turns positive or stops being positive (h = 0 counts as
    apart), by linear interpolation between the two samples."""
    touching = h > 0.0
    k = np.flatnonzero(touching[:-1] != touching[1:])
    return t[k] - h[k] * (t[k + 1] - t[k]) / (h[k + 1] - h[k])


@dataclass
class Collision:
    """A head-on normal collision along x: two spheres, or one sphere and the plane x = 0.

    Parameters
    ----------
    contact : the contact law
    radius : radii [m] of sphere 1 and sphere 2 (sphere 2 is ignored with ``wall``)
    mass : masses [kg]
    velocity : x-velocities [m/s] of sphere 1 and sphere 2 (sphere 1 must approach)
    wall : sphere 1 moves towards the plane x = 0 (velocity[0] < 0) instead of sphere 2
    materials : material rows of sphere 1 and of sphere 2 (or of the wall)
    tangential : y-velocity of sphere 1 [m/s], for an oblique impact (0: head-on); it starts behind by the way it
        travels until first touch, so that the centres are in line along x at touch whatever the gap
    """

    contact: ContactModel
    radius: tuple[float, float]
    mass: tuple[float, float]
    velocity: tuple[float, float]
    wall: bool = False
    materials: tuple[int, int] = (0, 0)
    tangential: float = 0.0

    @property
    def approach_speed(self) -> float:
        """Initial approach speed of the contact [m/s]."""
        return -self.velocity[0] if self.wall else self.velocity[0] - self.velocity[1]

    @property
    def reduced_mass(self) -> float:
        """m_eff [kg]."""
        return self.mass[0] if self.wall else self.mass[0] * self.mass[1] / (self.mass[0] + self.mass[1])

    @property
    def effective_radius(self) -> float:
        """R* [m]."""
        r1, r2 = self.radius
        return r1 if self.wall else r1 * r2 / (r1 + r2)

    def impact(self):
        """The closed-form solution of this collision (LinearImpact or HertzImpact)."""
        return self.contact.collision(self.reduced_mass, self.effective_radius, self.approach_speed, *self.materials)

    def simulate(
        self,
        dt: float,
        gap: float,
        *,
        integrator: str = "velocity_verlet",
        correct_contact_timing: bool = True,
        dimension: int = 3,
        duration: float | None = None,
        allow_unphysical: bool = False,
    ) -> CollisionResult:
        """Run the collision from a surface gap ``gap`` [m] with time step ``dt`` [s], until ``duration``
        (default: first touch plus 1.5 analytic contact times), and measure it."""
        r1, r2 = self.radius
        lag = -self.tangential * gap / self.approach_speed  # y of sphere 1 at the start [m]
        if self.wall:
            particles = Particles.create([[r1 + gap, lag, 0.0]], r1,
                                         velocity=[[self.velocity[0], self.tangential, 0.0]], mass=self.mass[0],
                                         material=self.materials[0])
            walls = Walls.create([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], material=self.materials[1])
        else:
            particles = Particles.create(
                [[-r1 - 0.5 * gap, lag, 0.0], [r2 + 0.5 * gap, 0.0, 0.0]], [r1, r2],
                velocity=[[self.velocity[0], self.tangential, 0.0], [self.velocity[1], 0.0, 0.0]], mass=list(self.mass),
                material=list(self.materials),
            )
            walls = None
        # the time step is what these runs vary: a step above t_c/10 is intended, and its warning (still kept in
        # sim.warnings) is not logged
        logger = logging.getLogger("graindem")
        level = logger.level
        logger.setLevel(logging.ERROR)
        try:
            sim = Simulation(particles, walls, self.contact, dt=dt, dimension=dimension, integrator=integrator,
                             correct_contact_timing=correct_contact_timing, allow_unphysical=allow_unphysical,
                             allow_large_dt=True)
        finally:
            logger.setLevel(level)
        t_c = self.impact().contact_time
        if duration is None:
            duration = gap / self.approach_speed + 1.5 * (t_c if math.isfinite(t_c) else 10.0 * dt)
        recorder = Recorder(every=1)
        sim.run(int(math.ceil(duration / dt)) + 2, [recorder])
        return self._measure(sim, recorder)

    def _measure(self, sim: Simulation, recorder: Recorder) -> CollisionResult:
        t = recorder.time
        x = recorder.position[:, :, 0]
        v = recorder.velocity[:, :, 0]
        r1, r2 = self.radius
        if self.wall:
            h = r1 - x[:, 0]
            separation_speed = v[-1, 0]
        else:
            h = r1 + r2 - (x[:, 1] - x[:, 0])
            separation_speed = v[-1, 1] - v[-1, 0]
        zeros = crossings(t, h)
        touch = zeros[0] if zeros.size else math.nan
        contact_time = zeros[1] - zeros[0] if zeros.size >= 2 else math.nan
        fel = [float(np.max(c["fn_elastic"], initial=0.0)) for c in recorder.contacts]
        fd = [float(np.max(np.abs(c["fn_damping"]), initial=0.0)) for c in recorder.contacts]
        return CollisionResult(
            restitution=separation_speed / self.approach_speed,
            contact_time=contact_time,
            touch_time=touch,
            max_overlap=float(h.max()),
            peak_elastic_force=max(fel),
            peak_damping_force=max(fd),
            time=t,
            overlap=h,
            recorder=recorder,
            simulation=sim,
        )
