"""The contact model as one scalar kernel, shared by particle pairs and walls, composed of roles.

Each role is chosen per material pair by its model id in the table (:mod:`graindem._kernels.layout`; one branch
that always goes the same way), and the roles are evaluated in a fixed order (:mod:`graindem.contact.role`):

* normal law: the linear spring k_n h; Hertz, K h^(3/2) with K = 4/3 E* sqrt(R*); JKR (Hertz with adhesion of the
  contact area); Luding's elasto-plastic adhesive law (:mod:`graindem._kernels.luding`);
* cohesion: the linear cohesion c pi a^2 (:mod:`graindem._kernels.adhesion`);
* damping: viscous, c_n = gamma_n m_eff + 2 zeta sqrt(k_n m_eff), or Tsuji's, c_n = alpha sqrt(m_eff S_n) with
  S_n = 2 E* a;
* tangential law: a spring k_t and dashpot gamma_t m_eff, or Mindlin's no-slip stiffness k_t = 8 G* a with
  dashpot alpha sqrt(m_eff k_t);
* rolling resistance, in the contact loops (:mod:`graindem._kernels.contacts`).

Everything else is shared: the timing of contact events, the implicit normal dashpot, the tangential
spring with history and the Coulomb slider.

Sign conventions (docs glossary): ``n`` points from j to i; the overlap h > 0 is compression; its rate
``hdot = -(v_ij . n)`` is positive while approaching; the returned force acts on i, j gets the opposite.

Timing of contact events (``correct_timing``)
---------------------------------------------
Velocity Verlet applies the force computed at t_n as the impulse of the cell [t_n - dt/2, t_n + dt/2]
(the midpoint rule). The dashpot force jumps at first touch (to c_n v0) and, with tension allowed, at
separation, so a contact that switches on and off at whole steps makes an O(dt) impulse error each time:
restitution and contact time are then only first-order accurate, as in LAMMPS, LIGGGHTS and YADE.

Here a contact acts in every cell that its active interval meets. From the overlap and its rate at t_n,
``h(t) = h + hdot (t - t_n)`` gives the part [t_n + a dt, t_n + b dt] of the cell in which h > 0:
``a = max(-1/2, -h/(hdot dt))`` while approaching, ``b = min(1/2, -h/(hdot dt))`` while separating. So a
contact is evaluated also when h < 0 at t_n if it touches within the next half step or separated within
the last one. The applied force is the cell average ``(b - a)(k_n h(t_m) + c_n hdot)``, with ``h(t_m)``
the overlap at the middle of the active part (exact for the spring while h is linear in time). What
remains is O(dt^2), and restitution and contact time converge at second order.

The normal dashpot is implicit in the contact's own velocity (the trapezoidal rule): the overlap rate at
t_n is the one the second half kick will produce,

    hdot = [hdot_half - dt/2 (A_other + F_spring(h) / m_eff)] / (1 + dt/2 c_n / m_eff),

with ``A_other`` the relative normal acceleration of the pair due to everything but this contact, taken from
the previous step's forces (error O(dt^2)). For an isolated collision this is exact, and the dashpot is
stable for any damping. The tangential dashpot sees the velocity predicted from the previous force
(``v + dt/2 F/m``); the tangential spring integrates the half-step velocity, the midpoint of its increment.
"""

import math

from numba import njit

from . import CONTACT_MATH
from .adhesion import (
    cohesion_energy,
    cohesion_force,
    jkr_contact_radius,
    jkr_energy,
    jkr_force,
    jkr_separation_overlap,
    jkr_separation_work,
)
from .layout import (
    ALPHA,
    COHESION,
    DAMPING_MODEL,
    DAMPING_TSUJI,
    DEFICIT,
    E_ROLLING,
    E_STAR,
    E_TANGENTIAL,
    FN_APPLIED,
    G_STAR,
    GAMMA_N,
    GAMMA_T,
    KN,
    KT,
    MU,
    NO_TENSION,
    NORMAL,
    NORMAL_JKR,
    NORMAL_LINEAR,
    NORMAL_LUDING,
    NORMAL_MODEL,
    ROLL_SPRING,
    TANGENTIAL_MINDLIN,
    TANGENTIAL_MODEL,
    VIMPACT,
    WORK_OF_ADHESION,
    XI,
    ZETA_N,
)
from .luding import luding_normal
from .vec3 import add, axpy, dot, scale


@njit(cache=True, error_model="numpy", inline="always")
def effective_radius(r_i, r_j):
    """R* = R_i R_j / (R_i + R_j) [m]; R_i for a plane (r_j = 0)."""
    return r_i if r_j == 0.0 else r_i * r_j / (r_i + r_j)


@njit(cache=True, error_model="numpy", inline="always")
def into_tangent_plane(u, n):
    """A spring's stored vector u (tuple) turned into the tangent plane of the unit normal n, keeping its
    length: the contact has rolled or turned since it was stored."""
    length2 = dot(u, u)
    along = dot(u, n)
    u = axpy(-along, n, u)
    # |u|^2 - (u.n)^2 rather than the projection's own square: a shorter chain of dependent operations, and the
    # contact loops wait on this one
    projected2 = length2 - along * along
    return scale(u, math.sqrt(length2 / projected2)) if projected2 > 0.0 else u


@njit(cache=True, error_model="numpy", inline="always")
def contact_force(h, n, v_dash, v_slip, accel_n, inv_m_eff, r_i, r_j, prm, hist, row, was_active, correct_timing,
                  dt, extended):
    """Force of one contact in this step, updating its history row in place.

    Parameters
    ----------
    h : overlap at t_n [m]; may be <= 0 with ``correct_timing`` (touch or separation within dt/2), or with
        JKR adhesion (a formed contact holds down to delta_c < 0)
    n : unit normal from j to i (tuple)
    v_dash : relative velocity of the contact point, i minus j, predicted at t_n [m/s] (tuple)
    v_slip : the same at the half step t_n - dt/2 [m/s] (tuple); equal to v_dash without correct_timing
    accel_n : (a_i - a_j) . n from the previous step's total forces [m/s^2]; unused without correct_timing
    inv_m_eff : inverse reduced mass 1/m_i + 1/m_j [1/kg], > 0
    r_i, r_j : radii [m]; r_j = 0 for a plane
    prm : the pair's row of the parameter table (:mod:`graindem._kernels.layout`)
    hist, row : the history array (P, NHIST) and the contact's row in it (an index, not a view: Numba counts
        the references to a view with two calls per contact, each an atomic add with the live registers
        spilled around it: ``docs/performance.md``)
    was_active : the contact acted in the last step (its state is not IDLE)
    correct_timing : treat first touch and separation inside a step (module docstring)
    dt : time step [s]
    extended : some pair of the table has a role beyond the linear ones; when false (a constant of the
        compiled loop: :func:`graindem._kernels.contacts.contact_loops`) their code is left out

    Returns
    -------
    (force on i (tuple) [N], True if the centres crossed since the last step, True if the contact acts in
    this step, for the energy ledger [J]: energy dissipated in this step by the normal dashpot, the
    tangential dashpot, friction slip and broken adhesion, and the elastic energy stored at t_n (with
    adhesion's potential, which is negative), and for outputs the point values at t_n of the elastic and
    the damping normal force [N], zero while the bodies are apart at t_n). The history row keeps what the
    next step needs (FN_APPLIED, NORMAL, the spring).
    """
    zero = (0.0, 0.0, 0.0)
    # a formed JKR contact ends at delta_c < 0, every other contact at h = 0: ``gap`` is the way to that end
    threshold = jkr_end_overlap(r_i, r_j, prm) if extended and prm[NORMAL_MODEL] == NORMAL_JKR and was_active else 0.0
    gap = h - threshold
    hdot_pred = -dot(v_dash, n)
    a = -0.5
    b = 0.5
    if correct_timing and gap < 0.5 * abs(hdot_pred) * dt:
        # an event within half a step: its time in cells from t_n, clipped to the cell (inf or NaN when hdot = 0,
        # then unused). Most contacts are farther from an event, and for them the test spares a division on
        # the longest chain of the law (5 % of the dense bed's pair loop: docs/performance.md); the
        # event's sign is decided by selects, not branches: approaching and separating contacts follow each
        # other as at random, and branching on which one it is mispredicted often enough to cost 8 % of the
        # pair loop (dense bed)
        event = gap / (abs(hdot_pred) * dt)
        a = -min(0.5, event) if hdot_pred > 0.0 else -0.5
        b = min(0.5, event) if hdot_pred < 0.0 else 0.5
    if correct_timing and hdot_pred == 0.0 and gap <= 0.0:
        b = a
    if b <= a or (not correct_timing and gap <= 0.0):
        released, broken = 0.0, 0.0
        if was_active:
            released, broken = open_contact(hist, row, prm, r_i, r_j, extended)
        return zero, False, False, 0.0, 0.0, released, broken, 0.0, 0.0, 0.0

    weight = b - a
    h_mid = h + hdot_pred * dt * 0.5 * (a + b)
    m_eff = 1.0 / inv_m_eff
    holds = gap > 0.0  # the contact holds at t_n (else it acts only in the part of the cell before or after)
    # the roles in their fixed order (graindem.contact.role): normal law, cohesion, damping, tangential law; rolling
    # resistance follows in the contact loops. Each is chosen by its model id in the table; without ``extended``
    # only the linear ones are compiled.
    # normal law: the elastic (and adhesive) force over the active part and at t_n, its energy, the factors of the
    # contact size that damping and tangential stiffness read (size_damping, size_tangential: two each, multiplied
    # in order, so each law keeps the exact arithmetic of its formula), the shift of the Coulomb limit and the energy
    # a plastic law lost in this step
    cap_shift = 0.0  # added to the normal force for the Coulomb limit: what adhesion takes away
    lost = 0.0
    damping_a = damping_b = tangential_a = tangential_b = 1.0
    if extended and prm[NORMAL_MODEL] != NORMAL_LINEAR:
        spring_mid, spring, stored, damping_a, damping_b, tangential_a, tangential_b, cap_shift, lost = \
            nonlinear_normal(h, h_mid, h + hdot_pred * dt * a, h + hdot_pred * dt * b, r_i, r_j, prm, was_active,
                             holds, hist, row)
    else:
        kn = prm[KN]
        spring_mid = kn * h_mid
        spring = kn * h
        stored = 0.5 * spring * h if h > 0.0 else 0.0
    # cohesion
    if extended and prm[COHESION] > 0.0:
        attraction, spring_shift, stored_shift = cohesion_terms(h_mid, h, r_i, r_j, prm[COHESION])
        spring_mid += attraction
        spring += spring_shift
        stored += stored_shift
        cap_shift = -attraction
    # damping: per unit reduced mass [1/s]
    if extended and prm[DAMPING_MODEL] == DAMPING_TSUJI:
        # alpha sqrt(S_n / m), S_n = 2 E* a with a the normal law's contact size
        gamma = prm[ALPHA] * math.sqrt(2.0 * prm[E_STAR] * damping_a * inv_m_eff) * damping_b
    else:
        gamma = prm[GAMMA_N]
        if prm[ZETA_N] > 0.0:
            gamma += 2.0 * prm[ZETA_N] * math.sqrt(prm[KN] * inv_m_eff)
    # tangential law: stiffness [N/m] and dashpot [kg/s]
    if extended and prm[TANGENTIAL_MODEL] == TANGENTIAL_MINDLIN:
        kt = 8.0 * prm[G_STAR] * tangential_a * tangential_b
        c_t = prm[ALPHA] * math.sqrt(kt * m_eff)
    else:
        kt = prm[KT]
        c_t = prm[GAMMA_T] * m_eff
    c_n = gamma * m_eff
    hdot = hdot_pred
    if correct_timing and was_active:
        accel_other = accel_n - hist[row, FN_APPLIED] * inv_m_eff
        hdot = (-dot(v_slip, n) - 0.5 * dt * (accel_other + spring * inv_m_eff)) / (1.0 + 0.5 * dt * gamma)

    fn = spring_mid + c_n * hdot
    # energy ledger of this step [J]: the dashpot's work over the active part of the step (and a plastic law's loss)
    dissipated_normal = weight * dt * c_n * hdot * hdot + lost
    dissipated_tangential = 0.0
    dissipated_friction = 0.0
    # point values at t_n, for output: zero while the bodies are apart at t_n (acting only through the
    # part of the cell after first touch or before separation)
    fn_elastic = spring if holds else 0.0
    fn_damping = c_n * hdot if holds else 0.0
    if prm[NO_TENSION] > 0.5 and fn < 0.0:
        fn = 0.0
        # clipped: the dashpot cancels the spring and dissipates what the spring gives up while unloading,
        # at the rate of the free motion (the implicit hdot assumed a force that is not applied)
        dissipated_normal = -weight * dt * spring_mid * hdot_pred

    nprev = (hist[row, NORMAL], hist[row, NORMAL + 1], hist[row, NORMAL + 2])
    crossed = was_active and dot(n, nprev) < 0.0

    ft = zero
    mu = prm[MU]
    if mu > 0.0 and (kt > 0.0 or c_t > 0.0):
        vt_slip = axpy(-dot(v_slip, n), n, v_slip)
        vt_dash = axpy(-dot(v_dash, n), n, v_dash)
        xi = zero
        if was_active:
            xi = into_tangent_plane((hist[row, XI], hist[row, XI + 1], hist[row, XI + 2]), n)
            elapsed = dt - hist[row, DEFICIT]
        elif correct_timing:
            elapsed = max(0.0, -a) * dt
        else:
            elapsed = dt
        # the spring force of the last step, k_t' xi' (its stiffness from the energy it held then)
        e_before = hist[row, E_TANGENTIAL]
        xi2 = dot(xi, xi)
        force_before = scale(xi, 2.0 * e_before / xi2) if xi2 > 0.0 else zero
        step = scale(vt_slip, elapsed)
        xi = add(xi, step)
        spring_f = scale(xi, -kt)
        dash_f = scale(vt_dash, -c_t)
        # the dashpot's loss, unless its force is capped below (then friction takes it)
        dissipated_tangential = weight * dt * c_t * dot(vt_dash, vt_dash)
        ft = add(spring_f, dash_f)
        cap = mu * abs(fn + cap_shift)
        if dot(ft, ft) > cap * cap:
            # sliding: the spring gives up displacement, xi -> s xi with s in [0, 1], until the total force
            # is at the Coulomb limit (|s F_spring + F_dashpot| = mu |F_n|); if the dashpot alone exceeds
            # the limit, the spring is emptied and the dashpot force capped. Shrinking only the spring never
            # stores energy that no motion put in, nor reverses the force, whatever the stiffness does. The
            # energy the spring gives up is dissipated by friction slip.
            aa = dot(spring_f, spring_f)
            ab = dot(spring_f, dash_f)
            bb = dot(dash_f, dash_f)
            if bb >= cap * cap or aa == 0.0:
                shrink = 0.0
                ft = scale(dash_f, cap / math.sqrt(bb)) if bb > 0.0 else zero
                # the capped dashpot force does its work on the slip
                dissipated_tangential = 0.0
                dissipated_friction += weight * dt * cap * math.sqrt(dot(vt_dash, vt_dash))
            else:
                shrink = min(1.0, (-ab + math.sqrt(max(ab * ab - aa * (bb - cap * cap), 0.0))) / aa)
                ft = axpy(shrink, spring_f, dash_f)
            xi = scale(xi, shrink)
        e_spring = 0.5 * kt * dot(xi, xi)
        # what the spring does not store of the work its force did on the relative motion is dissipated:
        # the slip, and the energy that Mindlin's stiffness k_t(h) creates or destroys as the overlap changes
        # at fixed xi. The work is the one velocity Verlet applies, the mean of the last and this step's
        # spring force over the increment, so the ledger closes exactly per step (zero for a sticking spring
        # of constant stiffness; a first-order error otherwise if the stiffness change were booked at the
        # old or new displacement alone).
        dissipated_friction += e_before - e_spring + 0.5 * dot(axpy(kt, xi, force_before), step)
        hist[row, E_TANGENTIAL] = e_spring
        stored += e_spring
        hist[row, XI] = xi[0]
        hist[row, XI + 1] = xi[1]
        hist[row, XI + 2] = xi[2]

    hist[row, NORMAL] = n[0]
    hist[row, NORMAL + 1] = n[1]
    hist[row, NORMAL + 2] = n[2]
    hist[row, DEFICIT] = max(0.0, a) * dt if not was_active else 0.0
    if not was_active:
        hist[row, VIMPACT] = hdot_pred
    hist[row, FN_APPLIED] = weight * fn
    force = scale(axpy(fn, n, ft), weight)
    return (force, crossed, True, dissipated_normal, dissipated_tangential, dissipated_friction, 0.0, stored,
            fn_elastic, fn_damping)


# Not inlined, nor jkr_end_overlap, cohesion_terms and the rolling resistance of the contact loops: the code
# of every law in the loop slows the linear law down, out of line less (docs/performance.md), and a call costs
# these laws little against their square roots and powers. Even out of line, their branches cost the linear law
# a few per cent, so a table without them gets loops compiled without them (``extended``:
# :func:`graindem._kernels.contacts.contact_loops`).
@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def nonlinear_normal(h, h_mid, h_a, h_b, r_i, r_j, prm, was_active, holds, hist, row):
    """The normal laws beyond the linear spring, by the pair's NORMAL_MODEL, over the active part of the cell,
    [t_n + a dt, t_n + b dt] (:func:`contact_force`): h, h_mid, h_a, h_b the overlap at t_n, at the middle of the
    active part and at its ends [m]; r_i, r_j the radii [m] (r_j = 0: a plane); ``was_active``: the contact acted
    in the last step; ``holds``: it holds at t_n; hist, row: the contact's history row, for laws with memory.

    Returns (spring force averaged over the active part [N], spring force at t_n [N], elastic energy at t_n [J],
    the two factors of the contact size a [m] that Tsuji damping reads (S_n = 2 E* a_1 a_2^2 in that order for
    Hertz, a_2 = 1 for JKR), the two that the Mindlin stiffness reads (k_t = 8 G* a_1 a_2), the shift of the
    normal force for the Coulomb limit [N], the energy lost to plastic deformation in this step [J]).
    """
    if prm[NORMAL_MODEL] == NORMAL_LUDING:
        spring_mid, spring, stored, cap_shift, lost = luding_normal(h, h_mid, prm, was_active, hist, row)
        return spring_mid, spring, stored, 1.0, 1.0, 1.0, 1.0, cap_shift, lost
    r_eff = effective_radius(r_i, r_j)
    if prm[NORMAL_MODEL] == NORMAL_JKR:
        # the elastic-adhesive force at the middle of the active part, and the damping and tangential
        # stiffness of the JKR contact radius (S_n = 2 E* a, k_t = 8 G* a)
        e_star = prm[E_STAR]
        w = prm[WORK_OF_ADHESION]
        a_mid = jkr_contact_radius(h_mid, r_eff, e_star, w)
        spring_mid = jkr_force(a_mid, r_eff, e_star, w)
        a_now = jkr_contact_radius(h, r_eff, e_star, w)
        spring = jkr_force(a_now, r_eff, e_star, w)
        if holds:
            stored = jkr_energy(a_now, r_eff, e_star, w)
        else:
            # not yet touching (0), or broken within this cell before t_n: it holds the work of separation
            # until it is opened and that work is booked as lost
            stored = jkr_separation_work(r_eff, e_star, w) if was_active else 0.0
        # Thornton and Yin (1991, Powder Technol. 65:153): sliding at mu |F_n + 2 F_c|
        return spring_mid, spring, stored, a_mid, 1.0, a_mid, 1.0, 3.0 * math.pi * w * r_eff, 0.0
    # Hertz: cell averages of h^(3/2) (spring) and h^(1/4) (Tsuji dashpot) over the active part, exact for an
    # overlap linear in time. In every cell, not only where first touch or separation falls: h^(1/4) is singular
    # at h = 0, and the midpoint rule in the cells just after first touch (and before separation) errs by
    # O(dt^(5/4)) in all, which took restitution down to first order (benchmarks/collision_errors.py). Where the
    # overlap hardly changes over the cell the exact difference would cancel digits, and there the mid-overlap
    # value is exact to (span/h)^2 / 128 < 1e-8.
    hm = max(h_mid, 0.0)
    h32 = hm * math.sqrt(hm)
    h14 = math.sqrt(math.sqrt(hm))
    h_a = max(h_a, 0.0)
    h_b = max(h_b, 0.0)
    span = h_b - h_a
    if abs(span) > 1e-3 * hm:
        h32 = (h_b * h_b * math.sqrt(h_b) - h_a * h_a * math.sqrt(h_a)) / (2.5 * span)
        h14 = (h_b * math.sqrt(math.sqrt(h_b)) - h_a * math.sqrt(math.sqrt(h_a))) / (1.25 * span)
    root_r = math.sqrt(r_eff)
    spring_mid = 4.0 / 3.0 * prm[E_STAR] * root_r * h32
    spring = 4.0 / 3.0 * prm[E_STAR] * root_r * h * math.sqrt(h) if h > 0.0 else 0.0
    stored = 0.4 * spring * h  # K h^(5/2) 2/5
    # S_n = 2 E* sqrt(R*) h^(1/4)^2, k_t = 8 G* sqrt(R*) sqrt(h)
    return spring_mid, spring, stored, root_r, h14, root_r, math.sqrt(hm), 0.0, 0.0


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def jkr_end_overlap(r_i, r_j, prm):
    """The overlap at which a formed JKR contact of the pair separates, -delta_c < 0 [m]."""
    return jkr_separation_overlap(effective_radius(r_i, r_j), prm[E_STAR], prm[WORK_OF_ADHESION])


@njit(cache=True, error_model="numpy", fastmath=CONTACT_MATH)
def cohesion_terms(h_mid, h, r_i, r_j, cohesion):
    """(attraction over the active part [N], at t_n [N], its potential energy at t_n [J]) of the cohesion
    law (:func:`graindem._kernels.adhesion.cohesion_force`) at the overlaps h_mid and h [m]."""
    return (cohesion_force(h_mid, r_i, r_j, cohesion), cohesion_force(h, r_i, r_j, cohesion),
            cohesion_energy(h, r_i, r_j, cohesion))


@njit(cache=True, error_model="numpy", inline="always")
def rolling_torque(w_rel, n, fn, mu_r, r_roll, i_eff, dt):
    """Rolling resistance of one contact: the constant directional torque of Ai, Chen, Rotter and Ooi
    (2011, Powder Technol. 206:269, doi:10.1016/j.powtec.2010.09.030, model A),

        M_r = -mu_r R_r F_n w_r / |w_r|,

    with w_r the relative rolling velocity (omega_i - omega_j, its part in the tangent plane) [rad/s],
    R_r = R_i R_j / (R_i + R_j) [m] and F_n >= 0 the normal force [N]. Near rest the torque is limited to
    what stops the relative rolling within the step (|M_r| <= |w_r| I_eff / dt, I_eff = I_i I_j/(I_i + I_j)),
    so that it does not flip sign from step to step (the chatter of model A).

    Returns the torque on i [N m] (j gets the opposite). Its work is booked after the step's forces are
    summed (:func:`graindem._kernels.contacts.rolling_work`).
    """
    wt = axpy(-dot(w_rel, n), n, w_rel)
    speed = math.sqrt(dot(wt, wt))
    if speed == 0.0 or fn <= 0.0:
        return (0.0, 0.0, 0.0)
    size = min(mu_r * r_roll * fn, speed * i_eff / dt)
    return scale(wt, -size / speed)


@njit(cache=True, error_model="numpy", inline="always")
def epsd_torque(hist, row, w_half, w_pred, n, fn, mu_r, r_roll, k_n, i_r, eta, dt):
    """Rolling resistance of one contact by the elastic-plastic spring-dashpot model (Ai, Chen, Rotter and
    Ooi 2011, Powder Technol. 206:269, doi:10.1016/j.powtec.2010.09.030, model C; after Iwashita and
    Oda 1998): a spring on the relative rolling rotation, stiffness k_r = 2.25 k_n mu_r^2 R_r^2, capped at
    M_m = mu_r R_r F_n, and a dashpot eta_r 2 sqrt(I_r k_r) on the relative rolling velocity while the spring
    is below its cap (I_r = 1 / (1/(I_i + m_i R_i^2) + 1/(I_j + m_j R_j^2))).

    The spring's torque is kept in row ``row`` of the history ``hist`` (turned into the current tangent plane,
    keeping its size) and grows by -k_r w_r dt with w_r the relative rolling velocity at the half step (the
    midpoint of the increment); the dashpot sees the one predicted at t_n. w_half, w_pred: relative angular velocities
    omega_i - omega_j [rad/s]; n: the contact normal; fn: the normal force [N]; k_n: the normal stiffness
    [N/m]; i_r [kg m^2]; eta [-].

    Returns (torque on i [N m], the spring's energy |M_k|^2 / (2 k_r) now [J], what it gave up in this
    step [J]: booked as dissipated, since the work of the whole torque is booked after the step).
    """
    k_r = 2.25 * k_n * (mu_r * r_roll) ** 2
    cap = mu_r * r_roll * max(fn, 0.0)
    stored = (hist[row, ROLL_SPRING], hist[row, ROLL_SPRING + 1], hist[row, ROLL_SPRING + 2])
    spring = into_tangent_plane(stored, n)
    # what the spring held at its own stiffness then (k_r changes with k_n under Hertz)
    e_before = hist[row, E_ROLLING]
    rolling = axpy(-dot(w_half, n), n, w_half)
    spring = axpy(-k_r * dt, rolling, spring)
    size = math.sqrt(dot(spring, spring))
    full = size >= cap
    if full:
        spring = scale(spring, cap / size) if size > 0.0 else spring
    torque = spring
    if not full and eta > 0.0:
        torque = axpy(-eta * 2.0 * math.sqrt(i_r * k_r), axpy(-dot(w_pred, n), n, w_pred), spring)
    hist[row, ROLL_SPRING] = spring[0]
    hist[row, ROLL_SPRING + 1] = spring[1]
    hist[row, ROLL_SPRING + 2] = spring[2]
    e_after = 0.5 * dot(spring, spring) / k_r if k_r > 0.0 else 0.0
    hist[row, E_ROLLING] = e_after
    return torque, e_after, e_before - e_after


@njit(cache=True, error_model="numpy", inline="always")
def open_contact(hist, row, prm, r_i, r_j, extended):
    """Forget a contact (row ``row`` of the history ``hist``) that acted in the last step and has now opened
    (r_j = 0: a plane; ``extended`` as in :func:`contact_force`). Returns the energy
    it takes with it [J]: what its tangential spring still held (with tension allowed the normal force, and so
    the Coulomb limit, is not zero at separation; the ledger books it as dissipated by friction, as what an
    EPSD rolling spring still held), and a JKR contact's work of separation (booked as dissipated by broken
    adhesion)."""
    released = hist[row, E_TANGENTIAL] + (hist[row, E_ROLLING] if hist.shape[1] > E_ROLLING else 0.0)
    broken = 0.0
    if extended and prm[NORMAL_MODEL] == NORMAL_JKR:
        broken = jkr_separation_work(effective_radius(r_i, r_j), prm[E_STAR], prm[WORK_OF_ADHESION])
    clear_history(hist, row)
    return released, broken


@njit(cache=True, error_model="numpy", inline="always")
def clear_history(hist, row):
    """Forget a contact that has ended: row ``row`` of the history ``hist`` cleared."""
    for k in range(hist.shape[1]):
        hist[row, k] = 0.0
