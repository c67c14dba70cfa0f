"""graindem: Discrete Element Method for spherical grains.

The public API: state (:class:`Particles`, :class:`Walls`), the contact model (:func:`contact_model`,
:class:`ContactModel`), the engine (:class:`Simulation`), observers, scenarios and the closed forms
(:mod:`graindem.analytic`).
"""

from . import analytic
from .contact import ContactModel, contact_model
from .errors import GraindemError, InputError, NonFiniteStateError, UnphysicalContactError
from .materials import Material
from .observers import ContactCsv, EnergyCsv, Observer, ParticleCsv, Recorder
from .particles import Particles
from .scenario import Scenario, load_scenario, parse_scenario
from .simulation import Simulation
from .walls import Walls

__version__ = "0.1.0"

__all__ = [
    "ContactCsv", "EnergyCsv", "GraindemError", "InputError", "ContactModel", "contact_model", "Material",
    "NonFiniteStateError", "Observer", "ParticleCsv", "Particles", "Recorder", "Scenario", "Simulation",
    "UnphysicalContactError", "Walls", "analytic", "load_scenario", "parse_scenario",
]
