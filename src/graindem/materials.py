"""Materials: named once, referred to by name from particles and walls; effective properties of a
contact between two materials by the usual mixing rules (Johnson 1985, Contact Mechanics)."""

from __future__ import annotations

import math
from dataclasses import InitVar, dataclass

from .errors import InputError

__all__ = ["Material", "effective_youngs_modulus", "effective_shear_modulus"]


@dataclass(frozen=True)
class Material:
    """A material: what belongs to it alone. Each property is needed only where it is used: ``density`` by
    the particles that take their mass from it, ``youngs_modulus`` and ``poisson_ratio`` by the
    Hertz-Mindlin law (:class:`graindem.contact.normal.HertzSpring`), which checks that its materials have
    them; the linear law takes none of them. A property that is given is checked here.

    Parameters
    ----------
    name : how particles and walls refer to it
    density : [kg/m^3]
    youngs_modulus : E [Pa]
    poisson_ratio : nu, in (-1, 0.5)
    rigid : E -> infinity (a rigid wall); then youngs_modulus and poisson_ratio are not used
    key : key path of this material in a scenario (``material[0]``), for the messages; default
        ``material[NAME]``
    """

    name: str
    density: float | None = None
    youngs_modulus: float | None = None
    poisson_ratio: float | None = None
    rigid: bool = False
    key: InitVar[str | None] = None

    def __post_init__(self, key: str | None) -> None:
        key = key or f"material[{self.name}]"
        if self.density is not None and not (math.isfinite(self.density) and self.density > 0.0):
            raise InputError(f"must be a finite number > 0 [kg/m^3], got {self.density!r}", key=f"{key}.density")
        if self.youngs_modulus is not None and not (math.isfinite(self.youngs_modulus) and self.youngs_modulus > 0.0):
            raise InputError(f"must be a finite number > 0 [Pa], got {self.youngs_modulus!r}",
                             key=f"{key}.youngs_modulus")
        if self.poisson_ratio is not None and not (-1.0 < self.poisson_ratio < 0.5):
            raise InputError(f"must lie in (-1, 0.5), got {self.poisson_ratio!r}", key=f"{key}.poisson_ratio")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) [Pa] (inf for a rigid material)."""
        if self.rigid:
            return math.inf
        youngs_modulus, poisson_ratio = self._elastic()
        return youngs_modulus / (2.0 * (1.0 + poisson_ratio))

    def _elastic(self) -> tuple[float, float]:
        """(E, nu) of a material that deforms; refused where either was not given (the Hertz-Mindlin law checks
        its materials first, so this is the message for a direct call with an incomplete material)."""
        if self.youngs_modulus is None or self.poisson_ratio is None:
            missing = "youngs_modulus" if self.youngs_modulus is None else "poisson_ratio"
            raise InputError(f"is needed for the elastic properties of material {self.name!r} (or rigid = true)",
                             key=f"material[{self.name}].{missing}")
        return self.youngs_modulus, self.poisson_ratio

    def _compliance(self) -> float:
        if self.rigid:
            return 0.0
        youngs_modulus, poisson_ratio = self._elastic()
        return (1.0 - poisson_ratio**2) / youngs_modulus

    def _shear_compliance(self) -> float:
        if self.rigid:
            return 0.0
        _, poisson_ratio = self._elastic()
        return (2.0 - poisson_ratio) / self.shear_modulus


def effective_youngs_modulus(a: Material, b: Material) -> float:
    """E* = 1 / ((1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b) [Pa]."""
    c = a._compliance() + b._compliance()
    if c == 0.0:
        raise InputError(f"materials {a.name!r} and {b.name!r} are both rigid: they cannot be in contact",
                         key="material")
    return 1.0 / c


def effective_shear_modulus(a: Material, b: Material) -> float:
    """G* = 1 / ((2 - nu_a)/G_a + (2 - nu_b)/G_b) [Pa]."""
    return 1.0 / (a._shear_compliance() + b._shear_compliance())
