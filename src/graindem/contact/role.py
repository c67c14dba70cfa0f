"""What every role of a contact model has: declared keys, checks, table columns, and the pair it acts in.

A contact model (:class:`graindem.contact.model.ContactModel`) is composed of five roles, as LAMMPS's GRANULAR
package composes its sub-models: a normal law, a normal damping, a tangential law, rolling resistance and
cohesion. Each role is a small frozen dataclass whose fields are its parameters, declared once in ``KEYS``
(type, unit, default, bounds: :class:`graindem.keys.Key`). From the declarations come the checks of the
Python API and of scenario files, and the generated key reference. A role writes its columns of the parameter
table (:mod:`graindem._kernels.layout`) in :meth:`Role.fill`, and the kernels evaluate each role by its model
id, in a fixed order: normal law, cohesion, damping, tangential law, rolling resistance.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar, Self

import numpy as np
from numpy.typing import NDArray

from ..keys import Key, check_value
from ..materials import Material

__all__ = ["Pair", "Role"]


@dataclass(frozen=True)
class Pair:
    """The material pair (a, b) a table row is filled for, with the material table (``materials[a]``; empty
    for laws that need no material properties)."""

    a: int
    b: int
    materials: tuple[Material, ...] = ()


@dataclass(frozen=True)
class Role:
    """Base of the roles: validation from ``KEYS`` at construction, and the defaults of the protocol.

    Subclasses declare their fields with the same names as their ``KEYS`` and define :meth:`fill`.
    """

    KEYS: ClassVar[dict[str, Key]] = {}
    """The role's parameters as they are named in ``[contact]`` and in the Python API."""
    OVERRIDES: ClassVar[tuple[str, ...]] = ()
    """The keys of this role that a ``[[material_pair]]`` may set for one pair of materials."""
    EXTENDED: ClassVar[bool] = True
    """Whether the role needs the contact loops compiled with every law (False only for the linear laws that
    the fast loops hold: :func:`graindem._kernels.contacts.contact_loops`)."""
    ADHESION: ClassVar[str | None] = None
    """The key whose positive value makes the role attract (which needs tension), if any."""
    FROM_MATERIALS: ClassVar[bool] = False
    """Whether the role derives its constants from the materials' elastic constants (then every particle and
    wall needs a material, and two rigid materials have no contact)."""
    HISTORY_END: ClassVar[int] = 0
    """The width of history row the role's own columns need (0: none of its own; :mod:`graindem._kernels.layout`)."""

    def __post_init__(self) -> None:
        for name, key in self.KEYS.items():
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, check_value(key, value, f"contact.{name}"))
        self.check()

    def check(self) -> None:
        """Checks beyond each key's own bounds (between keys of the role); raise InputError naming the key."""

    def check_materials(self, materials: tuple[Material, ...]) -> None:
        """Checks of the materials the role reads (raise InputError naming the material's key)."""

    @property
    def active(self) -> bool:
        """Whether the role acts at all (rolling resistance and cohesion with a zero coefficient do not)."""
        return True

    def fill(self, row: NDArray[np.float64], pair: Pair) -> None:
        """Write this role's columns of the table row of ``pair``."""
        raise NotImplementedError

    def with_overrides(self, values: dict[str, object]) -> Self:
        """This role with the pair's overrides of its own keys (:data:`OVERRIDES`) applied."""
        own = {k: v for k, v in values.items() if k in self.OVERRIDES}
        return dataclasses.replace(self, **own) if own else self

    def parameters(self) -> dict[str, object]:
        """The role's parameters, for summaries."""
        return {name: getattr(self, name) for name in self.KEYS}
