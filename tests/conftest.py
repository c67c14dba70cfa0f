"""Shared helpers for the test suite."""

import math

import pytest

from graindem import contact_model
from graindem.experiments.collision import Collision

GLASS = 2500.0  # [kg/m^3]
K_N = 3.0e5  # [N/m]


def sphere_mass(radius: float, density: float = GLASS) -> float:
    return density * 4.0 / 3.0 * math.pi * radius**3


def collision(kind: str, restitution: float, **law) -> Collision:
    """The head-on cases of the core issue: d = 5 mm glass, k_n = 3e5 N/m."""
    contact = contact_model("linear", k_n=K_N, restitution=restitution, **law)
    r = 0.0025
    if kind == "equal":
        return Collision(contact, (r, r), (sphere_mass(r), sphere_mass(r)), (1.0, -1.0))
    if kind == "unequal":
        r2 = 1.7 * r
        return Collision(contact, (r, r2), (sphere_mass(r), sphere_mass(r2)), (1.3, -0.4))
    if kind == "wall":
        return Collision(contact, (r, r), (sphere_mass(r), math.inf), (-1.0, 0.0), wall=True)
    raise ValueError(kind)


@pytest.fixture
def make_collision():
    return collision


def _restart_matches(tmp_path, data: dict) -> dict:
    """Run the scenario ``data`` (``simulation.steps`` steps, a checkpoint every half of them) through the
    command line, then once more from its middle checkpoint; assert that the two final checkpoints are the
    same bit for bit, and return the full run's final state."""
    import numpy as np
    import tomli_w

    from graindem.cli import main
    from graindem.io import read_checkpoint

    steps = data["simulation"]["steps"]
    data = {**data, "checkpoint": {"every": steps // 2}}
    path = tmp_path / "scenario.toml"
    path.write_text(tomli_w.dumps(data))
    assert main(["run", str(path), "--out", str(tmp_path / "full"), "--quiet"]) == 0
    assert main(["run", "--restart", str(tmp_path / "full" / f"checkpoint-{steps // 2:09d}.npz"), "--out",
                 str(tmp_path / "again"), "--quiet"]) == 0
    _, full = read_checkpoint(tmp_path / "full" / f"checkpoint-{steps:09d}.npz")
    _, again = read_checkpoint(tmp_path / "again" / f"checkpoint-{steps:09d}.npz")
    for key in full:
        assert np.array_equal(full[key], again[key]), key
    return full


@pytest.fixture
def restart_matches():
    return _restart_matches


def _ledger_closure(data: dict, steps_per_contact: float) -> tuple[float, dict]:
    """Run the scenario ``data`` (dt = "auto") with dt = t_c / steps_per_contact instead of t_c / 50;
    returns (|total - start| / start of the energy ledger, the final ledger)."""
    from graindem.scenario import parse_scenario

    data = {**data, "simulation": {**data["simulation"], "dt": "auto"}}
    data["simulation"]["dt"] = parse_scenario(data).build().dt * 50.0 / steps_per_contact
    scenario = parse_scenario(data)
    sim = scenario.build()
    start = sim.energy_ledger()["total"]
    sim.run(scenario.steps(sim.dt))
    ledger = sim.energy_ledger()
    return abs(ledger["total"] - start) / start, ledger


@pytest.fixture
def ledger_closure():
    return _ledger_closure
