"""Where a series of runs at growing cost reaches a target error: shared by the benchmarks that set error
against steps per contact or wall time (:mod:`graindem.experiments.bounce`,
:mod:`graindem.experiments.cooling_report`)."""

from __future__ import annotations

import math

__all__ = ["target_crossing"]


def target_crossing(costs, errors, target: float) -> float:
    """The cost (steps per contact, wall time, ...) from which the |error| stays at most ``target``, for runs
    given in the order of growing cost: log-log interpolation between the last run that misses the target
    and the next; the first run's cost when none misses (then an upper bound), NaN when the last one does."""
    errors = [abs(e) for e in errors]
    misses = [k for k, e in enumerate(errors) if e > target]
    if not misses:
        return float(costs[0])
    k = misses[-1]
    if k + 1 == len(errors):
        return math.nan
    e0, e1 = errors[k], max(errors[k + 1], 1e-300)
    f = math.log(e0 / target) / math.log(e0 / e1)
    return math.exp((1.0 - f) * math.log(costs[k]) + f * math.log(costs[k + 1]))
