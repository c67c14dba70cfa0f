"""Set-up: lattice and random fills from scenario tables, and particles from LAMMPS data files."""

import math

import numpy as np
import pytest

from graindem.errors import InputError
from graindem.experiments import bench, settle
from graindem.generate import Diameters, random_diameters
from graindem.io import read_lammps_data
from graindem.neighbor import brute_force_pairs
from graindem.scenario import parse_scenario

BOX = {"box_min": [0.0, 0.0, 0.0], "box_max": [0.02, 0.01, 0.03]}


def _scenario(fills, dimension=3):
    return parse_scenario({"simulation": {"dimension": dimension, "duration": 1e-3},
                           "contact": {"k_n": 1e4, "restitution": 0.5}, "fill": fills})


def _assert_inside_and_apart(p, lo, hi, dimension=3):
    x, r = p.position[:, :dimension], p.radius[:, None]
    assert np.all(x - r >= np.array(lo[:dimension]) - 1e-15)
    assert np.all(x + r <= np.array(hi[:dimension]) + 1e-15)
    assert len(brute_force_pairs(p.position, p.radius, 0.0)) == 0  # no two spheres overlap


def test_lattice_fills_the_box_at_the_given_spacing():
    p = _scenario([{"kind": "lattice", **BOX, "radius": 0.001, "spacing": 0.0025, "density": 2500.0}]).particles
    # centres from R to L - R in steps of 2.5 mm: 8 x 4 x 12
    assert len(p) == 8 * 4 * 12
    _assert_inside_and_apart(p, BOX["box_min"], BOX["box_max"])
    assert np.allclose(np.unique(np.round(np.diff(np.unique(p.position[:, 0])), 12)), 0.0025)
    assert p.mass[0] == pytest.approx(2500.0 * 4.0 / 3.0 * math.pi * 0.001**3)


@pytest.mark.parametrize("distribution", ["uniform", "normal", "lognormal"])
def test_random_fill_reaches_the_solid_fraction_without_overlaps(distribution):
    fill = {"kind": "random", **BOX, "diameter": 0.002, "diameter_std": 0.0004, "diameter_distribution": distribution,
            "solid_fraction": 0.3, "seed": 3, "density": 2500.0}
    p = _scenario([fill]).particles
    _assert_inside_and_apart(p, BOX["box_min"], BOX["box_max"])
    volume = 0.02 * 0.01 * 0.03
    solid = np.sum(4.0 / 3.0 * np.pi * p.radius**3)
    assert 0.3 * volume <= solid <= 0.3 * volume + 4.0 / 3.0 * np.pi * p.radius.max() ** 3
    # the same seed gives the same bed
    assert np.array_equal(_scenario([fill]).particles.position, p.position)


@pytest.mark.parametrize("distribution", ["normal", "lognormal"])
def test_diameter_distributions_have_the_requested_mean_and_spread(distribution):
    """Sample mean and standard deviation within 4 standard errors (bounds at 5 std clip very little)."""
    d = random_diameters(Diameters(distribution, 1.0e-3, 2.0e-4, (1e-6, 2.0e-3)), np.random.default_rng(1), count=20000)
    assert len(d) == 20000
    se = 2.0e-4 / math.sqrt(len(d))
    assert abs(d.mean() - 1.0e-3) < 4 * se
    assert abs(d.std() - 2.0e-4) < 4 * se * math.sqrt(2.0)


def test_random_fill_in_2d_uses_area_fraction():
    box = {"box_min": [0.0, 0.0, 0.0], "box_max": [0.05, 0.05, 0.0]}
    p = _scenario([{"kind": "random", **box, "diameter": 0.002, "solid_fraction": 0.4, "density": 2500.0}],
                  dimension=2).particles
    assert np.all(p.position[:, 2] == 0.0)
    _assert_inside_and_apart(p, box["box_min"], box["box_max"], dimension=2)
    assert np.sum(np.pi * p.radius**2) >= 0.4 * 0.05 * 0.05


def test_an_impossible_fill_names_the_key():
    with pytest.raises(InputError, match=r"fill\[0\]\.solid_fraction.*jams near 0\.38"):
        _scenario([{"kind": "random", **BOX, "diameter": 0.002, "solid_fraction": 0.45, "density": 2500.0}])
    with pytest.raises(InputError, match=r"fill\[0\]\.spacing"):
        _scenario([{"kind": "lattice", **BOX, "radius": 0.001, "spacing": 0.0015, "density": 2500.0}])
    with pytest.raises(InputError, match=r"fill\[0\]\.density"):
        _scenario([{"kind": "lattice", **BOX, "radius": 0.001}])


def test_lammps_data_file_reads_back_the_case_exactly(tmp_path):
    case = settle.generate(2000)
    bench.write_lammps_case(case, tmp_path)
    ids, types, p = read_lammps_data(tmp_path / "lammps.data")
    assert np.array_equal(ids, np.arange(1, 2001)) and np.all(types == 1)
    assert np.array_equal(p.position, case.position)
    assert np.array_equal(p.velocity, case.velocity)
    assert np.all(p.radius == 0.5 * settle.DIAMETER)
    scenario = parse_scenario({"simulation": {"duration": 1e-3, "particles_file": str(tmp_path / "lammps.data")},
                               "contact": {"k_n": 75.0, "restitution": 0.5}})
    assert np.array_equal(scenario.particles.position, case.position)


def test_lammps_data_errors_name_the_line(tmp_path):
    path = tmp_path / "bad.data"
    path.write_text("title\n\n2 atoms\n\nAtoms # sphere\n\n1 1 0.001 2500 0 0 0\n2 1 0.001 2500 0 0\n")
    with pytest.raises(InputError, match="line 8: expected 7 fields"):
        read_lammps_data(path)
    path.write_text("title\n\n1 atoms\n\nAtoms # atomic\n\n1 1 0 0 0\n")
    with pytest.raises(InputError, match="only atom_style sphere"):
        read_lammps_data(path)
