"""Linked-cell broad phase: all pairs closer than R_i + R_j + skin, in O(n).

Particles are binned into cells at least as wide as the largest cut-off (counting sort), and each
particle looks only at its own and the adjacent cells. Pairs come out with i < j, sorted by (i, j), so that
contact histories can be carried across rebuilds by binary search on the pair key.

Along a periodic axis (period L > 0) the cells tile [lo, lo + L) exactly, the neighbours of the last cell
are the first ones, and distances are those to the nearest image. With fewer than three cells along such
an axis the neighbour cells would repeat; then that axis has a single cell. With Lees-Edwards shear the
row of cells one period up along y is shifted along x by the offset: there, the four cells whose images
cover the three next to a particle's cell are searched.
"""

import numpy as np
from numba import njit, prange

from .twins import twins
from .vec3 import dot, sheared_image, sub


@njit(cache=True, error_model="numpy")
def bounding_box(x):
    """(lowest, highest) coordinate along each axis of the points x (n >= 1, 3) [m]. NumPy's
    ``x.min(axis=0)`` walks rows of three: 0.15 ms at 8000 points, this loop 0.02 ms."""
    lo = x[0].copy()
    hi = x[0].copy()
    for i in range(1, x.shape[0]):
        for k in range(3):
            lo[k] = min(lo[k], x[i, k])
            hi[k] = max(hi[k], x[i, k])
    return lo, hi


@njit(cache=True, error_model="numpy")
def bin_particles(x, lo, cell_size, n_cells, period, shear):
    """Cell of each particle and the particles of each cell (CSR: start (n_cells_total + 1), order);
    cell_size (3,) [m]; a position outside the grid goes to the edge cell, or, along a periodic axis,
    to the cell of its image (with Lees-Edwards shear, the image across y is also shifted by the offset
    shear[0] along x)."""
    n = x.shape[0]
    total = n_cells[0] * n_cells[1] * n_cells[2]
    cell = np.empty(n, np.int64)
    for i in range(n):
        # y first: an image across y under shear sits elsewhere along x
        up = 0.0
        if period[1] > 0.0:
            up = np.floor((x[i, 1] - lo[1]) / period[1])
        c = 0
        for k in range(3):
            xk = x[i, k] - up * shear[0] if k == 0 else x[i, k]
            ck = int(np.floor((xk - lo[k]) / cell_size[k]))
            if period[k] > 0.0:
                ck %= n_cells[k]
            else:
                ck = min(max(ck, 0), n_cells[k] - 1)
            c = c * n_cells[k] + ck
        cell[i] = c
    start = np.zeros(total + 1, np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(total):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return cell, start, order


@njit(cache=True, error_model="numpy", inline="always")
def _neighbour_cells(c, n, periodic):
    """The cells next to cell c along one axis of n cells (with c itself): (first, count, wraps)."""
    if periodic and n >= 3:
        return c - 1, 3, True
    first = max(c - 1, 0)
    return first, min(c + 1, n - 1) - first + 1, False


@njit(cache=True, error_model="numpy", inline="always")
def _scan_column(i, row, z0, z_count, z_wraps, nz, x, radius, skin, period, shear, start, order, pairs, base, share,
                 count, periodic):
    """Add to the share at ``base`` the partners j > i of particle i in the cells z0 ... of the column that
    starts at cell ``row``; returns the new count (it may exceed share - 1: the caller retries)."""
    # without a wrap along z the adjacent cells are consecutive, and so are their particles
    for run in range(z_count if z_wraps else 1):
        if z_wraps:
            s_first = start[row + (z0 + run) % nz]
            s_last = start[row + (z0 + run) % nz + 1]
        else:
            s_first = start[row + z0]
            s_last = start[row + z0 + z_count]
        # without a branch: whether a neighbour is a partner is as good as random from one to the next, so
        # the next slot is written either way and kept only for a partner. The last slot of a share is left
        # for those writes: a share holds share - 1 pairs (beyond, the search is repeated with a larger
        # buffer). 12 % faster a search on the 32,000-particle bed (docs/performance.md).
        for s in range(np.uint64(s_first), np.uint64(s_last)):
            j = np.uint64(order[s])
            d = sub((x[i, 0], x[i, 1], x[i, 2]), (x[j, 0], x[j, 1], x[j, 2]))
            if periodic:
                d = sheared_image(d, period, shear)
            cut = radius[i] + radius[j] + skin
            slot = np.uint64(base + min(count, share - 1))
            pairs[slot, 0] = i
            pairs[slot, 1] = j
            count += (j > i) & (dot(d, d) < cut * cut)
    return count


@twins(cache=True, error_model="numpy")
def find_pairs(x, radius, skin, lo, cell_size, n_cells, period, shear, pairs, n_chunks):
    """Write the candidate pairs into ``pairs`` (capacity, 2); returns (how many there are, the capacity
    that would have been enough). ``shear`` (2,) is the Lees-Edwards offset and velocity
    (:func:`graindem._kernels.vec3.sheared_image`), zeros without; with an offset, y must have three cells
    or more.

    The particles are split into ``n_chunks`` contiguous ranges searched in parallel, each writing into
    its own equal share of the buffer; the shares are then closed up in order, so the result is the same
    for any number of chunks. When a share overflows, nothing is lost silently: the caller grows the
    buffer to the returned capacity and repeats.
    """
    cell, start, order = bin_particles(x, lo, cell_size, n_cells, period, shear)
    nx, ny, nz = n_cells[0], n_cells[1], n_cells[2]
    periodic = period[0] > 0.0 or period[1] > 0.0 or period[2] > 0.0
    sheared = shear[0] != 0.0 and period[1] > 0.0 and ny >= 3
    n = x.shape[0]
    share = pairs.shape[0] // n_chunks
    if share < 1:  # every share needs its spare slot (_scan_column): the unsigned slot index must not go below it
        raise ValueError("the pair buffer must hold a row for each chunk")
    counts = np.zeros(n_chunks, np.int64)
    for chunk in prange(n_chunks):
        base = chunk * share
        count = 0
        # unsigned particle indices: a signed one that Numba cannot prove non-negative is tested for
        # wrap-around at every access
        for i in range(np.uint64(chunk * n // n_chunks), np.uint64((chunk + 1) * n // n_chunks)):
            c = cell[i]
            cz = c % nz
            cy = (c // nz) % ny
            cx = c // (ny * nz)
            first = count
            x0, x_count, x_wraps = _neighbour_cells(cx, nx, period[0] > 0.0)
            y0, y_count, y_wraps = _neighbour_cells(cy, ny, period[1] > 0.0)
            z0, z_count, z_wraps = _neighbour_cells(cz, nz, period[2] > 0.0)
            for a in range(x_count):
                ax = (x0 + a) % nx if x_wraps else x0 + a
                for b in range(y_count):
                    ay = (y0 + b) % ny if y_wraps else y0 + b
                    if sheared and ay != y0 + b:
                        continue  # a row of images across y: below, with its cells shifted along x
                    count = _scan_column(i, (ax * ny + ay) * nz, z0, z_count, z_wraps, nz, x, radius, skin, period,
                                         shear, start, order, pairs, base, share, count, periodic)
            if sheared:
                for b in range(y_count):
                    ay = (y0 + b) % ny
                    up = (y0 + b - ay) // ny  # periods along y to this row's image: -1 or 1 (0: done above)
                    if up == 0:
                        continue
                    # the four cells whose images cover the three next to cx (all of them when there are few)
                    first_x, shifted = ((int(np.floor(cx - 1.0 - up * shear[0] / cell_size[0])), 4) if nx > 4
                                        else (0, nx))
                    for a in range(shifted):
                        count = _scan_column(i, (((first_x + a) % nx) * ny + ay) * nz, z0, z_count, z_wraps, nz, x,
                                             radius, skin, period, shear, start, order, pairs, base, share, count,
                                             periodic)
            # insertion sort of this particle's partners by j (few per particle)
            if count < share:
                for a in range(first + 1, count):
                    jj = pairs[base + a, 1]
                    b = a - 1
                    while b >= first and pairs[base + b, 1] > jj:
                        pairs[base + b + 1, 1] = pairs[base + b, 1]
                        b -= 1
                    pairs[base + b + 1, 1] = jj
        counts[chunk] = count
    needed = n_chunks * (counts.max() + 1)  # with the spare slot of each share
    if needed > pairs.shape[0]:
        return counts.sum(), needed
    total = counts[0]
    for chunk in range(1, n_chunks):
        for a in range(counts[chunk]):
            pairs[total + a, 0] = pairs[chunk * share + a, 0]
            pairs[total + a, 1] = pairs[chunk * share + a, 1]
        total += counts[chunk]
    return total, needed
