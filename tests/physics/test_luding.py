"""Luding's elasto-plastic adhesive normal law: the scalar law, the restitution sqrt(k_1/k_2), the energy ledger
with the plastic loss, the scenario keys, and a checkpoint round trip bit for bit."""

import math

import numpy as np
import pytest

from graindem import InputError, parse_scenario
from graindem._kernels.luding import luding_force
from graindem.cli import main
from graindem.contact import contact_model
from graindem.experiments.verify.luding import K_LOADING, _impact
from graindem.io import read_checkpoint

K1, K2, KC = 100.0, 400.0, 50.0
force = luding_force.py_func  # the scalar law itself, without compiling


def test_loading_follows_k1_and_raises_the_largest_overlap():
    assert force(1e-3, 0.0, K1, K2, KC) == (K1 * 1e-3, 1e-3)
    assert force(2e-3, 1e-3, K1, K2, KC) == (K1 * 2e-3, 2e-3)


def test_unloading_follows_k2_to_zero_at_the_plastic_overlap():
    delta_max = 2e-3
    delta_0 = (1.0 - K1 / K2) * delta_max
    f, memory = force(1.8e-3, delta_max, K1, K2, KC)
    assert f == pytest.approx(K2 * (1.8e-3 - delta_0), rel=1e-14) and memory == delta_max
    assert force(delta_0, delta_max, K1, K2, KC)[0] == pytest.approx(0.0, abs=1e-15)
    # reloading below delta_max follows the same line
    assert force(1.9e-3, delta_max, K1, K2, KC)[0] == pytest.approx(K2 * (1.9e-3 - delta_0), rel=1e-14)


def test_the_adhesive_branch_caps_the_tension_and_moves_the_memory_down():
    delta_max = 2e-3
    f, memory = force(1e-3, delta_max, K1, K2, KC)  # k2 (delta - delta_0) = -0.2 N is below -kc delta = -0.05 N
    assert f == -KC * 1e-3
    assert memory < delta_max
    # the unloading line through the new memory passes through this point
    assert K2 * (1e-3 - (1.0 - K1 / K2) * memory) == pytest.approx(f, rel=1e-12)
    assert force(0.0, memory, K1, K2, KC) == (0.0, memory)  # the contact ends with the overlap


def test_an_elastic_law_is_the_linear_spring():
    """k_2 = k_1: no plastic overlap, the adhesive branch never reached."""
    for delta in (1e-4, 5e-4, 2e-3):
        assert force(delta, 2e-3, K1, K1, KC)[0] == pytest.approx(K1 * delta, rel=1e-14)


@pytest.mark.parametrize("ratio", [1.0, 2.0, 4.0])
def test_restitution_is_the_root_of_the_stiffness_ratio_at_second_order(ratio):
    """Within 1e-3 at dt = t_c / 50, and the error shrinks about fourfold (at least threefold) at t_c / 100."""
    errors = []
    for steps in (50.0, 100.0):
        sim, _, _, _ = _impact(ratio * K_LOADING, 0.0, 0.1, steps)
        v = sim.particles.velocity
        errors.append(abs((v[1, 0] - v[0, 0]) / 0.1 - math.sqrt(1.0 / ratio)))
    assert errors[0] < 1e-3 * math.sqrt(1.0 / ratio)
    if errors[0] > 1e-6:  # k_2 = k_1 is the linear spring, exact to rounding
        assert errors[1] < errors[0] / 3.0


def _pile(extra: str = "") -> str:
    lines = [f"""
[simulation]
dt = 2e-5
steps = 6000
gravity = [0.0, 0.0, -9.81]

[contact]
model = "luding"
k_loading = 75.0
k_unloading = 300.0
k_adhesive = 20.0
gamma_n = 5.0
k_t = 21.4
mu = 0.5
{extra}
"""]
    rng = np.random.default_rng(5)
    for k in range(36):
        x, y, z = (k % 3) * 1.05e-3, ((k // 3) % 3) * 1.05e-3, (k // 9) * 1.05e-3 + 6e-4
        vx, vy, vz = (float(v) for v in rng.normal(0, 0.05, 3))
        lines.append(f"[[particle]]\nposition = [{x!r}, {y!r}, {z!r}]\nvelocity = [{vx!r}, {vy!r}, {vz!r}]\n"
                     "radius = 0.0005\ndensity = 2500.0\n")
    lines.append("[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\n")
    return "\n".join(lines)


def test_the_energy_ledger_books_the_plastic_loss_at_second_order():
    """A sticky frictional pile falling onto a floor: kinetic, potential, elastic and dissipated energy add up to
    the start, but for the ledger's own error, which is second order in dt (measured: -0.57 % of the energy moved
    at dt = 2e-5 s, about t_c / 15, and -0.15 % at 1e-5 s; the linear law's on the same pile: -0.43 % and -0.13 %),
    while the plastic loss and the dashpot take most of it."""
    import tomllib

    errors = []
    for dt in (2e-5, 1e-5):
        data = tomllib.loads(_pile())
        data["simulation"].update(dt=dt, steps=round(0.12 / dt))
        sim = parse_scenario(data).build()
        start = sim.energy_ledger()
        sim.run(data["simulation"]["steps"])
        end = sim.energy_ledger()
        moved = start["kinetic"] + start["potential"] - end["kinetic"] - end["potential"]
        assert end["dissipated_normal_damping"] > 0.5 * moved  # the dashpot and the plastic deformation
        errors.append(abs(end["total"] - start["total"]) / moved)
    assert errors[1] < 3e-3 and errors[1] < errors[0] / 3.0


def test_bad_keys_name_the_key():
    with pytest.raises(InputError) as err:
        contact_model("luding", k_loading=100.0, k_unloading=50.0, gamma_n=0.0)
    assert err.value.key == "contact.k_unloading"
    with pytest.raises(InputError) as err:
        contact_model("luding", k_loading=100.0, k_unloading=200.0, k_adhesive=10.0, gamma_n=0.0, no_tension=True)
    assert err.value.key == "contact.k_adhesive"
    with pytest.raises(InputError) as err:
        contact_model("luding", k_n=100.0, k_unloading=200.0, gamma_n=0.0)
    assert err.value.key == "contact.k_n" and "linear" in str(err.value)


def test_a_checkpoint_round_trip_is_bit_for_bit(tmp_path):
    """The contact histories carry the plastic memory: a run of 2N steps equals N steps and a restart."""
    scenario = tmp_path / "pile.toml"
    scenario.write_text(_pile("[checkpoint]\nevery = 3000\n"))
    assert main(["run", str(scenario), "--out", str(tmp_path / "full")]) == 0
    assert main(["run", "--restart", str(tmp_path / "full" / "checkpoint-000003000.npz"),
                 "--out", str(tmp_path / "again")]) == 0
    _, middle = read_checkpoint(tmp_path / "full" / "checkpoint-000003000.npz")
    assert np.count_nonzero(middle["pairs.state"]) >= 10
    _, full = read_checkpoint(tmp_path / "full" / "checkpoint-000006000.npz")
    _, again = read_checkpoint(tmp_path / "again" / "checkpoint-000006000.npz")
    for key in full:
        assert np.array_equal(full[key], again[key]), key
