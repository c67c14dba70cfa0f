"""Periodic boundaries: a cluster crossing the boundary behaves as the same cluster away from it (contacts
and their histories carried across), and the energy ledger stays continuous when centres are wrapped
along gravity."""

import math

import numpy as np
import pytest

from graindem import Particles, Simulation, Walls, contact_model
from graindem.errors import InputError

R, RHO, L = 0.001, 2500.0, 0.03
CONTACT = contact_model("linear", k_n=1e4, restitution=0.5, k_t=1e4 * 2 / 7, mu=0.5)


def _cluster(shift: float, periodic: bool):
    """Six frictional spheres on a floor, touching in a row along x, sliding at 0.3 m/s with some spread:
    the row starts across x = 0 (periodic) or in the middle of the box (``shift`` = L/2, not periodic)."""
    rng = np.random.default_rng(4)
    x = np.array([[shift + (k - 2.5) * 1.999 * R, 0.0, R - 1e-6] for k in range(6)])
    v = np.column_stack([0.3 + rng.normal(0, 0.02, 6), rng.normal(0, 0.02, 6), np.zeros(6)])
    p = Particles.create(x, R, velocity=v, density=RHO)
    walls = Walls.create([[0, 0, 0]], [[0, 0, 1]])
    return Simulation(p, walls, CONTACT, gravity=[0, 0, -9.81], skin=0.2 * R,
                      periodic=[(0.0, L), None, None] if periodic else None)


def test_a_cluster_crossing_the_boundary_moves_as_one_away_from_it():
    periodic, reference = _cluster(0.0, True), _cluster(0.5 * L, False)
    assert len(periodic.pairs.index) == len(reference.pairs.index) > 0
    for _ in range(20):
        periodic.run(250)
        reference.run(250)
        # the same relative motion and forces, to rounding: the wrap by L only changes the last bits
        wrapped = np.mod(reference.particles.position[:, 0] - 0.5 * L, L)
        separation = np.abs(np.mod(periodic.particles.position[:, 0] - wrapped + 0.5 * L, L) - 0.5 * L)
        assert separation.max() < 1e-12
        assert np.allclose(periodic.particles.velocity, reference.particles.velocity, rtol=0, atol=1e-10)
        # (measured: positions 4e-15 m, velocities 2e-11 m/s, forces 5e-8 of the largest force apart; a
        # contact event seen a rounding earlier is what makes the forces differ most)
        assert np.allclose(periodic.force, reference.force, rtol=0, atol=1e-6 * np.abs(reference.force).max())
        assert np.count_nonzero(periodic.pairs.state) == np.count_nonzero(reference.pairs.state)
    # the row has crossed: the spheres that started below x = 0 were wrapped to the top of the box, and
    # the contacts between them and their neighbours on the other side kept acting throughout
    assert np.all(periodic.particles.position[:, 0] >= -0.5 * periodic.neighbors.skin)
    assert periodic.energy_ledger()["dissipated_friction"] > 0.0


def test_ledger_is_continuous_when_centres_wrap_along_gravity():
    """A sphere rolling down a periodic incline (20 degrees) wraps several times; the potential energy
    counts the wraps, so the total stays constant."""
    theta = math.radians(20.0)
    g = 9.81
    m = RHO * 4.0 / 3.0 * math.pi * R**3
    h0 = m * g * math.cos(theta) / 1e4
    p = Particles.create([[0.01, 0.0, R - h0]], R, density=RHO)
    sim = Simulation(p, Walls.create([[0, 0, 0]], [[0, 0, 1]]), CONTACT,
                     gravity=[g * math.sin(theta), 0.0, -g * math.cos(theta)], skin=0.2 * R,
                     periodic=[(0.0, 0.02), None, None])
    start = sim.energy_ledger()["total"]
    sim.run(int(0.25 / sim.dt))
    travelled = 0.5 * 5.0 / 7.0 * g * math.sin(theta) * sim.time**2
    assert travelled > 3 * 0.02  # wrapped at least three times
    assert 0.0 <= sim.particles.position[0, 0] < 0.02 + sim.neighbors.skin
    ledger = sim.energy_ledger()
    assert ledger["kinetic"] + ledger["rotational"] == pytest.approx(m * g * math.sin(theta) * travelled, rel=1e-3)
    assert abs(ledger["total"] - start) < 1e-6 * ledger["kinetic"]


def test_a_period_shorter_than_two_cutoffs_is_refused():
    p = Particles.create([[0.0, 0.0, 0.0]], R, density=RHO)
    with pytest.raises(InputError, match="periodic_y.*twice the largest cut-off"):
        Simulation(p, None, CONTACT, periodic=[None, (0.0, 0.004), None], dt=1e-6)
    with pytest.raises(InputError, match="periodic_z"):
        Simulation(p, None, CONTACT, periodic=[None, None, (0.0, 1.0)], dimension=2, dt=1e-6)


def test_periodic_scenario_restarts_bit_for_bit(tmp_path, restart_matches):
    """periodic_x from a scenario file; a restart across wraps continues exactly."""
    particles = [{"position": [(k + 0.5) * 2.1 * R, 0.0, R], "velocity": [0.4, 0.0, 0.0], "radius": R,
                  "density": RHO} for k in range(5)]
    data = {"simulation": {"steps": 6000, "dt": 2e-6, "gravity": [0.0, 0.0, -9.81], "periodic_x": [0.0, 0.012]},
            "contact": {"model": "linear", "k_n": 1e4, "restitution": 0.5, "k_t": 2857.0, "mu": 0.5},
            "particle": particles, "wall": [{"point": [0, 0, 0], "normal": [0, 0, 1]}],
            "output": {"every": 1000}}
    full = restart_matches(tmp_path, data)
    assert np.all(full["particles.position"][:, 0] < 0.012 + 0.2 * R)  # wrapped back into the box


def test_a_start_overlapping_across_the_boundary_is_refused():
    # the two spheres are 28.4 mm apart inside the box but 1.6 mm apart through the boundary: they overlap by
    # 0.4 mm there, 0.4 of the radius, which a start must not have
    p = Particles.create([[0.0008, 0.01, 0.01], [L - 0.0008, 0.01, 0.01]], R, density=RHO)
    with pytest.raises(InputError, match="particles 0 and 1 overlap by 0.0004 m"):
        Simulation(p, None, CONTACT, periodic=[(0.0, L), None, None], skin=0.2 * R)
    Simulation(p, None, CONTACT, periodic=[(0.0, L), None, None], skin=0.2 * R, max_initial_overlap=0.5)
    Simulation(p, None, CONTACT, skin=0.2 * R)  # no boundary: far apart
