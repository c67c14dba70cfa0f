"""Outputs: VTK frames read by VTK's own XML reader (what ParaView uses), HDF5 read back exactly and while
the run goes on, the thermo log, time-interval triggers and `graindem plot`."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from graindem import InputError
from graindem.cli import main
from graindem.observers import ContactCsv, Observer
from graindem.particles import Particles
from graindem.plot import read_series
from graindem.runner import run_scenario
from graindem.scenario import parse_scenario

vtk = pytest.importorskip("vtk")

R = 0.0005


def _box(output: dict, duration: float = 0.03) -> dict:
    """36 spheres dropped into an open box of five planes (the benchmark's physics)."""
    rng = np.random.default_rng(0)
    particles = [{"position": [(i + 0.5) * 2.4 * R + rng.uniform(-0.1, 0.1) * R, (j + 0.5) * 2.4 * R,
                               (k + 1.5) * 2.4 * R], "radius": R, "density": 2500.0}
                 for i in range(3) for j in range(3) for k in range(4)]
    side = 3 * 2.4 * R
    walls = [{"point": p, "normal": n} for p, n in (([0, 0, 0], [0, 0, 1]), ([0, 0, 0], [1, 0, 0]),
                                                     ([side, 0, 0], [-1, 0, 0]), ([0, 0, 0], [0, 1, 0]),
                                                     ([0, side, 0], [0, -1, 0]))]
    return {"simulation": {"duration": duration, "gravity": [0.0, 0.0, -9.81]},
            "contact": {"model": "linear", "k_n": 75.0, "restitution": 0.5, "k_t": 21.4, "mu": 0.5},
            "particle": particles, "wall": walls, "output": output}


def _read_vtu(path):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def _array(data, name):
    from vtk.util.numpy_support import vtk_to_numpy

    array = data.GetArray(name)
    assert array is not None, name
    return vtk_to_numpy(array)


@pytest.fixture(scope="module")
def box_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("box")
    run_scenario(parse_scenario(_box({"every": 500, "vtk": True, "hdf5": True}, duration=0.12)), out)
    return out


def test_vtk_particle_frames_hold_every_particle_and_field(box_run):
    csv = read_series(box_run / "particles.csv")
    steps = np.unique(csv["step"])
    frames = ET.parse(box_run / "particles.pvd").getroot().findall("./Collection/DataSet")
    assert len(frames) == len(steps)
    for frame, step in zip(frames, steps, strict=True):
        grid = _read_vtu(box_run / frame.get("file"))
        rows = csv[csv["step"] == step]
        assert grid.GetNumberOfPoints() == len(rows) == 36
        assert float(frame.get("timestep")) == rows["time"][0]
        from vtk.util.numpy_support import vtk_to_numpy

        points = vtk_to_numpy(grid.GetPoints().GetData())
        assert np.array_equal(points, np.stack([rows["x"], rows["y"], rows["z"]], axis=1))
        data = grid.GetPointData()
        assert np.array_equal(_array(data, "velocity"), np.stack([rows["vx"], rows["vy"], rows["vz"]], axis=1))
        assert np.array_equal(_array(data, "force"), np.stack([rows["fx"], rows["fy"], rows["fz"]], axis=1))
        assert np.all(_array(data, "radius") == R)
        for name in ("omega", "material", "id"):
            _array(data, name)


def test_vtk_contact_network_has_one_line_per_touching_contact(box_run):
    contacts = read_series(box_run / "contacts.csv")
    frames = ET.parse(box_run / "contacts.pvd").getroot().findall("./Collection/DataSet")
    seen_lines = 0
    for frame in frames:
        grid = _read_vtu(box_run / frame.get("file"))
        step = int(frame.get("file").split("_")[-1].split(".")[0])
        rows = contacts[(contacts["step"] == step) & (contacts["overlap"] > 0.0)]
        assert grid.GetNumberOfCells() == len(rows)
        if len(rows):
            seen_lines += len(rows)
            fn = _array(grid.GetCellData(), "normal_force")
            assert np.allclose(np.sort(fn), np.sort(rows["fn_elastic"] + rows["fn_damping"]), rtol=1e-9,
                               atol=1e-12 * np.abs(fn).max())
    assert seen_lines > 36  # the bed has settled onto the floor: contacts were drawn


def test_hdf5_reads_back_exactly_what_the_csv_holds(box_run):
    csv = read_series(box_run / "particles.csv")
    with h5py.File(box_run / "particles.h5", "r") as f:
        assert f["position"].attrs["units"] == "m"
        assert np.array_equal(f["step"][:], np.unique(csv["step"]))
        for t, step in enumerate(f["step"][:]):
            rows = csv[csv["step"] == step]
            assert np.array_equal(f["position"][t], np.stack([rows["x"], rows["y"], rows["z"]], axis=1))
            assert np.array_equal(f["omega"][t], np.stack([rows["wx"], rows["wy"], rows["wz"]], axis=1))
        assert np.all(f["radius"][:] == R)
        assert f["position"].compression == "gzip"


def test_hdf5_is_readable_while_the_run_goes_on(tmp_path):
    """A reader opening the file in SWMR mode mid-run sees the frames written so far."""
    seen = []

    class Peek(Observer):
        def fire(self, sim):
            if sim.step_count > 0:
                with h5py.File(tmp_path / "particles.h5.part", "r", swmr=True) as f:
                    seen.append((sim.step_count, f["position"].shape[0], f["time"][-1]))

    scenario = parse_scenario(_box({"every": 200, "hdf5": True, "particles": False, "contacts": False},
                                   duration=0.01))
    sim = scenario.build()
    from graindem.observers import Hdf5Writer

    writer = Hdf5Writer(tmp_path / "particles.h5", sim, every=200)
    sim.run(1000, [writer, Peek(every=500)])
    writer.close()
    assert [(step, frames) for step, frames, _ in seen] == [(500, 3), (1000, 6)]
    assert seen[-1][2] == pytest.approx(1000 * sim.dt)
    assert (tmp_path / "particles.h5").exists() and not (tmp_path / "particles.h5.part").exists()


def test_thermo_log_and_plot(box_run, capsys):
    thermo = read_series(box_run / "thermo.csv")
    energy = read_series(box_run / "energy.csv")
    assert np.array_equal(thermo["total"], energy["total"])
    assert np.all(thermo["particles"] == 36)
    assert thermo["mean_coordination"][-1] > 1.0 and thermo["max_overlap_ratio"][-1] > 0.0
    # at rest (KE down by five orders), the walls carry the weight of the bed: the floor most, the side
    # walls some through friction
    weight = 36 * 2500.0 * 4.0 / 3.0 * np.pi * R**3 * 9.81
    assert thermo["kinetic"][-1] < 1e-5 * thermo["kinetic"].max()
    assert sum(thermo[f"wall{k}_fz"][-1] for k in range(5)) == pytest.approx(-weight, rel=0.01)
    assert np.all(thermo["particle_steps_per_s"][1:] > 0.0)
    assert main(["plot", str(box_run)]) == 0
    for name in ("energies.png", "coordination.png"):
        assert (box_run / name).stat().st_size > 10_000


def test_a_run_without_the_energy_ledger_logs_the_energy_in_motion_only(tmp_path, capsys):
    data = _box({"every": 500}, duration=0.02)
    data["simulation"]["energy_ledger"] = False
    summary = run_scenario(parse_scenario(data), tmp_path)
    assert summary["output"]["energy"] is False and not (tmp_path / "energy.csv").exists()
    assert summary["final"]["energy_ledger_J"] is None and summary["simulation"]["energy_ledger"] is False
    thermo = read_series(tmp_path / "thermo.csv")
    assert np.all(np.isfinite(thermo["kinetic"])) and np.all(np.isfinite(thermo["rotational"]))
    assert np.all(np.isnan(thermo["total"])) and np.all(np.isnan(thermo["dissipated_friction"]))
    assert main(["plot", str(tmp_path)]) == 0
    # asking for the ledger's file without the ledger is refused before the run, naming the key
    data["output"]["energy"] = True
    with pytest.raises(InputError) as info:
        parse_scenario(data)
    assert info.value.key == "output.energy"


def test_interval_trigger_fires_once_per_interval_of_simulated_time(tmp_path):
    run_scenario(parse_scenario(_box({"interval": 0.004, "contacts": False, "thermo": False}, duration=0.03)),
                 tmp_path)
    times = np.unique(read_series(tmp_path / "particles.csv")["time"])
    assert len(times) == 8  # t = 0 and once in each of the 7 full intervals of 0.004 s up to 0.03 s
    assert np.all(np.diff(np.floor(times / 0.004)) == 1)


def test_steps_without_a_contact_report_move_the_particles_the_same(tmp_path):
    """run() records what each contact did only in the steps after which an output reads it (and its last):
    the particles move bit for bit as in steps that all record, and contacts.csv holds the same rows."""
    scenario = parse_scenario(_box({"every": 500}, duration=0.03))
    recording, run = scenario.build(), scenario.build()
    written = ContactCsv(tmp_path / "every-step.csv", every=500)
    written.maybe_fire(recording)
    for _ in range(4900):
        recording.step()
        written.maybe_fire(recording)
    written.close()
    read = ContactCsv(tmp_path / "when-read.csv", every=500)
    run.run(4900, [read])
    read.close()
    for name in ("position", "velocity", "omega"):
        assert np.array_equal(getattr(recording.particles, name), getattr(run.particles, name)), name
    rows = read_series(tmp_path / "when-read.csv")
    assert len(rows["step"]) > 10 and set(np.unique(rows["step"])) >= {3000, 4500}
    assert (tmp_path / "every-step.csv").read_bytes() == (tmp_path / "when-read.csv").read_bytes()
    run.step(record=False)
    with pytest.raises(RuntimeError, match="not recorded"):
        run.contacts()


@pytest.mark.parametrize("trigger", [{"every": 7}, {"interval": 7.3e-5}])
def test_an_observer_knows_before_a_step_whether_it_fires_after_it(trigger):
    sim = parse_scenario(_box({"every": 1000}, duration=0.03)).build()
    watch = Observer(**trigger)
    fired = 0
    for _ in range(300):
        expected = watch.due_after_next_step(sim)
        sim.step(record=False)
        assert watch.due(sim) == expected
        fired += expected
    assert 20 < fired < 300


def test_adding_particles_keeps_the_contacts_of_the_last_step():
    sim = parse_scenario(_box({"every": 1000}, duration=0.03)).build()
    sim.run(4500)
    before = sim.contacts()
    assert len(before["i"]) > 5
    sim.add_particles(Particles.create([[0.05, 0.05, 0.05]], R, density=2500.0))
    after = sim.contacts()
    for key, value in before.items():
        assert np.array_equal(value, after[key]), key


def test_a_figure_replaces_its_file_whole_or_not_at_all(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from graindem.io import save_figure

    path = tmp_path / "figure.png"
    path.write_bytes(b"the previous figure")
    fig, ax = plt.subplots()
    ax.plot([0.0, 1.0], [1.0, 0.0])
    save_figure(fig, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and not list(tmp_path.glob("*.tmp"))
    # a figure that fails to render leaves the file that was there
    before = path.read_bytes()
    ax.set_title("$\\badcommand$")  # mathtext raises while drawing
    with pytest.raises(ValueError):
        save_figure(fig, path)
    plt.close(fig)
    assert path.read_bytes() == before and not list(tmp_path.glob("*.tmp"))
