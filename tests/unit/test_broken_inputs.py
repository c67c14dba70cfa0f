"""A matrix of broken inputs, each refused before any work starts by the command line: exit code 2 and one
paragraph that names the key (or the file and line) and the fix, with no traceback."""

import io
import json
import shutil
import struct
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from graindem import InputError, Material, contact_model
from graindem.cli import main
from graindem.io import read_checkpoint

EXAMPLE = Path(__file__).parents[2] / "examples" / "two_spheres.toml"
HERTZ = Path(__file__).parents[2] / "examples" / "oblique_impact_hertz.toml"


def _set(path, value):
    def edit(d):
        node = d
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return edit


def _drop(path):
    def edit(d):
        node = d
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]
    return edit


CASES = [
    # (name, base, edit, text the message must contain)
    ("unknown key", EXAMPLE, _set(["simulation", "dimenson"], 2), "simulation.dimenson"),
    ("unknown section", EXAMPLE, _set(["contacts"], {}), "contacts"),
    ("wrong type", EXAMPLE, _set(["contact", "k_n"], "stiff"), "contact.k_n"),
    ("bool as number", EXAMPLE, _set(["contact", "mu"], True), "contact.mu"),
    ("missing stiffness", EXAMPLE, _drop(["contact", "k_n"]), "contact.k_n"),
    ("missing radius", EXAMPLE, _drop(["particle", 0, "radius"]), "particle[0].radius"),
    ("missing position", EXAMPLE, _drop(["particle", 1, "position"]), "particle[1].position"),
    ("no duration", EXAMPLE, _drop(["simulation", "duration"]), "simulation.duration"),
    ("both duration and steps", EXAMPLE, _set(["simulation", "steps"], 10), "simulation.duration"),
    ("negative radius", EXAMPLE, _set(["particle", 0, "radius"], -0.001), "particle[0].radius"),
    ("zero radius", EXAMPLE, _set(["particle", 0, "radius"], 0.0), "particle[0].radius"),
    ("negative density", EXAMPLE, _set(["particle", 0, "density"], -2500.0), "particle[0].density"),
    ("zero mass", EXAMPLE, lambda d: (d["particle"][0].pop("density"), d["particle"][0].update(mass=0.0)),
     "particle[0].mass"),
    ("mass and density", EXAMPLE, _set(["particle", 0, "mass"], 1.0), "particle[0].density"),
    ("negative stiffness", EXAMPLE, _set(["contact", "k_n"], -3e5), "contact.k_n"),
    ("restitution above 1", EXAMPLE, _set(["contact", "restitution"], 1.2), "contact.restitution"),
    ("restitution zero", EXAMPLE, _set(["contact", "restitution"], 0.0), "contact.restitution"),
    ("negative friction", EXAMPLE, _set(["contact", "mu"], -0.1), "contact.mu"),
    ("negative k_t", EXAMPLE, _set(["contact", "k_t"], -1.0), "contact.k_t"),
    ("restitution and gamma_n", EXAMPLE, _set(["contact", "gamma_n"], 10.0), "contact.restitution"),
    ("non-finite number", EXAMPLE, _set(["contact", "k_n"], float("inf")), "contact.k_n"),
    ("nan position", EXAMPLE, _set(["particle", 0, "position"], [float("nan"), 0.0, 0.0]), "particle[0].position"),
    ("short vector", EXAMPLE, _set(["particle", 0, "velocity"], [1.0, 0.0]), "particle[0].velocity"),
    ("dimension 4", EXAMPLE, _set(["simulation", "dimension"], 4), "simulation.dimension"),
    ("2D with z velocity", EXAMPLE, _set(["particle", 0, "velocity"], [1.0, 0.0, 0.1]), "velocity"),
    ("unknown integrator", EXAMPLE, _set(["simulation", "integrator"], "rk4"), "simulation.integrator"),
    ("dt too large", EXAMPLE, _set(["simulation", "dt"], 3e-5), "t_c/3"),
    ("negative dt", EXAMPLE, _set(["simulation", "dt"], -1e-7), "simulation.dt"),
    ("zero wall normal", EXAMPLE, _set(["wall"], [{"point": [0, 0, 0], "normal": [0, 0, 0]}]), "wall[0].normal"),
    ("overlapping particles", EXAMPLE, _set(["particle", 1, "position"], [-0.00175, 0.0, 0.0]), "overlap"),
    ("particle behind a wall", EXAMPLE, _set(["wall"], [{"point": [0, 0.01, 0], "normal": [0, 1, 0]}]),
     "behind wall 0"),
    ("output every 0", EXAMPLE, _set(["output", "every"], 0), "output.every"),
    ("checkpoint without every", EXAMPLE, _set(["checkpoint"], {"keep": 2}), "checkpoint.every"),
    ("poisson ratio 0.5", HERTZ, _set(["material", 0, "poisson_ratio"], 0.5), "material[0].poisson_ratio"),
    ("poisson ratio -1", HERTZ, _set(["material", 0, "poisson_ratio"], -1.0), "material[0].poisson_ratio"),
    ("unknown material", HERTZ, _set(["particle", 0, "material"], "steel"), "particle[0].material"),
    ("linear key in hertz", HERTZ, _set(["contact", "k_n"], 1e5), "contact.k_n"),
    ("duplicate material", HERTZ, lambda d: d["material"].append({"name": "alumina", "rigid": True}),
     "material[2].name"),
    ("missing particles file", EXAMPLE, _set(["simulation", "particles_file"], "nowhere.csv"), "nowhere.csv"),
    ("2D wall moving along z", EXAMPLE, _set(["wall"], [{"point": [0, -0.01, 0], "normal": [0, 1, 0],
                                                         "velocity": [0, 0, 0.1]}]), "wall.velocity"),
    ("negative rolling resistance", EXAMPLE, _set(["contact", "mu_roll"], -0.1), "contact.mu_roll"),
    ("cylinder without an axis", EXAMPLE, _set(["wall"], [{"kind": "cylinder", "point": [0, 0, 0], "radius": 0.05}]),
     "wall[0].axis"),
    ("cylinder without a radius", EXAMPLE, _set(["wall"], [{"kind": "cylinder", "point": [0, 0, 0],
                                                             "axis": [0, 0, 1]}]), "wall[0].radius"),
    ("plane with an axis", EXAMPLE, _set(["wall"], [{"point": [0, -0.01, 0], "normal": [0, 1, 0],
                                                     "axis": [0, 0, 1]}]), "wall[0].axis"),
    ("2D cylinder across the plane", EXAMPLE, _set(["wall"], [{"kind": "cylinder", "point": [0, 0, 0],
                                                                "axis": [1, 0, 0], "radius": 0.05}]), "wall.axis"),
    ("2D wall turning out of the plane", EXAMPLE, _set(["wall"], [{"point": [0, -0.01, 0], "normal": [0, 1, 0],
                                                                    "omega": [1.0, 0, 0]}]), "wall.omega"),
    ("velocity and displacement table", EXAMPLE, _set(["wall"], [{"point": [0, -0.01, 0], "normal": [0, 1, 0],
                                                                   "velocity": [0.1, 0, 0],
                                                                   "displacement": [[0, 0, 0, 0], [1, 0, 0, 0]]}]),
     "wall[0].displacement"),
    ("displacement times not increasing", EXAMPLE, _set(["wall"], [{"point": [0, -0.01, 0], "normal": [0, 1, 0],
                                                                     "displacement": [[0, 0, 0, 0], [0, 0.1, 0, 0]]}]),
     "wall[0].displacement"),
    ("rectangle without half widths", EXAMPLE, _set(["wall"], [{"kind": "rectangle", "point": [0, -0.01, 0],
                                                                 "normal": [0, 1, 0], "edge": [1, 0, 0]}]),
     "wall[0].half_widths"),
    ("disc with an axis", EXAMPLE, _set(["wall"], [{"kind": "disc", "point": [0, -0.01, 0], "normal": [0, 1, 0],
                                                    "radius": 0.01, "axis": [0, 0, 1]}]), "wall[0].axis"),
    ("cohesion without tension", EXAMPLE, lambda d: d["contact"].update(cohesion=10.0, no_tension=True),
     "cohesion"),
    ("JKR with the linear law", EXAMPLE, _set(["contact", "work_of_adhesion"], 0.1), "contact.work_of_adhesion"),
    ("fill without a radius", EXAMPLE, _set(["fill"], [{"kind": "lattice", "box_min": [0, 0, 0],
                                                        "box_max": [0.01, 0.01, 0], "density": 2500.0}]),
     "fill[0].radius"),
    ("inlet without a rate", EXAMPLE, _set(["inlet"], [{"box_min": [0, 0.01, 0], "box_max": [0.01, 0.02, 0],
                                                         "diameter": 0.001, "density": 2500.0}]),
     "inlet[0].mass_rate"),
]


@pytest.mark.parametrize("name, base, edit, expected", CASES, ids=[c[0] for c in CASES])
def test_broken_input_is_refused_with_a_clear_message(tmp_path, name, base, edit, expected):
    data = tomllib.loads(base.read_text())
    edit(data)
    scenario = tmp_path / "scenario.toml"
    scenario.write_bytes(tomli_w.dumps(data).encode())
    done = subprocess.run([sys.executable, "-m", "graindem.cli", "run", str(scenario), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert expected in done.stderr
    assert "Traceback" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1  # one paragraph
    assert not (tmp_path / "o" / "particles.csv").exists()


def test_matrix_is_large_enough():
    assert len(CASES) >= 30


@pytest.mark.parametrize("content, expected", [
    ("id,x,y\n1,0,0\n", "missing column(s) z, vx"),
    ("id,x,y,z,vx,vy,vz,radius,density\n1,0,0,0,0,0,0,0.001,2500\n2,0,0,oops,0,0,0,0.001,2500\n", "line 3"),
    ("id,x,y,z,vx,vy,vz,radius,density\n1,0,0,0,0,0,0,0.001,2500\n1,1,0,0,0,0,0,0.001,2500\n", "id 1 appears twice"),
    ("id,x,y,z,vx,vy,vz,radius,density\n1,0,0,0,0,0,0,-0.001,2500\n", "line 2: radius"),
    ("id,x,y,z,vx,vy,vz,radius,density\n1,0,0,0,0,0,0,0.001\n", "line 2: expected 9 fields"),
])
def test_broken_particles_file(tmp_path, content, expected):
    (tmp_path / "p.csv").write_text(content)
    data = tomllib.loads(EXAMPLE.read_text())
    data["particle"] = []
    data["simulation"]["particles_file"] = "p.csv"
    (tmp_path / "s.toml").write_bytes(tomli_w.dumps(data).encode())
    done = subprocess.run([sys.executable, "-m", "graindem.cli", "validate", str(tmp_path / "s.toml")],
                          capture_output=True, text=True)
    assert done.returncode == 2 and expected in done.stderr and "Traceback" not in done.stderr


def test_unwritable_output_directory(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    done = subprocess.run([sys.executable, "-m", "graindem.cli", "run", str(EXAMPLE), "--out", str(blocker / "o")],
                          capture_output=True, text=True)
    assert done.returncode == 2 and "--out" in done.stderr and "Traceback" not in done.stderr



# ---------------------------------------------------------------- checkpoints given to --restart

FIRST, LAST = "checkpoint-000000050.npz", "checkpoint-000000100.npz"


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory):
    """The output directory of a run of the two-sphere example that wrote complete checkpoints after steps 50
    and 100."""
    root = tmp_path_factory.mktemp("checkpoints")
    data = tomllib.loads(EXAMPLE.read_text())
    del data["simulation"]["duration"]
    data["simulation"]["steps"] = 100
    data["checkpoint"] = {"every": 50}
    (root / "s.toml").write_bytes(tomli_w.dumps(data).encode())
    assert main(["run", str(root / "s.toml"), "--out", str(root / "run"), "--quiet"]) == 0
    assert sorted(p.name for p in (root / "run").glob("checkpoint-*.npz")) == [FIRST, LAST]
    return root / "run"


def _bytes(change):
    """Replace the newest checkpoint by ``change`` of its bytes."""
    def edit(run):
        path = run / LAST
        path.write_bytes(change(path.read_bytes()))
        return path
    return edit


def _members(change):
    """Replace the newest checkpoint by an .npz of ``change`` of its members."""
    def edit(run):
        path = run / LAST
        with np.load(path) as data:
            members = {k: data[k] for k in data.files}
        change(members)
        with open(path, "wb") as f:
            np.savez(f, **members)
        return path
    return edit


def _damage_clock(content: bytes) -> bytes:
    """One bit of the data of the member clock changed: its CRC no longer matches."""
    with zipfile.ZipFile(io.BytesIO(content)) as archive:
        info = archive.getinfo("clock.npy")
    # the data follow the 30-byte local header, whose last fields are the lengths of the name and extra field
    name_length, extra_length = struct.unpack("<HH", content[info.header_offset + 26:info.header_offset + 30])
    data = bytearray(content)
    data[info.header_offset + 30 + name_length + extra_length + info.compress_size - 1] ^= 1
    return bytes(data)


CHECKPOINT_CASES = [
    # (name, edit of the run directory returning the path given to --restart, what the message says is wrong,
    #  the checkpoint it names to restart from instead)
    ("truncated", _bytes(lambda b: b[:len(b) // 2]), "it is truncated", FIRST),
    ("empty", _bytes(lambda b: b""), "the file is empty", FIRST),
    ("not a zip", _bytes(lambda b: b"[simulation]\ndimension = 2\n"), "it is not a zip archive", FIRST),
    ("damaged member", _bytes(_damage_clock), "its member clock cannot be read (Bad CRC-32", FIRST),
    ("missing member", _members(lambda m: m.pop("clock")), "it lacks the member clock", FIRST),
    ("a foreign .npz", _members(lambda m: (m.clear(), m.update(a=np.zeros(3)))),
     "it lacks the members format, version, scenario, particles.position", FIRST),
    ("other format", _members(lambda m: m.update(format=np.array("graindem-checkpoint-0"))),
     "it was written in another format, 'graindem-checkpoint-0', and this graindem reads 'graindem-checkpoint'",
     FIRST),
    ("newer version", _members(lambda m: m.update(version=np.array(99))), "it is of format version 99, newer", FIRST),
    ("scenario not JSON", _members(lambda m: m.update(scenario=np.array("{[simulation]"))),
     "its member scenario is not the JSON text of a scenario", FIRST),
    ("missing file", lambda run: run / "checkpoint-000000150.npz", "there is no such file", LAST),
    ("a directory", lambda run: run, "it is a directory", LAST),
]


@pytest.mark.parametrize("name, edit, wrong, earlier", CHECKPOINT_CASES, ids=[c[0] for c in CHECKPOINT_CASES])
def test_broken_checkpoint_is_refused_naming_an_earlier_one(tmp_path, capsys, checkpoints, name, edit, wrong,
                                                             earlier):
    run = tmp_path / "run"
    shutil.copytree(checkpoints, run)
    given = edit(run)
    assert main(["run", "--restart", str(given), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"graindem: error: {given}: is not a complete graindem checkpoint: {wrong}")
    assert f"restart from it with graindem run --restart {run / earlier} --out DIR" in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1  # one paragraph
    assert not (tmp_path / "o").exists()  # refused before any work started


def test_broken_checkpoint_without_a_complete_earlier_one(tmp_path, capsys, checkpoints):
    """An earlier checkpoint that is itself incomplete is not offered."""
    run = tmp_path / "run"
    shutil.copytree(checkpoints, run)
    for name in (FIRST, LAST):
        (run / name).write_bytes((run / name).read_bytes()[:1000])
    assert main(["run", "--restart", str(run / LAST), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"{run / LAST}: is not a complete graindem checkpoint: it is truncated" in err
    assert "There is no complete checkpoint of an earlier step beside it" in err
    assert FIRST not in err


def test_reading_a_broken_checkpoint_raises_input_error(tmp_path, checkpoints):
    """The Python API's loader raises the same InputError, not zipfile's BadZipFile."""
    path = tmp_path / LAST
    path.write_bytes((checkpoints / LAST).read_bytes()[:1000])
    with pytest.raises(InputError, match="it is truncated") as info:
        read_checkpoint(path)
    assert info.value.key == str(path)


# ---------------------------------------------------------------- materials: what the contact law uses


def test_a_linear_material_needs_only_a_density(tmp_path, capsys):
    data = tomllib.loads(EXAMPLE.read_text())
    data["material"] = [{"name": "glass", "density": 2500.0}]
    for particle in data["particle"]:
        del particle["density"]
        particle["material"] = "glass"
    (tmp_path / "s.toml").write_bytes(tomli_w.dumps(data).encode())
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o"), "--quiet"]) == 0, capsys.readouterr()
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["steps_done"] > 0
    assert Material("glass", density=2500.0).youngs_modulus is None  # the Python API alike


@pytest.mark.parametrize("key", ["youngs_modulus", "poisson_ratio"])
def test_a_hertz_material_without_elastic_constants_is_refused(tmp_path, capsys, key):
    data = tomllib.loads(HERTZ.read_text())
    del data["material"][0][key]
    (tmp_path / "s.toml").write_bytes(tomli_w.dumps(data).encode())
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f'material[0].{key}: is required by the contact law contact.model = "hertz_mindlin"' in err
    assert "give 'alumina' its" in err and "rigid = true" in err and 'contact.model = "linear"' in err
    assert not (tmp_path / "o" / "particles.csv").exists()
    # the Python API alike: the law checks its materials
    given = {"youngs_modulus": 3.8e11, "poisson_ratio": 0.23}
    del given[key]
    with pytest.raises(InputError, match='required by the contact law contact.model = "hertz_mindlin"') as info:
        contact_model("hertz_mindlin", materials=(Material("alumina", density=4000.0, **given),), restitution=0.9)
    assert info.value.key == f"material[0].{key}"
