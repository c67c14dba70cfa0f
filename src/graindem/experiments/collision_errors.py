"""The measured errors of one collision against the number of steps per contact: the data behind
``dt = { accuracy = ... }`` (:mod:`graindem.accuracy`).

A head-on collision of two equal spheres without gravity is run through the public API
(:class:`graindem.experiments.collision.Collision`) at N = t_c / dt steps per contact, with the first touch
at a series of offsets inside a step (the offset is what a gas or a pile draws at random), in graindem's
scheme (first touch and separation inside a step, second order) and in the peers' scheme (contacts switched
at whole steps: ``correct_contact_timing = false``, first order). Per (law, restitution, N) the table keeps
the worst and the mean over the offsets of the relative errors in

* the restitution e (separation speed over approach speed), and
* the contact time, measured as what an observer of the free flights sees: the time between the moment the
  incoming straight-line flights reach h = 0 and the moment the outgoing ones left it (the final positions
  and velocities extrapolated back). This is the delay of the outgoing trajectory, which is what a
  collision changes in a gas; it has no sampling error of its own.

Both errors scale with the steps per contact alone for these laws: the linear spring-dashpot is linear,
and Hertz with Tsuji's damping is self-similar (its e does not depend on the impact speed and its contact
time scales as v^(-1/5), so in units of t_c the collision is the same at every speed). The impact speed and
the masses therefore do not enter the table. ``python benchmarks/collision_errors.py`` rewrites it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..accuracy import QUANTITIES, error_model
from ..contact import ContactModel, contact_model
from ..materials import Material
from .collision import Collision

__all__ = ["LAWS", "N_GRID", "OFFSETS", "RESTITUTIONS", "PROMISE_OFFSETS", "collision_for", "error_table", "measure",
           "Outcome", "outcome", "promise"]

LAWS = ("linear", "hertz_mindlin")
RESTITUTIONS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99)
N_GRID = (4, 5, 6, 7, 8, 10, 12, 14, 17, 20, 24, 28, 34, 40, 48, 57, 68, 80, 100, 120, 150, 200, 250, 300)
OFFSETS = tuple(k / 16 for k in range(16))
"""First touch at these fractions of a step after a step's start."""

DENSITY = 2500.0  # [kg/m^3]
GLASS = Material("glass", density=DENSITY, youngs_modulus=63e9, poisson_ratio=0.24)
RADIUS = 1e-3  # [m]
SPEED = 1.0  # approach speed [m/s]


def contact_for(law: str, restitution: float, *, mu: float = 0.0) -> ContactModel:
    """The contact model of the table's collisions: glass spheres (linear: k_n = 1e5 N/m, k_t = 2/7 k_n)."""
    if law == "linear":
        return contact_model("linear", k_n=1e5, k_t=1e5 * 2.0 / 7.0, restitution=restitution, mu=mu)
    return contact_model("hertz_mindlin", materials=(GLASS,), restitution=restitution, mu=mu)


def collision_for(law: str, restitution: float, *, speed: float = SPEED, wall: bool = False, angle: float = 0.0,
                  mu: float = 0.0) -> Collision:
    """The collision of two glass spheres of radius 1 mm (or one and a plane wall) approaching at ``speed``
    [m/s] along the line of centres, head-on, or oblique at ``angle`` [deg] from it with friction ``mu``."""
    mass = DENSITY * 4.0 / 3.0 * math.pi * RADIUS**3
    velocity = (-speed, 0.0) if wall else (0.5 * speed, -0.5 * speed)
    return Collision(contact_for(law, restitution, mu=mu), (RADIUS, RADIUS), (mass, mass), velocity, wall=wall,
                     tangential=speed * math.tan(math.radians(angle)))


def _crossing(d: np.ndarray, w: np.ndarray, reach: float, later: bool) -> float:
    """The time [s] from now at which the free relative motion d + w t [m, m/s] is ``reach`` [m] long: the
    first such time ahead (``later``) or the last one behind."""
    a, b, c = w @ w, 2.0 * (d @ w), d @ d - reach * reach
    root = math.sqrt(max(b * b - 4.0 * a * c, 0.0))
    return (-b - root) / (2.0 * a) if later else (-b + root) / (2.0 * a)


class Outcome(NamedTuple):
    """What a collision run measured (:func:`outcome`)."""

    restitution: float  # [-]
    contact_time: float  # [s]
    dissipated: float  # kinetic energy lost, translational and rotational [J]


def outcome(collision: Collision, n: float, offset: float, *, correct_timing: bool = True) -> Outcome:
    """The restitution, contact time [s] and kinetic energy lost [J] of ``collision`` run at dt = t_c / n, the
    first touch ``offset`` of a step after a step's start along the line of approach. The first two from the
    free flights (module docstring): the touch where the incoming straight flights bring the surfaces
    together, the separation where the outgoing ones, extrapolated back, had them apart, and the restitution
    the separation speed along the line of centres there over the approach speed along it at touch (the line
    turns during an oblique impact of two spheres)."""
    impact = collision.impact()
    dt = impact.contact_time / n
    v = collision.approach_speed
    gap = (3.0 + offset) * v * dt
    r = collision.simulate(dt, gap, correct_contact_timing=correct_timing, dimension=2,
                           duration=gap / v + 1.2 * impact.contact_time + 3.0 * dt)
    sim = r.simulation
    x, vel = sim.particles.position, sim.particles.velocity
    r1, r2 = collision.radius
    m = collision.mass if not collision.wall else collision.mass[:1]
    u = [(collision.velocity[0], collision.tangential), (collision.velocity[1], 0.0)][:len(m)]
    before = sum(0.5 * mk * (ux * ux + uy * uy) for mk, (ux, uy) in zip(m, u, strict=True))
    dissipated = before - sim.particles.kinetic_energy() - sim.particles.rotational_energy()
    if collision.wall:  # the plane x = 0: only x matters
        separation = sim.time - (x[0, 0] - r1) / vel[0, 0]
        return Outcome(vel[0, 0] / v, separation - gap / v, dissipated)
    reach = r1 + r2
    d0 = np.array([reach + gap, collision.tangential * gap / v])  # sphere 2 from sphere 1 at the start
    w0 = np.array([collision.velocity[1] - collision.velocity[0], -collision.tangential])
    touch = _crossing(d0, w0, reach, later=True)
    approach = -(w0 @ (d0 + w0 * touch)) / reach
    d, w = x[1, :2] - x[0, :2], vel[1, :2] - vel[0, :2]
    back = _crossing(d, w, reach, later=False)
    return Outcome((w @ (d + w * back)) / reach / approach, sim.time + back - touch, dissipated)


def measure(collision: Collision, n: float, offset: float, *, correct_timing: bool = True,
            reference: tuple[float, float] | None = None) -> tuple[float, float]:
    """Relative errors (restitution, contact time) of ``collision`` at dt = t_c / n with first touch ``offset``
    of a step after a step's start (:func:`outcome`), against ``reference`` (default: the closed-form impact)."""
    if reference is None:
        impact = collision.impact()
        reference = (impact.restitution, impact.contact_time)
    e, t_c, _ = outcome(collision, n, offset, correct_timing=correct_timing)
    return e / reference[0] - 1.0, t_c / reference[1] - 1.0


def error_table(laws=LAWS, restitutions=RESTITUTIONS, ns=N_GRID, offsets=OFFSETS) -> dict:
    """The errors of both schemes: ``table[scheme][law][quantity][stat]`` a (len(restitutions), len(ns))
    list of relative errors, stat "worst" (largest |error| over the offsets) or "mean" (|mean error| over
    the offsets, what remains on average over many collisions), each the larger of a pair of spheres and a
    sphere against a plane wall (the same scheme; they differ by up to a few tens of per cent)."""
    table: dict = {"restitution": list(restitutions), "N": list(ns), "offsets": list(offsets),
                   "schemes": {}}
    for scheme, timing in (("graindem", True), ("first_order", False)):
        per_law: dict = {}
        for law in laws:
            out: dict[str, dict[str, list]] = {q: {"worst": [], "mean": []} for q in QUANTITIES}
            for e in restitutions:
                collisions = (collision_for(law, e), collision_for(law, e, wall=True))
                rows: dict[str, dict[str, list[float]]] = {q: {"worst": [], "mean": []} for q in out}
                for n in ns:
                    # (pair or wall, offset, quantity)
                    errs = np.array([[measure(c, n, off, correct_timing=timing) for off in offsets]
                                     for c in collisions])
                    for k, q in enumerate(out):
                        rows[q]["worst"].append(float(np.abs(errs[:, :, k]).max()))
                        rows[q]["mean"].append(float(np.abs(errs[:, :, k].mean(axis=1)).max()))
                for q in out:
                    for stat in ("worst", "mean"):
                        out[q][stat].append(rows[q][stat])
            per_law[law] = out
        table["schemes"][scheme] = per_law
    return table


REFERENCE_N = 5000
"""Steps per contact of the converged run that an oblique impact of two spheres is measured against."""
PROMISE_OFFSETS = tuple((k + 0.3) / 24 for k in range(24))
"""The offsets of the check of the promise: none of them is one of the table's."""


def promise(law: str, restitution: float, target: float, *, speed: float = SPEED, wall: bool = False,
            angle: float = 0.0, mu: float = 0.0, offsets=PROMISE_OFFSETS) -> dict:
    """Whether ``dt = { accuracy = target }`` keeps its promise on one collision: the steps per contact N that
    :mod:`graindem.accuracy` picks for it, and the measured worst relative errors in restitution and contact
    time over ``offsets`` at N and at N / 1.5 (a step 1.5 times larger: it should miss the target, which shows
    that the pick is within a factor 1.5 of the largest step that meets it)."""
    collision = collision_for(law, restitution, speed=speed, wall=wall, angle=angle, mu=mu)
    n = error_model().steps_for(law, collision.impact().restitution, target)
    # an oblique impact of two spheres has no closed form (the line of centres turns): a converged run instead
    # (second-order errors ~1e-8 at N = 5000)
    reference = outcome(collision, REFERENCE_N, 0.0)[:2] if angle and not wall else None

    def worst(steps: float) -> tuple[float, float]:
        errs = np.abs(np.array([measure(collision, steps, off, reference=reference) for off in offsets]))
        return float(errs[:, 0].max()), float(errs[:, 1].max())

    e_at, t_at = worst(n)
    e_big, t_big = worst(n / 1.5)
    return {"law": law, "restitution": restitution, "target": target, "speed": speed, "wall": wall,
            "angle": angle, "mu": mu, "N": n, "restitution_error": e_at, "contact_time_error": t_at,
            "kept": max(e_at, t_at) <= target, "restitution_error_at_1.5dt": e_big,
            "contact_time_error_at_1.5dt": t_big, "tight": max(e_big, t_big) > target}
