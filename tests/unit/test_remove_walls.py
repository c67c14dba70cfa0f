"""Walls taken away between stages (Simulation.remove_walls, [[stage]] remove_walls): the forces lose what the
wall gave, the ledger books the energy its contacts held, nothing touches it afterwards, a restart across the
removal continues bit for bit, and the scenario checks the indices before any work."""

import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest

from graindem import InputError, Particles, Simulation, contact_model
from graindem.io import read_checkpoint
from graindem.runner import run_scenario
from graindem.scenario import parse_scenario
from graindem.walls import Walls

COLUMN = Path(__file__).parents[2] / "examples" / "column_collapse" / "column_collapse.toml"
D = 1e-3


def _leaning_column():
    """Twelve discs stacked along a gate at x = 0 under gravity tilted towards it, with friction."""
    x = np.column_stack([np.full(12, 0.5 * D), (np.arange(12) + 0.5) * D, np.zeros(12)])
    walls = Walls.create([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    model = contact_model("linear", k_n=50.0, restitution=0.5, k_t=14.0, mu=0.5)
    return Simulation(Particles.create(x, 0.5 * D, density=2500.0), walls, model, gravity=(-3.0, -9.81, 0.0),
                      dimension=2)


def test_a_removed_wall_takes_its_forces_and_the_energy_its_contacts_held():
    sim = _leaning_column()
    start = sim.energy_ledger()["total"]
    sim.run(3000)
    c = sim.contacts(walls_only=True)
    gate = c["j"] == -2
    assert np.count_nonzero(gate) >= 8  # most discs lean on the gate
    held = float(np.sum(c["energy"][gate]))
    assert held > 0.0
    force = sim.force.copy()
    before = sim.energy_ledger()
    sim.remove_walls([1])
    # the last step's force on each disc without the gate's push
    np.testing.assert_allclose(sim.force[c["i"][gate]], force[c["i"][gate]] - c["force"][gate], rtol=0, atol=1e-18)
    after = sim.energy_ledger()
    assert after["wall_work"] == pytest.approx(before["wall_work"] - held, rel=1e-12)
    assert not sim.walls.active[1] and sim.walls.active[0]
    sim.run(10000)
    assert np.all(sim.contacts(walls_only=True)["j"] == -1)  # only the floor
    assert np.any(sim.particles.position[:, 0] < -D)  # the discs fall past where the gate stood
    ledger = sim.energy_ledger()
    # the ledger stays closed across the removal: what the gate's springs held left as its work
    assert abs(ledger["total"] - start) < 1e-3 * (ledger["kinetic"] + ledger["dissipated_friction"])
    with pytest.raises(InputError, match="the walls are 0 to 1"):
        sim.remove_walls([2])


def _short_column():
    data = tomllib.loads(COLUMN.read_text())
    data["fill"][0]["box_max"] = [0.006, 0.008, 0.0]
    data["stage"][0] = {"name": "settle", "steps": 3000}
    data["stage"][1]["duration"] = 0.03
    data["output"] = {"every": 1000, "particles": False, "contacts": False, "vtk": False}
    return data


def test_a_restart_after_the_gate_is_lifted_ends_where_the_run_ends(tmp_path):
    data = _short_column()
    data["checkpoint"] = {"every": 2000, "keep": 10}
    whole = run_scenario(parse_scenario(copy.deepcopy(data)), tmp_path / "whole")
    assert [s["stage"] for s in whole["stages"]] == ["settle", "collapse"]
    middle = tmp_path / "whole" / "checkpoint-000004000.npz"  # 1000 steps after the removal
    _, state = read_checkpoint(middle)
    assert not state["walls.active"][2]
    run_scenario(None, tmp_path / "again", restart=middle)
    _, end = read_checkpoint(sorted((tmp_path / "whole").glob("checkpoint-*.npz"))[-1])
    _, end_again = read_checkpoint(sorted((tmp_path / "again").glob("checkpoint-*.npz"))[-1])
    for key in end:
        assert np.array_equal(end[key], end_again[key]), key


@pytest.mark.parametrize("gone", [[3], [-1], [1.5], ["gate"]])
def test_the_walls_to_remove_are_checked_before_any_work(gone):
    data = _short_column()
    data["stage"][1]["remove_walls"] = gone
    with pytest.raises(InputError, match=r"give indices of \[\[wall\]\]s, 0 to 2") as refused:
        parse_scenario(data)
    assert refused.value.key == "stage[1].remove_walls"
