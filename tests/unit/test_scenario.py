"""Scenario files: the documented example runs, bad input names its key, dt rules hold."""

import copy
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from graindem import InputError, load_scenario, parse_scenario
from graindem.cli import main

EXAMPLE = Path(__file__).parents[2] / "examples" / "two_spheres.toml"


def example() -> dict:
    return tomllib.loads(EXAMPLE.read_text())


def test_example_parses_with_resolved_values():
    sc = load_scenario(EXAMPLE)
    sim = sc.build()
    assert sim.dimension == 2
    (pp,) = sim.contact_types
    assert sim.dt == pytest.approx(pp.contact_time / 50)
    assert pp.restitution == pytest.approx(0.9)
    assert sc.steps(sim.dt) == math.ceil(4e-4 / sim.dt)


@pytest.mark.parametrize(
    "edit, key",
    [
        (lambda d: d["simulation"].update(dimenson=2), "simulation.dimenson"),
        (lambda d: d["contact"].update(k_n="stiff"), "contact.k_n"),
        (lambda d: d["contact"].pop("k_n"), "contact.k_n"),
        (lambda d: d["contact"].update(restitution=1.5), "contact.restitution"),
        (lambda d: d["contact"].update(gamma_n=3.0), "contact.restitution"),
        (lambda d: d["contact"].update(mu=-0.1), "contact.mu"),
        (lambda d: d["particle"][1].update(radius=-1.0), "particle[1].radius"),
        (lambda d: d["particle"][0].update(mass=1.0), "particle[0].density"),
        (lambda d: d["particle"][0].update(position=[0.0, 1.0]), "particle[0].position"),
        (lambda d: d["simulation"].update(steps=10), "simulation.duration"),
        (lambda d: d["simulation"].update(integrator="rk4"), "simulation.integrator"),
        (lambda d: d.update(wall=[{"point": [0, 0, 0], "normal": [0, 0, 0]}]), "wall[0].normal"),
        (lambda d: d.update(outputs={}), "outputs"),
        (lambda d: d["simulation"].update(dt=float("nan")), "simulation.dt"),
    ],
)
def test_bad_input_names_the_key(edit, key):
    data = copy.deepcopy(example())
    edit(data)
    with pytest.raises(InputError) as info:
        parse_scenario(data).build()
    assert info.value.key == key
    assert key in str(info.value)


def test_unknown_key_suggests_the_right_one():
    data = example()
    data["contact"]["restitusion"] = 0.9
    with pytest.raises(InputError, match="Did you mean 'restitution'"):
        parse_scenario(data)


def test_planar_rule_in_2d():
    data = example()
    data["particle"][0]["velocity"] = [1.0, 0.0, 0.5]
    with pytest.raises(InputError, match="velocity"):
        parse_scenario(data).build()


def test_dt_above_a_third_of_the_contact_time_is_refused_unless_forced():
    data = example()
    t_c = parse_scenario(data).build().contact_types[0].contact_time
    data["simulation"]["dt"] = t_c / 2.5
    with pytest.raises(InputError, match="t_c/3"):
        parse_scenario(data).build()
    data["simulation"]["allow_large_dt"] = True
    assert parse_scenario(data).build().warnings  # accepted, with a warning


def test_dt_above_a_tenth_warns():
    data = example()
    t_c = parse_scenario(data).build().contact_types[0].contact_time
    data["simulation"]["dt"] = t_c / 8
    assert "fewer than 10 steps" in parse_scenario(data).build().warnings[0]


def test_contact_time_gives_the_stiffness():
    data = example()
    del data["contact"]["k_n"]
    data["contact"]["contact_time"] = 1e-4
    (pp,) = parse_scenario(data).build().contact_types
    assert pp.contact_time == pytest.approx(1e-4, rel=1e-12)
    assert pp.restitution == pytest.approx(0.9, rel=1e-12)


def test_run_writes_csv_and_summary(tmp_path):
    assert main(["run", str(EXAMPLE), "--out", str(tmp_path)]) == 0
    particles = np.loadtxt(tmp_path / "particles.csv", delimiter=",", comments="#", skiprows=3)
    header = (tmp_path / "particles.csv").read_text().splitlines()[:3]
    assert "x [m]" in header[1] and header[2].startswith("step,time,id,x")
    assert particles.shape[1] == 15
    n_steps = load_scenario(EXAMPLE).steps(load_scenario(EXAMPLE).build().dt)
    assert particles.shape[0] == 2 * (n_steps + 1)
    contacts = np.loadtxt(tmp_path / "contacts.csv", delimiter=",", comments="#", skiprows=3)
    assert contacts.shape[1] == 13 and len(contacts) > 20
    assert set(np.unique(contacts[:, 2:4])) == {0.0, 1.0}
    import json

    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "completed"
    assert summary["simulation"]["contact_types"][0]["restitution"] == pytest.approx(0.9)
    assert not list(tmp_path.glob("*.part")) and not list(tmp_path.glob("*.tmp"))


def test_cli_error_is_one_paragraph_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(EXAMPLE.read_text().replace("k_n = 3e5", "k_n = -3e5"))
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "contact.k_n" in err and "Traceback" not in err


def test_cli_reports_broken_toml_with_its_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[simulation]\ndt = \n")
    assert main(["validate", str(bad)]) == 2
    assert "line 2" in capsys.readouterr().err


HERTZ = Path(__file__).parents[2] / "examples" / "oblique_impact_hertz.toml"


def test_hertz_example_resolves_materials():
    sim = load_scenario(HERTZ).build()
    (pw,) = sim.contact_types
    assert pw.kind == "particle-wall" and pw.restitution == pytest.approx(0.98, rel=1e-9)
    assert sim.particles.mass[0] == pytest.approx(4000.0 * 4.0 / 3.0 * math.pi * 0.0025**3)
    assert math.isfinite(pw.rayleigh_time) and sim.dt <= 0.2 * pw.rayleigh_time + 1e-18


def test_hertz_material_needs_no_density_when_its_particles_give_theirs():
    """The law uses the particles' mass, and their own density in the Rayleigh time that bounds dt."""
    data = tomllib.loads(HERTZ.read_text())
    del data["material"][0]["density"]
    data["particle"][0]["density"] = 4000.0
    sim = parse_scenario(data).build()
    assert sim.dt == load_scenario(HERTZ).build().dt
    assert sim.particles.mass[0] == pytest.approx(4000.0 * 4.0 / 3.0 * math.pi * 0.0025**3)


@pytest.mark.parametrize(
    "edit, key",
    [
        (lambda d: d["particle"][0].update(material="steel"), "particle[0].material"),
        (lambda d: d["contact"].update(k_n=1e5), "contact.k_n"),
        (lambda d: d["material"][0].update(poisson_ratio=0.5), "material[0].poisson_ratio"),
        (lambda d: d["material"][0].pop("youngs_modulus"), "material[0].youngs_modulus"),
        (lambda d: d["material"].append({"name": "alumina", "rigid": True}), "material[2].name"),
        (lambda d: d["wall"][0].pop("material"), "wall[0].material"),
        (lambda d: d["material"][0].update(youngs_modulus=-1.0), "material[0].youngs_modulus"),
    ],
)
def test_bad_hertz_input_names_the_key(edit, key):
    data = tomllib.loads(HERTZ.read_text())
    edit(data)
    with pytest.raises(InputError) as info:
        parse_scenario(data).build()
    assert info.value.key == key
