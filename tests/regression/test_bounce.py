"""The bouncing-balls benchmark (graindem.experiments.bounce): its closed form, graindem's first-order mode
against LAMMPS on the same balls, and graindem's second order on a case where every collision counts."""

import logging
import math

import pytest

from graindem.contact import contact_model
from graindem.experiments.bounce import BounceCase, benchmark, errors, format_record, rebound_speed, run_graindem
from graindem.experiments.lammps import find_lammps

CASE = BounceCase(n=12, bounces=4)


@pytest.fixture(autouse=True)
def _quiet():
    logging.disable(logging.WARNING)
    yield
    logging.disable(logging.NOTSET)


def test_rebound_without_gravity_is_the_linear_impact():
    case = BounceCase()
    k_n, gamma_n = case.stiffness
    v, t_c = rebound_speed(0.7, k_n, gamma_n, case.mass, g=0.0)
    impact = contact_model("linear", k_n=k_n, gamma_n=gamma_n).collision(case.mass, case.radius, 0.7)
    assert v / 0.7 == pytest.approx(impact.restitution, rel=1e-12)
    assert t_c == pytest.approx(impact.contact_time, rel=1e-12)
    assert impact.restitution == pytest.approx(case.restitution, rel=1e-12)
    # gravity presses the ball into the plane during the contact: it comes back slower than without
    assert rebound_speed(0.7, k_n, gamma_n, case.mass)[0] < v


def test_graindem_converges_at_second_order_on_the_bounce_heights():
    worst = [errors(CASE, run_graindem(CASE, n))["height_worst"] for n in (20, 40)]
    assert math.log2(worst[0] / worst[1]) == pytest.approx(2.0, abs=0.3)


@pytest.mark.skipif(find_lammps() is None, reason="LAMMPS is not installed (apt-get install -y lammps)")
def test_first_order_mode_bounces_as_lammps_does():
    """graindem's first-order mode is the peers' scheme: the same balls reach the same heights in LAMMPS, to
    round-off, though both err by 1e-2 after four bounces at 50 steps per contact."""
    record = benchmark(CASE, graindem_ns=(40,), lammps_ns=(50,), first_order_ns=(50,), repeats=1,
                       lmp=find_lammps())
    ours, theirs = record["series"]["graindem first-order"][0], record["series"]["lammps"][0]
    assert ours["height_worst"] > 3e-3
    assert ours["height_worst"] == pytest.approx(theirs["height_worst"], rel=1e-8)
    assert ours["height_rms"] == pytest.approx(theirs["height_rms"], rel=1e-8)
    assert record["series"]["graindem"][0]["height_worst"] < 0.1 * theirs["height_worst"]
    assert set(record["fixed_cost_per_step_s"]) == {"graindem", "lammps"}
    assert "lammps" in format_record(record).split("fixed cost per step")[1]
