"""What a laboratory test reads from a sample: the stress inside it, its invariants and strains, the state of
its contact network, and how close it is to quasi-static equilibrium.

Love-Weber stress, compression positive, over the sample's volume V [Pa] (2D: [N/m] over its area),
with every contact of every particle, walls included (Christoffersen, Mehrabadi and Nemat-Nasser 1981,
J. Appl. Mech. 48:339, doi:10.1115/1.3157619)::

    sigma_contact = (1/V) [ sum over pairs of f_ij (x) (x_i - x_j)  +  sum over wall contacts of f_c (x) (x_i - x_c) ]
    sigma_kinetic = (1/V) sum over particles of m_i v'_i (x) v'_i       (v' about the mean velocity)

with f the force on i and x_c = x_i - (R_i - h) n the contact point on the wall's surface (h the overlap, n
the normal from the wall to i). In static equilibrium without body forces sigma_contact equals the boundary
stress of the walls (:class:`graindem.servo.StressBox`) exactly; the difference measures the inertia of
the sample. The kinetic part is reported apart: it is not carried by contacts.

Invariants of the principal stresses s1 >= s2 >= s3: 3D p = (s1 + s2 + s3)/3, q = sqrt(3 J2) (= s1 - s3 in a
triaxial test); 2D p = (s1 + s2)/2, q = (s1 - s2)/2. The mobilised friction angle of both is
sin(phi) = (s1 - s3)/(s1 + s3).

Quasi-static numbers (GDR MiDi 2004, Eur. Phys. J. E 14:341, doi:10.1140/epje/i2003-10153-0; Roux and
Combe 2002, C. R. Physique 3:131): the inertial number I = epsdot d sqrt(rho / p) (2D: with p / d for the
pressure, p being a force per length), I <= 1e-3 for a quasi-static test; the stiffness number
kappa = k_n / (p d) (linear springs, 3D; 2D: k_n / p) or (E* / p)^(2/3) (Hertz), kappa >= 1e3 for contacts
that deform little; the unbalanced force, the mean |net force| on the free particles over the mean
|contact force|, -> 0 at equilibrium.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ._kernels.layout import E_STAR, KN, MU, NORMAL_HERTZ, NORMAL_MODEL

__all__ = ["love_weber", "invariants", "friction_angle", "mechanical_coordination", "sliding_fraction",
           "unbalanced_force", "inertial_number", "stiffness_number", "porosity"]

SLIDING = 1.0 - 1e-6
"""A contact slides when |f_t| >= SLIDING mu |f_n| (the slider holds |f_t| at mu |f_n| to round-off)."""


def love_weber(sim, volume: float, contacts: dict | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(contact part, kinetic part) of the stress over ``volume`` [m^3] (2D: [m^2]), each (3, 3) [Pa]
    (module docstring), from the contacts of the last step (``contacts``: ``sim.contacts()`` if at hand, as in
    the other functions here)."""
    p = sim.particles
    c = sim.contacts() if contacts is None else contacts
    j = c["j"]
    pairs = j >= 0
    i = c["i"]
    reach = np.where(pairs, p.radius[i] + p.radius[np.maximum(j, 0)], p.radius[i]) - c["overlap"]
    contact = np.einsum("ca,cb->ab", c["force"], reach[:, None] * c["normal"]) / volume
    free = ~p.fixed
    if np.any(free):
        v = p.velocity[free] - np.average(p.velocity[free], axis=0, weights=p.mass[free])
        kinetic = np.einsum("n,na,nb->ab", p.mass[free], v, v) / volume
    else:
        kinetic = np.zeros((3, 3))
    return contact, kinetic


def invariants(sigma: NDArray[np.float64], dimension: int) -> tuple[float, float]:
    """(p, q) of a stress tensor [Pa] (module docstring) from its principal values in ``dimension``."""
    s = np.sort(np.linalg.eigvalsh(0.5 * (sigma + sigma.T)[:dimension, :dimension]))[::-1]
    if dimension == 2:
        return float(0.5 * (s[0] + s[1])), float(0.5 * (s[0] - s[1]))
    j2 = ((s[0] - s[1]) ** 2 + (s[1] - s[2]) ** 2 + (s[2] - s[0]) ** 2) / 6.0
    return float(s.mean()), float(math.sqrt(3.0 * j2))


def friction_angle(sigma1: float, sigma3: float) -> float:
    """The mobilised friction angle asin((s1 - s3)/(s1 + s3)) [deg] of the largest and smallest principal
    stresses (cohesionless Mohr-Coulomb)."""
    return math.degrees(math.asin((sigma1 - sigma3) / (sigma1 + sigma3)))


def _acting(c: dict) -> NDArray[np.bool_]:
    """The contacts that carry a force (overlap > 0 and a non-zero force)."""
    return (c["overlap"] > 0.0) & np.any(c["force"] != 0.0, axis=1)


def mechanical_coordination(sim, contacts: dict | None = None) -> tuple[float, float]:
    """(Z_m, rattler fraction): Thornton's (2000, Geotechnique 50:43, doi:10.1680/geot.2000.50.1.43)
    mechanical coordination number Z_m = (sum_i c_i - N1)/(N - N0 - N1) over the free particles, with c_i the
    force-carrying contacts of particle i (walls included), N0 and N1 the particles with none and with one;
    the rattlers are the N0 + N1 particles that carry no load, as a fraction of N."""
    p = sim.particles
    c = sim.contacts() if contacts is None else contacts
    acting = _acting(c)
    i, j = c["i"][acting], c["j"][acting]
    count = np.bincount(i, minlength=len(p)) + np.bincount(j[j >= 0], minlength=len(p))
    count = count[~p.fixed]
    n0, n1 = int(np.sum(count == 0)), int(np.sum(count == 1))
    loaded = len(count) - n0 - n1
    z = (count.sum() - n1) / loaded if loaded else 0.0
    return float(z), (n0 + n1) / max(len(count), 1)


def sliding_fraction(sim, contacts: dict | None = None) -> float:
    """The fraction of force-carrying contacts at the Coulomb limit |f_t| >= mu |f_n| (:data:`SLIDING`)."""
    p = sim.particles
    c = sim.contacts() if contacts is None else contacts
    acting = _acting(c)
    if not np.any(acting):
        return 0.0
    f, n = c["force"][acting], c["normal"][acting]
    i, j = c["i"][acting], c["j"][acting]
    fn = np.einsum("ca,ca->c", f, n)
    ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
    other = p.material[np.maximum(j, 0)]
    if np.any(j < 0):
        other = np.where(j >= 0, other, sim.walls.material[np.maximum(-1 - j, 0)])
    mu = sim.table[p.material[i], other, MU]
    return float(np.mean((mu > 0.0) & (ft >= SLIDING * mu * np.abs(fn))))


def unbalanced_force(sim, contacts: dict | None = None) -> float:
    """The mean |net force| on the free particles over the mean |force| of the force-carrying contacts [-]
    (inf without contacts)."""
    p = sim.particles
    c = sim.contacts() if contacts is None else contacts
    acting = _acting(c)
    if not np.any(acting):
        return math.inf
    net = np.linalg.norm(sim.force[~p.fixed], axis=1).mean()
    return float(net / np.linalg.norm(c["force"][acting], axis=1).mean())


def inertial_number(rate: float, diameter: float, density: float, pressure: float, dimension: int = 3) -> float:
    """I = |epsdot| d sqrt(rho / P) [-] with P = p (3D, [Pa]) or p / d (2D, p in [N/m]); ``rate`` [1/s],
    ``diameter`` [m], ``density`` of the grains [kg/m^3]."""
    stress = pressure if dimension == 3 else pressure / diameter
    return abs(rate) * diameter * math.sqrt(density / stress)


def stiffness_number(sim, pressure: float, diameter: float) -> float:
    """kappa [-] of the particles' own contacts (material 0 with itself) under the pressure p [Pa] (2D:
    [N/m]): k_n / (p d) for linear springs (2D: k_n / p), (E* / p)^(2/3) for Hertz (module docstring)."""
    row = sim.table[0, 0]
    if row[NORMAL_MODEL] == NORMAL_HERTZ:
        return float((row[E_STAR] / pressure) ** (2.0 / 3.0))
    return float(row[KN] / (pressure * (diameter if sim.dimension == 3 else 1.0)))


def porosity(sim, volume: float) -> float:
    """1 - (volume of the grains) / ``volume`` [-] (2D: with the discs' areas over an area [m^2])."""
    r = sim.particles.radius
    solid = np.sum(4.0 / 3.0 * math.pi * r**3) if sim.dimension == 3 else np.sum(math.pi * r**2)
    return float(1.0 - solid / volume)
