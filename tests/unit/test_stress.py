"""The stress tensor of a periodic box against the closed form of one pressed pair, and its kinetic part."""

import numpy as np
import pytest

from graindem.contact import contact_model
from graindem.particles import Particles
from graindem.simulation import Simulation
from graindem.stress import stress

L = 0.01
R = 1e-3


def _box(positions, velocities=None, rate=0.0):
    p = Particles.create(positions, R, velocity=np.zeros((len(positions), 3)) if velocities is None else velocities,
                         density=2500.0)
    sim = Simulation(p, None, contact_model("linear", k_n=1e3, restitution=0.5), periodic=[(0, L)] * 3, shear_rate=rate,
                     dt=1e-6)
    sim.run(1)
    return sim


def test_one_pressed_pair_gives_f_times_r_over_the_volume():
    overlap = 1e-5
    sim = _box([[0.004, 0.005, 0.005], [0.006 - overlap, 0.005, 0.005]])
    sigma = stress(sim)
    force = sim.contacts()["force"][0]  # on the particle at larger x... either way f and r point alike
    branch = 2 * R - sim.contacts()["overlap"][0]
    v = sim.particles.velocity[:, 0]  # after one step the pair has begun to push apart
    kinetic_xx = np.sum(sim.particles.mass * (v - v.mean()) ** 2) / L**3
    expected_xx = abs(force[0]) * branch / L**3 + kinetic_xx
    assert sigma[0, 0] == pytest.approx(expected_xx, rel=1e-12)
    assert sigma[0, 0] > 0.0  # compression positive
    assert np.allclose(sigma[1:, 1:], 0.0, atol=1e-12 * expected_xx)


def test_the_kinetic_part_is_taken_about_the_shear_flow():
    """Particles that move exactly with the shear flow carry no kinetic stress; a velocity across it does."""
    rate = 10.0
    x = np.array([[0.002, 0.002, 0.002], [0.007, 0.008, 0.007]])
    flow = np.column_stack([rate * (x[:, 1] - 0.5 * L), np.zeros(2), np.zeros(2)])
    sim = _box(x, flow, rate)
    assert np.allclose(stress(sim), 0.0, atol=1e-12)
    extra = flow + np.array([[0, 0.1, 0], [0, -0.1, 0]])
    sim = _box(x, extra, rate)
    m = sim.particles.mass[0]
    assert stress(sim)[1, 1] == pytest.approx(2 * m * 0.1**2 / L**3, rel=1e-6)
