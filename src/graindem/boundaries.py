"""Periodic boundaries: the box, the wrapping of centres back into it, and Lees-Edwards simple shear, whose
images one period up along y slide along x."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from .errors import InputError
from .particles import Particles

__all__ = ["PeriodicBox"]


def _periodic_box(periodic: Iterable | None, dimension: int, cutoff: float) -> tuple[NDArray, NDArray]:
    """(lower corner (3,), period (3,), 0 where not periodic) [m] from (lo, hi) or None per axis; the period
    must exceed twice the largest cut-off (a contact with two images of the same particle is not modelled)."""
    lo, period = np.zeros(3), np.zeros(3)
    if periodic is None:
        return lo, period
    axes = list(periodic)
    if len(axes) != 3:
        raise InputError(f"give (lo, hi) or None for each of x, y, z; got {len(axes)} entries", key="periodic")
    for k, bounds in enumerate(axes):
        if bounds is None:
            continue
        name = f"periodic_{'xyz'[k]}"
        if dimension == 2 and k == 2:
            raise InputError("dimension = 2 moves centres in the plane z = 0: z cannot be periodic", key=name)
        a, b = (float(v) for v in bounds)
        if not b - a > 2.0 * cutoff:
            raise InputError(f"the period {b - a!r} m must exceed twice the largest cut-off (diameter + skin, "
                             f"{cutoff:.4g} m): widen the box", key=name)
        lo[k], period[k] = a, b - a
    return lo, period


class PeriodicBox:
    """The box [lo, lo + period) along its periodic axes (period 0 along the others), and the Lees-Edwards
    shear u_x = shear_rate y across it.

    Parameters
    ----------
    periodic : per axis x, y, z either None or (lo, hi) [m] (:class:`graindem.simulation.Simulation`)
    dimension : 2 or 3 (in 2D z cannot be periodic)
    cutoff : the widest candidate pair, largest diameter + skin [m]
    shear_rate : [1/s]; needs periodic x and y, at least three cut-offs high along y

    Attributes
    ----------
    lo, period : (3,) [m]
    shear : (offset [m], velocity [m/s]) along x of the images one period up along y; the velocity is
        shear_rate L_y, the offset grows with it (:meth:`slide`), modulo L_x
    shear_travel : how far the images have slid since the last neighbour rebuild [m]
    """

    MEMBERS = ("shear", "shear_travel")
    """What a checkpoint holds of the box (:meth:`saved`); the box itself comes from the scenario."""

    def __init__(self, periodic: Iterable | None, dimension: int, cutoff: float, shear_rate: float = 0.0):
        self.lo, self.period = _periodic_box(periodic, dimension, cutoff)
        self.shear = np.array([0.0, float(shear_rate) * self.period[1]])
        self.shear_travel = 0.0
        if shear_rate != 0.0:
            if not (math.isfinite(shear_rate) and self.period[0] > 0.0 and self.period[1] >= 3.0 * cutoff):
                raise InputError(
                    f"Lees-Edwards shear needs a finite rate and a box periodic along x and y, at least three "
                    f"cut-offs ({3.0 * cutoff:.4g} m) high along y; set periodic_x and periodic_y", key="shear_rate")

    def slide(self, dt: float) -> None:
        """Slide the images above and below through a step dt [s] (only with shear)."""
        self.shear[0] = (self.shear[0] + dt * self.shear[1]) % self.period[0]
        self.shear_travel += dt * abs(self.shear[1])

    def wrap(self, particles: Particles, gravity: NDArray[np.float64]) -> tuple[float, float]:
        """Centres back into [lo, lo + L) along the periodic axes (contacts and histories are unchanged:
        they act between nearest images). With Lees-Edwards shear a centre that leaves through the top
        (bottom) comes back at the bottom (top) moved by the offset along x, -shear[0] (+shear[0]), and
        slowed (sped up) along x by the boundary's speed.

        Returns the kinetic energy this changed [J], which the ledger books with the boundary's work, and
        the change of the potential energy -sum m g . x of the free particles that moving centres by whole
        periods makes without any work [J] (both 0 without periodic axes)."""
        if not np.any(self.period > 0.0):
            return 0.0, 0.0
        p = particles
        kinetic = potential = 0.0
        if self.shear[1] != 0.0:
            up = np.floor((p.position[:, 1] - self.lo[1]) / self.period[1])
            crossing = (up != 0.0) & ~p.fixed
            if np.any(crossing):
                before = p.kinetic_energy()
                p.position[crossing, 0] -= up[crossing] * self.shear[0]
                p.velocity[crossing, 0] -= up[crossing] * self.shear[1]
                kinetic = p.kinetic_energy() - before
        periodic = self.period > 0.0
        length = np.where(periodic, self.period, 1.0)
        shift = np.where(periodic, -np.floor((p.position - self.lo) / length) * length, 0.0)
        moved = np.any(shift != 0.0, axis=1) & ~p.fixed
        if np.any(moved):
            potential = float(np.sum(p.mass[moved] * (shift[moved] @ gravity)))
        p.position += shift
        return kinetic, potential

    def saved(self) -> dict[str, NDArray]:
        """The shear's offset and velocity and how far it has slid since the last rebuild (:data:`MEMBERS`)."""
        return {"shear": self.shear, "shear_travel": np.array(self.shear_travel)}

    def load(self, saved: dict[str, NDArray]) -> None:
        self.shear[...] = saved["shear"]
        self.shear_travel = float(saved["shear_travel"])
