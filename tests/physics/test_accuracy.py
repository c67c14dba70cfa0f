"""dt = { accuracy = ... }: the error table matches the code, the picked step keeps its promise on collisions
that the table was not measured on, and the stability cap holds a dense packing (graindem.accuracy,
graindem.timestep)."""

import json
import logging
import math
from importlib import resources

import numpy as np
import pytest

from graindem.accuracy import error_model
from graindem.contact import contact_model
from graindem.errors import GraindemError, InputError
from graindem.experiments.collision_errors import OFFSETS, collision_for, measure, promise
from graindem.particles import Particles
from graindem.simulation import Simulation
from graindem.timestep import stability_limit
from graindem.walls import Walls


@pytest.fixture(autouse=True)
def _quiet():
    logging.disable(logging.WARNING)  # the large steps of these runs warn that they are large
    yield
    logging.disable(logging.NOTSET)


@pytest.mark.parametrize(("law", "e", "n"), [("linear", 0.7, 20), ("hertz_mindlin", 0.9, 40)])
def test_table_matches_the_code(law, e, n):
    """Entries of the packaged table measured again: a change of the scheme that moves them needs the table
    rewritten (python benchmarks/collision_errors.py)."""
    table = json.loads(resources.files("graindem").joinpath("data/collision_errors.json").read_text())
    row, col = table["restitution"].index(e), table["N"].index(n)
    errs = np.array([[measure(c, n, off) for off in OFFSETS] for c in (collision_for(law, e),
                                                                       collision_for(law, e, wall=True))])
    for k, q in enumerate(("restitution", "contact_time")):
        assert np.abs(errs[:, :, k]).max() == pytest.approx(table["schemes"]["graindem"][law][q]["worst"][row][col],
                                                            rel=1e-6)


@pytest.mark.parametrize(("law", "e", "target", "kwargs"), [
    ("linear", 0.5, 1e-3, {}),
    ("linear", 0.9, 1e-4, {"wall": True, "angle": 45.0, "mu": 0.3}),
    ("hertz_mindlin", 0.7, 1e-2, {"speed": 10.0}),
    ("hertz_mindlin", 0.9, 1e-3, {"angle": 30.0, "mu": 0.5}),
])
def test_the_picked_step_keeps_its_promise(law, e, target, kwargs):
    """Measured over first-touch offsets that are not the table's, on pairs and walls, head-on and oblique with
    friction, at another impact speed: the worst errors in restitution and contact time are at most the target,
    and a step 1.5 times larger misses it (the pick is within a factor 1.5 of the largest that meets it)."""
    offsets = tuple((k + 0.3) / 8 for k in range(8))
    row = promise(law, e, target, offsets=offsets, **kwargs)
    assert row["kept"], row
    assert row["tight"], row


def test_second_order_for_both_laws():
    """The table's worst-case restitution and contact-time errors of graindem's scheme fall at order 2 at large
    N for the linear law and for Hertz-Tsuji, and at order 1 in the peers' scheme."""
    model = error_model()
    for law in model.laws:
        for e in (0.5, 0.9):
            for q in ("restitution", "contact_time"):
                assert model.order(law, e, q) == pytest.approx(2.0, abs=0.3), (law, e, q)
            assert model.order(law, e, "restitution", "first_order") == pytest.approx(1.0, abs=0.3), (law, e)


def _pair_run(dt, **contact):
    particles = Particles.create([[0.0, 0.0, 0.0], [3e-3, 0.0, 0.0]], 1e-3, velocity=[[1.0, 0, 0], [-1.0, 0, 0]],
                                 density=2500.0)
    walls = Walls.create([[-5e-3, 0.0, 0.0]], [[1.0, 0.0, 0.0]])
    return Simulation(particles, walls, contact_model("linear", **contact), dt=dt)


def test_accuracy_dt_is_the_largest_over_contact_types():
    sim = _pair_run({"accuracy": 1e-3}, k_n=1e5, restitution=0.7)
    model = error_model()
    assert sim.accuracy is not None and len(sim.contact_types) == 2
    picks = [t.contact_time / model.steps_for(t.law, t.restitution, 1e-3) for t in sim.contact_types]
    assert sim.dt == pytest.approx(min(picks), rel=1e-12)
    assert sim.dt <= sim.accuracy.stability
    assert sim.summary()["dt_accuracy"]["target"] == 1e-3


@pytest.mark.parametrize(("dt", "fix"), [
    ({"accuracy": 0.5}, "between 1e-8 and 0.1"),
    ({"acuracy": 1e-3}, "takes one key, accuracy"),
    ({"accuracy": "high"}, "between 1e-8 and 0.1"),
])
def test_bad_accuracy_names_the_key(dt, fix):
    with pytest.raises(InputError, match=fix) as info:
        _pair_run(dt, k_n=1e5, restitution=0.7)
    assert info.value.key.startswith("simulation.dt") or info.value.key.startswith("dt")


def test_untabled_law_is_refused_with_the_fix():
    particles = Particles.create([[0.0, 0.0, 0.0], [3e-3, 0.0, 0.0]], 1e-3, density=2500.0)
    contact = contact_model("luding", k_loading=1e5, k_unloading=2e5, restitution=0.7)
    with pytest.raises(InputError, match="give dt in seconds or 'auto'"):
        Simulation(particles, None, contact, dt={"accuracy": 1e-3})


def _fcc(cells: int, diameter: float, squeeze: float):
    """Centres of a face-centred cubic crystal of ``cells``^3 cubic cells whose neighbours overlap by ``squeeze``
    of a diameter, and the side of its periodic box [m]: twelve contacts a sphere, the most there can be."""
    a = math.sqrt(2.0) * diameter * (1.0 - squeeze)
    base = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cell = np.array([[i, j, k] for i in range(cells) for j in range(cells) for k in range(cells)])
    return ((cell[:, None, :] + base[None, :, :]).reshape(-1, 3) + 0.25) * a, cells * a


@pytest.mark.parametrize(("factor", "stable"), [(1.0, True), (2.0, False)])
def test_stability_limit_of_a_dense_packing(factor, stable):
    """A compressed frictional FCC crystal (coordination 12, the estimate's own) with random velocities stays
    stable at the stability limit and is stopped by the guards at twice it."""
    r = 1e-3
    centres, side = _fcc(4, 2.0 * r, 1e-3)
    contact = contact_model("linear", k_n=1e5, k_t=1e5 * 2.0 / 7.0, restitution=0.9, mu=0.5)

    def crystal(dt):
        velocity = np.random.default_rng(3).normal(0.0, 1e-3, centres.shape)
        return Simulation(Particles.create(centres, r, velocity=velocity, density=2500.0), None, contact, dt=dt,
                          periodic=[(0.0, side)] * 3, allow_large_dt=True)

    limit = stability_limit(crystal("auto").contact_types, 3)
    sim = crystal(factor * limit)
    start = sim.particles.kinetic_energy()
    if stable:
        sim.run(2000)
        assert sim.particles.kinetic_energy() < start
    else:
        with pytest.raises(GraindemError):
            sim.run(2000)


def _deflection(contact, impact_parameter, dt, offset, timing=True):
    """Relative y-velocity [m/s] that two spheres of radius 1 mm approaching along x at 1 m/s with
    ``impact_parameter`` [m] gain from their collision, first touch ``offset`` of a step after a step."""
    r, speed = 1e-3, 1.0
    touch = math.sqrt((2.0 * r) ** 2 - impact_parameter**2)  # x-separation of the centres at touch
    gap = (3.0 + offset) * speed * dt
    particles = Particles.create([[0.0, 0.0, 0.0], [touch + gap, impact_parameter, 0.0]], r,
                                 velocity=[[0.5 * speed, 0, 0], [-0.5 * speed, 0, 0]], density=2500.0)
    sim = Simulation(particles, None, contact, dt=dt, dimension=2, correct_contact_timing=timing,
                     allow_large_dt=True)
    sim.run(int((gap + 2.0 * touch) / speed / dt + 2.5 * sim.contact_types[0].contact_time / dt) + 5)
    return float(sim.particles.velocity[1, 1] - sim.particles.velocity[0, 1])


def test_no_grazing_collision_is_lost_at_the_largest_picked_step():
    """Collisions shorter than a step: at the step that accuracy = 1e-2 picks (about t_c/8), impacts from
    head-on to grazing deflect the spheres as a converged run does within 3 %, and a contact whose free-flight
    overlap lasts a small fraction of a step (impact parameter 1 - 1e-9 of the contact distance) is still
    applied, not dropped: its deflection is off by at most 2e-5 of the approach speed (the peers' scheme,
    which switches contacts at whole steps, drops it at most offsets)."""
    contact = contact_model("linear", k_n=1e5, restitution=0.7)
    dt = _pair_run({"accuracy": 1e-2}, k_n=1e5, restitution=0.7).dt
    offsets = [k / 6 for k in range(6)]
    for fraction in (0.5, 0.99, 0.9999):
        b = fraction * 2e-3
        reference = _deflection(contact, b, dt / 40.0, 0.0)
        for off in offsets:
            assert _deflection(contact, b, dt, off) == pytest.approx(reference, rel=0.03), (fraction, off)
    b = (1.0 - 1e-9) * 2e-3
    grazing = [_deflection(contact, b, dt, off) for off in offsets]
    assert all(d > 0.0 for d in grazing)
    assert max(grazing) < 2e-5
    assert sum(_deflection(contact, b, dt, off, timing=False) == 0.0 for off in offsets) >= 3
