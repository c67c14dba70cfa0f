"""Grid set-up around the linked-cell kernel (:mod:`graindem._kernels.cells`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._kernels.cells import bounding_box, find_pairs
from .._kernels.layout import INDEX

MAX_CELLS_PER_PARTICLE = 8
"""A sparse system in a large box would need very many empty cells; the cells are widened until there are
at most this many per particle, which keeps memory O(n) at the price of a few more distance checks."""


def cell_list_pairs(
    x: NDArray[np.float64], radius: NDArray[np.float64], skin: float, capacity_hint: int = 0, threads: int = 1,
    box_lo: NDArray[np.float64] | None = None, period: NDArray[np.float64] | None = None,
    shear: NDArray[np.float64] | None = None, parallel: bool | None = None,
) -> NDArray[np.int32]:
    """All pairs i < j with |x_i - x_j| < R_i + R_j + skin [m], sorted by (i, j); shape (P, 2). Along the
    axes where ``period`` (3,) is > 0 the box [box_lo, box_lo + period) is periodic and the distance is the
    one to the nearest image; ``shear`` (2,) adds Lees-Edwards images (offset [m], velocity [m/s] along x of
    the images one period up along y; :func:`graindem._kernels.vec3.sheared_image`).

    ``capacity_hint`` sizes the first try of the output buffer; if it is too small the kernel reports the
    capacity needed and the search runs once more with a buffer of that size. ``threads`` share the
    search (the result does not depend on their number); ``parallel`` picks the compiled version
    (:mod:`graindem._kernels.twins`; by default the parallel one on several threads).
    """
    n = x.shape[0]
    if n < 2:
        return np.zeros((0, 2), INDEX)
    period = np.zeros(3) if period is None else np.asarray(period, dtype=np.float64)
    shear = np.zeros(2) if shear is None else np.asarray(shear, dtype=np.float64)
    periodic = period > 0.0
    lowest, highest = bounding_box(x)
    lo = np.where(periodic, 0.0 if box_lo is None else box_lo, lowest)
    extent = np.where(periodic, period, highest - lo)
    cell = cutoff = 2.0 * float(radius.max()) + skin
    # Lees-Edwards: the images across y are searched in a row of cells shifted along x, which needs three
    # rows of cells or more along y (a row at least a cut-off high)
    sheared = bool(shear[0] != 0.0 and periodic[1])
    if sheared and extent[1] < 3.0 * cutoff:
        raise ValueError(f"a sheared box needs a period along y of three cut-offs ({3.0 * cutoff:.4g} m) or more")
    while True:
        n_cells = np.maximum(1, np.floor(extent / cell)).astype(np.int64)
        # fewer than three cells along a periodic axis would list neighbour cells twice: one cell instead
        n_cells[periodic & (n_cells < 3)] = 1
        if sheared:  # even where the cells are widened for a sparse system
            n_cells[1] = max(n_cells[1], 3)
        if int(np.prod(n_cells)) <= MAX_CELLS_PER_PARTICLE * n:
            break
        cell *= 1.5
    # cells at least as wide as the cut-off, spread to fill the extent (exactly the period where periodic)
    cell_size = np.where(periodic, extent / n_cells, max(cell, float(np.max((extent / n_cells)[~periodic],
                                                                              initial=0.0))))
    search = find_pairs.pick(threads > 1 if parallel is None else parallel)
    # at least a row for each thread's share of the buffer (find_pairs)
    pairs = np.empty((max(capacity_hint if capacity_hint > 0 else 8 * n, threads), 2), INDEX)
    count, needed = search(x, radius, skin, lo, cell_size, n_cells, period, shear, pairs, threads)
    if needed > pairs.shape[0]:
        pairs = np.empty((needed, 2), INDEX)
        count, needed = search(x, radius, skin, lo, cell_size, n_cells, period, shear, pairs, threads)
    return pairs[:count].copy()  # trimmed: the list lives until the next rebuild
