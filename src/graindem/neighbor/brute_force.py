"""O(n^2) pair search: the reference the tests check the cell list against, and the search of systems of a few
particles (:data:`graindem.neighbor.verlet.ALL_PAIRS_UP_TO`), which it spares a compiled kernel."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._kernels.layout import INDEX


def brute_force_pairs(x: NDArray[np.float64], radius: NDArray[np.float64], skin: float,
                      period: NDArray[np.float64] | None = None, shear_offset: float = 0.0) -> NDArray[np.int32]:
    """All pairs i < j with |x_i - x_j| < R_i + R_j + skin [m], sorted by (i, j); shape (P, 2); along the
    axes where ``period`` (3,) > 0 the distance to the nearest periodic image, the images one period up
    along y shifted by ``shear_offset`` [m] along x (Lees-Edwards)."""
    sep = x[:, None, :] - x[None, :, :]
    if period is not None:
        length = np.asarray(period, dtype=np.float64)
        if length[1] > 0.0:
            up = np.round(sep[:, :, 1] / length[1])
            sep[:, :, 1] -= up * length[1]
            sep[:, :, 0] -= up * shear_offset
        safe = np.where(length > 0.0, length, 1.0)
        sep = np.where(length > 0.0, sep - length * np.round(sep / safe), sep)
    with np.errstate(over="ignore", invalid="ignore"):  # a run gone non-finite is the guards' to stop, not this
        d = np.linalg.norm(sep, axis=2)
    cut = radius[:, None] + radius[None, :] + skin
    i, j = np.nonzero(np.triu(d < cut, k=1))
    return np.stack([i, j], axis=1).astype(INDEX)
