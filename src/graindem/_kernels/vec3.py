"""3-vectors as tuples of floats: Numba keeps them in registers, so no array is allocated per contact.

They are compiled as functions of their own with the contact loops' fast-math flags, which LLVM inlines into
each caller with those flags: the same instructions, bits and speed as when Numba inlines them into its own
intermediate code (``inline="always"``), but the parallel pair loop compiles in half the time, for Numba's
inlining walks every call site again (``docs/first-run.md``). The cell list and the wall geometry get the same
flags: a fused multiply-add there moves a squared distance by an ulp, which can only decide whether a pair a
skin apart is listed, not any force.
"""

from numba import njit

from . import CONTACT_MATH


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def load(a, i):
    """Row i of an (n, 3) array as a tuple."""
    return (a[i, 0], a[i, 1], a[i, 2])


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def axpy(s, a, b):
    """s a + b."""
    return (s * a[0] + b[0], s * a[1] + b[1], s * a[2] + b[2])


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def periods_up(d, period):
    """How many periods along y the nearest image of a separation d [m] (tuple) lies away: round(d_y / L_y),
    0 when y is not periodic (``period`` (3,), 0 = not periodic)."""
    return round(d[1] / period[1]) if period[1] > 0.0 else 0.0


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def image_velocity(d, period, shear, rate):
    """The velocity [m/s] (tuple) of the nearest periodic image of j relative to j itself, for the separation
    d = x_i - x_j [m] (tuple, before wrapping, :func:`sheared_image`): an image n_k periods away along k (n_k =
    round(d_k / L_k), x after the Lees-Edwards offset) moves at n_y shear[1] along x (Lees-Edwards) and
    n_k rate_k along k (a box stretching at rate (3,) dL/dt [m/s])."""
    ny = periods_up(d, period)
    nx = round((d[0] - ny * shear[0]) / period[0]) if period[0] > 0.0 else 0.0
    nz = round(d[2] / period[2]) if period[2] > 0.0 else 0.0
    return (ny * shear[1] + nx * rate[0], ny * rate[1], nz * rate[2])


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def sheared_image(d, period, shear):
    """The separation d [m] (tuple) wrapped to its nearest periodic image: along each axis with a period
    L > 0 (``period`` (3,); 0 = not periodic), d - L round(d / L). With Lees-Edwards shear the images one
    period up along y are shifted by shear[0] [m] along x (and move at shear[1] [m/s] along x, which the
    caller adds for the :func:`periods_up` of the pair), so y is wrapped first and x takes k shear[0]."""
    k = periods_up(d, period)
    dx = d[0] - k * shear[0]
    dy = d[1] - k * period[1]
    dz = d[2]
    if period[0] > 0.0:
        dx -= period[0] * round(dx / period[0])
    if period[2] > 0.0:
        dz -= period[2] * round(dz / period[2])
    return (dx, dy, dz)
