"""The statistics of a bulk study over seeds, and its worker processes."""

import math

import pytest

from graindem import analytic
from graindem.experiments.seeds import Spread, run_seeds


def test_spread_of_known_values():
    s = Spread.of([1.0, 2.0, 3.0, 6.0])
    assert s.n == 4 and s.mean == 3.0
    assert s.std == pytest.approx(math.sqrt((4 + 1 + 0 + 9) / 3))  # sample standard deviation, n - 1
    assert s.sem == pytest.approx(s.std / 2)
    other = Spread.of([0.0, 2.0])
    assert s.sem_of_difference(other) == pytest.approx(math.sqrt(s.std**2 / 4 + 2.0 / 2))
    assert f"{s:.2g}" == "3 +- 2.2 (1 to 6, 4 seeds)"
    assert s.as_dict()["values"] == [1.0, 2.0, 3.0, 6.0]


def test_run_seeds_in_workers_keeps_the_order_of_the_calls():
    calls = [{"e": e} for e in (0.1, 0.5, 0.9)]
    expected = [analytic.damping_ratio_from_restitution(**c) for c in calls]
    assert run_seeds(analytic.damping_ratio_from_restitution, calls, workers=2) == expected
    assert run_seeds(analytic.damping_ratio_from_restitution, calls, workers=1) == expected
