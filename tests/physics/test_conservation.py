"""Conservation laws and symmetry of a binary collision."""

import math

import numpy as np
import pytest

from graindem import Particles, Recorder, Simulation, contact_model


def _pair(dimension=3, e=0.9, masses=(1.0, 1.0), radii=(0.0025, 0.0025), v=(1.0, -1.0)):
    r1, r2 = radii
    p = Particles.create([[-r1 - 1e-4, 0, 0], [r2 + 1e-4, 0, 0]], [r1, r2],
                         velocity=[[v[0], 0, 0], [v[1], 0, 0]], mass=[m * 1.6e-4 for m in masses])
    return Simulation(p, None, contact_model("linear", k_n=3e5, restitution=e), dt="auto", dimension=dimension)


def test_momentum_conserved_to_round_off():
    sim = _pair(masses=(1.0, 3.7), radii=(0.0025, 0.004), v=(1.3, -0.6))
    p0 = sim.particles.momentum()
    rec = Recorder()
    sim.run(600, [rec])
    assert sim.contact_types and rec.contacts  # the run went through the collision
    assert any(len(c["i"]) for c in rec.contacts)
    momentum = (sim.particles.mass[None, :, None] * rec.velocity).sum(axis=1)
    scale = np.abs(sim.particles.mass * sim.particles.velocity[:, 0]).sum()
    assert np.abs(momentum - p0).max() <= 1e-14 * scale


def test_set_up_a_is_symmetric_to_round_off():
    sim = _pair()
    rec = Recorder()
    sim.run(400, [rec])
    assert np.array_equal(rec.position[:, 0, 0], -rec.position[:, 1, 0])
    assert np.array_equal(rec.velocity[:, 0, 0], -rec.velocity[:, 1, 0])


def test_head_on_identical_in_2d_and_3d():
    runs = []
    for dimension in (2, 3):
        sim = _pair(dimension=dimension)
        rec = Recorder()
        sim.run(400, [rec])
        runs.append(rec)
    assert np.array_equal(runs[0].position, runs[1].position)
    assert np.array_equal(runs[0].velocity, runs[1].velocity)


@pytest.mark.parametrize("kind", ["equal", "wall"])
def test_elastic_collision_conserves_energy_at_second_order(make_collision, kind):
    """Without damping (e = 1) the kinetic energy after the collision equals that before, to the
    integrator's order: the error is within (omega0 dt)^2 and falls at least 4-fold when dt halves."""
    col = make_collision(kind, 1.0)
    impact = col.impact()
    errors = []
    for n in (50, 100):
        dt = impact.contact_time / n
        r = col.simulate(dt, 5.3 * col.approach_speed * dt)
        ke0 = 0.5 * sum(m * v * v for m, v in zip(col.mass, col.velocity, strict=True) if math.isfinite(m))
        ke1 = r.simulation.particles.kinetic_energy()
        errors.append(abs(ke1 / ke0 - 1.0))
    assert errors[0] < (math.pi / 50) ** 2
    assert errors[0] / errors[1] > 3.5


def test_ledger_books_the_collision_loss_as_normal_damping(make_collision):
    """A head-on collision with e = 0.5 loses (1 - e^2) of the kinetic energy, all in the normal dashpot;
    the ledger's error is the integrator's, O(dt^2)."""
    col = make_collision("equal", 0.5)
    dt = col.impact().contact_time / 200
    r = col.simulate(dt, 5.3 * col.approach_speed * dt)
    sim = r.simulation
    ke0 = 0.5 * sum(m * v * v for m, v in zip(col.mass, col.velocity, strict=True))
    ledger = sim.energy_ledger()
    assert ledger["dissipated_normal_damping"] == pytest.approx((1 - 0.5**2) * ke0, rel=(math.pi / 200) ** 2)
    assert ledger["total"] == pytest.approx(ke0, rel=(math.pi / 200) ** 2)
    assert ledger["dissipated_friction"] == 0.0 and ledger["elastic"] == 0.0


@pytest.mark.parametrize("fixed_first", [True, False])
def test_ledger_books_the_work_of_a_driven_particle(fixed_first):
    # a fixed sphere moving at 0.2 m/s and turning at 40 rad/s strikes a free sphere at rest off-centre, with
    # friction and rolling resistance: all the energy the free sphere leaves with (and what the contact
    # dissipated) is the driven sphere's work, booked as wall_work; the fixed sphere may come first or second
    r = 0.0025
    driven = ([-2 * r - 1e-4, 0.8 * r, 0], [0.2, 0, 0], [0, 0, 40.0])
    struck = ([0, 0, 0], [0, 0, 0], [0, 0, 0])
    order = (driven, struck) if fixed_first else (struck, driven)
    p = Particles.create([o[0] for o in order], r, velocity=[o[1] for o in order], omega=[o[2] for o in order],
                         density=2500.0, fixed=[fixed_first, not fixed_first])
    law = contact_model("linear", k_n=3e3, restitution=0.5, k_t=1e3, mu=0.3, mu_roll=0.05)
    sim = Simulation(p, None, law, dt="auto")
    start = sim.energy_ledger()["total"]
    free = 1 if fixed_first else 0
    while sim.time < 0.05:
        sim.run(100)
    ledger = sim.energy_ledger()
    v, w = p.velocity[free], p.omega[free]
    gained = 0.5 * p.mass[free] * v @ v + 0.5 * p.inertia[free] * w @ w
    assert gained > 1e-6 and ledger["wall_work"] > gained  # the struck sphere flew off; the contact dissipated
    # second order in dt: at t_c/50 the ledger closes to about 1e-4 of the work
    assert abs(ledger["total"] - start) <= 1e-3 * ledger["wall_work"]
