"""Luding's elasto-plastic adhesive normal law, for cohesive powders (``[contact] model = "luding"``).

S. Luding, "Cohesive, frictional powders: contact models for tension", Granular Matter 10 (2008) 235-246,
doi:10.1007/s10035-008-0099-x. Loading along k_1, unloading and reloading along k_2 >= k_1 from the plastic
overlap delta_0 = (1 - k_1/k_2) delta_max kept in the contact's history, and an adhesive branch -k_c delta
(the kernel: :mod:`graindem._kernels.luding`). It composes with viscous damping (gamma_n, default 0: the
plastic loss alone) and the linear tangential spring; friction sees the force above the adhesive branch.

Without damping or adhesion a head-on impact has the restitution sqrt(k_1/k_2) and lasts
pi/2 (sqrt(m/k_1) + sqrt(m/k_2)); :class:`LudingImpact` solves the impact in general.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from .._kernels import layout as col
from .._kernels.luding import HISTORY_END, K_ADHESIVE, K_UNLOADING
from ..errors import InputError
from ..keys import Key
from .role import Pair, Role

__all__ = ["LudingImpact", "LudingSpring"]


@dataclass(frozen=True)
class LudingImpact:
    """The head-on impact of a Luding contact of reduced mass m_eff [kg] at speed v0 [m/s], with viscous damping
    ``damping`` = c_n / m_eff [1/s]: loading along k1 until the overlap stops growing, then unloading along k2
    from the plastic overlap delta_0 (with the adhesive branch -kc delta) until the overlap is zero again."""

    k1: float
    k2: float
    kc: float
    m_eff: float
    damping: float
    v0: float
    no_tension: bool = False

    @functools.cached_property
    def _solution(self) -> tuple[float, float, float]:
        """(contact time [s], restitution, largest overlap [m]) by integrating the two phases."""
        m, c = self.m_eff, self.damping * self.m_eff

        def force(elastic: float, rate: float) -> float:
            total = elastic + c * rate
            return max(total, 0.0) if self.no_tension else total

        def stopped(t, y):
            return y[1]

        stopped.terminal, stopped.direction = True, -1  # type: ignore[attr-defined]  # solve_ivp reads them
        scale = math.sqrt(m / self.k1)
        load = solve_ivp(lambda t, y: (y[1], -force(self.k1 * y[0], y[1]) / m), (0.0, 100.0 * scale),
                         (0.0, self.v0), events=stopped, rtol=1e-11, atol=1e-14 * self.v0 * scale)
        t1, (delta_max, _) = load.t_events[0][0], load.y_events[0][0]
        delta_0 = (1.0 - self.k1 / self.k2) * delta_max

        def elastic(delta: float) -> float:
            return max(self.k2 * (delta - delta_0), -self.kc * delta)

        def apart(t, y):
            return y[0]

        apart.terminal, apart.direction = True, -1  # type: ignore[attr-defined]  # solve_ivp reads them
        unload = solve_ivp(lambda t, y: (y[1], -force(elastic(y[0]), y[1]) / m), (0.0, 1000.0 * scale),
                           (delta_max, 0.0), events=apart, rtol=1e-11, atol=1e-14 * self.v0 * scale,
                           max_step=0.05 * scale)
        if not len(unload.t_events[0]):
            return math.inf, 0.0, delta_max
        return t1 + unload.t_events[0][0], -unload.y_events[0][0][1] / self.v0, delta_max

    @property
    def contact_time(self) -> float:
        return self._solution[0]

    @property
    def restitution(self) -> float:
        return self._solution[1]

    @property
    def max_overlap(self) -> float:
        return self._solution[2]


@dataclass(frozen=True)
class LudingSpring(Role):
    """Loading stiffness k_1 [N/m] > 0, unloading stiffness k_2 >= k_1, adhesive stiffness k_c >= 0."""

    k_loading: float = 0.0
    k_unloading: float = 0.0
    k_adhesive: float = 0.0

    KEYS: ClassVar[dict[str, Key]] = {
        "k_loading": Key("float", "luding: loading stiffness k_1 [N/m]", required=True, exclusive_minimum=0.0),
        "k_unloading": Key("float", "luding: unloading and reloading stiffness k_2 >= k_1 [N/m]; restitution "
                                    "sqrt(k_1/k_2) without damping", required=True, exclusive_minimum=0.0),
        "k_adhesive": Key("float", "luding: adhesive stiffness k_c [N/m] of the tensile branch -k_c delta", 0.0,
                          minimum=0.0),
    }
    ADHESION: ClassVar[str | None] = "k_adhesive"
    HISTORY_END: ClassVar[int] = HISTORY_END

    def check(self) -> None:
        if self.k_unloading < self.k_loading:
            raise InputError(f"must be at least k_loading ({self.k_loading:g} N/m): unloading is stiffer than "
                             f"loading, got {self.k_unloading:g}", key="contact.k_unloading")

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        row[col.NORMAL_MODEL] = col.NORMAL_LUDING
        row[col.KN] = self.k_loading
        row[K_UNLOADING] = self.k_unloading
        row[K_ADHESIVE] = self.k_adhesive

    def impact(self, m_eff: float, r_eff: float, v0: float, damping, pair: Pair, no_tension: bool) -> LudingImpact:
        """The head-on impact of a contact of reduced mass m_eff [kg] at v0 [m/s] (r_eff unused)."""
        return LudingImpact(self.k_loading, self.k_unloading, self.k_adhesive, m_eff,
                            damping.coefficient(self.k_loading, m_eff) / m_eff, v0, no_tension)

    def elastic_contact_time(self, m_eff: float, r_eff: float, v0: float, pair: Pair) -> float:
        """Loading and unloading quarter periods without damping or adhesion [s]."""
        return 0.5 * math.pi * (math.sqrt(m_eff / self.k_loading) + math.sqrt(m_eff / self.k_unloading))

    def rayleigh_time(self, radius: float, density: float, pair: Pair) -> float:
        """nan: the stiffness is not a material's."""
        return math.nan

    def advice(self, m_eff: float, r_eff: float, v0: float, target: float, pair: Pair) -> str:
        """What keeps the largest overlap of such an impact below ``target`` [m]."""
        return (f"raise k_loading to at least {m_eff * (v0 / target) ** 2:.3g} N/m, or lower the reduced mass or "
                f"the impact speed")
