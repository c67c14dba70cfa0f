"""The Hertz-Mindlin contact law from material properties (registry key ``"hertz_mindlin"``).

Normal force on i along n (Hertz 1882; Johnson 1985, Contact Mechanics, ch. 4):

    F_n = K h^(3/2) + c_n hdot,   K = 4/3 E* sqrt(R*),   c_n = alpha sqrt(m* S_n),   S_n = 2 E* sqrt(R* h),

the Tsuji-type dashpot of EDEM and LIGGGHTS (Tsuji, Tanaka and Ishida 1992, Powder Technol. 71:239,
doi:10.1016/0032-5910(92)88030-L), for which the restitution does not depend on the impact speed.
Tangential force: a spring on the accumulated displacement xi with the Mindlin no-slip stiffness
k_t = 8 G* sqrt(R* h) (Mindlin 1949), F_t = -k_t xi - alpha sqrt(m* k_t) v_t, capped at mu |F_n| as in
the linear law.

Effective properties: 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j, 1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j,
R* = R_i R_j/(R_i + R_j) (R_i against a plane), m* = m_i m_j/(m_i + m_j) (m_i against a wall). A rigid wall
contributes no compliance.

Damping convention and its restitution: alpha is found from e by solving the dimensionless impact
xi'' = -xi^(3/2) - alpha sqrt(3/2) xi^(1/4) xi' once (:func:`graindem.analytic.hertz_damping_from_restitution`),
so the restitution is e exactly, in either tension mode. With tension allowed this alpha equals the
EDEM/LIGGGHTS formula 2 sqrt(5/6) (-ln e)/sqrt(ln^2 e + pi^2) to solver precision; with ``no_tension``
that formula gives far too high a restitution at strong damping (0.21 for e = 0.05), which the fit of
Thornton, Cummins and Cleary (2013, Powder Technol. 233:30, doi:10.1016/j.powtec.2012.08.012) corrects
approximately; graindem's inversion is exact instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .. import analytic
from .._kernels import layout as col
from ..errors import InputError
from ..materials import Material, effective_shear_modulus, effective_youngs_modulus
from .linear import ROLLING_MODELS, _check_cohesion, _check_rolling
from .pairs import law_for_pair

__all__ = ["HertzMindlinContact"]


@dataclass(frozen=True)
class HertzMindlinContact:
    """Hertz-Mindlin law for the given materials (rows of the material table, in order).

    Parameters
    ----------
    materials : the materials that particles and walls refer to by index
    restitution : normal coefficient of restitution e in (0, 1]
    mu : Coulomb friction coefficient >= 0
    no_tension : clip the total normal force at zero
    pair_overrides : friction and restitution of particular material pairs (:mod:`graindem.contact.pairs`)
    mu_roll : rolling resistance coefficient mu_r >= 0 (:func:`graindem._kernels.law.rolling_torque`)
    cohesion : linear cohesion energy density c [Pa] >= 0 (:mod:`graindem._kernels.adhesion`)
    work_of_adhesion : JKR work of adhesion w [J/m^2] >= 0; 0 is plain Hertz (:mod:`graindem._kernels.adhesion`)
    rolling_model, rolling_damping : as in :class:`graindem.contact.LinearContact`
    """

    materials: tuple[Material, ...]
    restitution: float
    mu: float = 0.0
    no_tension: bool = False
    pair_overrides: tuple = ()
    mu_roll: float = 0.0
    cohesion: float = 0.0
    work_of_adhesion: float = 0.0
    rolling_model: str = "constant"
    rolling_damping: float = 0.3
    alpha: float = field(init=False)

    name = "hertz_mindlin"

    def __post_init__(self) -> None:
        if not self.materials:
            raise InputError("the hertz_mindlin model needs at least one [[material]]", key="material")
        for k, m in enumerate(self.materials):
            for name, what in (("youngs_modulus", "Young's modulus E [Pa]"), ("poisson_ratio", "Poisson ratio nu")):
                if not m.rigid and getattr(m, name) is None:
                    raise InputError(
                        f'is required by the contact law contact.model = "hertz_mindlin", which derives the stiffness '
                        f"of each contact from its materials' Young's modulus and Poisson ratio: give {m.name!r} its "
                        f'{what}, or set rigid = true for a wall that does not deform, or choose contact.model = '
                        '"linear", whose stiffness contact.k_n needs no elastic constants', key=f"material[{k}].{name}")
        if not (isinstance(self.restitution, int | float) and 0.0 < self.restitution <= 1.0):
            raise InputError(f"must lie in (0, 1], got {self.restitution!r}", key="contact.restitution")
        if not (math.isfinite(self.mu) and self.mu >= 0.0):
            raise InputError(f"must be a finite number >= 0, got {self.mu!r}", key="contact.mu")
        if not (math.isfinite(self.mu_roll) and self.mu_roll >= 0.0):
            raise InputError(f"must be a finite number >= 0, got {self.mu_roll!r}", key="contact.mu_roll")
        _check_rolling(self.rolling_model, self.rolling_damping, "contact.")
        _check_cohesion(self.cohesion, self.no_tension, "contact.cohesion")
        _check_cohesion(self.work_of_adhesion, self.no_tension, "contact.work_of_adhesion")
        if self.cohesion > 0.0 and self.work_of_adhesion > 0.0:
            raise InputError("give either a linear cohesion or a JKR work_of_adhesion, not both (JKR already "
                             "holds the attraction of the contact area)", key="contact.cohesion")
        object.__setattr__(self, "alpha", analytic.hertz_damping_from_restitution(self.restitution,
                                                                                  self.no_tension))

    def pair_row(self, a: int, b: int) -> NDArray[np.float64]:
        """The table row of a contact between materials a and b (with that pair's overrides)."""
        law = law_for_pair(self, a, b)
        r = np.zeros(col.NPARAM)
        r[col.NORMAL_MODEL] = col.NORMAL_HERTZ
        r[col.DAMPING_MODEL] = col.DAMPING_TSUJI
        r[col.TANGENTIAL_MODEL] = col.TANGENTIAL_MINDLIN
        r[col.E_STAR] = effective_youngs_modulus(self.materials[a], self.materials[b])
        r[col.G_STAR] = effective_shear_modulus(self.materials[a], self.materials[b])
        r[col.ALPHA] = law.alpha
        r[col.MU] = law.mu
        r[col.MU_ROLL] = law.mu_roll
        r[col.COHESION] = law.cohesion
        r[col.WORK_OF_ADHESION] = law.work_of_adhesion
        r[col.ROLLING_MODEL] = ROLLING_MODELS[self.rolling_model]
        r[col.ROLLING_DAMPING] = self.rolling_damping
        r[col.NO_TENSION] = 1.0 if self.no_tension else 0.0
        return r

    def table(self, n_materials: int) -> NDArray[np.float64]:
        if n_materials > len(self.materials):
            raise InputError(f"material index {n_materials - 1} has no [[material]]", key="material")
        rows = {}
        for a in range(n_materials):
            for b in range(a, n_materials):
                if self.materials[a].rigid and self.materials[b].rigid:
                    continue  # two rigid bodies never touch in a simulation (walls are not particles)
                rows[(a, b)] = self.pair_row(a, b)
        full = np.zeros((n_materials, n_materials, col.NPARAM))
        for (a, b), row in rows.items():
            full[a, b] = row
            full[b, a] = row
        return full

    def collision(self, m_eff: float, r_eff: float, v0: float, a: int, b: int) -> analytic.HertzImpact:
        """The normal impact of a contact between materials a and b [m_eff kg, r_eff m, v0 m/s]."""
        e_star = effective_youngs_modulus(self.materials[a], self.materials[b])
        return analytic.HertzImpact(e_star, r_eff, m_eff, v0, law_for_pair(self, a, b).alpha, self.no_tension)

    def advice(self, m_eff: float, r_eff: float, v0: float, target: float, a: int, b: int) -> str:
        """What keeps the largest (elastic) overlap of such an impact below ``target`` [m]."""
        e_needed = 15.0 * m_eff * v0**2 / (16.0 * math.sqrt(r_eff) * target**2.5)
        return (f"use stiffer materials (E* of at least {e_needed:.3g} Pa), lighter particles, or an impact speed "
                f"well below {v0:.3g} m/s")

    def rayleigh_time(self, radius: float, density: float, a: int) -> float:
        """Rayleigh time [s] of a particle of this radius [m] and density [kg/m^3] (its own: its material may
        have none) of material a."""
        m = self.materials[a]
        return analytic.rayleigh_time(radius, density, m.shear_modulus, m.poisson_ratio)

    def parameters(self) -> dict:
        return {
            "model": self.name,
            "restitution": self.restitution,
            "mu": self.mu,
            "mu_roll": self.mu_roll,
            "cohesion": self.cohesion,
            "work_of_adhesion": self.work_of_adhesion,
            "rolling_model": self.rolling_model,
            "rolling_damping": self.rolling_damping,
            "no_tension": self.no_tension,
            "alpha": self.alpha,
            "alpha_edem_formula": analytic.tsuji_alpha(self.restitution),
            "materials": [m.__dict__ for m in self.materials],
        }
