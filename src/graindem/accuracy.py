"""How accurate one collision is at a given number of steps per contact, and the steps a target accuracy needs.

The model is the measured error table ``data/collision_errors.json`` (written by
``benchmarks/collision_errors.py`` from :mod:`graindem.experiments.collision_errors`): the relative errors
in restitution and contact time of an isolated head-on collision at N = t_c / dt steps per contact, worst
and mean over where the first touch falls inside a step, for each supported law (``linear``: linear spring
and viscous dashpot; ``hertz_mindlin``: Hertz with Tsuji's damping), at restitutions 0.1 ... 0.99 and
N = 4 ... 300, in graindem's scheme and in the peers' first-order one (``first_order``: LAMMPS, LIGGGHTS and
YADE switch contacts at whole steps).

The worst case is taken as the largest error measured at N or at any larger N (the measured worst over 16
offsets is not quite monotone in N: the offsets sample it), interpolated linearly in log(error) against
log(N) between the table's points; at a restitution between two of the table's the larger of the two is
taken. So the prediction errs on the safe side. Beyond N = 300 it is extrapolated with the order that the
last eight points show, fitted by least squares and kept within 0.5 ... 3: 2 for the linear law; 1-2 for
Hertz-Tsuji, whose dashpot grows as h^(1/4) from first touch, a force that is not smooth there, so that the
midpoint rule loses part of its order (the less so the weaker the damping). Below N = 4 nothing is
predicted. Restitutions outside 0.1 ... 0.99 take the nearest end of the table.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np

__all__ = ["QUANTITIES", "ErrorModel", "error_model"]

QUANTITIES = ("restitution", "contact_time")
N_TAIL = 8
"""The order used beyond the table is fitted over its last eight N."""
MARGIN = 0.8
""":meth:`ErrorModel.steps_for` aims at this fraction of the target: the table's worst case is the largest
over 16 offsets at its own N, and between them the worst over all offsets was measured up to 5 % above the
interpolation (``benchmarks/accuracy_promise.py``). A step about 10 % smaller (order 2) buys that back."""


@dataclass(frozen=True)
class ErrorModel:
    """The measured collision errors: ``errors[scheme, law, quantity, stat]`` a (restitution, N) array of
    relative errors, stat ``"worst"`` or ``"mean"`` (module docstring)."""

    restitution: np.ndarray
    n: np.ndarray
    errors: dict[tuple[str, str, str, str], np.ndarray]

    @property
    def laws(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(law for _, law, _, _ in self.errors))

    def error(self, law: str, restitution: float, n: float, quantity: str, stat: str = "worst",
              scheme: str = "graindem") -> float:
        """Predicted relative error of ``quantity`` at ``n`` steps per contact [-]; inf below the table."""
        table = self.errors[scheme, law, quantity, stat]
        e = min(max(restitution, self.restitution[0]), self.restitution[-1])
        above = int(np.searchsorted(self.restitution, e - 1e-9))  # the first tabled restitution >= e, to rounding
        rows = (above,) if abs(self.restitution[above] - e) <= 1e-9 else (above - 1, above)
        return max(self._along_n(table[r], n) for r in rows)

    def _along_n(self, row: np.ndarray, n: float) -> float:
        if n < self.n[0]:
            return math.inf
        envelope = np.maximum.accumulate(row[::-1])[::-1]
        if n <= self.n[-1]:
            return float(np.exp(np.interp(math.log(n), np.log(self.n), np.log(np.maximum(envelope, 1e-300)))))
        return float(envelope[-1] * (n / self.n[-1]) ** -_order(self.n, row))

    def order(self, law: str, restitution: float, quantity: str, scheme: str = "graindem") -> float:
        """The convergence order the table shows over its last eight N (worst case), as it is extrapolated."""
        e = min(max(restitution, self.restitution[0]), self.restitution[-1])
        return _order(self.n, self.errors[scheme, law, quantity, "worst"][int(np.argmin(np.abs(self.restitution - e)))])

    def worst(self, law: str, restitution: float, n: float, scheme: str = "graindem") -> float:
        """The larger of the predicted worst-case errors in restitution and contact time [-]."""
        return max(self.error(law, restitution, n, q, "worst", scheme) for q in QUANTITIES)

    def steps_for(self, law: str, restitution: float, target: float, scheme: str = "graindem") -> float:
        """The fewest steps per contact N whose predicted worst-case errors in restitution and contact time
        are at most :data:`MARGIN` times ``target`` [-], by bisection in log N (the prediction falls with N)."""
        if not (target > 0.0):
            raise ValueError("target must be > 0")
        target *= MARGIN
        big = float(self.n[-1])
        while self.worst(law, restitution, big, scheme) > target:
            big *= 2.0
            if big > 1e9:
                return math.inf
        grid = np.unique(np.concatenate([self.n[self.n < big], [big]])).astype(float)
        worst = np.array([self.worst(law, restitution, n, scheme) for n in grid])
        ok = np.flatnonzero(worst <= target)
        k = int(ok[0])
        if k == 0:
            return float(grid[0])
        lo, hi = float(grid[k - 1]), float(grid[k])  # worst(lo) > target >= worst(hi); monotone between them
        for _ in range(40):
            mid = math.sqrt(lo * hi)
            if self.worst(law, restitution, mid, scheme) <= target:
                hi = mid
            else:
                lo = mid
        return hi


def _order(n: np.ndarray, row: np.ndarray) -> float:
    """Least-squares order p of error ~ N^-p over the last :data:`N_TAIL` points, kept within 0.5 ... 3."""
    slope = np.polyfit(np.log(n[-N_TAIL:]), np.log(np.maximum(row[-N_TAIL:], 1e-300)), 1)[0]
    return float(min(max(-slope, 0.5), 3.0))


@cache
def error_model() -> ErrorModel:
    """The model of the packaged error table (read once)."""
    data = json.loads(resources.files("graindem").joinpath("data/collision_errors.json").read_text())
    errors = {}
    for scheme, laws in data["schemes"].items():
        for law, quantities in laws.items():
            for quantity, stats in quantities.items():
                for stat, values in stats.items():
                    errors[scheme, law, quantity, stat] = np.array(values, dtype=np.float64)
    return ErrorModel(np.array(data["restitution"], dtype=np.float64), np.array(data["N"], dtype=np.float64),
                      errors)
