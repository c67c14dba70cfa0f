"""Renumbering particles along a Morton curve (``reorder_every``) changes only the order of sums: the same run
from a shuffled start, renumbered at nearly every rebuild, follows the run in the original order to rounding,
in every output; the contact histories (with their vectors' signs) survive the renumbering; a restart goes
on bit for bit."""

import numpy as np
import pytest

from graindem.contact import contact_model
from graindem.neighbor.order import morton_order
from graindem.observers import Recorder, contacts_by_id
from graindem.particles import Particles
from graindem.simulation import Simulation
from graindem.walls import Walls

R = 5e-4  # [m]


def test_morton_order_depends_on_positions_only():
    """One particle per cell: the order is that of the cells' Morton keys, whatever the input order, and
    consecutive particles of the sorted order are mostly neighbours (the curve is local)."""
    grid = np.stack(np.meshgrid(*[np.arange(8)] * 3, indexing="ij"), axis=-1).reshape(-1, 3) * 1e-3
    shuffle = np.random.default_rng(3).permutation(len(grid))
    assert np.array_equal(grid[morton_order(grid, 1e-3)], grid[shuffle][morton_order(grid[shuffle], 1e-3)])
    steps = np.linalg.norm(np.diff(grid[morton_order(grid, 1e-3)], axis=0), axis=1)
    assert np.median(steps) == pytest.approx(1e-3)
    # x varies fastest within a 2 x 2 x 2 block, as in the Z-order
    assert np.array_equal(grid[morton_order(grid, 1e-3)][:2], [[0, 0, 0], [1e-3, 0, 0]])


def _pile(order, reorder_every, mu_roll=0.0):
    """Frictional spheres packed with overlaps into a box with a tilted floor, so that they fly apart
    (contacts slide, roll and open), in the given order; ids name the particles of the unshuffled order."""
    rng = np.random.default_rng(11)
    lattice = np.stack(np.meshgrid(np.arange(6), np.arange(5), np.arange(4), indexing="ij"), -1).reshape(-1, 3)
    position = lattice * 1.98 * R + 1.5 * R + rng.uniform(-0.005 * R, 0.005 * R, lattice.shape)
    velocity = rng.uniform(-0.02, 0.02, lattice.shape)
    p = Particles.create(position, R, velocity=velocity, density=2500.0)
    fields = {k: getattr(p, k)[order] for k in p.__dataclass_fields__}
    fields["ids"] = order
    particles = Particles(**fields)
    walls = Walls.create([[0, 0, 0], [0, 0, 0], [0.02, 0, 0], [0, 0, 0], [0, 0.02, 0]],
                         [[0.2, 0, 1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]])
    contact = contact_model("linear", k_n=500.0, restitution=0.5, k_t=150.0, mu=0.4, mu_roll=mu_roll,
                            rolling_model="epsd" if mu_roll else "constant")
    return Simulation(particles, walls, contact, dt=2e-6, gravity=(0, 0, -9.81), skin=0.2 * R,
                      reorder_every=reorder_every)


@pytest.mark.parametrize("mu_roll", [0.0, 0.1])
def test_renumbered_run_follows_the_original(mu_roll):
    n = 120
    plain = _pile(np.arange(n), 0, mu_roll)
    shuffled = _pile(np.random.default_rng(5).permutation(n), 20, mu_roll)
    assert not np.array_equal(shuffled.particles.ids, np.arange(n))  # renumbered at the first build
    record_plain, record_shuffled = Recorder(every=100), Recorder(every=100)
    plain.run(3000, [record_plain])
    shuffled.run(3000, [record_shuffled])
    assert shuffled.neighbors.builds > 10  # renumbered again and again during the run
    # the pile starts compressed and flies apart: many contacts, with tangential springs, were renumbered
    assert max(np.sum(c["overlap"] > 0.0) for c in record_shuffled.contacts) > 2 * n
    # the same trajectories in the order of ids, to the rounding of sums (a wrong sign of a carried
    # tangential or rolling spring would move the spheres by a fair part of their radius)
    for name in ("position", "velocity", "omega", "force"):
        a, b = getattr(record_plain, name), getattr(record_shuffled, name)
        scale = np.abs(a).max()
        assert np.abs(a - b).max() <= 1e-9 * scale, name
    # the same contacts, named by ids
    def key(c):
        i, j = c["i"], c["j"]
        low, high = np.where(j >= 0, np.minimum(i, j), i), np.where(j >= 0, np.maximum(i, j), j)
        return sorted(zip(low.tolist(), high.tolist(), strict=True))
    assert key(contacts_by_id(plain)) == key(contacts_by_id(shuffled))
    assert plain.energy_ledger()["total"] == pytest.approx(shuffled.energy_ledger()["total"], rel=1e-9)


def _scenario(reorder_every):
    particles = [{"position": [x * 2.3 * R + R, y * 2.3 * R + R, R + z * 2.3 * R], "radius": R, "density": 2500.0,
                  "velocity": [0.05 * (z - 1), 0.02 * (x - 2), 0.0]}
                 for z in range(3) for y in range(3) for x in range(5)]
    return {"simulation": {"steps": 2000, "dt": 2e-6, "gravity": [0.0, 0.0, -9.81], "reorder_every": reorder_every},
            "contact": {"model": "linear", "k_n": 1e3, "restitution": 0.5, "k_t": 300.0, "mu": 0.5},
            "particle": particles[::-1], "wall": [{"point": [0, 0, 0], "normal": [0, 0, 1]}],
            "output": {"every": 500}}


def test_restart_with_renumbering_is_bit_for_bit(tmp_path, restart_matches):
    full = restart_matches(tmp_path, _scenario(100))
    assert not np.array_equal(full["particles.ids"], np.arange(45))


def test_outputs_are_in_the_order_of_ids(tmp_path):
    """particles.csv, contacts.csv, the ParaView files and particles.h5 of a renumbered run are those of the run
    in the given order, to rounding."""
    import h5py
    import meshio
    import tomli_w

    from graindem.cli import main

    runs = {}
    for every in (0, 100):
        data = _scenario(every)
        data["output"].update({"vtk": True, "hdf5": True})
        path = tmp_path / f"scenario-{every}.toml"
        path.write_text(tomli_w.dumps(data))
        out = tmp_path / f"out-{every}"
        assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
        runs[every] = out
    plain, renumbered = runs[0], runs[100]
    for name in ("particles.csv", "contacts.csv"):
        a = np.loadtxt(plain / name, delimiter=",", comments="#", skiprows=3)
        b = np.loadtxt(renumbered / name, delimiter=",", comments="#", skiprows=3)
        if name == "contacts.csv":  # the same contacts, in another order of rows
            a, b = (rows[np.lexsort(rows[:, 3::-1].T)] for rows in (a, b))
        assert a.shape == b.shape and len(a) > 45
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12), name
    last = sorted((plain / "vtk").glob("particles_*.vtu"))[-1].name
    a, b = (meshio.read(run / "vtk" / last) for run in (plain, renumbered))
    assert np.allclose(a.points, b.points, rtol=1e-12, atol=1e-15)
    assert np.allclose(a.point_data["velocity"], b.point_data["velocity"], rtol=1e-9, atol=1e-12)
    with h5py.File(plain / "particles.h5") as fa, h5py.File(renumbered / "particles.h5") as fb:
        assert np.allclose(fa["position"][-1], fb["position"][-1], rtol=1e-12, atol=1e-15)
