"""Closed-form solutions of the linear spring-dashpot impact.

The normal motion of a contact with the linear law ``F = k_n h + c hdot`` (``h`` the overlap [m],
``hdot = dh/dt`` [m/s], positive while the bodies approach, ``c = gamma_n m_eff`` [kg/s]) is the damped
oscillator

    m_eff h'' + c h' + k_n h = 0,    h(0) = 0,  h'(0) = v0,

with ``omega0 = sqrt(k_n / m_eff)``, ``beta = c / (2 m_eff) = gamma_n / 2`` and the damping ratio
``zeta = beta / omega0``. Its solution is ``h(t) = v0 exp(-beta t) S(t)`` with
``S = sin(omega t)/omega`` (``omega = sqrt(omega0^2 - beta^2)``, under-damped), ``S = t`` (critical) or
``S = sinh(omega' t)/omega'`` (``omega' = sqrt(beta^2 - omega0^2)``, over-damped).

Two ends of contact are in use (the ``no_tension`` switch of the contact law):

* tension allowed (LAMMPS, the paper): the contact ends when ``h`` returns to zero, at
  ``t_c = pi / omega``, and ``e = exp(-beta t_c) = exp(-pi zeta / sqrt(1 - zeta^2))``. The normal force is
  tensile (attractive) shortly before the end.
* ``no_tension``: the total force is clipped at zero, so the contact ends when ``F = m_eff h'' = 0``, at
  ``omega t_c = atan2(2 beta omega, beta^2 - omega^2)``, with ``e = -h'(t_c)/v0``; Schwager and Poeschel
  (2008), "Coefficient of restitution and linear-dashpot model revisited", Granular Matter 9:465-469,
  doi:10.1007/s10035-007-0065-z. Here ``e > 0`` for every damping.

A sphere hitting a wall is the same problem with ``m_eff = m`` (the wall has infinite mass).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

__all__ = [
    "JkrContact",
    "LinearImpact",
    "cohesion_rest_overlap",
    "hertz_cohesion_pull_off",
    "damping_ratio_from_restitution",
    "restitution_from_damping_ratio",
    "contact_time_factor",
    "stiffness_and_damping_from_contact_time",
    "reduced_mass",
]


def reduced_mass(m_i: float, m_j: float = math.inf) -> float:
    """Reduced mass ``m_i m_j / (m_i + m_j)`` [kg]; ``m_j = inf`` (a wall) gives ``m_i``."""
    if math.isinf(m_j):
        return m_i
    return m_i * m_j / (m_i + m_j)


def _regime_functions(beta: float, omega0: float, t: NDArray) -> tuple[NDArray, NDArray]:
    """S(t) and C(t) = S'(t) of the oscillator (see the module docstring), vectorised over t [s]."""
    w2 = omega0 * omega0 - beta * beta
    if w2 > 0.0:
        w = math.sqrt(w2)
        return np.sin(w * t) / w, np.cos(w * t)
    if w2 == 0.0:
        return t.astype(float), np.ones_like(t, dtype=float)
    w = math.sqrt(-w2)
    return np.sinh(w * t) / w, np.cosh(w * t)


def _end_of_contact(beta: float, omega0: float, no_tension: bool) -> float:
    """Contact duration t_c [s]; ``inf`` when the overlap never returns to zero (tension allowed,
    critical or over-damped)."""
    w2 = omega0 * omega0 - beta * beta
    if not no_tension:
        return math.pi / math.sqrt(w2) if w2 > 0.0 else math.inf
    # force zero: (beta^2 - omega^2) S = 2 beta C, with omega^2 = w2 (may be negative)
    if beta == 0.0:
        return math.pi / omega0
    if w2 > 0.0:
        w = math.sqrt(w2)
        return math.atan2(2.0 * beta * w, beta * beta - w2) / w
    if w2 == 0.0:
        return 2.0 / beta
    w = math.sqrt(-w2)
    return math.atanh(2.0 * beta * w / (beta * beta + w * w)) / w


def restitution_from_damping_ratio(zeta: float, no_tension: bool = False) -> float:
    """Normal coefficient of restitution e of the linear law for the damping ratio ``zeta`` [-].

    Tension allowed: ``e = exp(-pi zeta / sqrt(1 - zeta^2))`` (0 for ``zeta >= 1``). ``no_tension``: the
    Schwager-Poeschel (2008) result, evaluated in closed form for every regime.
    """
    if zeta < 0.0:
        raise ValueError("damping ratio must be >= 0")
    impact = LinearImpact(k_n=1.0, m_eff=1.0, damping=2.0 * zeta, v0=1.0, no_tension=no_tension)
    return impact.restitution


def damping_ratio_from_restitution(e: float, no_tension: bool = False) -> float:
    """Damping ratio zeta = beta/omega0 [-] that gives the restitution ``e`` (0 < e <= 1).

    Tension allowed: ``zeta = -ln e / sqrt(pi^2 + ln^2 e)`` exactly. ``no_tension``: the inverse of the
    Schwager-Poeschel relation, found by Brent's method to machine precision (e(zeta) is monotonic).
    The damping coefficient of a contact of reduced mass m_eff is then ``c = 2 zeta sqrt(k_n m_eff)``
    [kg/s], which gives every contact, whatever its masses, the same e.
    """
    if not 0.0 < e <= 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {e}")
    if e == 1.0:
        return 0.0
    ln_e = math.log(e)
    zeta_tension = -ln_e / math.sqrt(math.pi**2 + ln_e**2)
    if not no_tension:
        return zeta_tension
    # clipping raises e, so the clipped model needs more damping than the tension model for the same e
    hi = max(2.0 * zeta_tension, 1.0)
    while restitution_from_damping_ratio(hi, True) > e:
        hi *= 2.0
        if hi > 1e12:
            raise ValueError(f"restitution {e} is not reachable with the no_tension linear law")
    return brentq(lambda z: restitution_from_damping_ratio(z, True) - e, 0.0, hi, xtol=1e-15, rtol=1e-15)


def contact_time_factor(zeta: float, no_tension: bool = False) -> float:
    """The product ``omega0 t_c`` [-] for damping ratio ``zeta``; ``pi/sqrt(1-zeta^2)`` with tension."""
    return _end_of_contact(zeta, 1.0, no_tension)


def stiffness_and_damping_from_contact_time(
    contact_time: float, e: float, m_eff: float, no_tension: bool = False
) -> tuple[float, float]:
    """Normal stiffness k_n [N/m] and damping ratio zeta [-] that give a contact of reduced mass
    ``m_eff`` [kg] the contact time ``contact_time`` [s] and the restitution ``e``."""
    if contact_time <= 0.0 or m_eff <= 0.0:
        raise ValueError("contact time and reduced mass must be positive")
    zeta = damping_ratio_from_restitution(e, no_tension)
    omega0 = contact_time_factor(zeta, no_tension) / contact_time
    return m_eff * omega0 * omega0, zeta


@dataclass(frozen=True)
class LinearImpact:
    """Normal impact of a linear spring-dashpot contact, from first touch at t = 0.

    Parameters
    ----------
    k_n : normal stiffness [N/m]
    m_eff : reduced mass of the pair [kg] (the particle's mass for a wall)
    damping : gamma_n, the damping per unit reduced mass [1/s]; the dashpot force is gamma_n m_eff hdot
    v0 : approach speed at first touch [m/s], > 0
    no_tension : clip the total normal force at zero (see the module docstring)
    """

    k_n: float
    m_eff: float
    damping: float
    v0: float
    no_tension: bool = False

    @property
    def omega0(self) -> float:
        """Undamped angular frequency sqrt(k_n/m_eff) [rad/s]."""
        return math.sqrt(self.k_n / self.m_eff)

    @property
    def beta(self) -> float:
        """Decay rate gamma_n/2 [1/s]."""
        return 0.5 * self.damping

    @property
    def zeta(self) -> float:
        """Damping ratio beta/omega0 [-]."""
        return self.beta / self.omega0

    @property
    def contact_time(self) -> float:
        """Duration of the contact t_c [s]."""
        return _end_of_contact(self.beta, self.omega0, self.no_tension)

    @property
    def restitution(self) -> float:
        """Normal coefficient of restitution: separation speed over approach speed [-]."""
        t_c = self.contact_time
        if math.isinf(t_c):
            return 0.0
        return float(-self.overlap_rate(np.array([t_c]), clip=False)[0] / self.v0)

    @property
    def time_of_max_overlap(self) -> float:
        """Time of the largest overlap, where hdot = 0 [s]."""
        beta, omega0 = self.beta, self.omega0
        w2 = omega0 * omega0 - beta * beta
        if w2 > 0.0:
            w = math.sqrt(w2)
            return math.atan2(w, beta) / w
        if w2 == 0.0:
            return 1.0 / beta
        w = math.sqrt(-w2)
        return math.atanh(w / beta) / w

    @property
    def max_overlap(self) -> float:
        """Largest overlap h_max [m]; v0/omega0 without damping."""
        return float(self.overlap(np.array([self.time_of_max_overlap]))[0])

    @property
    def peak_elastic_force(self) -> float:
        """k_n h_max [N]."""
        return self.k_n * self.max_overlap

    @property
    def peak_damping_force(self) -> float:
        """Largest dashpot force [N]: gamma_n m_eff v0, at first touch, where hdot is largest."""
        return self.damping * self.m_eff * self.v0

    def _inside(self, t: NDArray) -> tuple[NDArray, NDArray]:
        s, c = _regime_functions(self.beta, self.omega0, t)
        decay = np.exp(-self.beta * t)
        return self.v0 * decay * s, self.v0 * decay * (c - self.beta * s)

    def overlap(self, t: ArrayLike) -> NDArray:
        """Overlap h(t) [m], also before (free approach, h = v0 t < 0) and after the contact (free flight
        at the separation speed)."""
        t = np.asarray(t, dtype=float)
        t_c = self.contact_time
        h, _ = self._inside(np.clip(t, 0.0, t_c if math.isfinite(t_c) else None))
        out = np.where(t < 0.0, self.v0 * t, h)
        if math.isfinite(t_c):
            h_end, hdot_end = self._inside(np.array([t_c]))
            out = np.where(t > t_c, h_end[0] + hdot_end[0] * (t - t_c), out)
        return out

    def overlap_rate(self, t: ArrayLike, clip: bool = True) -> NDArray:
        """Rate of overlap hdot(t) [m/s]; constant outside the contact (``clip``)."""
        t = np.asarray(t, dtype=float)
        t_c = self.contact_time
        tt = np.clip(t, 0.0, t_c if math.isfinite(t_c) else None) if clip else t
        _, hdot = self._inside(tt)
        return np.where(t < 0.0, self.v0, hdot) if clip else hdot

    def in_contact(self, t: ArrayLike) -> NDArray:
        """True where 0 <= t < t_c."""
        t = np.asarray(t, dtype=float)
        return (t >= 0.0) & (t < self.contact_time)

    def elastic_force(self, t: ArrayLike) -> NDArray:
        """Normal spring force k_n h(t) [N] during the contact (zero outside), positive = repulsive."""
        return np.where(self.in_contact(t), self.k_n * self.overlap(t), 0.0)

    def damping_force(self, t: ArrayLike) -> NDArray:
        """Normal dashpot force gamma_n m_eff hdot(t) [N] during the contact (zero outside), positive =
        repulsive (approach), negative while the bodies separate."""
        return np.where(self.in_contact(t), self.damping * self.m_eff * self.overlap_rate(t), 0.0)


# --------------------------------------------------------------------------------------------- Hertz
HERTZ_ELASTIC_TIME = 2.0 * 0.4 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)
"""t_c v0 / h_max of an elastic Hertz impact: 2 int_0^1 (1 - x^(5/2))^(-1/2) dx = 2.9432 (Johnson 1985)."""


def _hertz_dimensionless_run(alpha: float):
    return _hertz_dimensionless(alpha, False, require_end=False)


def _hertz_dimensionless(alpha: float, no_tension: bool, require_end: bool = True):
    """Solve xi'' = -xi^(3/2) - alpha sqrt(3/2) xi^(1/4) xi', xi(0) = 0, xi'(0) = 1, to the end of contact:
    the Hertz impact with Tsuji-type damping in units h0 = (m v0^2/K)^(2/5), t0 = h0/v0."""
    from scipy.integrate import solve_ivp

    a = alpha * math.sqrt(1.5)

    def rhs(t, y):
        x = max(y[0], 0.0)
        return [y[1], -(x**1.5) - a * x**0.25 * y[1]]

    def end(t, y):
        x = max(y[0], 0.0)
        return x**1.25 + a * y[1] if no_tension else y[0]

    end.terminal, end.direction = True, -1  # type: ignore[attr-defined]  # solve_ivp reads them off the event
    y0 = [1e-9, 1.0]  # start just after first touch: xi^(1/4) is singular at 0, xi = t there
    # None when the overlap creeps back without ending the contact (heavy damping, tension allowed): e = 0
    sol = solve_ivp(rhs, (1e-9, 200.0), y0, method="DOP853", events=end, rtol=1e-12, atol=1e-14, dense_output=True)
    return sol if (sol.t_events[0].size or not require_end) else None


_HERTZ_CACHE: dict = {}


def _hertz_dimensionless_max(alpha: float, no_tension: bool) -> float:
    """Largest xi of the damped solution (where xi' = 0), by Brent's method on the dense output."""
    sol = _hertz_solution(alpha, no_tension) or _hertz_dimensionless_run(alpha)
    t_end = sol.t_events[0][0] if sol.t_events[0].size else sol.t[-1]
    t_star = brentq(lambda t: sol.sol(t)[1], 1e-9, t_end, xtol=1e-14)
    return float(sol.sol(t_star)[0])


def _hertz_solution(alpha: float, no_tension: bool):
    key = (round(alpha, 15), no_tension)
    if key not in _HERTZ_CACHE:
        _HERTZ_CACHE[key] = _hertz_dimensionless(alpha, no_tension)
    return _HERTZ_CACHE[key]


def hertz_restitution(alpha: float, no_tension: bool = False) -> float:
    """Restitution of the Hertz law with dashpot c = alpha sqrt(m* S_n), S_n = 2 E* sqrt(R* h) (the
    Tsuji-type damping of EDEM and LIGGGHTS): independent of speed, mass and moduli."""
    if alpha == 0.0:
        return 1.0
    sol = _hertz_solution(alpha, no_tension)
    return 0.0 if sol is None else float(-sol.y_events[0][0][1])


def hertz_damping_from_restitution(e: float, no_tension: bool = False) -> float:
    """The alpha that gives the Hertz-Tsuji law the restitution e exactly, by Brent's method on the
    dimensionless solution. EDEM's and LIGGGHTS' alpha = 2 sqrt(5/6) (-ln e)/sqrt(ln^2 e + pi^2) uses
    the linear law's relation instead (:func:`tsuji_alpha`) and misses e by up to a few percent."""
    if not 0.0 < e <= 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {e}")
    if e == 1.0:
        return 0.0
    hi = 1.0
    while hertz_restitution(hi, no_tension) > e:
        hi *= 2.0
        if hi > 1e4:
            raise ValueError(f"restitution {e} is not reachable with the Hertz-Tsuji law")
    return brentq(lambda a: hertz_restitution(a, no_tension) - e, 0.0, hi, xtol=1e-13, rtol=1e-13)


def tsuji_alpha(e: float) -> float:
    """alpha = 2 sqrt(5/6) beta, beta = -ln e / sqrt(ln^2 e + pi^2): the EDEM/LIGGGHTS convention."""
    ln_e = math.log(e)
    return 2.0 * math.sqrt(5.0 / 6.0) * (-ln_e) / math.sqrt(ln_e**2 + math.pi**2)


def rayleigh_time(radius: float, density: float, shear_modulus: float, poisson_ratio: float) -> float:
    """Rayleigh-wave time pi R sqrt(rho/G) / (0.1631 nu + 0.8766) [s] (Ning and Thornton): the time a
    surface wave takes across a particle, the usual bound on dt for Hertz contacts."""
    return math.pi * radius * math.sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766)


@dataclass(frozen=True)
class HertzImpact:
    """Normal impact under the Hertz law F = K h^(3/2) + alpha sqrt(m S_n) hdot, K = 4/3 E* sqrt(R*),
    S_n = 2 E* sqrt(R* h).

    Parameters
    ----------
    e_star : effective Young's modulus E* [Pa]
    r_eff : effective radius R* [m] (the sphere's radius against a plane)
    m_eff : reduced mass [kg]
    v0 : approach speed [m/s]
    alpha : damping coefficient [-] (0: elastic)
    no_tension : clip the total normal force at zero
    """

    e_star: float
    r_eff: float
    m_eff: float
    v0: float
    alpha: float = 0.0
    no_tension: bool = False

    @property
    def stiffness(self) -> float:
        """K = 4/3 E* sqrt(R*) [N/m^(3/2)]."""
        return 4.0 / 3.0 * self.e_star * math.sqrt(self.r_eff)

    @property
    def length_scale(self) -> float:
        """h0 = (m v0^2 / K)^(2/5) [m]."""
        return (self.m_eff * self.v0**2 / self.stiffness) ** 0.4

    @property
    def time_scale(self) -> float:
        """t0 = h0 / v0 [s]."""
        return self.length_scale / self.v0

    def _solution(self):
        return _hertz_solution(self.alpha, self.no_tension) if self.alpha > 0.0 else None

    @property
    def max_overlap(self) -> float:
        """Largest overlap [m]; (15 m v0^2 / (16 E* sqrt(R*)))^(2/5) when elastic."""
        if self.alpha == 0.0:
            return (15.0 * self.m_eff * self.v0**2 / (16.0 * self.e_star * math.sqrt(self.r_eff))) ** 0.4
        sol = _hertz_dimensionless_max(self.alpha, self.no_tension)
        return sol * self.length_scale

    @property
    def peak_force(self) -> float:
        """Largest elastic force K h_max^(3/2) [N]."""
        return self.stiffness * self.max_overlap**1.5

    @property
    def contact_time(self) -> float:
        """Duration of the contact [s]; 2.9432 h_max / v0 when elastic."""
        if self.alpha == 0.0:
            return HERTZ_ELASTIC_TIME * self.max_overlap / self.v0
        sol = self._solution()
        return math.inf if sol is None else float(sol.t_events[0][0] * self.time_scale)

    @property
    def restitution(self) -> float:
        """Normal coefficient of restitution [-]."""
        return hertz_restitution(self.alpha, self.no_tension)

    def overlap(self, t: ArrayLike) -> NDArray:
        """Overlap h(t) [m] from first touch to the end of the contact (zero outside), from the
        dimensionless solution h = h0 xi(t / t0)."""
        t = np.asarray(t, dtype=float)
        sol = _hertz_dimensionless(self.alpha, self.no_tension, require_end=False)
        tau = np.clip(t / self.time_scale, sol.t[0], sol.t[-1])
        inside = (t >= 0.0) & (t <= self.contact_time)
        return np.where(inside, np.clip(sol.sol(tau)[0], 0.0, None) * self.length_scale, 0.0)

    def elastic_force(self, h: ArrayLike) -> NDArray:
        """K h^(3/2) for h > 0 [N]."""
        h_clipped = np.clip(np.asarray(h, dtype=float), 0.0, None)
        return self.stiffness * h_clipped**1.5


# ------------------------------------------------------------------------------------------------ adhesion
def cohesion_rest_overlap(k_n: float, cohesion: float, radius: float, load: float) -> float:
    """Overlap [m] at which a sphere of radius R [m] rests on a plane under a load W [N] (its weight) with
    the linear law and linear cohesion: k_n h - c pi (2 R h - h^2) = W, the root of
    c pi h^2 + (k_n - 2 c pi R) h - W = 0 that tends to W / k_n as c -> 0."""
    a = cohesion * math.pi
    b = k_n - 2.0 * a * radius
    return 2.0 * load / (b + math.sqrt(b * b + 4.0 * a * load))


def hertz_cohesion_pull_off(e_star: float, cohesion: float, radius: float) -> tuple[float, float]:
    """(overlap [m], force [N] < 0) of the largest tension of a sphere of radius R [m] on a plane with the
    Hertz spring and linear cohesion, F(h) = 4/3 E* sqrt(R) h^(3/2) - c pi (2 R h - h^2): where
    F'(h) = 0, a quadratic in u = sqrt(h), 2 c pi u^2 + 2 E* sqrt(R) u - 2 c pi R = 0."""
    stiffness = 4.0 / 3.0 * e_star * math.sqrt(radius)
    a = 2.0 * cohesion * math.pi
    b = 1.5 * stiffness
    u = 2.0 * a * radius / (b + math.sqrt(b * b + 4.0 * a * a * radius))
    h = u * u
    return h, stiffness * h * u - cohesion * math.pi * (2.0 * radius * h - h * h)


@dataclass(frozen=True)
class JkrContact:
    """Closed forms of the elastic JKR contact (Johnson, Kendall and Roberts 1971; Johnson 1985, Contact
    Mechanics, section 5.5) of effective modulus E* [Pa], radius R* [m] and work of adhesion w [J/m^2],
    parametrised by the contact radius a [m]:

        delta(a) = a^2 / R* - sqrt(2 pi w a / E*),    F(a) = 4 E* a^3 / (3 R*) - sqrt(8 pi w E* a^3).
    """

    e_star: float
    r_eff: float
    work_of_adhesion: float

    def overlap(self, a: ArrayLike) -> NDArray:
        a = np.asarray(a, dtype=float)
        return a**2 / self.r_eff - np.sqrt(2.0 * math.pi * self.work_of_adhesion * a / self.e_star)

    def force(self, a: ArrayLike) -> NDArray:
        a = np.asarray(a, dtype=float)
        return 4.0 * self.e_star * a**3 / (3.0 * self.r_eff) - np.sqrt(8.0 * math.pi * self.work_of_adhesion
                                                                        * self.e_star * a**3)

    @property
    def pull_off_force(self) -> float:
        """F_c = 3/2 pi w R* [N], the largest tension (at a^3 = 9 pi w R*^2 / (8 E*))."""
        return 1.5 * math.pi * self.work_of_adhesion * self.r_eff

    @property
    def touch_radius(self) -> float:
        """a0 [m], the contact radius at delta = 0: a0^3 = 2 pi w R*^2 / E*."""
        return (2.0 * math.pi * self.work_of_adhesion * self.r_eff**2 / self.e_star) ** (1.0 / 3.0)

    @property
    def separation_radius(self) -> float:
        """a_c [m], where d(delta)/da = 0 and the contact breaks under displacement control: a0 / 16^(1/3)."""
        return self.touch_radius / 16.0 ** (1.0 / 3.0)

    @property
    def separation_overlap(self) -> float:
        """delta_c = -3/4 (pi^2 w^2 R* / E*^2)^(1/3) [m]."""
        return -0.75 * (math.pi**2 * self.work_of_adhesion**2 * self.r_eff / self.e_star**2) ** (1.0 / 3.0)

    @property
    def rest_overlap(self) -> float:
        """Overlap at zero force [m]: a^3 = 9 pi w R*^2 / (2 E*)."""
        a = (4.5 * math.pi * self.work_of_adhesion * self.r_eff**2 / self.e_star) ** (1.0 / 3.0)
        return float(self.overlap(a))

    def work(self, a_from: float, a_to: float) -> float:
        """int F d(delta) along the curve from contact radius a_from to a_to [J], by quadrature."""
        from scipy.integrate import quad

        beta = math.sqrt(2.0 * math.pi * self.work_of_adhesion / self.e_star)
        value, _ = quad(lambda a: float(self.force(a)) * (2.0 * a / self.r_eff - 0.5 * beta / math.sqrt(a)),
                        a_from, a_to, epsabs=0.0, epsrel=1e-12)
        return value

    @property
    def separation_work(self) -> float:
        """Work of separation [J]: what pulling a contact from first touch (delta = 0) to delta_c takes."""
        return self.work(self.touch_radius, self.separation_radius)

    def sticking_velocity(self, m_eff: float) -> float:
        """Approach speed [m/s] below which an elastic sphere of reduced mass m_eff [kg] sticks: the
        kinetic energy it keeps at delta = 0 on the way out, 1/2 m v^2, must exceed the work of separation."""
        return math.sqrt(2.0 * self.separation_work / m_eff)
