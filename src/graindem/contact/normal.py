"""Normal laws: the elastic (and adhesive) normal force as a function of the overlap h [m].

* :class:`LinearSpring`: F = k_n h (the paper, section IV).
* :class:`HertzSpring`: F = 4/3 E* sqrt(R*) h^(3/2) (Hertz 1882; Johnson 1985, Contact Mechanics, ch. 4), with
  1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j from the materials (a rigid wall contributes no compliance) and
  R* = R_i R_j/(R_i + R_j) (R_i against a plane). With a work of adhesion w > 0 it is the JKR law (Johnson,
  Kendall and Roberts 1971): the adhesive force of the contact area, holding a formed contact down to the
  tension overlap -delta_c (:mod:`graindem._kernels.adhesion`).

Each law gives the closed-form impact that the time step and the guards use (:mod:`graindem.analytic`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from .. import analytic
from .._kernels import layout as col
from ..errors import InputError
from ..keys import Key
from ..materials import Material, effective_youngs_modulus
from .role import Pair, Role

__all__ = ["HertzSpring", "LinearSpring"]


@dataclass(frozen=True)
class LinearSpring(Role):
    """The linear normal spring F = k_n h: k_n [N/m] > 0, common to every pair of materials."""

    k_n: float = 0.0

    KEYS: ClassVar[dict[str, Key]] = {
        "k_n": Key("float", "linear: normal stiffness [N/m] (or give contact_time)", exclusive_minimum=0.0),
    }
    EXTENDED: ClassVar[bool] = False

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        row[col.NORMAL_MODEL] = col.NORMAL_LINEAR
        row[col.KN] = self.k_n

    def impact(self, m_eff: float, r_eff: float, v0: float, damping, pair: Pair,
               no_tension: bool) -> analytic.LinearImpact:
        """The closed-form impact of a contact of reduced mass m_eff [kg] at speed v0 [m/s] (r_eff unused)."""
        return analytic.LinearImpact(k_n=self.k_n, m_eff=m_eff, damping=damping.coefficient(self.k_n, m_eff) / m_eff,
                                     v0=v0, no_tension=no_tension)

    def elastic_contact_time(self, m_eff: float, r_eff: float, v0: float, pair: Pair) -> float:
        """The contact time without damping, pi sqrt(m_eff / k_n) [s]."""
        return math.pi * math.sqrt(m_eff / self.k_n)

    def rayleigh_time(self, radius: float, density: float, pair: Pair) -> float:
        """nan: the stiffness is not a material's, so there is no Rayleigh wave to resolve."""
        return math.nan

    def advice(self, m_eff: float, r_eff: float, v0: float, target: float, pair: Pair) -> str:
        """What keeps the largest overlap of such an impact below ``target`` [m]."""
        return (f"raise k_n to at least {m_eff * (v0 / target) ** 2:.3g} N/m, or lower the reduced mass to at "
                f"most {self.k_n * (target / v0) ** 2:.3g} kg (e.g. a smaller density), or the impact speed to "
                f"at most {target * math.sqrt(self.k_n / m_eff):.3g} m/s")


@dataclass(frozen=True)
class HertzSpring(Role):
    """The Hertz normal spring of the materials' elastic constants, with JKR adhesion when w > 0."""

    work_of_adhesion: float = 0.0

    KEYS: ClassVar[dict[str, Key]] = {
        "work_of_adhesion": Key("float", "hertz_mindlin: JKR adhesion with work of adhesion w [J/m^2] (2 gamma for "
                                         "a surface energy gamma); pull-off force 3/2 pi w R*", 0.0, minimum=0.0),
    }
    OVERRIDES: ClassVar[tuple[str, ...]] = ("work_of_adhesion",)
    ADHESION: ClassVar[str | None] = "work_of_adhesion"
    FROM_MATERIALS: ClassVar[bool] = True

    def check_materials(self, materials: tuple[Material, ...]) -> None:
        """Every material needs E and nu unless it is rigid."""
        if not materials:
            raise InputError("the hertz_mindlin model needs at least one [[material]]", key="material")
        for k, m in enumerate(materials):
            for name, what in (("youngs_modulus", "Young's modulus E [Pa]"), ("poisson_ratio", "Poisson ratio nu")):
                if not m.rigid and getattr(m, name) is None:
                    raise InputError(
                        f'is required by the contact law contact.model = "hertz_mindlin", which derives the stiffness '
                        f"of each contact from its materials' Young's modulus and Poisson ratio: give {m.name!r} its "
                        f'{what}, or set rigid = true for a wall that does not deform, or choose contact.model = '
                        '"linear", whose stiffness contact.k_n needs no elastic constants', key=f"material[{k}].{name}")

    @staticmethod
    def e_star(pair: Pair) -> float:
        """E* of the pair's materials [Pa]."""
        return effective_youngs_modulus(pair.materials[pair.a], pair.materials[pair.b])

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        row[col.NORMAL_MODEL] = col.NORMAL_JKR if self.work_of_adhesion > 0.0 else col.NORMAL_HERTZ
        row[col.E_STAR] = self.e_star(pair)
        row[col.WORK_OF_ADHESION] = self.work_of_adhesion

    def impact(self, m_eff: float, r_eff: float, v0: float, damping, pair: Pair,
               no_tension: bool) -> analytic.HertzImpact:
        """The closed-form (adhesion-free) impact of a contact [m_eff kg, r_eff m, v0 m/s]."""
        return analytic.HertzImpact(self.e_star(pair), r_eff, m_eff, v0, damping.alpha, no_tension)

    def elastic_contact_time(self, m_eff: float, r_eff: float, v0: float, pair: Pair) -> float:
        """The contact time without damping [s]."""
        return analytic.HertzImpact(self.e_star(pair), r_eff, m_eff, v0).contact_time

    def rayleigh_time(self, radius: float, density: float, pair: Pair) -> float:
        """Rayleigh time [s] of a sphere of this radius [m] and density [kg/m^3] (its own: its material may have
        none) of material ``pair.a``."""
        m = pair.materials[pair.a]
        if m.poisson_ratio is None:  # rigid: no Rayleigh wave
            return math.nan
        return analytic.rayleigh_time(radius, density, m.shear_modulus, m.poisson_ratio)

    def advice(self, m_eff: float, r_eff: float, v0: float, target: float, pair: Pair) -> str:
        """What keeps the largest (elastic) overlap of such an impact below ``target`` [m]."""
        e_needed = 15.0 * m_eff * v0**2 / (16.0 * math.sqrt(r_eff) * target**2.5)
        return (f"use stiffer materials (E* of at least {e_needed:.3g} Pa), lighter particles, or an impact speed "
                f"well below {v0:.3g} m/s")
