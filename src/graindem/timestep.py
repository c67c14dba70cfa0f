"""The time step: the derived constants of the shortest contact of each kind, dt = "auto", the checks of a
given dt against them, and the sentence that relates an unstable run's dt to them."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from . import analytic
from .contact import ContactModel
from .errors import InputError
from .particles import Particles
from .walls import Walls

__all__ = ["ContactType", "auto_time_step", "check_time_step", "contact_kinds", "contact_types",
           "expected_impact_speed", "time_step_diagnosis"]

DT_AUTO_DIVISOR = 50.0
"""dt = "auto" gives t_c / 50 of the shortest contact."""
DT_WARN_DIVISOR = 10.0
"""A warning is logged when dt > t_c / 10."""
DT_REFUSE_DIVISOR = 3.0
"""dt > t_c / 3 is refused unless ``allow_large_dt``."""


@dataclass(frozen=True)
class ContactType:
    """Derived constants of one kind of contact (the lightest of its kind), for summaries and dt."""

    kind: str  # "particle-particle" or "particle-wall"
    m_eff: float  # reduced mass [kg]
    r_eff: float  # effective radius [m]
    contact_time: float  # [s] at impact_speed; inf when the contact never ends (over-damped with tension)
    restitution: float  # [-]
    elastic_contact_time: float  # the same contact without damping [s]
    impact_speed: float  # [m/s] the speed it was evaluated at (the linear law does not depend on it)
    rayleigh_time: float  # [s] Rayleigh time of the particle (Hertz-Mindlin), nan for the linear law

    @property
    def time_scale(self) -> float:
        """The time dt = 'auto' divides by 50: the contact time (the undamped one where the contact never
        ends), and for Hertz-Mindlin at most 10 Rayleigh times, so that dt <= 0.2 T_R."""
        t = self.contact_time if math.isfinite(self.contact_time) else self.elastic_contact_time
        if math.isfinite(self.rayleigh_time):
            t = min(t, 10.0 * self.rayleigh_time)
        return t

    def as_dict(self) -> dict[str, float | str]:
        return {
            "kind": self.kind,
            "m_eff": self.m_eff,
            "r_eff": self.r_eff,
            "contact_time": self.contact_time,
            "restitution": self.restitution,
            "impact_speed": self.impact_speed,
            "rayleigh_time": self.rayleigh_time,
        }


def _lightest(particles: Particles) -> list[int]:
    free = np.flatnonzero(~particles.fixed)
    return [int(i) for i in free[np.argsort(particles.mass[free], kind="stable")[:2]]]


def contact_kinds(particles: Particles, walls: Walls) -> list[tuple[str, float]]:
    """The lightest contact of each kind that can occur, as (kind, reduced mass [kg]): between the two
    lightest free particles (or a free and a fixed one), and between the lightest free particle and a
    wall. The lightest contact is the shortest one."""
    return [(kind, m_eff) for kind, m_eff, *_ in _contact_kinds(particles, walls)]


def _contact_kinds(particles: Particles, walls: Walls) -> list[tuple[str, float, float, int, int]]:
    """(kind, m_eff, r_eff, material a, material b) of the lightest contact of each kind."""
    light = _lightest(particles)
    m, r, mat = particles.mass, particles.radius, particles.material
    kinds: list[tuple[str, float, float, int, int]] = []
    if len(light) == 2:
        i, j = light
        kinds.append(("particle-particle", analytic.reduced_mass(m[i], m[j]), r[i] * r[j] / (r[i] + r[j]),
                      int(mat[i]), int(mat[j])))
    elif len(light) == 1 and particles.fixed.any():
        i = light[0]
        j = int(np.flatnonzero(particles.fixed)[0])
        kinds.append(("particle-particle", float(m[i]), r[i] * r[j] / (r[i] + r[j]), int(mat[i]), int(mat[j])))
    if light:
        i = light[0]
        for k in sorted(set(walls.material.tolist())):
            kinds.append(("particle-wall", float(m[i]), float(r[i]), int(mat[i]), int(k)))
    return kinds


def expected_impact_speed(particles: Particles, gravity: NDArray[np.float64]) -> float:
    """The largest impact speed to expect [m/s]: twice the fastest particle (a head-on collision) or the
    speed of a fall through the extent of the particles along gravity, at least 1 mm/s."""
    v = 2.0 * float(np.sqrt((particles.velocity**2).sum(axis=1)).max(initial=0.0))
    g = float(np.linalg.norm(gravity))
    if g > 0.0 and len(particles):
        along = particles.position @ (gravity / g)
        v = max(v, math.sqrt(2.0 * g * (float(along.max() - along.min()) + 2.0 * float(particles.radius.max()))))
    return max(v, 1e-3)


def contact_types(particles: Particles, walls: Walls, contact: ContactModel,
                  impact_speed: float = 1.0) -> list[ContactType]:
    """Derived constants of the lightest contact of each kind; of the particle-wall kinds (one per wall
    material) only the shortest is kept."""
    out: dict[str, ContactType] = {}
    for kind, m_eff, r_eff, a, b in _contact_kinds(particles, walls):
        impact = contact.collision(m_eff, r_eff, impact_speed, a, b)
        elastic = contact.elastic_contact_time(m_eff, r_eff, impact_speed, a, b)
        i = _lightest(particles)[0]
        radius = float(particles.radius[i])
        rayleigh = contact.rayleigh_time(radius, float(particles.mass[i]) / (4.0 / 3.0 * math.pi * radius**3),
                                         int(particles.material[i]))
        t = ContactType(kind, m_eff, r_eff, impact.contact_time, impact.restitution, elastic, impact_speed,
                        rayleigh)
        if kind not in out or t.time_scale < out[kind].time_scale:
            out[kind] = t
    return list(out.values())


def auto_time_step(types: list[ContactType]) -> float:
    """t_c / 50 of the shortest contact [s]."""
    if not types:
        raise InputError("dt = 'auto' needs at least one possible contact; give dt in seconds", key="dt")
    return min(t.time_scale for t in types) / DT_AUTO_DIVISOR


def check_time_step(dt: float, types: list[ContactType], allow_large_dt: bool) -> str | None:
    """Refuse a dt [s] that is not a finite positive time, or above t_c / 3 of the shortest contact unless
    ``allow_large_dt``; returns the warning for a dt above t_c / 10, else None."""
    if not (math.isfinite(dt) and dt > 0.0):
        raise InputError(f"must be a finite number of seconds > 0 or 'auto', got {dt!r}", key="dt")
    if not types:
        return None
    shortest = min(types, key=lambda t: t.time_scale)
    t_c = shortest.time_scale
    ratio = t_c / dt
    if dt > t_c / DT_REFUSE_DIVISOR and not allow_large_dt:
        raise InputError(
            f"dt = {dt:.4g} s is t_c/{ratio:.3g} of the {shortest.kind} contact (t_c = {t_c:.4g} s); "
            f"above t_c/{DT_REFUSE_DIVISOR:g} the contact is resolved by too few steps to be stable. "
            f"Use dt <= {t_c / DT_WARN_DIVISOR:.4g} s (t_c/10), dt = 'auto' (t_c/50), or force it with "
            "allow_large_dt = true.",
            key="dt",
        )
    if dt > t_c / DT_WARN_DIVISOR:
        return (f"dt = {dt:.4g} s is t_c/{ratio:.3g} of the {shortest.kind} contact (t_c = {t_c:.4g} s): "
                "fewer than 10 steps per contact; restitution and contact time will be inaccurate")
    return None


def time_step_diagnosis(dt: float, types: list[ContactType]) -> str:
    """dt against the shortest contact, for the diagnoses of an unstable run."""
    if not types:
        return f"dt = {dt:.4g} s"
    shortest = min(types, key=lambda t: t.time_scale)
    return f"dt = {dt:.4g} s is t_c/{shortest.time_scale / dt:.3g} of the {shortest.kind} contact"
