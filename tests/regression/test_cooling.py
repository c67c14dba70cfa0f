"""The homogeneous-cooling benchmark (graindem.experiments.cooling): kinetic theory's closed forms, the fit,
the reading of wall times, and short runs of 1,000 spheres in graindem and, where ``lmp`` is installed, in
LAMMPS from the same start. No timing is asserted."""

import json
import math

import numpy as np
import pytest

from graindem.experiments import cooling, cooling_report
from graindem.experiments.lammps import find_lammps

LMP = find_lammps()
N = 1000


def test_kinetic_theory_constants():
    assert cooling.carnahan_starling(0.0) == 1.0
    assert cooling.carnahan_starling(0.1) == pytest.approx(0.95 / 0.9**3, rel=1e-15)
    case = cooling.generate(N, 0.1, 0.9, seed=0)
    # zeta0 = (1 - e^2) omega_E / 3 and tau = 2 / zeta0
    assert case.haff_time == pytest.approx(6.0 / ((1.0 - 0.81) * case.collision_frequency), rel=1e-14)
    # omega_E = 24 phi g0 sqrt(T / (pi m)) / sigma with n = 6 phi / (pi sigma^3)
    sigma = 2.0 * cooling.RADIUS
    expected = 24.0 * 0.1 * cooling.carnahan_starling(0.1) * math.sqrt(case.temperature / (math.pi * case.mass))
    assert case.collision_frequency == pytest.approx(expected / sigma, rel=1e-12)
    assert case.temperature == pytest.approx(case.mass * cooling.V_RMS**2 / 3.0, rel=1e-14)
    assert cooling.sonine_a2(1.0) == 0.0
    assert cooling.sonine_a2(0.9) == pytest.approx(-0.01456, abs=1e-5)


def test_initial_state_is_a_gas_without_overlaps():
    case = cooling.generate(N, 0.1, 0.7, seed=3)
    d = case.position[:, None, :] - case.position[None, :, :]
    d -= case.side * np.round(d / case.side)
    r2 = np.einsum("ijk,ijk->ij", d, d) + np.eye(N)
    assert r2.min() >= (2.0 * cooling.RADIUS) ** 2
    assert np.all((case.position >= 0.0) & (case.position < case.side))
    assert np.abs(case.velocity.sum(axis=0)).max() < 1e-12
    assert N * 4.0 / 3.0 * math.pi * cooling.RADIUS**3 / case.side**3 == pytest.approx(0.1, rel=1e-12)
    # the same start for every restitution
    assert np.array_equal(case.position, cooling.generate(N, 0.1, 0.9, seed=3).position)


def test_fit_and_soft_sphere_estimate():
    t = np.linspace(0.0, 0.03, 101)
    assert cooling.fit_haff(t, 2.0 / (1.0 + t / 0.01) ** 2) == pytest.approx(0.01, rel=1e-12)
    assert cooling.soft_sphere_haff_time(0.01, 0.0, t) == pytest.approx(0.01, rel=1e-12)
    slower = cooling.soft_sphere_haff_time(0.01, 0.05, t)
    # the dead time slows the cooling by about omega_E t_c at the start, less as the gas cools
    assert 0.01 * 1.02 < slower < 0.01 * 1.05


def test_wall_time_at():
    points = [(1.0, 0.2), (2.0, 0.05), (4.0, 0.02), (8.0, 0.004)]
    at = cooling_report.wall_time_at(points, 0.01, 0.002)
    assert (at["kind"], at["lower"], at["upper"]) == ("value", 4.0, 8.0)
    assert at["seconds"] == pytest.approx(4.0 * 2.0 ** (math.log(0.01 / 0.02) / math.log(0.004 / 0.02)))
    assert cooling_report.wall_time_at(points, 0.001, 0.002)["kind"] == "below the scatter"
    assert cooling_report.wall_time_at(points, 0.001, 0.0005)["kind"] == "not reached"
    assert cooling_report.wall_time_at(points, 0.3, 0.002) == {"seconds": 1.0, "lower": None, "upper": 1.0,
                                                                "kind": "at most"}
    # within the scatter of the target: 0.02 does not miss 0.01 by more than a floor of 0.01
    at = cooling_report.wall_time_at(points, 0.01, 0.01)
    assert (at["kind"], at["lower"], at["upper"]) == ("at most", 2.0, 4.0)
    # an error above the target but consistent with it bounds the time from above
    points = [(1.0, 0.2), (2.0, 0.012), (4.0, 0.002)]
    assert cooling_report.wall_time_at(points, 0.01, 0.005) == {"seconds": 2.0, "lower": 1.0, "upper": 2.0,
                                                                 "kind": "at most"}


def test_graindem_cools_as_haff_and_repeats_itself():
    runs = [cooling.run_cooling("graindem", N, 0.1, 0.7, 0.0, 10, 6.0, 0) for _ in range(2)]
    assert runs[0]["temperature"] == runs[1]["temperature"]
    r = runs[0]
    assert r["steps"] == 1200 and len(r["temperature"]) == cooling.SAMPLES + 1
    # about half a Haff time: a few per cent from kinetic theory with the soft spheres' dead time
    assert r["tau"] == pytest.approx(r["tau_soft_sphere_estimate"], rel=0.06)
    assert r["tau"] > r["tau_kinetic_theory"]


@pytest.mark.skipif(LMP is None, reason="LAMMPS (lmp) is not installed: apt-get install -y lammps")
def test_lammps_from_the_same_start(tmp_path):
    common = {"n": N, "phi": 0.1, "restitution": 0.9, "mu": 0.0, "steps_per_contact": 10,
              "duration_collisions": 2.0, "seed": 0, "workdir": tmp_path, "count_collisions": True}
    theirs = cooling.run_cooling("lammps", **common)
    peer_scheme = cooling.run_cooling("graindem", **common, correct_contact_timing=False)
    ours = cooling.run_cooling("graindem", **common)
    assert theirs["steps"] == ours["steps"] == 400
    assert theirs["temperature"][0] == pytest.approx(ours["temperature"][0], rel=1e-14)
    # graindem with the peer's scheme follows LAMMPS's trajectory (to round-off over two free times)
    assert np.allclose(peer_scheme["temperature"], theirs["temperature"], rtol=1e-9, atol=0.0)
    assert peer_scheme["collisions"] == theirs["collisions"]
    assert peer_scheme["acting_at_end"] == theirs["acting_at_end"]
    assert peer_scheme["energy_dissipated"] == pytest.approx(theirs["energy_dissipated"], rel=1e-6)
    # graindem's own scheme differs by its second-order timing of the contacts, and the difference grows as the
    # trajectories part (measured: 5e-4 over the first half, 4e-3 at the end)
    half = len(ours["temperature"]) // 2
    assert np.allclose(ours["temperature"][:half], theirs["temperature"][:half], rtol=2e-3, atol=0.0)
    assert np.allclose(ours["temperature"], theirs["temperature"], rtol=2e-2, atol=0.0)
    assert abs(ours["collisions"] - theirs["collisions"]) <= 0.02 * theirs["collisions"]


@pytest.mark.skipif(LMP is None, reason="LAMMPS (lmp) is not installed: apt-get install -y lammps")
def test_friction_in_both_codes(tmp_path):
    common = {"n": N, "phi": 0.1, "restitution": 0.9, "mu": 0.5, "steps_per_contact": 20,
              "duration_collisions": 2.0, "seed": 0, "workdir": tmp_path}
    theirs = cooling.run_cooling("lammps", **common)
    ours = cooling.run_cooling("graindem", **common)
    assert ours["k_t"] == theirs["k_t"] == pytest.approx(2.0 / 7.0 * ours["k_n"])
    # the tangential springs are not the same arithmetic (graindem's keeps its length as it turns): the two
    # agree to the differences of their schemes (measured: 4e-3 in T, 3.5 % in the energy dissipated)
    assert np.allclose(ours["temperature"], theirs["temperature"], rtol=1e-2, atol=0.0)
    assert ours["energy_dissipated"] == pytest.approx(theirs["energy_dissipated"], rel=0.06)
    # friction turns the spheres: the translational temperature falls faster than without
    smooth = cooling.run_cooling("graindem", **{**common, "mu": 0.0})
    assert ours["tau"] < 0.5 * smooth["tau"]


def test_binary_collisions_predict_second_order_and_the_steps_a_target_needs():
    """The gas's binary collisions (quadrature over impact parameters, phases of first touch) give the error
    of tau noise-free: second order in graindem's scheme, and the steps and wall time a target needs."""
    case = cooling.generate(N, 0.1, 0.9, seed=0)
    model = cooling.binary_collisions(case, (20, 40), nodes=4, phases={"graindem": 8, "first_order": 8})
    ours = [r["tau_error"] for r in model["graindem"]]
    assert math.log2(ours[0] / ours[1]) == pytest.approx(2.0, abs=0.4)
    assert ours[0] > 0.0  # each collision takes too little energy: the gas cools too slowly
    assert abs(model["first_order"][0]["tau_error"]) > 2.0 * ours[0]
    summary = {"series": {code: {"points": [{"steps_per_contact": 20, "wall_seconds": 1.0},
                                            {"steps_per_contact": 40, "wall_seconds": 2.0}]}
                          for code in ("graindem", "lammps")}}
    cooling_report.predict(summary, model, targets=(0.5 * (ours[0] + ours[1]),))
    (row,) = summary["predicted"].values()
    assert 20.0 < row["graindem"]["steps_per_contact"] < 40.0
    assert 1.0 < row["graindem"]["wall_seconds"] < 2.0


@pytest.mark.skipif(LMP is None, reason="LAMMPS (lmp) is not installed: apt-get install -y lammps")
def test_bench_cooling_command(tmp_path, monkeypatch):
    """graindem bench --case cooling --peer lammps, on a small gas and a coarse quadrature: every run saved beside
    the JSON, the summary with its prediction, the figure."""
    from graindem.cli import main

    full, model = cooling_report.benchmark, cooling_report.binary_collisions
    monkeypatch.setattr(cooling_report, "benchmark", lambda **kw: full(
        restitutions=(0.9,), particles=300, steps_per_contact=(5, 10), first_order=(5,), seeds=2, haff_times=0.1,
        count_duration=0.5, **kw))
    monkeypatch.setattr(cooling_report, "binary_collisions", lambda case, steps: model(
        case, steps, nodes=2, phases={"graindem": 2, "first_order": 2}))
    out = tmp_path / "cooling.json"
    assert main(["bench", "--case", "cooling", "--peer", "lammps", "--json", str(out)]) == 0
    (summary,) = json.loads(out.read_text())["summaries"]
    assert set(summary["predicted"]) == {"0.01", "0.001"}
    # seed 0 at N = 5 (both codes and the first-order mode) and 10, seed 1 at 10, and four counting runs
    assert len(json.loads((tmp_path / "cooling-N300-e0.9.json").read_text())["runs"]) == 11
    assert (tmp_path / "cooling-N300.png").stat().st_size > 0
