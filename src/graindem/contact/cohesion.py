"""Linear cohesion: an attraction c pi a^2 over the circle of radius a in which the surfaces intersect, with c
[Pa] a cohesion energy density (:mod:`graindem._kernels.adhesion`; LIGGGHTS's ``cohesion sjkr``). It acts with
any normal law; with tension allowed only (no_tension would clip it away)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from .._kernels import layout as col
from ..keys import Key
from .role import Pair, Role

__all__ = ["LinearCohesion"]


@dataclass(frozen=True)
class LinearCohesion(Role):
    """c [Pa] >= 0; 0 (the default) is no cohesion."""

    cohesion: float = 0.0

    KEYS: ClassVar[dict[str, Key]] = {
        "cohesion": Key("float", "linear cohesion energy density c [Pa]: an attraction c pi a^2 over the circle "
                                 "of radius a in which the surfaces intersect (every model)", 0.0, minimum=0.0),
    }
    OVERRIDES: ClassVar[tuple[str, ...]] = ("cohesion",)
    ADHESION: ClassVar[str | None] = "cohesion"

    @property
    def active(self) -> bool:
        return self.cohesion > 0.0

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        row[col.COHESION] = self.cohesion
