"""The integer type of the contact lists' rows (i, j), j = -1 - k for wall k.

32 bits: half the bytes of int64 in every list that the neighbour search writes and the contact loops
stream through each step (the pairs alone are 8 B a candidate, about 34 B a particle in the settled
128,000-particle bed), for particle counts up to 2^31 - 1; the pair loop is 3 % faster at 128,000 particles
(``docs/performance.md``). Keys that combine i and j
(:func:`graindem._kernels.history.contact_key`) are computed in 64 bits.
"""

import numpy as np

INDEX = np.int32
