"""Triangle meshes: reading STL, welding, the quality report, [[mesh]] in scenarios, and checkpoints of a
moving mesh (graindem.mesh)."""

import json

import meshio
import numpy as np
import pytest

from graindem import InputError, Particles, Simulation, contact_model
from graindem.experiments.shapes import parallelograms
from graindem.io import read_checkpoint, write_checkpoint
from graindem.mesh import MeshWall, TriangleMesh, read_mesh
from graindem.scenario import parse_scenario


def grid(n=3, size=0.01):
    """A flat square of n x n squares, each two triangles, in the plane z = 0 [m]."""
    step = 2.0 * size / n
    return parallelograms((-size, -size, 0.0), (step, 0.0, 0.0), (0.0, step, 0.0), n, n)


def write_stl(path, vertices, faces, binary=True):
    meshio.write(path, meshio.Mesh(vertices, [("triangle", faces)]), file_format="stl", binary=binary)


@pytest.mark.parametrize("binary", [True, False])
def test_an_stl_file_is_read_and_welded(tmp_path, binary):
    vertices, faces = grid()
    path = tmp_path / "floor.stl"
    # as STL stores it: three corners per triangle, each apart
    write_stl(path, vertices[faces].reshape(-1, 3), np.arange(3 * len(faces)).reshape(-1, 3), binary)
    mesh = read_mesh(path)
    assert mesh.name == "floor" and len(mesh.faces) == len(faces)
    assert len(mesh.vertices) == len(vertices)  # welded back to the 16 grid points
    _, _, uses = mesh.edges()
    assert np.count_nonzero(uses == 1) == 12 and np.count_nonzero(uses == 2) == len(uses) - 12
    assert np.isclose(mesh.areas().sum(), 0.02 ** 2, rtol=1e-6)  # single precision in the file


def test_welding_merges_within_its_tolerance_only():
    vertices, faces = grid(1)
    copy = np.concatenate([vertices, vertices[[1, 3]] + 1e-9])  # two near-duplicates, as a second triangle uses
    faces = np.array([[0, 1, 3], [0, 5, 2]])
    welded = TriangleMesh.from_arrays(copy, faces)
    assert len(welded.vertices) == 4
    apart = TriangleMesh.from_arrays(copy, faces, weld=0.0)
    assert len(apart.vertices) == 6
    report = apart.quality()
    assert any("unwelded seam" in w for w in report.warnings)


def test_the_quality_report_names_the_triangle_and_the_fix():
    vertices, faces = grid(2)
    mesh = TriangleMesh.from_arrays(vertices, np.concatenate([faces, faces[[3]]]))
    report = mesh.quality()
    assert any("triangle 3 appears 2 times" in e for e in report.errors)
    with pytest.raises(InputError, match="remove the duplicates"):
        report.raise_errors("mesh[0]")
    flipped = faces.copy()
    flipped[2] = flipped[2, ::-1]
    assert any("opposite winding" in w for w in TriangleMesh.from_arrays(vertices, flipped).quality().warnings)
    millimetres = TriangleMesh.from_arrays(vertices * 1000.0, faces)
    assert any("scale = 1e-3" in e for e in millimetres.quality(domain=[[0, 0, 0], [0.01, 0.01, 0.01]]).errors)
    sliver = TriangleMesh.from_arrays([[0, 0, 0], [1, 0, 0], [0.5, 1e-4, 0]], [[0, 1, 2]])
    assert any("sliver" in w for w in sliver.quality().warnings)
    fin = TriangleMesh.from_arrays(np.concatenate([vertices, [[0.0, 0.0, 0.01]]]),
                                   np.concatenate([faces, [[4, 5, 9]]]))
    assert any("non-manifold" in w for w in fin.quality().warnings)
    assert TriangleMesh.from_arrays(vertices, faces).quality(0.001).errors == []


def test_a_triangle_without_area_is_refused_before_any_work():
    mesh = TriangleMesh.from_arrays([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 1, 3]], weld=0.0)
    p = Particles.create([[0.2, 0.2, 0.5]], 0.1, density=1000.0)
    with pytest.raises(InputError, match="mesh\\[0\\].*triangle 0"):
        Simulation(p, None, contact_model("linear", k_n=1e3, restitution=0.5), meshes=[MeshWall(mesh)], dt=1e-4)


def scenario(path, **mesh):
    return {"simulation": {"steps": 400, "dt": 2e-5, "gravity": [0.0, 0.0, -9.81]},
            "contact": {"model": "linear", "k_n": 100.0, "restitution": 0.5, "mu": 0.5},
            "particle": [{"position": [0.001, 0.0012, 0.0005 - 1e-7], "radius": 0.0005, "density": 2500.0,
                          "velocity": [0.01, 0.0, 0.0]}],
            "mesh": [{"file": str(path), **mesh}], "output": {"every": 100}}


def test_a_scenario_reads_scales_and_places_a_mesh(tmp_path):
    vertices, faces = grid()
    write_stl(tmp_path / "floor.stl", vertices * 1000.0, faces)  # in mm
    s = parse_scenario(scenario(tmp_path / "floor.stl", scale=1e-3, rotation_angle=90.0, offset=[0, 0, -1e-4]))
    mesh = s.meshes[0].mesh
    assert np.allclose(mesh.vertices[:, 2], -1e-4) and np.isclose(np.ptp(mesh.vertices[:, 0]), 0.02)
    sim = s.build()
    assert len(sim.walls) == len(faces) and sim.mesh_rows == [range(0, len(faces))]
    with pytest.raises(InputError, match="mesh\\[0\\].*scale = 1e-3"):
        parse_scenario(scenario(tmp_path / "floor.stl")).build()
    with pytest.raises(InputError, match="mesh\\[0\\].file"):
        parse_scenario(scenario(tmp_path / "missing.stl"))
    with pytest.raises(InputError, match="mesh\\[0\\].scal"):
        parse_scenario(scenario(tmp_path / "floor.stl", scal=1e-3))


def test_meshes_need_three_dimensions():
    vertices, faces = grid()
    p = Particles.create([[0.0, 0.0, 0.001]], 0.0005, density=2500.0)
    with pytest.raises(InputError, match="mesh: meshes need dimension = 3"):
        Simulation(p, None, contact_model("linear", k_n=1e2, restitution=0.5),
                   meshes=[MeshWall(TriangleMesh.from_arrays(vertices, faces))], dt=1e-5, dimension=2)


def test_a_turning_mesh_restarts_bit_for_bit(tmp_path):
    """A floor that turns about a tilted axis (its triangles' points, edges, spans and normals all turn) under
    spheres that slide on it: a checkpoint mid-run continues as the run that wrote it."""
    vertices, faces = grid(4)
    write_stl(tmp_path / "floor.stl", vertices, faces)
    data = scenario(tmp_path / "floor.stl", omega=[0.5, 0.0, 2.0], centre=[0.0, 0.0, 0.0])
    data["particle"] += [{"position": [-0.004, 0.003, 0.0005 - 1e-7], "radius": 0.0005, "density": 2500.0}]
    text = json.dumps(data)
    full = parse_scenario(data).build()
    full.run(200)
    write_checkpoint(tmp_path / "half.npz", full.state(), text)
    full.run(200)
    _, state = read_checkpoint(tmp_path / "half.npz")
    again = parse_scenario(data).build()
    again.load_state(state)
    again.run(200)
    assert np.count_nonzero(full.wall_contacts.state) == 2  # both spheres still on the floor
    for a, b in ((full.particles.position, again.particles.position), (full.particles.omega, again.particles.omega),
                 (full.walls.edge, again.walls.edge), (full.wall_contacts.history, again.wall_contacts.history)):
        assert np.array_equal(a, b)


def test_a_mesh_run_on_two_threads_is_the_same_every_time(tmp_path):
    """The mesh pass gives each particle's rows to one thread and the broad phase counts before it writes: two
    runs on two threads (with the parallel kernels) agree to the last bit."""
    vertices, faces = grid(6)
    write_stl(tmp_path / "floor.stl", vertices, faces)
    data = scenario(tmp_path / "floor.stl", omega=[0.0, 0.0, 3.0], centre=[0.0, 0.0, 0.0])
    rng = np.random.default_rng(3)
    data["particle"] = [{"position": [float(x), float(y), 0.0005 - 1e-7 + 0.0011 * k], "radius": 0.0005,
                         "density": 2500.0, "velocity": rng.normal(0.0, 0.05, 3).tolist()}
                        for k in range(3) for x in np.linspace(-0.008, 0.008, 6) for y in np.linspace(-0.008, 0.008, 6)]
    data["simulation"]["threads"] = 2  # the parallel kernels
    runs = []
    for _ in range(2):
        sim = parse_scenario(data).build()
        sim.run(400)
        runs.append(sim)
    assert np.count_nonzero(runs[0].wall_contacts.state) > 20
    assert np.array_equal(runs[0].particles.position, runs[1].particles.position)
    assert np.array_equal(runs[0].wall_contacts.history, runs[1].wall_contacts.history)
