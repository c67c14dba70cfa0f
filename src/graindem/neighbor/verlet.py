"""Verlet lists: candidate particle pairs within R_i + R_j + skin and candidate particle-wall contacts
within skin of touching a wall, rebuilt only when some particle has moved more than skin/2 since the last
build (then no contact can have started unseen)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._kernels.history import carry_rows, contact_keys
from .._kernels.layout import INDEX, TRIANGLE
from .._kernels.surfaces import wall_candidates as _wall_candidates
from .._kernels.triangles import triangle_candidates
from ..walls import Walls
from .brute_force import brute_force_pairs
from .cell_list import cell_list_pairs

ALL_PAIRS_UP_TO = 32
"""Up to this many particles the pair search tests all pairs with NumPy (32 particles: 496 pairs, 0.16 ms here),
which needs no compiled kernel: a first run of a few particles does not wait for the cell list's (5 s here)."""


def pair_keys(pairs: NDArray[np.int32], n: int) -> NDArray[np.int64]:
    """A unique, order-preserving int64 key per contact: i n + j for pairs, i n + (-1 - j) for walls
    (``n`` must exceed every j). Contacts sorted by (i, j) give sorted keys."""
    return contact_keys(pairs, n)


def remap_history(
    old_pairs: NDArray[np.int32], old_history: NDArray[np.float64], old_state: NDArray[np.int8],
    new_pairs: NDArray[np.int32], n: int
) -> tuple[NDArray[np.float64], NDArray[np.int8]]:
    """(history, state) for ``new_pairs``: rows carried over by key where the contact was listed and acting
    before (``old_state`` not IDLE), zero and IDLE for the others (a new candidate cannot be touching: it was
    farther apart than the skin)."""
    return carry_rows.serial(old_pairs, old_history, old_state, new_pairs, n, 1)


def wall_candidates(x: NDArray[np.float64], radius: NDArray[np.float64], walls: Walls,
                    skin: float, parallel: bool = False) -> NDArray[np.int32]:
    """(Q, 2) rows (i, -1 - k) for every particle i within ``skin`` [m] of touching wall k, sorted; the
    triangles of meshes through their own broad phase (``parallel`` picks its compiled version). Walls that are
    not ``active`` have none."""
    if len(walls) == 0 or x.shape[0] == 0:
        return np.zeros((0, 2), INDEX)
    rows = _wall_candidates(x, radius, walls.point, walls.normal, walls.shape, walls.size, walls.edge, skin)
    if np.any(walls.shape == TRIANGLE):
        cell = float(radius.max()) + skin
        on_meshes = triangle_candidates.pick(parallel)(x, radius, walls.shape, walls.point, walls.edge, walls.span,
                                                       walls.normal, skin, cell)
        rows = np.concatenate([rows, on_meshes])
        rows = rows[np.lexsort((-rows[:, 1], rows[:, 0]))]
    if not np.all(walls.active):
        rows = rows[walls.active[-1 - rows[:, 1]]]
    return rows


class VerletList:
    """Candidate contacts with a skin [m]: ``pairs`` (P, 2) and ``wall_pairs`` (Q, 2), both sorted; the
    pair search is shared by ``threads`` and uses the ``parallel`` compiled version or not
    (:func:`graindem.neighbor.cell_list_pairs`); the box [box_lo, box_lo + period) is periodic along the axes
    where ``period`` > 0."""

    def __init__(self, skin: float, threads: int = 1, box_lo: NDArray[np.float64] | None = None,
                 period: NDArray[np.float64] | None = None, parallel: bool | None = None):
        if not skin > 0.0:
            raise ValueError("skin must be > 0")
        self.skin = float(skin)
        self.threads = int(threads)
        self.parallel = parallel
        self.box_lo = np.zeros(3) if box_lo is None else np.asarray(box_lo, dtype=np.float64)
        self.period = np.zeros(3) if period is None else np.asarray(period, dtype=np.float64)
        self.pairs = np.zeros((0, 2), INDEX)
        self.wall_pairs = np.zeros((0, 2), INDEX)
        self.reference_position = np.zeros((0, 3))
        self.builds = 0

    def needs_rebuild(self, max_displacement_squared: float, margin: float = 0.0) -> bool:
        """True once a pair left out of the list may have come within ``margin`` [m] of touching: the contact
        loops look at pairs that far apart (a gap that can close within half a step, whose first touch they
        time inside the step; an adhesive range). A pair left out was at least ``skin`` apart at the build
        and has closed by at most twice the largest displacement since, so the list is rebuilt once
        2 max displacement > skin - margin (skin/2 alone let a pair whose touch fell on the rebuild's step
        skip its timing: 0.6 % in restitution at e = 0.5, tests/physics/test_head_on.py)."""
        limit = 0.5 * (self.skin - margin)
        return limit <= 0.0 or max_displacement_squared > limit * limit

    def _capacity_hint(self, n: int) -> int:
        """The pair buffer for the next search of ``n`` particles: each thread writes the pairs of its range of
        particles into an equal share of it, so the share must hold the busiest range's, with 20 % to spare
        (sized from the total instead, an uneven split would overflow a share and repeat every search). From
        the last list, whose rows are sorted by i."""
        edges = np.searchsorted(self.pairs[:, 0], np.arange(self.threads + 1) * n // self.threads)
        return int(1.2 * self.threads * np.diff(edges).max(initial=0)) + self.threads

    def build(self, x: NDArray[np.float64], radius: NDArray[np.float64], walls: Walls,
              shear: NDArray[np.float64] | None = None) -> None:
        """Rebuild both lists from positions x [m], the walls and the Lees-Edwards ``shear`` (offset [m],
        velocity [m/s]; :func:`graindem.neighbor.cell_list_pairs`); up to :data:`ALL_PAIRS_UP_TO` particles,
        the pairs by :func:`graindem.neighbor.brute_force_pairs`."""
        if len(x) <= ALL_PAIRS_UP_TO:
            offset = 0.0 if shear is None else float(shear[0])
            self.pairs = brute_force_pairs(x, radius, self.skin, self.period, shear_offset=offset)
        else:
            self.pairs = cell_list_pairs(x, radius, self.skin, capacity_hint=self._capacity_hint(len(x)),
                                         threads=self.threads, box_lo=self.box_lo, period=self.period,
                                         shear=shear, parallel=self.parallel)
        self.wall_pairs = wall_candidates(x, radius, walls, self.skin, bool(self.parallel))
        self.reference_position = x.copy()
        self.builds += 1
