"""The integer type of the contact lists' rows (i, j), j = -1 - k for wall k.

32 bits: half the bytes of int64 in every list that the neighbour search writes and the contact loops
stream through each step (the pairs alone are 8 B a candidate, about 34 B a particle in the settled
128,000-particle bed), for particle counts up to 2^31 - 1. Measured with the row index cast to 32 bits
before the pair loop on the settled settle beds: 24.6 against 25.4 ms a pair loop at 128,000 particles,
1.194 against 1.207 ms at 8,000. Keys that combine i and j (:func:`graindem._kernels.history.contact_key`)
are computed in 64 bits.
"""

import numpy as np

INDEX = np.int32
