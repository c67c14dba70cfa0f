"""Contact models composed of roles: normal law, normal damping, tangential law, rolling resistance, cohesion.

A model is described once here, in Python: each role validates its parameters from its declared keys, derives
the constants the kernels need (damping from restitution, stiffness from contact time or from the materials) and
fills its columns of one row per material pair of a ``float64[n_mat, n_mat, NPARAM]`` table, read in the
kernels through the named columns of :mod:`graindem._kernels.layout`. Models by name: :mod:`graindem.contact.presets`.
"""

from .model import ContactModel, KernelFlags
from .presets import OVERRIDABLE, PRESETS, Preset, contact_model

__all__ = ["OVERRIDABLE", "PRESETS", "ContactModel", "KernelFlags", "Preset", "contact_model"]
