"""Physics guards: the paper's parameters make the spheres pass through each other; graindem stops and
says why, unless the user opts in to study the artefact."""

import math

import numpy as np
import pytest

from graindem import NonFiniteStateError, Particles, Simulation, UnphysicalContactError, Walls, contact_model
from graindem.experiments.collision import Collision

PAPER = contact_model("linear", k_n=3e5, restitution=0.9)


def paper_collision(v=(1.0, -1.0)):
    return Collision(PAPER, (0.0025, 0.0025), (10.0, 10.0), v)


def test_paper_parameters_stop_with_a_diagnosis():
    col = paper_collision()
    with pytest.raises(UnphysicalContactError) as info:
        col.simulate(col.impact().contact_time / 50, 2.5e-4)
    msg = str(info.value)
    assert "particles 0 and 1" in msg
    assert "t = " in msg and "maximum overlap" in msg
    # the expected maximum overlap is named, and the stiffness that would fix it
    assert f"{col.impact().max_overlap:.4g} m" in msg
    assert "raise k_n to at least" in msg and "allow_unphysical" in msg


def test_allow_unphysical_logs_and_shows_the_pass_through():
    col = paper_collision()
    r = col.simulate(col.impact().contact_time / 50, 2.5e-4, allow_unphysical=True)
    warnings = r.simulation.warnings
    assert any("their centres have crossed" in w for w in warnings)
    assert r.restitution < 0.0  # they went through each other, as in the peer codes
    assert len(warnings) <= 3  # reported once per kind, not every step


def test_set_up_b_overlap_guard():
    col = paper_collision((1.0, 0.0))
    with pytest.raises(UnphysicalContactError, match="of the smaller radius"):
        col.simulate(col.impact().contact_time / 50, 2.5e-4)


def test_guard_fraction_is_configurable():
    col = Collision(contact_model("linear", k_n=3e5, restitution=0.9), (0.0025, 0.0025), (1.6e-4, 1.6e-4), (1.0, -1.0))
    # the physical set reaches 1.25 % of R: a 1 % limit trips, the default does not
    col.simulate(col.impact().contact_time / 50, 2.5e-5)
    p = Particles.create([[-0.00251, 0, 0], [0.00251, 0, 0]], 0.0025, velocity=[[1, 0, 0], [-1, 0, 0]],
                         mass=1.6e-4)
    sim = Simulation(p, None, col.contact, max_overlap_fraction=0.01)
    with pytest.raises(UnphysicalContactError):
        sim.run(200)


def test_non_finite_state_stops_with_a_diagnosis():
    """A body force that overflows double precision within a few steps (before any energy check)."""
    p = Particles.create([[0, 0, 0]], 0.1, mass=1.0)
    sim = Simulation(p, None, contact_model("linear", k_n=1e3, restitution=0.5), dt=1.0, gravity=[1e308, 0, 0])
    with np.errstate(over="ignore", invalid="ignore"):
        with pytest.raises(NonFiniteStateError, match=r"particle 0 became non-finite during step \d+") as info:
            sim.run(100)
    assert "Likely cause" in str(info.value)
    assert sim.step_count < 50


def test_particle_escaping_through_a_wall_is_stopped():
    """A sphere squeezed between two walls with a forced dt = 6/omega0 is thrown through a wall: the run
    stops and names the particle, the wall and the fix."""
    p = Particles.create([[0.001, 0, 0]], 0.1, mass=1.0)
    walls = Walls.create([[-0.095, 0, 0], [0.095, 0, 0]], [[1, 0, 0], [-1, 0, 0]])
    sim = Simulation(p, walls, contact_model("linear", k_n=900.0, restitution=1.0), dt=0.2, allow_large_dt=True,
                     max_overlap_fraction=1e300)
    with pytest.raises(UnphysicalContactError, match="particle 0 and wall 1.*passed through the wall.*raise k_n"):
        sim.run(10_000)


def test_energy_growth_stops_an_unstable_run():
    """A sphere resting on a wall with dt = t_c/1.2 (omega0 dt > 2: velocity Verlet is unstable): the
    ledger's total grows and the run stops with a diagnosis, before anything becomes non-finite."""
    from graindem import Walls
    from graindem.errors import UnstableError

    law = contact_model("linear", k_n=1e4, restitution=0.9)
    m = 2500.0 * 4 / 3 * math.pi * 0.005**3
    t_c = law.collision(m, 0.0, 1.0).contact_time
    p = Particles.create([[0, 0, 0.005 - m * 9.81 / 1e4]], 0.005, density=2500.0)
    sim = Simulation(p, Walls.create([[0, 0, 0]], [[0, 0, 1]]), law, dt=t_c / 1.2, gravity=[0, 0, -9.81],
                     allow_large_dt=True, max_overlap_fraction=1e300)
    with pytest.raises(UnstableError, match="total energy has grown") as info:
        sim.run(100_000)
    assert "t_c/1.2" in str(info.value)
    assert all(math.isfinite(x) for x in sim.particles.position.ravel())


def test_energy_guard_is_quiet_in_a_stable_run(make_collision):
    col = make_collision("wall", 0.5)
    dt = col.impact().contact_time / 50
    col.simulate(dt, 3.0 * dt * col.approach_speed, duration=400 * dt)
