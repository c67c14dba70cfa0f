"""Luding's elasto-plastic adhesive normal law (S. Luding, "Cohesive, frictional powders: contact models for
tension", Granular Matter 10 (2008) 235-246, doi:10.1007/s10035-008-0099-x, section 2.2, with a constant
unloading stiffness).

The normal force on i of a contact of overlap delta [m], with the largest overlap it has reached, delta_max:

    f = k_1 delta                    loading, delta >= delta_max (then delta_max follows delta)
    f = k_2 (delta - delta_0)        unloading and reloading, delta_0 = (1 - k_1 / k_2) delta_max
    f = -k_c delta                   the adhesive branch, where k_2 (delta - delta_0) would fall below it

with 0 < k_1 <= k_2 and k_c >= 0 [N/m]. On the adhesive branch delta_max moves down with delta, so that the
unloading line through the current point is the one a reloading follows (Luding's eq. 5). The contact ends when
the overlap does (delta <= 0). Without damping or adhesion a head-on impact loads along k_1 and unloads along k_2,
so the restitution is sqrt(k_1 / k_2) (:class:`graindem.contact.luding.LudingImpact`).

Energy: the elastic energy held is that of the k_2 spring, f^2 / (2 k_2) [J]; what the force's work over a step
does not add to it (the trapezoid of the last and this step's force over the change of overlap) is lost to
plastic deformation and booked with the normal dissipation.
"""

from numba import njit

from . import CONTACT_MATH
from .layout import KN, NORMAL_HISTORY, NORMAL_PARAMETERS

K_UNLOADING = NORMAL_PARAMETERS
"""Table column of the unloading and reloading stiffness k_2 [N/m] (the loading stiffness k_1 is KN)."""
K_ADHESIVE = NORMAL_PARAMETERS + 1
"""Table column of the adhesive stiffness k_c [N/m]."""
MAX_OVERLAP = NORMAL_HISTORY
"""History column of delta_max [m], the plastic memory of the contact."""
LAST_OVERLAP = NORMAL_HISTORY + 1
"""History column of the overlap at the last step [m]."""
LAST_FORCE = NORMAL_HISTORY + 2
"""History column of the elastic-plastic force at the last step [N]."""
HISTORY_END = NORMAL_HISTORY + 3
"""Width of a history row with this law."""


@njit(cache=True, error_model="numpy", inline="always")
def luding_force(delta, delta_max, k1, k2, kc):
    """(force [N], the contact's new delta_max [m]) at overlap ``delta`` [m] (module docstring)."""
    if delta <= 0.0:
        return 0.0, delta_max
    if delta >= delta_max:
        return k1 * delta, delta
    f = k2 * (delta - (1.0 - k1 / k2) * delta_max)
    if f > -kc * delta:
        return f, delta_max
    # the adhesive branch (only reached with k2 > k1: otherwise f = k2 delta > 0): the unloading line through here
    return -kc * delta, delta * (1.0 + kc / k2) / (1.0 - k1 / k2)


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def luding_normal(h, h_mid, prm, was_active, hist, row):
    """The law over the active part of the cell (:func:`graindem._kernels.law.nonlinear_normal`): the force at the
    middle of the active part ``h_mid`` and at t_n, ``h`` [m], from the contact's delta_max, which then moves with
    the overlap at t_n. Returns (force over the active part [N], force at t_n [N], elastic energy at t_n [J], the
    shift of the Coulomb limit, k_c delta [N] (Luding's eq. 8: friction sees the force above the adhesive
    branch), the energy lost to plastic deformation in this step [J])."""
    k1 = prm[KN]
    k2 = prm[K_UNLOADING]
    kc = prm[K_ADHESIVE]
    delta_max = hist[row, MAX_OVERLAP] if was_active else 0.0
    spring_mid, _ = luding_force(h_mid, delta_max, k1, k2, kc)
    spring, delta_max = luding_force(h, delta_max, k1, k2, kc)
    stored = 0.5 * spring * spring / k2
    last_h = hist[row, LAST_OVERLAP] if was_active else 0.0
    last_f = hist[row, LAST_FORCE] if was_active else 0.0
    last_stored = 0.5 * last_f * last_f / k2
    lost = last_stored - stored + 0.5 * (last_f + spring) * (max(h, 0.0) - max(last_h, 0.0))
    hist[row, MAX_OVERLAP] = delta_max
    hist[row, LAST_OVERLAP] = h
    hist[row, LAST_FORCE] = spring
    return spring_mid, spring, stored, kc * max(h, 0.0), lost
