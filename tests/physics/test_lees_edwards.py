"""Lees-Edwards shear: particles keep to the shear flow across the sliding boundary, the ledger books the
boundary's work, and a restart continues bit for bit. (The cell list against the brute force over sheared
images is in tests/neighbor; the stress ratio against mu(I) is ``python -m graindem.experiments.shear``.)"""

import numpy as np

from graindem.contact import contact_model
from graindem.experiments import shear
from graindem.particles import Particles
from graindem.simulation import Simulation

L = 0.01
RATE = 50.0


def test_free_particles_keep_their_streamline_across_the_boundary():
    """Without contacts a particle moves in a straight line until it leaves through the top (bottom) and
    comes back at the bottom (top) slowed (sped up) along x by the boundary's speed, rate L: k crossings
    upwards change v_x by -k rate L."""
    rng = np.random.default_rng(3)
    n = 20
    # each in its own layer along z: they never touch
    x = np.column_stack([rng.uniform(0, L, n), rng.uniform(0, L, n), np.linspace(0.0, L, n, endpoint=False)])
    radius = np.full(n, 1e-4)
    velocity = np.column_stack([RATE * (x[:, 1] - 0.5 * L), rng.choice([-1, 1], n) * 0.3, np.zeros(n)])
    p = Particles.create(x, radius, velocity=velocity, density=2500.0)
    sim = Simulation(p, None, contact_model("linear", k_n=1.0, restitution=0.5), periodic=[(0, L)] * 3, dt=1e-5,
                     shear_rate=RATE)
    start = sim.energy_ledger()["total"]
    sim.run(5000)  # 0.05 s: each particle crosses the box along y once or more
    sim._rebuild_neighbors()  # wrap into the box
    q = sim.particles
    y_free = x[:, 1] + velocity[:, 1] * sim.time
    crossings = np.floor(y_free / L)
    assert np.all(np.abs(crossings) >= 1)
    assert np.allclose(q.position[:, 1], y_free - crossings * L, atol=1e-12)
    assert np.allclose(q.velocity[:, 0], velocity[:, 0] - crossings * RATE * L, atol=1e-12)
    assert np.isclose(sim.box.shear[0], (RATE * L * sim.time) % L)
    # the kinetic energy the wraps changed is the boundary's work: the total stays
    ledger = sim.energy_ledger()
    assert ledger["wall_work"] != 0.0
    assert abs(ledger["total"] - start) < 1e-12 * ledger["kinetic"]


def test_a_dense_sheared_box_closes_its_ledger_with_the_boundary_work():
    particles, length = shear.pack(120, 0.56, seed=2)
    row = shear.shear(particles, length, 20.0, 0.5, threads=1)
    assert row["ledger_closure"] < 1e-3
    assert 0.1 < row["mu"] < 1.0 and row["sigma_yy"] > 0.0


def test_restart_under_shear_is_bit_for_bit(tmp_path, restart_matches):
    particles, length = shear.pack(60, 0.5, seed=4)
    data = {"simulation": {"steps": 2000, "dt": 2e-6, "shear_rate": 20.0, "periodic_x": [0.0, length],
                           "periodic_y": [0.0, length], "periodic_z": [0.0, length]},
            "contact": {"model": "linear", "k_n": shear.K_N, "restitution": 0.5, "k_t": 571.0, "mu": 0.5},
            "particle": [{"position": list(map(float, x)), "radius": float(r), "density": shear.DENSITY,
                          "velocity": [20.0 * (float(x[1]) - 0.5 * length), 0.0, 0.0]}
                         for x, r in zip(particles.position, particles.radius, strict=True)],
            "output": {"every": 500}}
    full = restart_matches(tmp_path, data)
    assert full["box.shear"][0] > 0.0
