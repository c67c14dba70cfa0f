"""Normal damping: the dashpot c_n hdot that acts with the normal spring, hdot > 0 while approaching.

* :class:`ViscousDamping`: c_n = gamma_n m_ij (the paper, section IV: ``-gamma_n m_ij v_n``), or
  c_n = 2 zeta sqrt(k_n m_ij) with zeta from a restitution e (:func:`graindem.analytic.damping_ratio_from_restitution`),
  so that every contact, whatever its masses, has exactly that e. With tension allowed (the default, as in the
  paper and LAMMPS) the normal force turns tensile just before separation and e = exp(-pi zeta/sqrt(1 - zeta^2));
  with ``no_tension`` the total normal force is clipped at zero and e follows Schwager and Poeschel (2008). The
  damping is derived for the chosen mode, so the contact has that e in either.
* :class:`TsujiDamping`: c_n = alpha sqrt(m* S_n), S_n the normal law's contact stiffness (2 E* sqrt(R* h)
  for Hertz), the dashpot of EDEM and LIGGGHTS (Tsuji, Tanaka and Ishida 1992, Powder Technol. 71:239,
  doi:10.1016/0032-5910(92)88030-L), for which the Hertz restitution does not depend on the impact speed. alpha
  is found from e by solving the dimensionless impact xi'' = -xi^(3/2) - alpha sqrt(3/2) xi^(1/4) xi' once
  (:func:`graindem.analytic.hertz_damping_from_restitution`), so the restitution is e exactly, in either tension
  mode. With tension allowed this alpha equals the EDEM/LIGGGHTS formula 2 sqrt(5/6) (-ln e)/sqrt(ln^2 e + pi^2)
  to solver precision; with ``no_tension`` that formula gives far too high a restitution at strong damping (0.21
  for e = 0.05), which the fit of Thornton, Cummins and Cleary (2013, Powder Technol. 233:30,
  doi:10.1016/j.powtec.2012.08.012) corrects approximately; graindem's inversion is exact instead.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from .. import analytic
from .._kernels import layout as col
from ..errors import InputError
from ..keys import Key
from .role import Pair, Role

__all__ = ["TsujiDamping", "ViscousDamping"]

RESTITUTION = Key("float", "normal coefficient of restitution e in (0, 1]", exclusive_minimum=0.0, maximum=1.0)


@dataclass(frozen=True)
class ViscousDamping(Role):
    """c_n = gamma_n m_ij, or c_n = 2 zeta sqrt(k_n m_ij) from a restitution e: give exactly one. ``no_tension``
    is the model's (a restitution gives another zeta in each mode)."""

    restitution: float | None = None
    gamma_n: float | None = None
    no_tension: bool = False

    KEYS: ClassVar[dict[str, Key]] = {
        "restitution": RESTITUTION,
        "gamma_n": Key("float", "normal damping per unit reduced mass [1/s] (instead of restitution)", minimum=0.0),
    }
    OVERRIDES: ClassVar[tuple[str, ...]] = ("restitution",)
    EXTENDED: ClassVar[bool] = False

    def check(self) -> None:
        if (self.restitution is None) == (self.gamma_n is None):
            raise InputError("give exactly one of restitution (e in (0, 1]) or gamma_n [1/s]",
                             key="contact.restitution")

    def with_overrides(self, values: dict[str, object]) -> ViscousDamping:
        # a pair's restitution replaces gamma_n for that pair
        if "restitution" in values:
            return ViscousDamping(restitution=float(values["restitution"]), no_tension=self.no_tension)  # type: ignore[arg-type]
        return self

    @property
    def damping_ratio(self) -> float:
        """zeta from the restitution, 0 when gamma_n is given instead [-]."""
        if self.restitution is None:
            return 0.0
        return analytic.damping_ratio_from_restitution(self.restitution, self.no_tension)

    def coefficient(self, k_n: float, m_eff: float) -> float:
        """The dashpot c_n [kg/s] of a contact of stiffness k_n [N/m] and reduced mass m_eff [kg]."""
        if self.gamma_n is not None:
            return self.gamma_n * m_eff
        return 2.0 * self.damping_ratio * math.sqrt(k_n * m_eff)

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        row[col.DAMPING_MODEL] = col.DAMPING_VISCOUS
        row[col.GAMMA_N] = self.gamma_n or 0.0
        row[col.ZETA_N] = self.damping_ratio

    def parameters(self) -> dict[str, object]:
        return {**super().parameters(), "damping_ratio": self.damping_ratio}


@functools.cache
def _alpha(restitution: float, no_tension: bool) -> float:
    return analytic.hertz_damping_from_restitution(restitution, no_tension)


@dataclass(frozen=True)
class TsujiDamping(Role):
    """c_n = alpha sqrt(m* S_n), alpha from the restitution e (required) in the model's tension mode."""

    restitution: float | None = None
    no_tension: bool = False

    KEYS: ClassVar[dict[str, Key]] = {"restitution": RESTITUTION}
    OVERRIDES: ClassVar[tuple[str, ...]] = ("restitution",)

    def check(self) -> None:
        if self.restitution is None:
            raise InputError("is required for the Tsuji damping of hertz_mindlin (e in (0, 1])",
                             key="contact.restitution")

    @property
    def alpha(self) -> float:
        """The damping coefficient alpha [-] that gives the Hertz law the restitution e exactly."""
        return _alpha(float(self.restitution or 1.0), self.no_tension)

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        row[col.DAMPING_MODEL] = col.DAMPING_TSUJI
        row[col.ALPHA] = self.alpha

    def parameters(self) -> dict[str, object]:
        return {**super().parameters(), "alpha": self.alpha,
                "alpha_edem_formula": analytic.tsuji_alpha(float(self.restitution or 1.0))}
