"""The linear spring-dashpot contact with a Cundall-Strack tangential spring and Coulomb slider.

Normal force on particle i, along the unit normal n pointing from j to i (the paper, section IV):

    F_n = k_n h n - gamma_n m_ij v_n  =  (k_n h + c_n hdot) n,

with the overlap h = R_i + R_j - |x_i - x_j| [m], its rate hdot = -(v_ij . n) [m/s] (positive while
approaching) and the reduced mass m_ij = m_i m_j / (m_i + m_j) (m_i for a wall). The dashpot coefficient is
either c_n = gamma_n m_ij (the user gives gamma_n [1/s]) or c_n = 2 zeta sqrt(k_n m_ij) with zeta from a
restitution e (:func:`graindem.analytic.damping_ratio_from_restitution`), so that every contact, whatever
its masses, has exactly that e.

Tangential force (Cundall and Strack 1979, Geotechnique 29:47, doi:10.1680/geot.1979.29.1.47): a spring on
the accumulated tangential displacement xi, kept in the current tangent plane, and a dashpot,
F_t = -k_t xi - gamma_t m_ij v_t, limited by the Coulomb slider |F_t| <= mu |F_n|; when it slides, only the
spring gives way (xi -> s xi, 0 <= s <= 1, until the total is at the limit); with gamma_t = 0 this is the
reset of LAMMPS gran/hooke/history.

Restitution in each mode: with tension allowed (default, as in the paper and LAMMPS) the normal force turns
tensile just before separation and e = exp(-pi zeta/sqrt(1 - zeta^2)); with ``no_tension`` the total normal
force is clipped at zero and e follows Schwager and Poeschel (2008). When the user gives e, the damping is
derived for the chosen mode, so the contact has that e in either mode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .. import analytic
from .._kernels import layout as col
from ..errors import InputError
from .pairs import law_for_pair, pair_table

__all__ = ["LinearContact"]


@dataclass(frozen=True)
class LinearContact:
    """Parameters of the linear spring-dashpot law (registry key ``"linear"``).

    Parameters
    ----------
    k_n : normal stiffness [N/m], > 0
    restitution : normal coefficient of restitution e in (0, 1]; give this or ``gamma_n``
    gamma_n : normal damping per unit reduced mass [1/s], >= 0; give this or ``restitution``
    k_t : tangential stiffness [N/m], >= 0 (0 switches the spring off)
    gamma_t : tangential damping per unit reduced mass [1/s], >= 0
    mu : Coulomb friction coefficient, >= 0 (0 switches the tangential force off)
    no_tension : clip the total normal force at zero
    pair_overrides : friction and restitution of particular material pairs (:mod:`graindem.contact.pairs`)
    mu_roll : rolling resistance coefficient mu_r, >= 0 (:func:`graindem._kernels.law.rolling_torque`)
    cohesion : linear cohesion energy density c [Pa], >= 0: attraction c pi a^2 (:mod:`graindem._kernels.adhesion`)
    rolling_model : "constant" (Ai et al. model A) or "epsd" (model C, :func:`graindem._kernels.law.epsd_torque`)
    rolling_damping : EPSD: the rolling dashpot's fraction of critical damping eta_r, >= 0
    """

    k_n: float
    restitution: float | None = None
    gamma_n: float | None = None
    k_t: float = 0.0
    gamma_t: float = 0.0
    mu: float = 0.0
    no_tension: bool = False
    pair_overrides: tuple = ()
    mu_roll: float = 0.0
    cohesion: float = 0.0
    rolling_model: str = "constant"
    rolling_damping: float = 0.3

    name = "linear"

    def __post_init__(self) -> None:
        _positive_finite(self.k_n, "k_n")
        if (self.restitution is None) == (self.gamma_n is None):
            raise InputError(
                "give exactly one of restitution (e in (0, 1]) or gamma_n [1/s]", key="restitution"
            )
        if self.restitution is not None and not (0.0 < self.restitution <= 1.0):
            raise InputError(
                f"must lie in (0, 1], got {self.restitution!r}; e = 1 is elastic, smaller e dissipates more",
                key="restitution",
            )
        if self.gamma_n is not None:
            _non_negative_finite(self.gamma_n, "gamma_n")
        _non_negative_finite(self.k_t, "k_t")
        _non_negative_finite(self.gamma_t, "gamma_t")
        _non_negative_finite(self.mu, "mu")
        _non_negative_finite(self.mu_roll, "mu_roll")
        _check_cohesion(self.cohesion, self.no_tension)
        _check_rolling(self.rolling_model, self.rolling_damping)

    @classmethod
    def from_contact_time(
        cls,
        contact_time: float,
        restitution: float,
        reference_mass: float,
        *,
        k_t: float = 0.0,
        gamma_t: float = 0.0,
        mu: float = 0.0,
        no_tension: bool = False,
        pair_overrides: tuple = (),
        mu_roll: float = 0.0,
        cohesion: float = 0.0,
        rolling_model: str = "constant",
        rolling_damping: float = 0.3,
    ) -> LinearContact:
        """The law whose contact of reduced mass ``reference_mass`` [kg] lasts ``contact_time`` [s] with
        restitution e: k_n = m_ref omega0^2, omega0 t_c from :func:`graindem.analytic.contact_time_factor`.
        Heavier contacts then last longer, with the same e."""
        _positive_finite(contact_time, "contact_time")
        if not 0.0 < restitution <= 1.0:
            raise InputError(f"must lie in (0, 1], got {restitution!r}", key="restitution")
        k_n, _ = analytic.stiffness_and_damping_from_contact_time(
            contact_time, restitution, reference_mass, no_tension
        )
        return cls(k_n=k_n, restitution=restitution, k_t=k_t, gamma_t=gamma_t, mu=mu, no_tension=no_tension,
                   pair_overrides=pair_overrides, mu_roll=mu_roll, cohesion=cohesion, rolling_model=rolling_model,
                   rolling_damping=rolling_damping)

    @property
    def damping_ratio(self) -> float:
        """zeta from the restitution, 0 when gamma_n is given instead [-]."""
        if self.restitution is None:
            return 0.0
        return analytic.damping_ratio_from_restitution(self.restitution, self.no_tension)

    def damping_coefficient(self, m_eff: float) -> float:
        """Normal dashpot coefficient c_n of a contact of reduced mass ``m_eff`` [kg/s]."""
        if self.gamma_n is not None:
            return self.gamma_n * m_eff
        return 2.0 * self.damping_ratio * math.sqrt(self.k_n * m_eff)

    def impact(self, m_eff: float, v0: float = 1.0) -> analytic.LinearImpact:
        """The closed-form normal impact of a contact of reduced mass ``m_eff`` [kg] at speed v0 [m/s]."""
        return analytic.LinearImpact(
            k_n=self.k_n,
            m_eff=m_eff,
            damping=self.damping_coefficient(m_eff) / m_eff,
            v0=v0,
            no_tension=self.no_tension,
        )

    def collision(self, m_eff: float, r_eff: float, v0: float, a: int = 0, b: int = 0) -> analytic.LinearImpact:
        """The closed-form impact of a contact between materials a and b (the radius does not enter)."""
        return law_for_pair(self, a, b).impact(m_eff, v0)

    def advice(self, m_eff: float, r_eff: float, v0: float, target: float, a: int = 0, b: int = 0) -> str:
        """What keeps the largest overlap of such an impact below ``target`` [m]."""
        return (f"raise k_n to at least {m_eff * (v0 / target) ** 2:.3g} N/m, or lower the reduced mass to at "
                f"most {self.k_n * (target / v0) ** 2:.3g} kg (e.g. a smaller density), or the impact speed to "
                f"at most {target * math.sqrt(self.k_n / m_eff):.3g} m/s")

    def table(self, n_materials: int) -> NDArray[np.float64]:
        """The pair table: this law for every pair of materials, with the pairs' overrides."""
        return pair_table({(a, b): law_for_pair(self, a, b).row() for a in range(n_materials)
                           for b in range(a, n_materials)}, n_materials)

    def row(self) -> NDArray[np.float64]:
        """This law as one row of the pair table (:mod:`graindem._kernels.layout`)."""
        r = np.zeros(col.NPARAM)
        r[col.KN] = self.k_n
        r[col.KT] = self.k_t
        r[col.GAMMA_N] = self.gamma_n or 0.0
        r[col.ZETA_N] = self.damping_ratio
        r[col.GAMMA_T] = self.gamma_t
        r[col.MU] = self.mu
        r[col.NO_TENSION] = 1.0 if self.no_tension else 0.0
        r[col.MU_ROLL] = self.mu_roll
        r[col.COHESION] = self.cohesion
        r[col.ROLLING_MODEL] = ROLLING_MODELS[self.rolling_model]
        r[col.ROLLING_DAMPING] = self.rolling_damping
        return r

    def parameters(self) -> dict[str, float | bool | None]:
        """The law's parameters as given and as derived, for summaries."""
        return {
            "model": self.name,
            "k_n": self.k_n,
            "restitution": self.restitution,
            "gamma_n": self.gamma_n,
            "damping_ratio": self.damping_ratio,
            "k_t": self.k_t,
            "gamma_t": self.gamma_t,
            "mu": self.mu,
            "mu_roll": self.mu_roll,
            "cohesion": self.cohesion,
            "rolling_model": self.rolling_model,
            "rolling_damping": self.rolling_damping,
            "no_tension": self.no_tension,
        }


def _positive_finite(value: float, key: str) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
        raise InputError(f"must be a finite number > 0, got {value!r}", key=key)


ROLLING_MODELS = {"constant": col.ROLLING_CONSTANT, "epsd": col.ROLLING_EPSD}
"""Rolling resistance models by name: Ai et al. (2011) model A and model C."""


def _check_rolling(model: str, damping: float, prefix: str = "") -> None:
    if model not in ROLLING_MODELS:
        raise InputError(f"must be one of {', '.join(ROLLING_MODELS)}; got {model!r}", key=f"{prefix}rolling_model")
    _non_negative_finite(damping, f"{prefix}rolling_damping")


def _check_cohesion(value: float, no_tension: bool, key: str = "cohesion") -> None:
    """Adhesion must be finite, >= 0, and not clipped away by no_tension."""
    _non_negative_finite(value, key)
    if value > 0.0 and no_tension:
        raise InputError("needs tension: no_tension clips the attraction away; set no_tension = false", key=key)


def _non_negative_finite(value: float, key: str) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0.0):
        raise InputError(f"must be a finite number >= 0, got {value!r}", key=key)
