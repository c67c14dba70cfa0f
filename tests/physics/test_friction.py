"""A sphere launched sliding on a wall (the classic billiard-ball problem).

With friction mu it decelerates at mu g while it slides; friction conserves the angular momentum about
the contact point, m v R + I omega, so it rolls without slip at 5/7 of its initial speed from
t = 2 v0 / (7 mu g) on.
"""

import math

import numpy as np
import pytest

from graindem import Particles, Recorder, Simulation, Walls, contact_model

R, RHO, G, MU, V0, KN = 0.005, 2500.0, 9.81, 0.3, 0.5, 1e5


@pytest.fixture(scope="module")
def rolling():
    m = RHO * 4.0 / 3.0 * math.pi * R**3
    contact = contact_model("linear", k_n=KN, restitution=0.3, k_t=2.0 / 7.0 * KN, mu=MU)
    h0 = m * G / KN  # start at the static overlap, so the normal force is m g from the first step
    p = Particles.create([[0.0, 0.0, R - h0]], R, velocity=[[V0, 0.0, 0.0]], density=RHO)
    sim = Simulation(p, Walls.create([[0, 0, 0]], [[0, 0, 1]]), contact, dt="auto", gravity=[0, 0, -G])
    t_roll = 2.0 * V0 / (7.0 * MU * G)
    rec = Recorder(every=10)
    sim.run(int(1.6 * t_roll / sim.dt), [rec])
    rec.ledger = sim.energy_ledger()
    return rec, t_roll


def test_decelerates_at_mu_g_while_sliding(rolling):
    rec, t_roll = rolling
    t, vx = rec.time, rec.velocity[:, 0, 0]
    sliding = (t > 0.1 * t_roll) & (t < 0.8 * t_roll)
    assert -np.polyfit(t[sliding], vx[sliding], 1)[0] == pytest.approx(MU * G, rel=1e-6)


def test_rolls_at_five_sevenths(rolling):
    """Once rolling, the tangential spring oscillates about the rolling state; its mean speed is 5/7 v0."""
    rec, t_roll = rolling
    t, vx, wy = rec.time, rec.velocity[:, 0, 0], rec.omega[:, 0, 1]
    late = t > 1.1 * t_roll
    assert vx[late].mean() == pytest.approx(5.0 / 7.0 * V0, rel=1e-4)
    assert (wy[late] * R).mean() == pytest.approx(5.0 / 7.0 * V0, rel=1e-4)


def test_friction_dissipates_two_sevenths(rolling):
    """Sliding until rolling dissipates 2/7 of the initial kinetic energy in friction slip."""
    rec, t_roll = rolling
    m = RHO * 4.0 / 3.0 * math.pi * R**3
    ke0 = 0.5 * m * V0**2
    # the rolling state still oscillates in the tangential spring: its energy is bounded by mu^2 (m g)^2/k_t
    assert rec.ledger["dissipated_friction"] == pytest.approx(2.0 / 7.0 * ke0, rel=1e-3)
