"""The scalar contact law, called directly (its Python function, not a simulation): each role's formula at one
contact, and the history row it leaves."""

import math

import numpy as np
import pytest

from graindem import Material
from graindem._kernels.law import contact_force, nonlinear_normal
from graindem._kernels.layout import E_TANGENTIAL, FN_APPLIED, NHIST, NORMAL, XI
from graindem.analytic import JkrContact
from graindem.contact import contact_model

force = contact_force.py_func
N = (0.0, 0.0, 1.0)
STILL = (0.0, 0.0, 0.0)
M_EFF = 2e-3  # [kg]


def _call(prm, h, v=STILL, hist=None, was_active=False, correct_timing=False, dt=1e-5, extended=False):
    hist = np.zeros((1, NHIST)) if hist is None else hist
    out = force(h, N, v, v, 0.0, 1.0 / M_EFF, 1e-3, 1e-3, prm, hist, 0, was_active, correct_timing, dt, extended)
    return out, hist


def test_a_linear_spring_at_rest_pushes_k_h_along_the_normal_and_stores_half_k_h2():
    prm = contact_model("linear", k_n=1e4, gamma_n=0.0).row()
    (f, crossed, acting, dn, dtan, dfr, dadh, stored, fn_elastic, fn_damping), hist = _call(prm, 1e-5)
    assert acting and not crossed
    assert f == (0.0, 0.0, pytest.approx(0.1, rel=1e-15))
    assert stored == pytest.approx(0.5e4 * 1e-10, rel=1e-15) and fn_elastic == pytest.approx(0.1, rel=1e-15)
    assert dn == dtan == dfr == dadh == fn_damping == 0.0
    assert hist[0, FN_APPLIED] == pytest.approx(0.1, rel=1e-15) and tuple(hist[0, NORMAL:NORMAL + 3]) == N


def test_the_viscous_dashpot_of_a_restitution_is_two_zeta_root_k_m():
    law = contact_model("linear", k_n=1e4, restitution=0.5)
    zeta = law.damping.damping_ratio
    approach = 0.2  # [m/s], i approaching j along -n
    (f, *_, fn_damping), _ = _call(law.row(), 1e-5, v=(0.0, 0.0, -approach))
    c_n = 2.0 * zeta * math.sqrt(1e4 * M_EFF)
    assert fn_damping == pytest.approx(c_n * approach, rel=1e-13)
    assert f[2] == pytest.approx(1e4 * 1e-5 + c_n * approach, rel=1e-13)


def test_a_sliding_contact_is_held_at_the_coulomb_limit_by_shrinking_its_spring():
    prm = contact_model("linear", k_n=1e4, gamma_n=0.0, k_t=3e3, mu=0.3).row()
    hist = np.zeros((1, NHIST))
    hist[0, XI] = 1e-3  # a stretched tangential spring: k_t xi = 3 N, far beyond mu k_n h = 0.03 N
    hist[0, E_TANGENTIAL] = 0.5 * 3e3 * 1e-6
    hist[0, NORMAL + 2] = 1.0
    (f, *_), hist = _call(prm, 1e-5, hist=hist, was_active=True)
    assert math.hypot(f[0], f[1]) == pytest.approx(0.3 * f[2], rel=1e-12)
    assert hist[0, XI] == pytest.approx(0.3 * 0.1 / 3e3, rel=1e-12)  # the spring left at the limit


def test_first_touch_inside_the_step_weighs_the_force_by_the_part_of_the_cell_in_contact():
    """Approaching at v, the overlap at t_n is -0.2 v dt: touch 0.2 dt after t_n, in contact for 0.3 of the cell,
    with the spring at the middle of that part."""
    prm = contact_model("linear", k_n=1e4, gamma_n=0.0).row()
    v, dt = 0.1, 1e-5
    (f, _, acting, *_), _ = _call(prm, -0.2 * v * dt, v=(0.0, 0.0, -v), correct_timing=True, dt=dt)
    h_mid = -0.2 * v * dt + v * dt * 0.5 * (0.2 + 0.5)
    assert acting and f[2] == pytest.approx(0.3 * 1e4 * h_mid, rel=1e-12)


MATERIALS = (Material("glass", 2500.0, 7e10, 0.25),)


def test_the_hertz_spring_and_the_contact_size_it_hands_damping_and_friction():
    law = contact_model("hertz_mindlin", materials=MATERIALS, restitution=0.8)
    prm = law.row()
    h, r = 2e-7, 1e-3
    spring_mid, spring, stored, d1, d2, t1, t2, shift, lost = nonlinear_normal.py_func(
        h, h, h, h, r, r, prm, False, True, np.zeros((1, NHIST)), 0)
    e_star, r_eff = 7e10 / (2.0 * (1.0 - 0.25**2)), 0.5 * r
    assert spring == pytest.approx(4.0 / 3.0 * e_star * math.sqrt(r_eff) * h**1.5, rel=1e-13)
    assert spring_mid == pytest.approx(spring, rel=1e-13) and stored == pytest.approx(0.4 * spring * h, rel=1e-13)
    assert d1 * d2**2 == pytest.approx(math.sqrt(r_eff * h), rel=1e-13)  # the contact radius a, S_n = 2 E* a
    assert t1 * t2 == pytest.approx(math.sqrt(r_eff * h), rel=1e-13)  # k_t = 8 G* a
    assert shift == lost == 0.0


def test_hertz_cell_averages_are_exact_for_a_linear_overlap():
    """h^(3/2) and h^(1/4) averaged over the cell in every cell, not at the mid-overlap: h^(1/4) is singular at
    h = 0, and the midpoint rule there cost the Tsuji dashpot its second order."""
    prm = contact_model("hertz_mindlin", materials=MATERIALS, restitution=0.8).row()
    h, r = 2e-7, 1e-3
    e_star, r_eff = 7e10 / (2.0 * (1.0 - 0.25**2)), 0.5 * r
    for h_a, h_b in ((0.5 * h, 1.5 * h), (0.0, 2.0 * h), (1.2 * h, 0.8 * h)):
        mid = 0.5 * (h_a + h_b)
        spring_mid, _, _, _, d2, *_ = nonlinear_normal.py_func(mid, mid, h_a, h_b, r, r, prm, True, True,
                                                               np.zeros((1, NHIST)), 0)
        average_32 = (h_b**2.5 - h_a**2.5) / (2.5 * (h_b - h_a))
        assert spring_mid == pytest.approx(4.0 / 3.0 * e_star * math.sqrt(r_eff) * average_32, rel=1e-12)
        assert d2 == pytest.approx((h_b**1.25 - h_a**1.25) / (1.25 * (h_b - h_a)), rel=1e-12)


def test_jkr_forms_at_touch_with_eight_ninths_of_the_pull_off_force():
    law = contact_model("hertz_mindlin", materials=MATERIALS, restitution=0.8, work_of_adhesion=0.05)
    r = 1e-3
    spring_mid, spring, *_ = nonlinear_normal.py_func(0.0, 0.0, 0.0, 0.0, r, r, law.row(), False, True,
                                                      np.zeros((1, NHIST)), 0)
    pull_off = JkrContact(7e10 / (2.0 * (1.0 - 0.25**2)), 0.5 * r, 0.05).pull_off_force
    assert spring == pytest.approx(-8.0 / 9.0 * pull_off, rel=1e-9)
