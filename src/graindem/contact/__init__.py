"""Contact laws: parameters, derived constants and the pair table the kernels read.

A contact law is described once here, in Python: it validates its parameters, derives the constants the
kernel needs (damping from restitution, stiffness from contact time) and fills one row per material pair of
a ``float64[n_mat, n_mat, NPARAM]`` table, read in the kernels through the named column indices of
:mod:`graindem._kernels.layout`.
"""

from .._kernels.layout import NPARAM
from .hertz import HertzMindlinContact
from .linear import LinearContact
from .pairs import pair_table

ContactLaw = LinearContact | HertzMindlinContact
"""Any contact law: each provides table(), collision(), advice() and parameters()."""

__all__ = ["ContactLaw", "HertzMindlinContact", "LinearContact", "NPARAM", "pair_table"]
