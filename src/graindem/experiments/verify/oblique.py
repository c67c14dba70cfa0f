"""Oblique and spinning impacts: a sphere on a rigid plane (T4-T6) and two spheres (T7, T8), against
rigid-body impact theory.

Oblique impacts (T4-T6) are checked against rigid-body impact theory with Coulomb friction in the gross
sliding range (Maw, Barber and Fawcett 1976, Wear 38:101, doi:10.1016/0043-1648(76)90201-X): with the
normal restitution e and the incoming normal speed v_n, friction removes mu (1 + e) v_n of tangential
velocity and adds 5/2 mu (1 + e) v_n / R of spin, as long as the contact point slides throughout, which is
when its incoming tangential speed exceeds 7/2 mu (1 + e) v_n. Below that, only the sign of the contact
point's rebound velocity is checked (a tangential spring with history reverses it); that check is
qualitative, and the report says so.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...observers import Recorder
from ...scenario import parse_scenario
from .checks import Check, Record
from .plots import _plot
from .scenarios import _hertz, _material, _scenario, _sphere_on_floor


def _rigid_body_sliding(vt: float, vn: float, omega: float, radius: float, e: float, mu: float):
    """Rebound (v_t', omega', contact-point v_t') of a sphere on a plane sliding throughout the impact;
    the contact point's tangential velocity is v_t - R omega (omega about the axis that rolls it along +t)."""
    impulse = mu * (1.0 + e) * vn
    vc = vt - radius * omega
    direction = math.copysign(1.0, vc)
    vt_after = vt - direction * impulse
    omega_after = omega + direction * 2.5 * impulse / radius
    return vt_after, omega_after, vt_after - radius * omega_after


def t4_oblique(out: Path, quick: bool) -> Record:
    rec = Record("T4", "Oblique impact of an alumina sphere on a rigid plane at 3.9 m/s, mu = 0.092, e = 0.98")
    r, speed, mu, e = 0.0025, 3.9, 0.092, 0.98
    angles = [5, 15, 25, 45, 65, 85] if quick else list(range(5, 90, 5))
    # Maw, Barber and Fawcett: the elastic reversal of the contact point (negative recoil angle) occurs at
    # normalised incident angles of about 1 to 3; for a sphere of alumina (chi = 3.05) at the smallest angles
    # the contact point still rebounds forwards. Checked between 10 deg and 5 deg below the critical angle.
    critical = math.degrees(math.atan(3.5 * mu * (1.0 + e)))
    rows = []
    for angle in angles:
        th = math.radians(angle)
        vt, vn = speed * math.sin(th), speed * math.cos(th)
        sim, recd = _sphere_on_floor("alumina", r, (vt, 0.0, -vn), _hertz(e, mu, no_tension=True))
        v_after = recd.velocity[-1, 0]
        w_after = recd.omega[-1, 0, 1]
        vn_after = v_after[2]
        vc_after = v_after[0] - r * w_after
        rows.append((angle, vt, vn, v_after[0], w_after, vc_after, vn_after))
        vt_th, w_th, vc_th = _rigid_body_sliding(vt, vn, 0.0, r, e, mu)
        if angle > critical + 5.0:
            rec.checks += [
                Check(f"{angle} deg: tangential restitution of the contact point", vc_after / vt, vc_th / vt, 0.02),
                Check(f"{angle} deg: spin after impact [rad/s]", w_after, w_th, 0.02),
            ]
        elif 10.0 < angle < critical - 5.0:
            rec.checks.append(Check(f"{angle} deg: rebound angle of the contact point [rad]",
                                    math.atan2(vc_after, vn_after), -1.0, 0.0, qualitative=True))
    rec.notes = (f"Gross sliding above the critical incident angle atan(7/2 mu (1 + e)) = {critical:.1f} deg: "
                 "tangential restitution and spin against rigid-body theory (within 2 %). Below it, between 10 deg "
                 "and the critical angle, the contact point rebounds backwards (negative rebound angle), which only "
                 "a tangential spring with history produces: checked for its sign only (qualitative). At the "
                 "smallest angles the contact sticks throughout and the contact point rebounds forwards, as the "
                 "normalised curves of Maw, Barber and Fawcett (1976) give for a sphere's tangential-to-normal "
                 "frequency ratio. The oblique tests use no_tension, so that friction acts on the compressive "
                 "normal force only, as rigid-body theory assumes.")
    a = np.array(rows)
    incident = np.radians(np.linspace(1, 89, 200))
    vt_t, vn_t = speed * np.sin(incident), speed * np.cos(incident)
    vc_theory = np.where(vt_t > 3.5 * mu * (1 + e) * vn_t, vt_t - 3.5 * mu * (1 + e) * vn_t, 0.0)
    rec.figure = "T4.png"
    _plot(out / rec.figure, rec.title, "incident angle [deg]", "rebound angle of the contact point [deg]",
          [(np.degrees(incident), np.degrees(np.arctan2(vc_theory, e * vn_t)), "rigid body, sliding or rolling")],
          [(a[:, 0], np.degrees(np.arctan2(a[:, 5], a[:, 6])), "graindem, Hertz-Mindlin")])
    return rec


def t5_tangential_speed(out: Path, quick: bool) -> Record:
    rec = Record("T5", "Oblique impact at constant normal speed 5 m/s, tangential speed 0.1 to 70 m/s "
                       "(R = 1e-5 m, mu = 0.3, elastic)")
    r, vn, mu, e = 1e-5, 5.0, 0.3, 1.0
    speeds = [1.0, 20.0, 70.0] if quick else [0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 40.0, 70.0]
    series = []
    for name in ("steel",) if quick else ("steel", "polyethylene"):
        spins = []
        for vt in speeds:
            sim, recd = _sphere_on_floor(name, r, (vt, 0.0, -vn), _hertz(e, mu, no_tension=True))
            w_after = recd.omega[-1, 0, 1]
            spins.append(w_after * r / vn)
            _, w_th, _ = _rigid_body_sliding(vt, vn, 0.0, r, e, mu)
            if vt > 2.0 * 3.5 * mu * (1 + e) * vn:
                rec.checks.append(Check(f"{name}, v_t = {vt:g} m/s: spin after impact [rad/s]", w_after, w_th, 0.02))
        series.append((speeds, spins, f"graindem, {name}"))
    vv = np.logspace(-1, np.log10(70), 100)
    sliding = 2.5 * mu * (1 + e) * np.ones_like(vv)
    rolling = vv / vn * 5.0 / 7.0
    rec.notes = ("e = 1 (the issue gives no restitution for this test). Spin checked against rigid-body sliding "
                 "theory where the contact point slides throughout (v_t > 7 mu (1 + e) v_n); in between, the "
                 "normalised curves of Maw, Barber and Fawcett (1976) apply, shown here for comparison only.")
    rec.figure = "T5.png"
    _plot(out / rec.figure, rec.title, "tangential speed [m/s]", "normalised spin after impact R omega / v_n",
          [(vv, np.minimum(sliding, rolling), "rigid body: sliding, or rolling (5/7)")], series, logx=True)
    return rec


def t6_spin(out: Path, quick: bool) -> Record:
    rec = Record("T6", "A spinning sphere hits a plane at 0.2 m/s normal speed, spin 0.175 to 21 rad/s "
                       "(R = 0.1 m, mu = 0.4, e = 0.5)")
    r, vn, mu, e = 0.1, 0.2, 0.4, 0.5
    spins = [0.175, 5.0, 21.0] if quick else [0.175, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 16.0, 21.0]
    series = []
    for name in ("aluminium alloy",) if quick else ("aluminium alloy", "nylon"):
        ratios = []
        for w0 in spins:
            sim, recd = _sphere_on_floor(name, r, (0.0, 0.0, -vn), _hertz(e, mu, no_tension=True),
                                         omega=(0.0, w0, 0.0))
            v_after = recd.velocity[-1, 0, 0]
            ratios.append(v_after / vn)
            vt_th, w_th, _ = _rigid_body_sliding(0.0, vn, w0, r, e, mu)
            if r * w0 > 2.0 * 3.5 * mu * (1 + e) * vn:
                rec.checks += [
                    Check(f"{name}, omega = {w0:g} rad/s: tangential velocity after impact [m/s]", v_after, vt_th,
                          0.02),
                    Check(f"{name}, omega = {w0:g} rad/s: spin after impact [rad/s]", recd.omega[-1, 0, 1], w_th,
                          0.02),
                ]
        series.append((spins, ratios, f"graindem, {name}"))
    ww = np.linspace(0.05, 21.0, 200)
    theory = np.minimum(mu * (1 + e) * np.ones_like(ww), 2.0 / 7.0 * r * ww / vn)
    rec.notes = ("Checked against rigid-body sliding theory where the contact point slides throughout "
                 "(R omega > 7 mu (1 + e) v_n); for slower spins the curve is for comparison only.")
    rec.figure = "T6.png"
    _plot(out / rec.figure, rec.title, "initial spin [rad/s]", "tangential velocity after impact / v_n",
          [(ww, theory, "rigid body: sliding, or rolling")], series)
    return rec


def _two_sphere_sliding(m1, r1, m2, r2, vn_rel, vc_rel, e, mu):
    """Rigid-body impact of two spheres along x that slides throughout: the tangential (y) velocity and the
    spin (about z) changes of each. vc_rel is the relative tangential velocity of the contact points (1 minus
    2). The normal impulse is (1 + e) m* v_n, the tangential one mu times it, opposing vc_rel."""
    m_eff = m1 * m2 / (m1 + m2)
    j = mu * (1.0 + e) * m_eff * vn_rel * -math.copysign(1.0, vc_rel)  # on sphere 1, along y
    # torque about z of a force j y at +r1 x (sphere 1) is r1 j; at -r2 x (sphere 2, force -j) is r2 j
    return j / m1, r1 * j / (0.4 * m1 * r1**2), -j / m2, r2 * j / (0.4 * m2 * r2**2)


def _two_sphere_test(rec: Record, name1: str, r1: float, name2: str, r2: float, v1: float, v2: float,
                     w1: float, w2: float, e: float, mu: float) -> tuple[float, float]:
    """Sphere 1 at -x, sphere 2 at +x, moving along x with spins about z; checks the sliding prediction
    when the contact points slide throughout. Returns (tangential velocity of sphere 1 after, its spin)."""
    gap = 1e-4 * min(r1, r2)
    materials = [_material(name1)] + ([_material(name2)] if name2 != name1 else [])
    data = _scenario(
        [{"position": [-r1 - gap, 0, 0], "velocity": [v1, 0, 0], "omega": [0, 0, w1], "radius": r1,
          "material": name1},
         {"position": [r2 + gap, 0, 0], "velocity": [v2, 0, 0], "omega": [0, 0, w2], "radius": r2,
          "material": name2}],
        materials=materials, contact=_hertz(e, mu, no_tension=True), duration=1.0)
    scenario = parse_scenario(data)
    sim = scenario.build()
    t_c = sim.contact_types[0].contact_time
    recorder = Recorder(every=1)
    sim.run(int(math.ceil((2 * gap / (v1 - v2) + 2.0 * t_c) / sim.dt)), [recorder])
    m1, m2 = sim.particles.mass
    # contact points: +r1 x on sphere 1 (velocity w1 z x r1 x = w1 r1 y), -r2 x on sphere 2 (-w2 r2 y)
    vc_rel = w1 * r1 + w2 * r2
    dv1, dw1, dv2, dw2 = _two_sphere_sliding(m1, r1, m2, r2, v1 - v2, vc_rel, e, mu)
    # friction changes the relative contact-point velocity by j (1/m1 + 1/m2 + r1^2/I1 + r2^2/I2) = 3.5 j
    # (1/m1 + 1/m2): the contact slides throughout (with a factor 2 to spare) if that stays below vc_rel
    m_eff = m1 * m2 / (m1 + m2)
    slides = abs(vc_rel) > 2.0 * mu * (1.0 + e) * m_eff * (v1 - v2) * 3.5 * (1.0 / m1 + 1.0 / m2)
    vy1, wz1 = recorder.velocity[-1, 0, 1], recorder.omega[-1, 0, 2]
    if slides:
        tag = f"spin {w1:g} rad/s"
        rec.checks += [
            Check(f"{tag}: tangential velocity of sphere 1 after impact [m/s]", vy1, dv1, 0.02),
            Check(f"{tag}: spin of sphere 1 after impact [rad/s]", wz1, w1 + dw1, 0.02),
            Check(f"{tag}: tangential velocity of sphere 2 after impact [m/s]", recorder.velocity[-1, 1, 1], dv2,
                  0.02),
        ]
    return vy1, wz1


def t7_spinning_pair(out: Path, quick: bool) -> Record:
    rec = Record("T7", "Two identical spheres, normal speed 0.2 m/s each way, spins of equal size and sense "
                       "(R = 0.1 m, mu = 0.4, e = 0.5)")
    spins = [5.0, 20.0] if quick else [0.5, 1.0, 2.0, 5.0, 10.0, 20.0]
    series = []
    for name in ("aluminium alloy",) if quick else ("aluminium alloy", "copper"):
        out_v = [_two_sphere_test(rec, name, 0.1, name, 0.1, 0.2, -0.2, w, w, 0.5, 0.4)[0] for w in spins]
        series.append((spins, out_v, f"graindem, {name}"))
    ww = np.linspace(0.1, max(spins), 100)
    # sliding: |dv| = mu (1 + e) m*/m 0.4 = 0.06 m/s; rolling limit from the relative contact velocity
    theory = -np.minimum(0.4 * 1.5 * 0.5 * 0.4 * np.ones_like(ww), 2 * ww * 0.1 / 7.0)
    rec.notes = ("The spins have the same sense, so the contact points slide against each other at 2 omega R; "
                 "by symmetry each sphere meets the other as a moving plane. Checked against rigid-body sliding "
                 "theory where the contact slides throughout; no_tension, as for T4.")
    rec.figure = "T7.png"
    _plot(out / rec.figure, rec.title, "spin of each sphere [rad/s]", "tangential velocity of sphere 1 after [m/s]",
          [(ww, theory, "rigid body: sliding, or rolling")], series)
    return rec


def t8_unequal_pair(out: Path, quick: bool) -> Record:
    rec = Record("T8", "A spinning sphere (R1 = 0.1 m, 0.2 m/s) hits a sphere five times larger at rest "
                       "(aluminium alloy, mu = 0.4, e = 0.5)")
    spins = [5.0, 20.0] if quick else [0.5, 1.0, 2.0, 5.0, 10.0, 20.0]
    out_v = [_two_sphere_test(rec, "aluminium alloy", 0.1, "aluminium alloy", 0.5, 0.2, 0.0, w, 0.0, 0.5, 0.4)[0]
             for w in spins]
    rec.notes = "Checked against two-body rigid-body sliding theory where the contact slides throughout."
    rec.figure = "T8.png"
    _plot(out / rec.figure, rec.title, "spin of the small sphere [rad/s]",
          "tangential velocity of the small sphere after [m/s]", [], [(spins, out_v, "graindem")])
    return rec
