"""Particle order along a space-filling curve, for memory locality.

A contact loop reads the rows of both particles of each pair. When particles that are close in space are
also close in memory, those rows come from the cache; in a flow that mixes, the order the particles were
created in decays towards random, and the loops slow down (measured on the 32,000-particle settle bed:
3.4e6 particle-steps/s in a shuffled order against 4.8e6 in the lattice order). Sorting the particles by the
Z-order (Morton) index of their cell, as LAMMPS' ``atom_modify sort`` does with bins, restores it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

BITS = 21
"""Bits per axis of the Morton key (3 x 21 = 63 bits): 2 million cells along each axis."""


def morton_order(position: NDArray[np.float64], cell: float) -> NDArray[np.int64]:
    """Indices that sort the particles by the Morton index of the cube of side ``cell`` [m] holding their
    centre (a stable sort: particles of one cell keep their order)."""
    if len(position) == 0:
        return np.zeros(0, np.int64)
    cells = np.floor((position - position.min(axis=0)) / cell).astype(np.uint64)
    cells = np.minimum(cells, np.uint64(2**BITS - 1))
    key = np.zeros(len(position), np.uint64)
    for bit in range(BITS):
        for axis in range(3):
            key |= ((cells[:, axis] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit + axis)
    return np.argsort(key, kind="stable")
