"""Adhesion: the kernels against closed forms, the energy ledger with cohesive contacts, and bad input.
The single-contact benchmarks (rest overlap, pull-off, sticking velocity) are graindem verify T14 and T15."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from graindem import analytic
from graindem._kernels.adhesion import (
    cohesion_energy,
    cohesion_force,
    contact_radius2,
    jkr_contact_radius,
    jkr_energy,
    jkr_force,
    jkr_separation_overlap,
    jkr_separation_work,
)
from graindem.errors import InputError
from graindem.scenario import parse_scenario


def _intersection_area(d, r_i, r_j):
    """Area of the circle in which two spheres with centres d apart intersect [m^2] (the radius of that
    circle as MathWorld's "Sphere-Sphere Intersection" gives it, which LIGGGHTS' cohesion sjkr uses)."""
    return math.pi / 4.0 * (-d + r_i - r_j) * (-d - r_i + r_j) * (-d + r_i + r_j) * (d + r_i + r_j) / d**2


@pytest.mark.parametrize("r_i, r_j", [(1e-3, 1e-3), (1e-3, 3e-4), (2e-3, 5e-3)])
@pytest.mark.parametrize("fraction", [1e-4, 1e-2, 0.2])
def test_contact_radius_is_the_circle_in_which_the_spheres_intersect(r_i, r_j, fraction):
    h = fraction * min(r_i, r_j)
    assert math.pi * contact_radius2(h, r_i, r_j) == pytest.approx(_intersection_area(r_i + r_j - h, r_i, r_j),
                                                                    rel=1e-12 / fraction)
    # a plane is the limit of a very large sphere
    assert contact_radius2(h, r_i, 0.0) == pytest.approx(contact_radius2(h, r_i, 1e6 * r_i), rel=1e-6)
    assert contact_radius2(-h, r_i, r_j) == 0.0


@pytest.mark.parametrize("r_j", [0.0, 1e-3, 3e-4])
def test_cohesion_energy_is_the_integral_of_its_force(r_j):
    c, r_i = 2e4, 1e-3
    for h in (1e-8, 1e-5, 2e-4):
        integral, _ = quad(lambda x: cohesion_force(x, r_i, r_j, c), 0.0, h, epsabs=0.0, epsrel=1e-13)
        assert cohesion_energy(h, r_i, r_j, c) == pytest.approx(integral, rel=1e-9)


def test_jkr_kernels_match_the_closed_forms():
    e_star, r, w = 1.1e8, 1e-3, 0.1
    jkr = analytic.JkrContact(e_star, r, w)
    f_c = jkr.pull_off_force
    assert jkr_separation_overlap(r, e_star, w) == pytest.approx(jkr.separation_overlap, rel=1e-14)
    # the Newton solve inverts delta(a) on the whole stable branch
    for a in np.linspace(1.0001 * jkr.separation_radius, 10 * jkr.touch_radius, 50):
        assert jkr_contact_radius(float(jkr.overlap(a)), r, e_star, w) == pytest.approx(a, rel=1e-9)
    a0 = jkr_contact_radius(0.0, r, e_star, w)
    assert a0 == pytest.approx(jkr.touch_radius, rel=1e-12)
    assert jkr_force(a0, r, e_star, w) == pytest.approx(-8.0 / 9.0 * f_c, rel=1e-12)
    a_c = jkr_contact_radius(jkr.separation_overlap, r, e_star, w)
    assert jkr_force(a_c, r, e_star, w) == pytest.approx(-5.0 / 9.0 * f_c, rel=1e-9)
    # the largest tension on the branch is the pull-off force
    a = np.linspace(jkr.separation_radius, jkr.touch_radius, 2001)
    assert min(jkr_force(x, r, e_star, w) for x in a) == pytest.approx(-f_c, rel=1e-6)
    # the potential against the quadrature of F d(delta)
    for a in (0.5 * jkr.touch_radius, 3 * jkr.touch_radius):
        assert jkr_energy(a, r, e_star, w) == pytest.approx(jkr.work(jkr.touch_radius, a), rel=1e-9)
    assert jkr_separation_work(r, e_star, w) == pytest.approx(jkr.separation_work, rel=1e-9)
    assert jkr.separation_work > 0.0


def _oblique_jkr(speed: float, restitution: float, mu: float) -> dict:
    """Ledger closure of a JKR impact at 30 degrees (soft spheres on a rigid plane): adhesion formed, and
    broken if the sphere leaves."""
    r, angle = 1e-3, math.radians(30.0)
    data = {
        "simulation": {"dt": "auto", "duration": 4e-4, "skin": 2e-4},
        "contact": {"model": "hertz_mindlin", "restitution": restitution, "mu": mu, "work_of_adhesion": 0.1},
        "material": [{"name": "soft", "youngs_modulus": 1e8, "poisson_ratio": 0.3, "density": 1000.0},
                     {"name": "table", "rigid": True}],
        "particle": [{"position": [0.0, 0.0, r + 1e-7], "radius": r, "material": "soft",
                      "velocity": [speed * math.sin(angle), 0.0, -speed * math.cos(angle)]}],
        "wall": [{"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "material": "table"}],
    }
    return data


def test_jkr_energy_ledger_closes_at_second_order_while_the_contact_holds(ledger_closure):
    """Damped and frictional: the sphere sticks (the adhesion then holds more than the spring)."""
    coarse, ledger = ledger_closure(_oblique_jkr(0.01, 0.5, 0.3), 50)
    fine, _ = ledger_closure(_oblique_jkr(0.01, 0.5, 0.3), 100)
    assert ledger["elastic"] < 0.0 and ledger["dissipated_adhesion"] == 0.0
    # (the friction channel also books what Mindlin's k_t(a) creates or destroys at fixed displacement, so
    # for a contact that sticks and rocks it may end slightly negative)
    assert ledger["dissipated_normal_damping"] > 0.0 and ledger["dissipated_friction"] != 0.0
    assert fine < 2e-4
    assert coarse / fine > 3.0  # 4 for second order, 2 for first


def test_jkr_energy_ledger_converges_when_the_contact_breaks(ledger_closure):
    """Elastic, leaving: at delta_c the JKR force has a square-root cusp (d delta / da = 0, so dF/d delta is
    unbounded), and the step in which the contact breaks is integrated to first order only."""
    coarse, ledger = ledger_closure(_oblique_jkr(0.01, 1.0, 0.0), 50)
    fine, _ = ledger_closure(_oblique_jkr(0.01, 1.0, 0.0), 100)
    assert ledger["dissipated_adhesion"] > 0.0 and ledger["elastic"] == 0.0
    assert fine < 3e-4
    assert coarse / fine > 1.8


def test_a_cohesive_bed_settles_with_a_closed_ledger():
    """Spheres with linear cohesion and friction fall into a box and settle, touching each other and the
    walls: the ledger, with adhesion's negative potential in the elastic energy, closes to the integrator's
    error."""
    from graindem.generate import random_fill

    r = 5e-4
    centres, radii = random_fill([0, 0, 0], [6e-3, 6e-3, 8e-3], np.random.default_rng(1).uniform(0.8, 1.2, 120) * 2 * r,
                                 3, seed=1)
    walls = [{"point": [0, 0, 0], "normal": n} for n in ([0, 0, 1], [1, 0, 0], [0, 1, 0])] + [
        {"point": [6e-3, 6e-3, 0], "normal": n} for n in ([-1, 0, 0], [0, -1, 0])]
    k_n = 50.0
    data = {
        "simulation": {"dt": "auto", "duration": 0.1, "gravity": [0, 0, -9.81]},
        "contact": {"model": "linear", "k_n": k_n, "restitution": 0.5, "k_t": 2 / 7 * k_n, "mu": 0.4,
                    "cohesion": 0.2 * k_n / (2 * math.pi * r)},
        "particle": [{"position": list(c), "radius": a, "density": 2500.0}
                     for c, a in zip(centres, radii, strict=True)],
        "wall": walls,
    }
    scenario = parse_scenario(data)
    sim = scenario.build()
    start = sim.energy_ledger()
    sim.run(scenario.steps(sim.dt))
    ledger = sim.energy_ledger()
    released = start["potential"] - ledger["potential"]
    assert released > 0.0 and len(sim.contacts()["i"]) > 2 * len(centres)
    assert abs(ledger["total"] - start["total"]) < 1e-3 * released


def _adhesive(contact, **simulation):
    return {
        "simulation": {"duration": 1e-3, **simulation},
        "contact": contact,
        "material": [{"name": "soft", "youngs_modulus": 1e8, "poisson_ratio": 0.3, "density": 1000.0}],
        "particle": [{"position": [0, 0, 0], "radius": 1e-3, "material": "soft"},
                     {"position": [0, 0, 3e-3], "radius": 1e-3, "material": "soft", "velocity": [0, 0, -0.1]}],
    }


@pytest.mark.parametrize("contact, simulation, key", [
    ({"model": "linear", "k_n": 100.0, "restitution": 0.5, "cohesion": 10.0, "no_tension": True}, {},
     "contact.cohesion"),
    ({"model": "hertz_mindlin", "restitution": 0.5, "work_of_adhesion": 0.1, "no_tension": True}, {},
     "contact.work_of_adhesion"),
    ({"model": "linear", "k_n": 100.0, "restitution": 0.5, "work_of_adhesion": 0.1}, {}, "contact.work_of_adhesion"),
    ({"model": "hertz_mindlin", "restitution": 0.5, "work_of_adhesion": 0.1, "cohesion": 10.0}, {}, "contact.cohesion"),
    ({"model": "hertz_mindlin", "restitution": 0.5, "work_of_adhesion": 1e3}, {"skin": 1e-6}, "simulation.skin"),
])
def test_bad_adhesion_input_names_the_key(contact, simulation, key):
    with pytest.raises(InputError) as err:
        parse_scenario(_adhesive(contact, **simulation)).build()
    assert err.value.key == key
