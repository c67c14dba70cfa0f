"""Rolling resistance (Ai, Chen, Rotter and Ooi 2011, Powder Technol. 206:269, doi:10.1016/j.powtec.2010.09.030).

* ``"constant"`` (model A): the directional torque M_r = -mu_r R_r F_n w_r/|w_r|
  (:func:`graindem._kernels.law.rolling_torque`);
* ``"epsd"`` (model C, after Iwashita and Oda 1998): an elastic-plastic spring on the relative rolling rotation
  with a dashpot (:func:`graindem._kernels.law.epsd_torque`).

R_r = R_i R_j/(R_i + R_j) [m]; mu_r = 0 (the default) is no rolling resistance, and its history columns are
then left out of the contact rows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from .._kernels import layout as col
from ..keys import Key
from .role import Pair, Role

__all__ = ["ROLLING_MODELS", "RollingResistance"]

ROLLING_MODELS = {"constant": col.ROLLING_CONSTANT, "epsd": col.ROLLING_EPSD}
"""Rolling resistance models by name: Ai et al. (2011) model A and model C."""


@dataclass(frozen=True)
class RollingResistance(Role):
    """mu_r >= 0 (0 = none), the model by name, and the EPSD dashpot's fraction of critical damping eta_r."""

    mu_roll: float = 0.0
    rolling_model: str = "constant"
    rolling_damping: float = 0.3

    KEYS: ClassVar[dict[str, Key]] = {
        "mu_roll": Key("float", "rolling resistance coefficient mu_r: a torque mu_r R_r |F_n| against the relative "
                                "rolling (Ai et al. 2011, model A)", 0.0, minimum=0.0),
        "rolling_model": Key("str", "rolling resistance: a constant torque (Ai et al. 2011 model A) or an "
                                    "elastic-plastic spring and dashpot (model C, EPSD)", "constant",
                             choices=tuple(ROLLING_MODELS)),
        "rolling_damping": Key("float", "epsd: the rolling dashpot's fraction eta_r of its critical damping", 0.3,
                               minimum=0.0),
    }
    OVERRIDES: ClassVar[tuple[str, ...]] = ("mu_roll",)

    @property
    def active(self) -> bool:
        return self.mu_roll > 0.0

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        row[col.MU_ROLL] = self.mu_roll
        row[col.ROLLING_MODEL] = ROLLING_MODELS[self.rolling_model]
        row[col.ROLLING_DAMPING] = self.rolling_damping
