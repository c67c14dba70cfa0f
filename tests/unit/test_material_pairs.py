"""[[material_pair]] overrides: friction and restitution of one pair of materials, the others untouched."""

import numpy as np
import pytest

from graindem._kernels.layout import ALPHA, MU
from graindem.errors import InputError
from graindem.scenario import parse_scenario

MATERIALS = [{"name": "alumina", "youngs_modulus": 3.8e11, "poisson_ratio": 0.23, "density": 4000.0},
             {"name": "iron", "youngs_modulus": 1.0e11, "poisson_ratio": 0.25, "density": 7000.0},
             {"name": "table", "rigid": True}]


def _drop(pairs, contact=None, duration=1e-4):
    """An alumina and an iron sphere falling onto a rigid table, far apart."""
    r = 0.0025
    particles = [{"position": [x, 0.0, r + 1e-5], "velocity": [0.0, 0.0, -1.0], "radius": r, "material": m}
                 for x, m in ((0.0, "alumina"), (0.05, "iron"))]
    return parse_scenario({
        "simulation": {"duration": duration},
        "contact": contact or {"model": "hertz_mindlin", "restitution": 0.9, "mu": 0.3},
        "material": MATERIALS, "material_pair": pairs, "particle": particles,
        "wall": [{"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "material": "table"}],
    })


def test_hertz_pair_restitution_and_friction_act_on_that_pair_only():
    scenario = _drop([{"materials": ["table", "alumina"], "restitution": 0.5, "mu": 0.1}])
    sim = scenario.build()
    assert sim.table[0, 2, MU] == sim.table[2, 0, MU] == 0.1
    assert sim.table[1, 2, MU] == 0.3
    assert sim.table[0, 2, ALPHA] > sim.table[1, 2, ALPHA]
    sim.run(scenario.steps(sim.dt))
    rebound = sim.particles.velocity[:, 2]
    # the exact restitution mapping, at dt = t_c/50: within the second-order error of T3 (0.5 %)
    assert rebound[0] == pytest.approx(0.5, rel=5e-3)
    assert rebound[1] == pytest.approx(0.9, rel=5e-3)


def test_linear_pair_restitution_replaces_gamma_n_for_that_pair():
    contact = {"model": "linear", "k_n": 1e5, "gamma_n": 0.0, "mu": 0.2}
    scenario = _drop([{"materials": ["iron", "table"], "restitution": 0.6}], contact, duration=6e-4)
    sim = scenario.build()
    law = scenario.contact_law()
    assert law.collision(1e-3, 1e-3, 1.0, 1, 2).restitution == pytest.approx(0.6, rel=1e-9)
    assert law.collision(1e-3, 1e-3, 1.0, 0, 2).restitution == pytest.approx(1.0, rel=1e-9)
    sim.run(scenario.steps(sim.dt))
    assert sim.particles.velocity[1, 2] == pytest.approx(0.6, rel=5e-3)
    assert sim.particles.velocity[0, 2] == pytest.approx(1.0, rel=5e-3)
    assert np.all(sim.table[:, :, MU] == 0.2)


@pytest.mark.parametrize("pairs, key", [
    ([{"materials": ["alumina", "glass"], "mu": 0.1}],
     r"material_pair\[0\]\.materials.*no \[\[material\]\] is named 'glass'"),
    ([{"materials": ["alumina", "table"], "mu": 0.1}, {"materials": ["table", "alumina"], "mu": 0.2}],
     r"material_pair\[1\]\.materials.*twice"),
    ([{"materials": ["alumina", "table"]}], r"material_pair\[0\].*sets nothing"),
    ([{"materials": ["alumina"], "mu": 0.1}], r"material_pair\[0\]\.materials.*two material names"),
    ([{"materials": ["alumina", "table"], "restitution": 1.5}], r"material_pair\[0\]\.restitution"),
])
def test_bad_pairs_name_the_key(pairs, key):
    with pytest.raises(InputError, match=key):
        _drop(pairs)
