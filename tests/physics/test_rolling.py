"""Rolling resistance in a many-contact flow: the energy ledger books the torques' work exactly, also
while they hold contacts at rest (the stopping distance on a plane is graindem verify T12)."""

import numpy as np

from graindem._kernels.contacts import contact_loops
from graindem._kernels.layout import NHIST, NHIST_ROLLING, ROLL_SPRING
from graindem.experiments import column
from graindem.simulation import Simulation
from graindem.walls import Walls


def test_ledger_closes_through_a_collapse_with_rolling_resistance():
    settled = column.settled_column(0.01, 0.006, seed=2, mu_roll=0.2)
    walls = Walls.create([[0, 0, 0], [0, 0, 0]], [[0, 1, 0], [1, 0, 0]])
    sim = Simulation(settled, walls, column.contact(0.2), gravity=column.GRAVITY, dimension=2, skin=2e-4)
    # a linear law with rolling resistance
    assert sim.forces.loops == contact_loops(extended=True, ledger=True, parallel=False)
    start = sim.energy_ledger()
    totals = []
    for _ in range(10):
        sim.run(10000)
        totals.append(sim.energy_ledger()["total"])
    ledger = sim.energy_ledger()
    assert ledger["dissipated_rolling"] > 0.1 * (start["potential"] - ledger["potential"])
    # closure to the integrator's error, also over the last half where the bed is at rest and the torques
    # hold it there
    assert np.max(np.abs(np.array(totals) - start["total"])) < 1e-3 * (start["potential"] - ledger["potential"])


def test_epsd_restart_is_bit_for_bit_and_carries_the_rolling_springs(tmp_path, restart_matches):
    """The EPSD springs live in the longer history rows: a checkpoint carries them, and a restart goes on
    exactly; a run without rolling resistance keeps the shorter rows."""
    from graindem.scenario import parse_scenario

    r = 5e-4
    particles = [{"position": [x * 2.05 * r, 0.0, r + z * 2.05 * r], "radius": r, "density": 2500.0,
                  "velocity": [0.05 * (z - 1), 0.0, 0.0]} for x in range(5) for z in range(3)]
    data = {"simulation": {"steps": 2000, "dt": 2e-6, "gravity": [0.0, 0.0, -9.81]},
            "contact": {"model": "linear", "k_n": 1e3, "restitution": 0.5, "k_t": 300.0, "mu": 0.5, "mu_roll": 0.1,
                        "rolling_model": "epsd"},
            "particle": particles, "wall": [{"point": [0, 0, 0], "normal": [0, 0, 1]}],
            "output": {"every": 500}}
    full = restart_matches(tmp_path, data)
    assert full["pairs.history"].shape[1] == NHIST_ROLLING
    assert np.any(full["wall_contacts.history"][:, ROLL_SPRING:ROLL_SPRING + 3] != 0.0)  # rolling on the floor
    data["contact"]["mu_roll"] = 0.0
    sim = parse_scenario(data).build()
    sim.run(10)
    assert sim.pairs.history.shape[1] == NHIST
