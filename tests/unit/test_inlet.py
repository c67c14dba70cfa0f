"""Inlets: the mass rate, placement clear of everything, the energy ledger, and bit-for-bit restarts."""

import numpy as np
import pytest

from graindem.cli import main
from graindem.errors import InputError
from graindem.io import read_checkpoint
from graindem.neighbor import brute_force_pairs
from graindem.observers import Observer
from graindem.scenario import parse_scenario

RATE = 2e-3  # kg/s: about 1500 spheres of 1 mm per second


def _rain(steps=8000, **inlet):
    """Spheres rained into a box with a floor (the benchmark's contact law)."""
    side = 0.008
    walls = [{"point": p, "normal": n} for p, n in (([0, 0, 0], [0, 0, 1]), ([0, 0, 0], [1, 0, 0]),
                                                     ([side, 0, 0], [-1, 0, 0]), ([0, 0, 0], [0, 1, 0]),
                                                     ([0, side, 0], [0, -1, 0]))]
    return {
        "simulation": {"steps": steps, "dt": 1e-5, "gravity": [0.0, 0.0, -9.81], "skin": 2e-4},
        "contact": {"model": "linear", "k_n": 75.0, "restitution": 0.5, "k_t": 21.4, "mu": 0.5},
        "particle": [{"position": [0.004, 0.004, 0.0005], "radius": 0.0005, "density": 2500.0}],
        "inlet": [{"box_min": [0.0, 0.0, 0.006], "box_max": [side, side, 0.009], "mass_rate": RATE,
                   "diameter": 0.001, "diameter_std": 1e-4, "density": 2500.0, "every": 200,
                   "velocity": [0.0, 0.0, -0.1], **inlet}],
        "wall": walls,
        "output": {"every": 1000, "contacts": False},
    }


class _Watch(Observer):
    """After each insertion: no new particle overlaps another."""

    def __init__(self):
        super().__init__(every=200)
        self.seen = 1
        self.checked = 0

    def fire(self, sim):
        p = sim.particles
        if len(p) > self.seen:
            pairs = brute_force_pairs(p.position, p.radius, 0.0)
            assert not np.any(pairs.max(axis=1) >= self.seen), "a new particle overlaps"
            self.checked += len(p) - self.seen
            self.seen = len(p)


def test_inlet_keeps_its_mass_rate_and_places_clear_of_everything():
    scenario = parse_scenario(_rain())
    sim = scenario.build()
    inlets = scenario.make_inlets()
    watch = _Watch()
    sim.run(8000, [*inlets, watch])
    inserted = sim.particles.mass[1:].sum()
    one = 2500.0 * np.pi / 6.0 * 0.0011**3  # the heaviest sphere the inlet draws
    # the last insertion was at step 8000: the target is the rate times the time, to within one particle
    assert RATE * sim.time <= inserted <= RATE * sim.time + one
    assert watch.checked == len(sim.particles) - 1 > 50
    assert sim.inlet_state["inlet[0].mass"] == pytest.approx(inserted, rel=1e-12)
    # the ledger counts the energy brought in, so its total stays what it was (to the integrator's error)
    ledger = sim.energy_ledger()
    assert ledger["inserted"] > 0.0
    assert abs(ledger["total"] - sim.books.start["total"]) < 2e-3 * ledger["inserted"]


def test_restart_with_an_inlet_is_bit_for_bit(tmp_path):
    import tomli_w

    data = _rain(steps=4000)
    data["checkpoint"] = {"every": 2000}
    path = tmp_path / "rain.toml"
    path.write_text(tomli_w.dumps(data))
    assert main(["run", str(path), "--out", str(tmp_path / "full"), "--quiet"]) == 0
    assert main(["run", "--restart", str(tmp_path / "full" / "checkpoint-000002000.npz"),
                 "--out", str(tmp_path / "again"), "--quiet"]) == 0
    _, full = read_checkpoint(tmp_path / "full" / "checkpoint-000004000.npz")
    _, again = read_checkpoint(tmp_path / "again" / "checkpoint-000004000.npz")
    assert len(full["particles.radius"]) > len(read_checkpoint(
        tmp_path / "full" / "checkpoint-000002000.npz")[1]["particles.radius"])
    for key in full:
        assert np.array_equal(full[key], again[key]), key


def test_hdf5_grows_with_an_inlet(tmp_path):
    """The particle axis widens as particles arrive; earlier frames hold NaN for particles not yet there."""
    import h5py

    from graindem.runner import run_scenario

    data = _rain(steps=2000)
    data["output"] = {"every": 500, "hdf5": True, "particles": True, "contacts": False}
    run_scenario(parse_scenario(data), tmp_path)
    from graindem.plot import read_series

    csv = read_series(tmp_path / "particles.csv")
    with h5py.File(tmp_path / "particles.h5", "r") as f:
        counts = [int(np.sum(csv["step"] == s)) for s in f["step"][:]]
        assert counts[0] == 1 and counts[-1] == f["position"].shape[1] == f["radius"].shape[0] > 10
        for t, n in enumerate(counts):
            rows = csv[csv["step"] == f["step"][t]]
            assert np.array_equal(f["position"][t, :n], np.stack([rows["x"], rows["y"], rows["z"]], axis=1))
            assert np.all(np.isnan(f["position"][t, n:]))


def test_inlet_input_errors_name_the_key():
    with pytest.raises(InputError, match=r"inlet\[0\]\.box_max.*narrower"):
        parse_scenario(_rain(box_max=[0.008, 0.008, 0.0065]) | {})
    with pytest.raises(InputError, match=r"inlet\[0\]\.stop"):
        parse_scenario(_rain(start=0.05, stop=0.01))
    periodic = _rain()
    periodic["simulation"]["periodic_x"] = [0.0, 0.008]
    with pytest.raises(InputError, match=r"inlet\[0\]\.box_min.*periodic image"):
        parse_scenario(periodic)
