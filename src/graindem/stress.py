"""The stress tensor of a granular assembly from its contacts and velocities (the micromechanical average).

    sigma = (1/V) [ sum over pair contacts of f_ij (x) r_ij  +  sum over particles of m_i v'_i (x) v'_i ]

with f_ij the force on i, r_ij = x_i - x_j the branch vector from j to the (image of the) particle i it
touches, and v'_i the velocity relative to the mean flow (with Lees-Edwards shear the streaming profile
u_x = shear_rate y is taken off, in a stretching box the affine flow u_k = (Ldot_k / L_k) (x_k - c_k));
compression positive [Pa] (Christoffersen, Mehrabadi and Nemat-Nasser
1981, J. Appl. Mech. 48:339, doi:10.1115/1.3157619). Contacts with walls are not included: this is the
stress inside a periodic box, or inside a region away from walls.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["stress"]


def stress(sim, volume: float | None = None, contacts: dict | None = None) -> NDArray[np.float64]:
    """(3, 3) stress [Pa], compression positive, over ``volume`` [m^3] (2D: area [m^2]); by default the
    periodic box's (every axis of the simulation's dimension periodic). ``contacts``: those of the last step
    (:meth:`Simulation.contacts`) when the caller has read them already."""
    p = sim.particles
    if volume is None:
        lengths = sim.box.period[: sim.dimension]
        if not np.all(lengths > 0.0):
            raise ValueError("give the volume: the box is not periodic along every axis")
        volume = float(np.prod(lengths))
    c = sim.contacts() if contacts is None else contacts
    pairs = c["j"] >= 0
    i, j = c["i"][pairs], c["j"][pairs]
    branch = (p.radius[i] + p.radius[j] - c["overlap"][pairs])[:, None] * c["normal"][pairs]
    contact_part = np.einsum("ca,cb->ab", c["force"][pairs], branch)
    fluctuation = p.velocity.copy()
    box = sim.box
    if box.shear[1] != 0.0:
        rate = box.shear[1] / box.period[1]
        fluctuation[:, 0] -= rate * (p.position[:, 1] - box.lo[1] - 0.5 * box.period[1])
    stretching = box.rate != 0.0
    if np.any(stretching):
        centre = box.lo + 0.5 * box.period
        fluctuation[:, stretching] -= (box.rate / np.where(stretching, box.period, 1.0))[stretching] * (
            p.position[:, stretching] - centre[stretching])
    fluctuation -= np.average(fluctuation, axis=0, weights=p.mass)
    kinetic_part = np.einsum("n,na,nb->ab", p.mass, fluctuation, fluctuation)
    return (contact_part + kinetic_part) / volume
