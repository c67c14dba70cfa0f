"""A contact model composed of roles, its parameter table, and what the kernels must be compiled for.

:class:`ContactModel` holds one role of each kind (:mod:`graindem.contact.role`), the materials, the tension
mode and the per-material-pair overrides. It fills the ``float64[n_mat, n_mat, NPARAM]`` parameter table that
the kernels read (:mod:`graindem._kernels.layout`), tells the simulation what the contact loops need
(:meth:`ContactModel.flags`), and gives the closed-form impact of each kind of contact for the time step and
the guards. The simulation never reads the table's columns itself.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .._kernels import layout as col
from .._kernels.adhesion import jkr_separation_overlap
from ..errors import InputError
from ..materials import Material
from .cohesion import LinearCohesion
from .role import Pair, Role
from .rolling import RollingResistance

__all__ = ["ContactModel", "KernelFlags"]


class KernelFlags(NamedTuple):
    """What the contact loops of a run need, from the model's table."""

    extended: bool
    """Some pair uses a role beyond the linear ones (the loops are compiled with every law)."""
    spin: bool
    """Some pair has a tangential dashpot, which reads the spins predicted at t_n."""
    rolling: bool
    """Some pair has rolling resistance (its history rows carry the rolling columns)."""
    history_width: int
    """Columns of a contact-history row (:mod:`graindem._kernels.layout`)."""
    adhesion_range: float
    """The largest tension overlap -delta_c at which a formed contact still holds [m], 0 without JKR."""


@dataclass(frozen=True)
class ContactModel:
    """A contact model: normal law, normal damping, tangential law, rolling resistance and cohesion.

    Parameters
    ----------
    name : the preset it was built from (``"linear"``, ``"hertz_mindlin"``, ...; :mod:`graindem.contact.presets`)
    normal, damping, tangential, rolling, cohesion : the roles
    materials : the materials that particles and walls refer to by index (laws from elastic constants need them)
    no_tension : clip the total normal force at zero
    pair_overrides : ``(a, b, ((key, value), ...))`` per material pair: values of the roles' :data:`Role.OVERRIDES`
        for that pair (:meth:`for_pair`)
    """

    name: str
    normal: Any
    damping: Any
    tangential: Any
    rolling: RollingResistance = RollingResistance()
    cohesion: LinearCohesion = LinearCohesion()
    materials: tuple[Material, ...] = ()
    no_tension: bool = False
    pair_overrides: tuple = ()

    def __post_init__(self) -> None:
        owned = {k for role in self.roles for k in role.OVERRIDES}
        for a, b, changes in self.pair_overrides:
            for key, _ in changes:
                if key not in owned:
                    raise InputError(f"the {self.name} model has no {key} (a [[material_pair]] of materials {a} and "
                                     f"{b} sets it); its pairs may set {', '.join(sorted(owned))}",
                                     key=f"material_pair.{key}")
        for role in self.roles:
            role.check_materials(self.materials)
        for role in self.roles:
            if role.ADHESION is not None and getattr(role, role.ADHESION) > 0.0 and self.no_tension:
                raise InputError("needs tension: no_tension clips the attraction away; set no_tension = false",
                                 key=f"contact.{role.ADHESION}")
        if self.cohesion.active and getattr(self.normal, "work_of_adhesion", 0.0) > 0.0:
            raise InputError("give either a linear cohesion or a JKR work_of_adhesion, not both (JKR already "
                             "holds the attraction of the contact area)", key="contact.cohesion")

    @property
    def roles(self) -> tuple[Role, ...]:
        """The roles in the order the kernels evaluate them."""
        return (self.normal, self.cohesion, self.damping, self.tangential, self.rolling)

    def for_pair(self, a: int, b: int) -> ContactModel:
        """The model between materials a and b: this one, or a copy with that pair's overrides."""
        for i, j, changes in self.pair_overrides:
            if {i, j} == {a, b}:
                values = dict(changes)
                return dataclasses.replace(
                    self, pair_overrides=(), normal=self.normal.with_overrides(values),
                    damping=self.damping.with_overrides(values), tangential=self.tangential.with_overrides(values),
                    rolling=self.rolling.with_overrides(values), cohesion=self.cohesion.with_overrides(values))
        return self

    def row(self, a: int = 0, b: int = 0) -> NDArray[np.float64]:
        """The table row of a contact between materials a and b (with that pair's overrides)."""
        model = self.for_pair(a, b)
        row = np.zeros(col.NPARAM)
        row[col.NO_TENSION] = 1.0 if self.no_tension else 0.0
        pair = Pair(a, b, self.materials)
        for role in model.roles:
            role.fill(row, pair)
        return row

    def table(self, n_materials: int) -> NDArray[np.float64]:
        """The (n_materials, n_materials, NPARAM) table. Two rigid materials never touch (walls are not
        particles): their row stays zero."""
        if self.normal.FROM_MATERIALS and n_materials > len(self.materials):
            raise InputError(f"material index {n_materials - 1} has no [[material]]", key="material")
        table = np.zeros((n_materials, n_materials, col.NPARAM))
        for a in range(n_materials):
            for b in range(a, n_materials):
                if self.normal.FROM_MATERIALS and self.materials[a].rigid and self.materials[b].rigid:
                    continue
                table[a, b] = table[b, a] = self.row(a, b)
        return table

    def flags(self, table: NDArray[np.float64], largest_radius: float) -> KernelFlags:
        """What the contact loops need for this model's ``table`` (with its overrides), with spheres of radius up
        to ``largest_radius`` [m]."""
        models = [self.for_pair(a, b) for a in range(table.shape[0]) for b in range(a, table.shape[0])]
        rolling = any(m.rolling.active for m in models)
        extended = any(m.cohesion.active or rolling or any(r.EXTENDED for r in (m.normal, m.damping, m.tangential))
                       for m in models)
        spin = any(m.tangential.damped(m.damping) for m in models)
        width = col.NHIST_ROLLING if rolling else col.NHIST
        width = max(width, *(role.HISTORY_END for role in self.roles))
        jkr = (table[:, :, col.NORMAL_MODEL] == col.NORMAL_JKR)
        reach = max((-jkr_separation_overlap(largest_radius, e_star, w) for e_star, w in
                     zip(table[:, :, col.E_STAR][jkr], table[:, :, col.WORK_OF_ADHESION][jkr], strict=True)),
                    default=0.0)
        return KernelFlags(extended, spin, rolling, width, reach)

    def collision(self, m_eff: float, r_eff: float, v0: float, a: int = 0, b: int = 0):
        """The closed-form normal impact of a contact between materials a and b [m_eff kg, r_eff m, v0 m/s]."""
        model = self.for_pair(a, b)
        return model.normal.impact(m_eff, r_eff, v0, model.damping, Pair(a, b, self.materials), self.no_tension)

    def elastic_contact_time(self, m_eff: float, r_eff: float, v0: float, a: int = 0, b: int = 0) -> float:
        """The same contact's duration without damping [s]."""
        return self.normal.elastic_contact_time(m_eff, r_eff, v0, Pair(a, b, self.materials))

    def rayleigh_time(self, radius: float, density: float, a: int) -> float:
        """Rayleigh time [s] of a sphere of this radius [m] and density [kg/m^3] of material a, for laws from
        elastic constants; nan for the others (their stiffness is not a material's)."""
        return self.normal.rayleigh_time(radius, density, Pair(a, a, self.materials))

    def advice(self, m_eff: float, r_eff: float, v0: float, target: float, a: int = 0, b: int = 0) -> str:
        """What keeps the largest overlap of such an impact below ``target`` [m]."""
        return self.for_pair(a, b).normal.advice(m_eff, r_eff, v0, target, Pair(a, b, self.materials))

    def parameters(self) -> dict[str, Any]:
        """The model's parameters as given and as derived, for summaries."""
        out: dict[str, Any] = {"model": self.name}
        for role in self.roles:
            out.update(role.parameters())
        out["no_tension"] = self.no_tension
        if self.materials:
            out["materials"] = [m.__dict__ for m in self.materials]
        return out
