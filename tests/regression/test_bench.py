"""The settle benchmark: graindem's generator reproduces the canonical initial state, and a short run of
the bench gives the documented JSON keys."""

import json
from pathlib import Path

import numpy as np
import pytest

from graindem.cli import main
from graindem.experiments import settle
from graindem.experiments.bench import bench, format_record
from graindem.io import read_particles_csv

SHARED = Path(__file__).parents[2].parent / "shared" / "bench" / "settle" / "cases"


@pytest.mark.parametrize("n", [8000, 32000])
def test_generator_matches_the_canonical_state(n):
    """The positions are the lattice plus uniform draws, sums that IEEE arithmetic rounds alike on every
    CPU: equal. Each speed is a cube root, numpy's ``power`` loop, of which numpy has one SIMD version per
    CPU (AVX-512, AVX2, baseline), each within an ulp but not correctly rounded: a component differs by up to
    3 ulp between CPUs (measured: 994 of the 24,000 components of the 8,000 case, 3 ulp at most, between
    this machine's AVX-512 loop and the baseline loop, ``NPY_DISABLE_CPU_FEATURES``). 4 ulp allows that
    and no more: a wrong draw or formula would be off by far more."""
    path = SHARED / f"N{n}" / "init.csv.gz"
    if not path.exists():
        pytest.skip("../shared/bench/settle is not beside this checkout")
    ids, particles = read_particles_csv(path)
    case = settle.generate(n)
    assert np.array_equal(ids, np.arange(1, n + 1))
    assert np.array_equal(particles.position, case.position)
    np.testing.assert_array_max_ulp(particles.velocity, case.velocity, maxulp=4)
    params = json.loads((SHARED / f"N{n}" / "params.json").read_text())
    assert settle.gamma_n() == pytest.approx(params["gamma_n"], rel=1e-14)
    assert case.lx == params["Lx"]


def test_bench_json_keys(tmp_path):
    out = tmp_path / "bench.json"
    assert main(["bench", "--case", "settle-2000", "--steps", "30", "--repeats", "1", "--json", str(out)]) == 0
    record = json.loads(out.read_text())
    for key in ("particles", "steps", "threads", "loop_seconds", "particle_steps_per_s", "peak_memory_bytes",
                "final_kinetic_energy", "final_rotational_energy", "mean_coordination"):
        assert key in record
    assert record["particles"] == 2000 and record["steps"] == 30
    assert record["particle_steps_per_s"] > 0
    assert record["energy_ledger"] is False and record["correct_contact_timing"] is True


def test_bench_first_order_timing_reaches_the_simulation(monkeypatch):
    seen = []
    original = settle.SettleCase.simulation

    def spy(case, **kwargs):
        seen.append(kwargs["correct_contact_timing"])
        return original(case, **kwargs)

    monkeypatch.setattr(settle.SettleCase, "simulation", spy)
    record = bench("settle-2000", 10, 1, None, 1, correct_contact_timing=False)
    assert record["correct_contact_timing"] is False
    assert seen and not any(seen)
    assert "first order" in format_record(record)
