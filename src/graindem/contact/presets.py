"""The registry of contact models by name: which roles each is composed of, and its keys.

``[contact] model = "linear"`` in a scenario, or ``contact_model("linear", k_n=1e5, restitution=0.9, mu=0.3)`` in
Python, picks a :class:`Preset`; its keys are those its roles declare (:data:`graindem.contact.role.Role.KEYS`),
with rolling resistance and cohesion for every model, and they are validated and documented from those
declarations alone. A new model is a preset of roles: one line in :data:`PRESETS`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from .. import analytic
from ..errors import InputError
from ..keys import Key, suggest, validate_table
from ..materials import Material
from .cohesion import LinearCohesion
from .damping import TsujiDamping, ViscousDamping
from .luding import LudingSpring
from .model import ContactModel
from .normal import HertzSpring, LinearSpring
from .role import Role
from .rolling import RollingResistance
from .tangential import LinearTangential, MindlinTangential

__all__ = ["OVERRIDABLE", "PRESETS", "Preset", "contact_model", "preset_keys", "validated_values"]

NO_TENSION = Key("bool", "clip the total normal force at zero", False)


def _linear_stiffness(values: dict[str, Any], reference_mass: Callable[[], float] | None) -> dict[str, Any]:
    """k_n from ``contact_time`` [s] where it is given instead: the stiffness whose contact of reduced mass
    ``reference_mass()`` [kg] (the lightest of the run) lasts that long with restitution e
    (:func:`graindem.analytic.stiffness_and_damping_from_contact_time`); heavier contacts then last longer, with
    the same e."""
    if values["contact_time"] is None:
        if values["k_n"] is None:
            raise InputError("is required (normal stiffness [N/m]), or give contact_time", key="contact.k_n")
        return values
    if values["k_n"] is not None:
        raise InputError("give k_n or contact_time, not both", key="contact.contact_time")
    if values["restitution"] is None or values["gamma_n"] is not None:
        raise InputError("contact_time needs restitution (and no gamma_n)", key="contact.restitution")
    if reference_mass is None:
        raise InputError("needs the particles, to find the lightest contact: give k_n instead",
                         key="contact.contact_time")
    k_n, _ = analytic.stiffness_and_damping_from_contact_time(values["contact_time"], values["restitution"],
                                                              reference_mass(), values["no_tension"])
    return {**values, "k_n": k_n}


@dataclass(frozen=True)
class Preset:
    """A named composition of a normal law, a damping and a tangential law (with rolling resistance and
    cohesion, which every model has). ``extra`` keys are turned into role keys by ``prepare`` (values, a
    callable giving the reference mass [kg]) before the roles are built."""

    name: str
    doc: str
    normal: type[Role]
    damping: type[Role]
    tangential: type[Role]
    extra: dict[str, Key] = field(default_factory=dict)
    prepare: Callable[[dict[str, Any], Callable[[], float] | None], dict[str, Any]] | None = None

    @property
    def needs_materials(self) -> bool:
        """Whether every particle and wall needs a material (the roles read their elastic constants)."""
        return any(kind.FROM_MATERIALS for kind in (self.normal, self.damping, self.tangential))

    def keys(self) -> dict[str, Key]:
        """Every key of the model, each declared once by its role (the first role that declares it)."""
        out: dict[str, Key] = {}
        for source in (self.normal.KEYS, self.extra, self.damping.KEYS, self.tangential.KEYS,
                       RollingResistance.KEYS, LinearCohesion.KEYS, {"no_tension": NO_TENSION}):
            for name, key in source.items():
                out.setdefault(name, key)
        return out

    def build(self, values: dict[str, Any], materials: tuple[Material, ...] = (), pair_overrides: tuple = (),
              reference_mass: Callable[[], float] | None = None) -> ContactModel:
        """The model from validated ``values`` (every key of :meth:`keys`, defaults filled in)."""
        if self.prepare is not None:
            values = self.prepare(values, reference_mass)
        no_tension = bool(values["no_tension"])

        def role(kind: type[Role], **extra: Any) -> Any:
            return kind(**{k: values[k] for k in kind.KEYS}, **extra)

        return ContactModel(self.name, role(self.normal), role(self.damping, no_tension=no_tension),
                            role(self.tangential), role(RollingResistance), role(LinearCohesion),
                            tuple(materials), no_tension, tuple(pair_overrides))


PRESETS: dict[str, Preset] = {p.name: p for p in (
    Preset("linear", "linear spring-dashpot, Cundall-Strack tangential spring (the paper's law)", LinearSpring,
           ViscousDamping, LinearTangential,
           extra={"contact_time": Key("float", "linear: contact duration [s] of the lightest contact, with "
                                               "restitution (instead of k_n)", exclusive_minimum=0.0)},
           prepare=_linear_stiffness),
    Preset("hertz_mindlin", "Hertz-Mindlin from the materials' elastic constants, Tsuji damping, JKR adhesion",
           HertzSpring, TsujiDamping, MindlinTangential),
    Preset("luding", "Luding's elasto-plastic adhesive spring, viscous damping", LudingSpring, ViscousDamping,
           LinearTangential),
)}
"""Every contact model by its name in ``[contact] model``."""

OVERRIDABLE = tuple(dict.fromkeys(k for p in PRESETS.values() for kind in (p.normal, p.damping, p.tangential,
                                                                          RollingResistance, LinearCohesion)
                                  for k in kind.OVERRIDES))
"""What a ``[[material_pair]]`` may set: the keys that the roles let a pair of materials override."""


def preset_keys() -> dict[str, Key]:
    """The keys of ``[contact]``: ``model`` and every key of every preset, for the key reference."""
    out = {"model": Key("str", "contact model: " + "; ".join(f"{p.name}: {p.doc}" for p in PRESETS.values()),
                        "linear", choices=tuple(PRESETS))}
    for preset in PRESETS.values():
        for name, key in preset.keys().items():
            out.setdefault(name, key)
    return out


def validated_values(name: str, given: dict[str, Any], path: str = "contact") -> dict[str, Any]:
    """The values of model ``name`` from ``given`` (without ``model``), checked against its declared keys and
    completed with their defaults. A key of another model is refused with the models that have it."""
    if name not in PRESETS:
        raise InputError(f"must be one of {', '.join(PRESETS)}; got {name!r}", key=f"{path}.model")
    own = PRESETS[name].keys()
    for key in given:
        if key not in own:
            others = [p.name for p in PRESETS.values() if key in p.keys()]
            if others:
                raise InputError(f"is a key of the {' and '.join(others)} model, not of {name}: it sets what "
                                 f"{name} derives otherwise (its keys: {', '.join(own)})", key=f"{path}.{key}")
            raise InputError(f"unknown key '{key}'.{suggest(key, own)}", key=f"{path}.{key}")
    return validate_table(given, own, path)


def contact_model(name: str, *, materials: tuple[Material, ...] = (), pair_overrides: tuple = (),
                  reference_mass: float | None = None, **values: Any) -> ContactModel:
    """The contact model ``name`` of :data:`PRESETS` with the given keys (the others at their defaults), for
    ``materials`` and with ``pair_overrides``; ``reference_mass`` [kg] is the reduced mass that a linear model's
    ``contact_time`` refers to."""
    return PRESETS[name].build(validated_values(name, values), materials, pair_overrides,
                               None if reference_mass is None else (lambda: reference_mass))
