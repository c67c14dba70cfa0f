"""Per-material-pair overrides of a contact law's friction, restitution, rolling resistance and adhesion.

A law holds its overrides as ``pair_overrides``: a tuple of ``(a, b, (("mu", 0.3), ("restitution", 0.7)))``
entries (hashable, so that the laws stay frozen dataclasses); :func:`law_for_pair` gives the law that acts
between materials a and b (either order), with every derived constant (the damping from e) recomputed.
Pairs without an entry use the law's own values. Stiffness comes from the materials by the mixing rules
(Hertz-Mindlin) or is common to all pairs (linear).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from .._kernels.layout import NPARAM

__all__ = ["OVERRIDABLE", "law_for_pair", "pair_table"]

OVERRIDABLE = ("mu", "restitution", "mu_roll", "cohesion", "work_of_adhesion")
"""What a [[material_pair]] may set."""


def law_for_pair(law, a: int, b: int):
    """The law between materials a and b: ``law`` itself, or a copy with that pair's overrides."""
    for i, j, changes in law.pair_overrides:
        if {i, j} == {a, b}:
            values = dict(changes)
            if "restitution" in values and getattr(law, "gamma_n", None) is not None:
                values["gamma_n"] = None  # the pair's damping comes from its restitution instead
            return dataclasses.replace(law, pair_overrides=(), **values)
    return law


def pair_table(rows: dict[tuple[int, int], NDArray[np.float64]], n_materials: int) -> NDArray[np.float64]:
    """Assemble the symmetric (n_materials, n_materials, NPARAM) table (:mod:`graindem._kernels.layout`) from
    rows given per material pair."""
    table = np.full((n_materials, n_materials, NPARAM), np.nan)
    for (a, b), row in rows.items():
        table[a, b] = row
        table[b, a] = row
    if np.isnan(table).any():
        missing = np.argwhere(np.isnan(table[:, :, 0]))[0]
        raise ValueError(f"no contact parameters for material pair {tuple(int(m) for m in missing)}")
    return table
