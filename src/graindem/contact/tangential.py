"""Tangential laws: a spring on the accumulated tangential displacement xi, a dashpot, and the Coulomb slider.

Cundall and Strack (1979, Geotechnique 29:47, doi:10.1680/geot.1979.29.1.47): F_t = -k_t xi - c_t v_t, with xi
kept in the current tangent plane, limited to |F_t| <= mu |F_n|; when it slides, only the spring gives way
(xi -> s xi, 0 <= s <= 1, until the total is at the limit); with c_t = 0 this is the reset of LAMMPS
gran/hooke/history (:func:`graindem._kernels.law.contact_force`).

* :class:`LinearTangential`: constant k_t [N/m] and c_t = gamma_t m_ij.
* :class:`MindlinTangential`: the Mindlin (1949) no-slip stiffness k_t = 8 G* a of the contact radius a
  (a = sqrt(R* h) for Hertz), 1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j, and c_t = alpha sqrt(m* k_t) with the
  Tsuji damping's alpha.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from .._kernels import layout as col
from ..keys import Key
from ..materials import effective_shear_modulus
from .role import Pair, Role

__all__ = ["LinearTangential", "MindlinTangential"]

MU = Key("float", "Coulomb friction coefficient", 0.0, minimum=0.0)


@dataclass(frozen=True)
class LinearTangential(Role):
    """k_t [N/m] >= 0 (0 switches the spring off), gamma_t [1/s] >= 0, mu >= 0 (0 switches the force off)."""

    k_t: float = 0.0
    gamma_t: float = 0.0
    mu: float = 0.0

    KEYS: ClassVar[dict[str, Key]] = {
        "k_t": Key("float", "linear: tangential stiffness [N/m]", 0.0, minimum=0.0),
        "gamma_t": Key("float", "linear: tangential damping per unit reduced mass [1/s]", 0.0, minimum=0.0),
        "mu": MU,
    }
    OVERRIDES: ClassVar[tuple[str, ...]] = ("mu",)
    EXTENDED: ClassVar[bool] = False

    def damped(self, damping: Role) -> bool:
        """Whether the tangential dashpot exists (then the kernels predict spins too)."""
        return self.gamma_t > 0.0

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        row[col.TANGENTIAL_MODEL] = col.TANGENTIAL_LINEAR
        row[col.KT] = self.k_t
        row[col.GAMMA_T] = self.gamma_t
        row[col.MU] = self.mu


@dataclass(frozen=True)
class MindlinTangential(Role):
    """The Mindlin stiffness of the materials' shear moduli, damped with the Tsuji alpha; mu >= 0."""

    mu: float = 0.0

    KEYS: ClassVar[dict[str, Key]] = {"mu": MU}
    OVERRIDES: ClassVar[tuple[str, ...]] = ("mu",)

    def damped(self, damping: Role) -> bool:
        return getattr(damping, "alpha", 0.0) > 0.0

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        row[col.TANGENTIAL_MODEL] = col.TANGENTIAL_MINDLIN
        row[col.G_STAR] = effective_shear_modulus(pair.materials[pair.a], pair.materials[pair.b])
        row[col.MU] = self.mu
