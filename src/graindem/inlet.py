"""Inlets: particles inserted into a box at a mass rate while a run goes on (an updater: unlike the
writers of :mod:`graindem.observers` it changes the simulation, between steps).

Every ``every`` steps from ``start`` to ``stop`` an inlet adds what it is behind, the mass rate times the
time since ``start`` less the mass it has inserted: diameters drawn from its distribution until their mass
covers the deficit, placed at random in the box clear of every particle already there (random sequential
addition, :func:`graindem.generate.random_fill`). What finds no room waits for the next insertion, and a
run whose inlet falls behind says so once in its warnings. The mean rate is the given one to within one
particle; its counters live in the simulation, so checkpoints and restarts carry them.
"""

from __future__ import annotations

import math

import numpy as np

from .generate import Diameters, random_diameters, random_fill
from .observers import Observer
from .particles import Particles

__all__ = ["Inlet"]


class Inlet(Observer):
    """Insert particles into the box [box_min, box_max] [m] at ``mass_rate`` [kg/s].

    Parameters
    ----------
    name : key of its counters in ``sim.inlet_state`` (and of its warnings), e.g. ``inlet[0]``
    box : (box_min, box_max), its lower and upper corners [m]
    diameters : the diameter distribution (:class:`graindem.generate.Diameters`)
    density : [kg/m^3]; material : material index; velocity : of the new particles [m/s]
    start, stop : when it inserts [s]; every : steps between insertions; seed : of its random draws
    """

    reads_contacts = False

    def __init__(self, name: str, box, mass_rate: float, diameters: Diameters, density: float, material: int = 0,
                 velocity=(0.0, 0.0, 0.0), start: float = 0.0, stop: float = math.inf, every: int = 100, seed: int = 0,
                 dimension: int = 3):
        super().__init__(every)
        self.name = name
        self.lo, self.hi = (np.asarray(corner, float) for corner in box)
        self.mass_rate, self.density, self.material = mass_rate, density, material
        self.diameters = diameters
        self.velocity = np.asarray(velocity, float)
        self.start, self.stop, self.seed, self.dimension = start, stop, seed, dimension

    def template(self) -> Particles:
        """The lightest particle it can insert, at the top of its box: what the time step must allow for."""
        top = 0.5 * (self.lo + self.hi)
        top[2 if self.dimension == 3 else 1] = self.hi[2 if self.dimension == 3 else 1]
        if self.dimension == 2:
            top[2] = 0.0
        return Particles.create([top], 0.5 * self.diameters.bounds[0], velocity=[self.velocity], density=self.density,
                                material=[self.material])

    def fire(self, sim) -> None:
        if sim.time < self.start:
            return
        state = sim.inlet_state
        inserted = state.get(f"{self.name}.mass", 0.0)
        count = int(state.get(f"{self.name}.insertions", 0.0))
        owed = self.mass_rate * (min(sim.time, self.stop) - self.start) - inserted
        if owed <= 0.0:
            return
        rng = np.random.default_rng([self.seed, count])
        volume = owed / self.density  # the particles' own volume (a disc in 2D is a sphere in the plane)
        d = random_diameters(self.diameters, rng, volume=volume, dimension=3)
        p = sim.particles
        centres, radii = random_fill(self.lo, self.hi, d, self.dimension, seed=self.seed + 7919 * (count + 1),
                                     obstacles=(p.position, p.radius), partial=True)
        if len(radii) < len(d) and f"{self.name}.behind" not in state:
            state[f"{self.name}.behind"] = 1.0
            sim.warn(f"{self.name}: at t = {sim.time:.6g} s only {len(radii)} of {len(d)} particles found room in "
                      "the inlet box; the inlet falls behind its mass rate until there is room (enlarge the box or "
                      "lower mass_rate)")
        new = Particles.create(centres, radii, velocity=np.tile(self.velocity, (len(radii), 1)),
                               density=self.density, material=np.full(len(radii), self.material, np.int32))
        sim.add_particles(new)
        state[f"{self.name}.mass"] = inserted + float(new.mass.sum())
        state[f"{self.name}.insertions"] = float(count + 1)
