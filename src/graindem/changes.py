"""What may change between the steps of a run, as the stages of a test change it (:mod:`graindem.protocol`):
the contact parameters, gravity, the walls that are there, and the rates at which a periodic cell stretches and
shears.
Each change keeps the energy ledger closed. :class:`graindem.simulation.Simulation` has these as methods."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .contact import ContactModel
from .errors import InputError

if TYPE_CHECKING:
    from .boundaries import PeriodicBox
    from .forces import Forces
    from .ledger import EnergyLedger
    from .particles import Particles
    from .walls import Walls

__all__ = ["Changes"]


class Changes:
    """The changes between steps; a mixin of :class:`graindem.simulation.Simulation`, whose state they change."""

    # the simulation's, which these change
    particles: Particles
    walls: Walls
    box: PeriodicBox
    forces: Forces
    books: EnergyLedger
    contact: ContactModel
    table: NDArray[np.float64]
    gravity: NDArray[np.float64]
    dimension: int
    _largest_radius: float

    if TYPE_CHECKING:
        def contacts(self, walls_only: bool = False) -> dict[str, NDArray]: ...

        def _rebuild_neighbors(self, renumber: bool = True) -> None: ...

    def change_contact(self, contact: ContactModel) -> None:
        """Go on with the contact model ``contact`` (a stage's new friction, :mod:`graindem.protocol`): its table
        replaces the current one from the next step; the histories are kept (a spring beyond the new Coulomb
        limit slides in the next step). The model must need the same contact loops (:meth:`ContactModel.flags`):
        the kernels are compiled for them."""
        table = contact.table(self.table.shape[0])
        flags = contact.flags(table, self._largest_radius)  # as the run's loops were chosen: inlets included
        if flags != self.forces.flags:
            raise InputError(f"the new contact model needs other contact loops ({flags}) than the run's "
                             f"({self.forces.flags}): change only its parameters", key="contact")
        self.contact, self.table = contact, table

    def change_gravity(self, gravity, book: bool = True) -> None:
        """Go on with the acceleration of gravity ``gravity`` (3,) [m/s^2] from the next step (a stage's change,
        :mod:`graindem.protocol`). With ``book``, the force of this step takes the change too (the next half kick
        reads it), and the potential energy -sum m g . x keeps its value in the ledger (changing the field does no
        work: the ledger's wrap term takes the jump); without, only the field changes (a restart, whose
        checkpoint holds both already)."""
        new = np.array(gravity, dtype=np.float64).reshape(3)
        if self.dimension == 2 and new[2] != 0.0:
            raise InputError("gravity must lie in the xy plane in 2D", key="gravity")
        if book:
            p = self.particles
            free = ~p.fixed
            change = new - self.gravity
            self.forces.force[free] += p.mass[free, None] * change
            self.books.wrap += float(np.sum(p.mass[free] * (p.position[free] @ change)))
        self.gravity[...] = new

    def remove_walls(self, which) -> None:
        """Take the walls ``which`` (indices) away between steps, as a gate is lifted: from now on they touch
        nothing (they keep their indices; outputs list them with no force). Their contacts go with them: the
        last step's forces and torques lose what those gave, and the elastic energy they held leaves the ledger
        as the walls' work. Reads the contacts of the last step (:meth:`contacts`)."""
        which = np.unique(np.atleast_1d(np.asarray(which, dtype=np.int64)))
        if which.size and not (which[0] >= 0 and which[-1] < len(self.walls)):
            raise InputError(f"the walls are 0 to {len(self.walls) - 1}; got {which.tolist()}", key="remove_walls")
        c = self.contacts(walls_only=True)
        gone = np.isin(-1 - c["j"], which)
        i, f = c["i"][gone], c["force"][gone]
        np.subtract.at(self.forces.force, i, f)
        lever = self.particles.radius[i] - 0.5 * c["overlap"][gone]
        np.add.at(self.forces.torque, i, lever[:, None] * np.cross(c["normal"][gone], f))
        self.books.shear -= float(np.sum(c["energy"][gone]))
        self.walls.active[which] = False
        self._rebuild_neighbors(renumber=False)

    def set_cell_rate(self, rate) -> None:
        """Stretch the periodic box at ``rate`` (3,) dL/dt [m/s] from now on (:meth:`PeriodicBox.set_rate`; a
        stress-controlled cell, :class:`graindem.servo.StressCell`); the kinetic energy that the change of the
        affine flow gives the particles is booked as the boundary's work."""
        self.books.shear += self.box.set_rate(rate, self.particles)

    def set_shear_rate(self, shear_rate: float) -> None:
        """Shear the periodic box at ``shear_rate`` [1/s] from now on, Lees-Edwards (:meth:`PeriodicBox.set_shear`;
        a stage of simple shear after a cell's compaction); the kinetic energy that the change of the streaming
        flow gives the particles is booked as the boundary's work."""
        self.books.shear += self.box.set_shear(shear_rate, self.particles)
