"""``graindem verify``: the particle-impact benchmarks of Chung and Ooi (2011) and classic closed forms.

C. Y. Chung and J. Y. Ooi, "Benchmark tests for verifying discrete element modelling codes at particle
impact level", Granular Matter 13 (2011) 643-656, doi:10.1007/s10035-011-0277-0. Each test is an ordinary
scenario (the same data a TOML file holds) run through the public API; every expected value comes from a
closed form (:mod:`graindem.analytic`, rigid-body impact theory), never from an earlier run. The output is
``verification.json`` (one record per test: ``name``, ``passed``, and per checked quantity ``measured``,
``expected``, ``rel_error``, ``tolerance``), one figure per test and ``report.md``.

Oblique impacts (T4-T6) are checked against rigid-body impact theory with Coulomb friction in the gross
sliding range (Maw, Barber and Fawcett 1976, Wear 38:101, doi:10.1016/0043-1648(76)90201-X): with the
normal restitution e and the incoming normal speed v_n, friction removes mu (1 + e) v_n of tangential
velocity and adds 5/2 mu (1 + e) v_n / R of spin, as long as the contact point slides throughout, which is
when its incoming tangential speed exceeds 7/2 mu (1 + e) v_n. Below that, only the sign of the contact
point's rebound velocity is checked (a tangential spring with history reverses it); that check is
qualitative, and the report says so.
"""

from __future__ import annotations

import itertools
import math
import textwrap
import time
from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import analytic  # noqa: E402
from ..analytic import HertzImpact, hertz_restitution, tsuji_alpha  # noqa: E402
from ..io import atomic_write_json, atomic_write_text, save_figure  # noqa: E402
from ..materials import Material, effective_youngs_modulus  # noqa: E402
from ..observers import Recorder  # noqa: E402
from ..scenario import parse_scenario  # noqa: E402
from . import verify_bulk  # noqa: E402
from .checks import Bound, Check, Record  # noqa: E402
from .collision import crossings  # noqa: E402

MATERIALS = {
    # name: (Young's modulus [Pa], Poisson ratio, density [kg/m^3]), as in Chung and Ooi (2011)
    "glass": (4.8e10, 0.20, 2800.0),
    "limestone": (2.0e10, 0.25, 2500.0),
    "aluminium alloy": (7.0e10, 0.33, 2700.0),
    "magnesium alloy": (4.0e10, 0.35, 1800.0),
    "alumina": (3.8e11, 0.23, 4000.0),
    "cast iron": (1.0e11, 0.25, 7000.0),
    "steel": (2.08e11, 0.30, 7850.0),
    "polyethylene": (1.0e9, 0.40, 1400.0),
    "nylon": (2.5e9, 0.40, 1000.0),
    "copper": (1.2e11, 0.35, 8900.0),
}


# ------------------------------------------------------------------------------------------------- helpers
def _material(name: str) -> dict:
    e, nu, rho = MATERIALS[name]
    return {"name": name, "youngs_modulus": e, "poisson_ratio": nu, "density": rho}


def _scenario(particles: list[dict], *, walls: list[dict] = (), materials: list[dict] = (), contact: dict,
              duration: float, gravity=(0.0, 0.0, 0.0), dimension: int = 3, dt="auto") -> dict:
    return {
        "simulation": {"dimension": dimension, "dt": dt, "duration": duration, "gravity": list(gravity)},
        "contact": contact,
        "material": list(materials),
        "particle": particles,
        "wall": list(walls),
    }


def _run(data: dict, every: int = 1):
    scenario = parse_scenario(data)
    sim = scenario.build()
    recorder = Recorder(every=every)
    sim.run(scenario.steps(sim.dt), [recorder])
    return sim, recorder


def _hertz(e: float, mu: float = 0.0, no_tension: bool = False) -> dict:
    return {"model": "hertz_mindlin", "restitution": e, "mu": mu, "no_tension": no_tension}


RIGID = {"name": "rigid wall", "rigid": True}
FLOOR = {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "material": "rigid wall"}
PLAIN_FLOOR = {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}  # for laws without materials


def _sphere_on_floor(material: str, radius: float, v: tuple[float, float, float], contact: dict,
                     omega=(0.0, 0.0, 0.0), gap_fraction: float = 0.02):
    """A sphere of ``material`` a small gap above the rigid floor z = 0, moving with v, spinning with omega;
    run until well after the rebound. Returns (simulation, recorder)."""
    vn = -v[2]
    gap = gap_fraction * radius
    # the number of steps comes from the contact time once dt is known; the scenario needs a duration
    data = _scenario([{"position": [0.0, 0.0, radius + gap], "velocity": list(v), "omega": list(omega),
                       "radius": radius, "material": material}], walls=[FLOOR],
                     materials=[_material(material), RIGID], contact=contact, duration=1.0)
    scenario = parse_scenario(data)
    sim = scenario.build()
    t_c = sim.contact_types[0].contact_time
    steps = int(math.ceil((gap / vn + 2.0 * t_c) / sim.dt))
    recorder = Recorder(every=1)
    sim.run(steps, [recorder])
    return sim, recorder


def _rigid_body_sliding(vt: float, vn: float, omega: float, radius: float, e: float, mu: float):
    """Rebound (v_t', omega', contact-point v_t') of a sphere on a plane sliding throughout the impact;
    the contact point's tangential velocity is v_t - R omega (omega about the axis that rolls it along +t)."""
    impulse = mu * (1.0 + e) * vn
    vc = vt - radius * omega
    direction = math.copysign(1.0, vc)
    vt_after = vt - direction * impulse
    omega_after = omega + direction * 2.5 * impulse / radius
    return vt_after, omega_after, vt_after - radius * omega_after


def _plot(path: Path, title: str, xlabel: str, ylabel: str, theory: list[tuple], simulation: list[tuple],
          logx: bool = False) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    # when each series has its own theory line, the two share a colour
    paired = len(theory) == len(simulation)
    for k, (x, y, label) in enumerate(theory):
        ax.plot(x, y, "-", lw=1.5, label=label, color=f"C{k}" if paired else None)
    offset = 0 if paired else len(theory)
    for k, ((x, y, label), marker) in enumerate(zip(simulation, itertools.cycle("osd^v<>ph"), strict=False)):
        ax.plot(x, y, marker, mfc="none", ms=6, label=label, color=f"C{(k + offset) % 10}")
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(textwrap.fill(title, 70), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, path)
    plt.close(fig)


# --------------------------------------------------------------------------------------------------- tests
def _finish_figure(fig, ax, out: Path, rec: Record, xlabel: str, ylabel: str, title: str) -> None:
    """Label, grid and legend; save as DIR/<test name>.png, the record's figure."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    rec.figure = f"{rec.name}.png"
    save_figure(fig, out / rec.figure)
    plt.close(fig)


def _elastic_checks(rec: Record, name: str, recd: Recorder, h: np.ndarray, impact: HertzImpact) -> np.ndarray:
    """Maximum overlap, peak force and contact time of an elastic Hertz impact against theory (1 %);
    returns the sampled peak elastic force of each step."""
    zeros = crossings(recd.time, h)
    forces = np.array([c["fn_elastic"].max(initial=0.0) for c in recd.contacts])
    rec.checks += [
        Check(f"{name}: maximum overlap [m]", float(h.max()), impact.max_overlap, 0.01),
        Check(f"{name}: peak force [N]", float(forces.max()), impact.peak_force, 0.01),
        Check(f"{name}: contact time [s]", float(zeros[1] - zeros[0]), impact.contact_time, 0.01),
    ]
    return forces


def t1_two_spheres(out: Path, quick: bool) -> Record:
    rec = Record("T1", "Elastic normal impact of two identical spheres (R = 0.010 m, 10 m/s each way)")
    theory, sim_pts = [], []
    for name in ("glass",) if quick else ("glass", "limestone"):
        r = 0.010
        data = _scenario(
            [{"position": [-r - 1e-5, 0, 0], "velocity": [10.0, 0, 0], "radius": r, "material": name},
             {"position": [r + 1e-5, 0, 0], "velocity": [-10.0, 0, 0], "radius": r, "material": name}],
            materials=[_material(name)], contact=_hertz(1.0), duration=1e-4)
        sim, recd = _run(data)
        impact = sim.contact.collision(0.5 * sim.particles.mass[0], 0.5 * r, 20.0, 0, 0)
        forces = _elastic_checks(rec, name, recd, 2 * r - (recd.position[:, 1, 0] - recd.position[:, 0, 0]), impact)
        overlaps = np.array([c["overlap"].max(initial=0.0) for c in recd.contacts])
        hh = np.linspace(0.0, impact.max_overlap, 100)
        theory.append((hh * 1e6, impact.elastic_force(hh) / 1e3, f"Hertz theory, {name}"))
        acting = overlaps > 0
        sim_pts.append((overlaps[acting][::3] * 1e6, forces[acting][::3] / 1e3, f"graindem, {name}"))
    rec.figure = "T1.png"
    _plot(out / rec.figure, rec.title, "overlap [um]", "normal force [kN]", theory, sim_pts)
    return rec


def t2_sphere_plane(out: Path, quick: bool) -> Record:
    rec = Record("T2", "Elastic normal impact of a sphere with a rigid plane (R = 0.10 m, 0.2 m/s)")
    theory, sim_pts = [], []
    for name in ("aluminium alloy",) if quick else ("aluminium alloy", "magnesium alloy"):
        r = 0.10
        sim, recd = _sphere_on_floor(name, r, (0.0, 0.0, -0.2), _hertz(1.0), gap_fraction=1e-4)
        impact = sim.contact.collision(float(sim.particles.mass[0]), r, 0.2, 0, 1)
        h = r - recd.position[:, 0, 2]
        forces = _elastic_checks(rec, name, recd, h, impact)
        tt = np.linspace(0.0, impact.contact_time, 200)
        theory.append((tt * 1e3, impact.elastic_force(impact.overlap(tt)), f"Hertz theory, {name}"))
        acting = forces > 0
        t0 = crossings(recd.time, h)[0]
        sim_pts.append(((recd.time[acting] - t0)[::8] * 1e3, forces[acting][::8], f"graindem, {name}"))
    rec.figure = "T2.png"
    _plot(out / rec.figure, rec.title, "time from first touch [ms]", "normal force [N]", theory, sim_pts)
    return rec


def t3_restitution(out: Path, quick: bool) -> Record:
    rec = Record("T3", "Normal impact with damping: output against input restitution (R = 2.5 mm, 3.9 m/s, "
                       "onto a rigid plane)")
    inputs = [0.1, 0.5, 0.9] if quick else [round(0.1 * k, 1) for k in range(1, 11)]
    materials = ("alumina",) if quick else ("alumina", "cast iron")
    series = []
    for name in materials:
        for law in ("linear", "hertz_mindlin"):
            for no_tension in (False, True):
                measured = []
                for e in inputs:
                    if law == "hertz_mindlin":
                        contact = _hertz(e, no_tension=no_tension)
                    else:
                        # the linear law with the elastic Hertz contact time of this impact
                        e_star = effective_youngs_modulus(Material(**_material(name)), Material(**RIGID))
                        m = MATERIALS[name][2] * 4.0 / 3.0 * math.pi * 0.0025**3
                        t_c = HertzImpact(e_star, 0.0025, m, 3.9).contact_time
                        contact = {"model": "linear", "contact_time": t_c, "restitution": e,
                                   "no_tension": no_tension}
                    sim, recd = _sphere_on_floor(name, 0.0025, (0.0, 0.0, -3.9), contact)
                    e_out = float(recd.velocity[-1, 0, 2] / 3.9)
                    measured.append(e_out)
                    rec.checks.append(Check(f"{name}, {law}, {'no_tension' if no_tension else 'tension'}, "
                                            f"e = {e:g}", e_out, e, 0.005))
                series.append((inputs, measured, f"{name}, {law}, {'no_tension' if no_tension else 'tension'}"))
    rec.notes = ("Input e from 0.1 to 1: e = 0 is the limit of an infinite dashpot, which no finite damping "
                 "reaches. Both tension modes of both laws use exact mappings (the linear one in closed form, "
                 "Hertz-Tsuji by solving the dimensionless impact), so every series is checked. The EDEM / "
                 "LIGGGHTS formula for the Hertz dashpot, exact with tension, overestimates e with no_tension: "
                 "dashed line.")
    ee = np.linspace(0.05, 1.0, 60)
    theory = [(ee, ee, "output = input"),
              (ee, [hertz_restitution(tsuji_alpha(x), True) if x < 1 else 1.0 for x in ee],
               "Hertz, no_tension, with the EDEM/LIGGGHTS damping formula")]
    rec.figure = "T3.png"
    _plot(out / rec.figure, rec.title, "input restitution", "output restitution", theory, series)
    return rec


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
    th = np.radians(np.linspace(1, 89, 200))
    vt_t, vn_t = speed * np.sin(th), speed * np.cos(th)
    vc_theory = np.where(vt_t > 3.5 * mu * (1 + e) * vn_t, vt_t - 3.5 * mu * (1 + e) * vn_t, 0.0)
    rec.figure = "T4.png"
    _plot(out / rec.figure, rec.title, "incident angle [deg]", "rebound angle of the contact point [deg]",
          [(np.degrees(th), np.degrees(np.arctan2(vc_theory, e * vn_t)), "rigid body, sliding or rolling")],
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


def t9_linear_convergence(out: Path, quick: bool) -> Record:
    from ..contact import LinearContact
    from .collision import Collision

    rec = Record("T9", "Linear spring-dashpot head-on impact (d = 5 mm glass, k_n = 3e5 N/m): accuracy and order")
    m = 2500.0 * math.pi / 6.0 * 0.005**3
    col = Collision(LinearContact(k_n=3e5, restitution=0.9), (0.0025, 0.0025), (m, m), (1.0, -1.0))
    impact = col.impact()
    offsets = [0.0, 0.5] if quick else list(np.linspace(0.0, 1.0, 8, endpoint=False))
    errors = {}
    for n in (50, 200):
        dt = impact.contact_time / n
        worst = [0.0, 0.0]
        for off in offsets:
            r = col.simulate(dt, (5.0 + off) * col.approach_speed * dt)
            worst[0] = max(worst[0], abs(r.restitution / impact.restitution - 1.0))
            worst[1] = max(worst[1], abs(r.contact_time / impact.contact_time - 1.0))
        errors[n] = worst
    orders = [math.log(errors[50][k] / errors[200][k]) / math.log(4.0) for k in (0, 1)]
    rec.checks += [
        Bound("restitution error at t_c/50, worst over offsets", errors[50][0], 3e-4, 0.0),
        Bound("contact-time error at t_c/50, worst over offsets", errors[50][1], 3e-4, 0.0),
        Bound("observed order of the restitution error, N = 50 to 200", orders[0], 1.8, 0.0, upper=False),
        Bound("observed order of the contact-time error, N = 50 to 200", orders[1], 1.8, 0.0, upper=False),
    ]
    rec.notes = "Bounds: errors at most 3e-4, orders at least 1.8, between N = 50 and N = 200 steps per contact."
    rec.figure = "T9.png"
    _plot(out / rec.figure, rec.title, "steps per contact N", "relative error (worst over offsets)",
          [([50, 200], [3e-4, 3e-4 / 16], "slope 2 from the target")],
          [([50, 200], [errors[50][0], errors[200][0]], "restitution"),
           ([50, 200], [errors[50][1], errors[200][1]], "contact time")], logx=True)
    return rec


def t10_rolling(out: Path, quick: bool) -> Record:
    rec = Record("T10", "Sliding then rolling on a plane (5/7 rule); rolling and sliding down an incline")
    r, mu, g = 0.005, 0.3, 9.81
    v0 = 0.5
    contact = {"model": "linear", "k_n": 1e5, "restitution": 0.3, "k_t": 1e5 * 2 / 7, "mu": mu}
    m = 2500.0 * 4.0 / 3.0 * math.pi * r**3
    h0 = m * g / 1e5
    t_roll = 2 * v0 / (7 * mu * g)
    data = _scenario([{"position": [0, 0, r - h0], "velocity": [v0, 0, 0], "radius": r, "density": 2500.0}],
                     walls=[{"point": [0, 0, 0], "normal": [0, 0, 1]}], contact=contact, duration=1.6 * t_roll,
                     gravity=(0, 0, -g))
    sim, recd = _run(data, every=10)
    late = recd.time > 1.1 * t_roll
    rec.checks.append(Check("final speed / initial speed (mean over rolling)", float(recd.velocity[late, 0, 0].mean()
                                                                                     / v0), 5.0 / 7.0, 0.005))
    fig_rows = []
    for angle in (20.0, 60.0):
        th = math.radians(angle)
        gravity = (g * math.sin(th), 0.0, -g * math.cos(th))
        h_static = m * g * math.cos(th) / 1e5
        data = _scenario([{"position": [0, 0, r - h_static], "radius": r, "density": 2500.0}],
                         walls=[{"point": [0, 0, 0], "normal": [0, 0, 1]}], contact=contact, duration=0.05,
                         gravity=gravity)
        sim, recd = _run(data, every=10)
        t, vx = recd.time, recd.velocity[:, 0, 0]
        window = t > 0.01
        accel = float(np.polyfit(t[window], vx[window], 1)[0])
        rolls = math.tan(th) < 3.5 * mu
        expected = 5.0 / 7.0 * g * math.sin(th) if rolls else g * (math.sin(th) - mu * math.cos(th))
        rec.checks.append(Check(f"incline {angle:g} deg ({'rolling' if rolls else 'sliding'}): acceleration "
                                f"[m/s^2]", accel, expected, 0.005))
        fig_rows.append((t, vx, angle, expected))
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    for (t, vx, angle, expected), mk in zip(fig_rows, "os", strict=True):
        ax.plot(t, expected * t, "-", label=f"theory, {angle:g} deg")
        ax.plot(t[::20], vx[::20], mk, mfc="none", label=f"graindem, {angle:g} deg")
    _finish_figure(fig, ax, out, rec, "time [s]", "speed down the incline [m/s]",
                   "T10: a sphere released on an incline (mu = 0.3)")
    rec.notes = ("Rolling without slip needs tan(theta) < 7/2 mu (46.4 deg here): then a = 5/7 g sin(theta); "
                 "above, the sphere slides with a = g (sin(theta) - mu cos(theta)).")
    return rec


def _settling_box(steps_per_contact: float, n_side: int, law: str):
    """n_side^3 frictional spheres (D = 1 mm) dropped into an open box of five planes with e = 0.5 and
    mu = 0.5, under the linear law (the benchmark's k_n, k_t = 2/7 k_n, no tangential dashpot) or
    Hertz-Mindlin (a soft polymer, E = 5 MPa, on rigid walls: every dissipation channel is active); returns
    the ledger every 1/20 of 0.12 s and the initial total energy."""
    rng = np.random.default_rng(1)
    r, spacing = 0.0005, 1.2e-3
    lattice = np.stack(np.meshgrid(*(np.arange(n_side),) * 3, indexing="ij"), -1).reshape(-1, 3)
    pos = (lattice + 0.5) * spacing + rng.uniform(-0.05 * r, 0.05 * r, lattice.shape)
    pos[:, 2] += 2 * r
    vel = rng.normal(0.0, 0.05, lattice.shape)
    side = n_side * spacing
    walls = [{"point": p, "normal": n} for p, n in (([0, 0, 0], [0, 0, 1]), ([0, 0, 0], [1, 0, 0]),
                                                     ([side, 0, 0], [-1, 0, 0]), ([0, 0, 0], [0, 1, 0]),
                                                     ([0, side, 0], [0, -1, 0]))]
    particles = [{"position": list(x), "velocity": list(v), "radius": r} for x, v in zip(pos, vel, strict=True)]
    materials = []
    if law == "linear":
        contact = {"model": "linear", "k_n": 75.0, "restitution": 0.5, "k_t": 75.0 * 2 / 7, "mu": 0.5}
        for particle in particles:
            particle["density"] = 2500.0
    else:
        contact = _hertz(0.5, mu=0.5)
        materials = [{"name": "soft", "youngs_modulus": 5e6, "poisson_ratio": 0.3, "density": 2500.0}, RIGID]
        for particle in particles:
            particle["material"] = "soft"
        for wall in walls:
            wall["material"] = RIGID["name"]
    data = _scenario(particles, walls=walls, materials=materials, contact=contact, duration=0.12,
                     gravity=(0, 0, -9.81))
    t_c = parse_scenario(data).build().dt * 50.0
    data["simulation"]["dt"] = t_c / steps_per_contact
    scenario = parse_scenario(data)
    sim = scenario.build()
    e0 = sim.energy_ledger()["total"]
    rows = [(0.0, sim.energy_ledger())]
    steps = scenario.steps(sim.dt)
    for _ in range(20):
        sim.run(steps // 20)
        rows.append((sim.time, sim.energy_ledger()))
    return rows, e0


def t11_energy_ledger(out: Path, quick: bool) -> Record:
    rec = Record("T11", "Energy ledger of a box settling: kinetic + rotational + elastic + potential + dissipated "
                        "(normal dashpot, tangential dashpot, friction slip) stays constant")
    n_side = 4 if quick else 5
    notes = []
    for law in ("linear", "hertz_mindlin"):
        closures = {}
        ledgers = {}
        for n in (50, 100) if quick else (50, 100, 200):
            rows, e0 = _settling_box(n, n_side, law)
            closures[n] = max(abs(ledger["total"] - e0) / e0 for _, ledger in rows)
            ledgers[n] = rows
        rec.checks.append(Bound(f"{law}: ledger closure at dt = t_c/100, relative to the initial energy",
                                closures[100], 1e-4, 0.0))
        notes.append(f"{law}: " + ", ".join(f"{closures[n]:.2e} at t_c/{n}" for n in closures))
        if law == "linear":
            linear_ledgers = ledgers
    rec.notes = (f"Closure (largest |total - initial| / initial over 0.12 s, {n_side ** 3} particles): "
                 + "; ".join(notes) + ". It falls at second order with dt (Hertz-Mindlin) or close to it (linear: "
                 "the contacts that open with a tensile force, allowed here, make events at small overlap rates). "
                 "The tangential spring's booking is exact per step: what it does not store of the work of its "
                 "force (the mean of the last and this step's, as velocity Verlet applies it) is dissipated, "
                 "which covers the slip and the energy Mindlin's stiffness k_t(h) creates or destroys as the "
                 "overlap changes. The energy a contact's tangential spring holds when the contact opens leaves "
                 "the model and is booked as friction dissipation.")
    ledgers = linear_ledgers
    rows = ledgers[100]
    t = np.array([r[0] for r in rows])
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    keys = ["kinetic", "rotational", "potential", "elastic", "dissipated_normal_damping", "dissipated_friction"]
    bottom = np.zeros_like(t)
    for key in keys:
        values = np.array([r[1][key] for r in rows]) * 1e6
        ax.fill_between(t, bottom, bottom + values, label=key.replace("_", " "), alpha=0.7)
        bottom = bottom + values
    ax.plot(t, np.array([r[1]["total"] for r in rows]) * 1e6, "k--", label="total")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("energy [uJ]")
    ax.set_title("T11: energy ledger, dt = t_c/100", fontsize=10)
    ax.legend(fontsize=7)
    rec.figure = "T11.png"
    save_figure(fig, out / rec.figure)
    plt.close(fig)
    return rec


def t12_rolling_resistance(out: Path, quick: bool) -> Record:
    rec = Record("T12", "Rolling resistance (constant directional torque): a sphere rolling on a plane stops "
                        "after s = 7 v0^2 / (10 mu_r g)")
    r, g, v0, k_n = 0.005, 9.81, 0.1, 1e5
    m = 2500.0 * 4.0 / 3.0 * math.pi * r**3
    h0 = m * g / k_n
    rows = []
    for mu_r in (0.05,) if quick else (0.02, 0.05, 0.1):
        expected = 7.0 * v0**2 / (10.0 * mu_r * g)
        contact = {"model": "linear", "k_n": k_n, "restitution": 0.5, "k_t": k_n * 2 / 7, "mu": 0.5,
                   "mu_roll": mu_r}
        data = _scenario([{"position": [0, 0, r - h0], "velocity": [v0, 0, 0], "omega": [0, v0 / r, 0],
                           "radius": r, "density": 2500.0}], walls=[{"point": [0, 0, 0], "normal": [0, 0, 1]}],
                         contact=contact, duration=1.2 * v0 / (5.0 / 7.0 * mu_r * g), gravity=(0, 0, -g))
        sim, recd = _run(data, every=50)
        rec.checks.append(Check(f"mu_r = {mu_r:g}: stopping distance [m]", float(sim.particles.position[0, 0]),
                                expected, 0.01))
        ledger = sim.energy_ledger()
        rec.checks.append(Check(f"mu_r = {mu_r:g}: energy dissipated by rolling resistance [J]",
                                ledger["dissipated_rolling"], 0.5 * m * v0**2 * 1.4, 0.01))
        rows.append((mu_r, recd.time, recd.position[:, 0, 0], expected))
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    for (mu_r, t, x, expected), mk in zip(rows, "os^", strict=False):
        a = 5.0 / 7.0 * mu_r * g
        tt = np.linspace(0.0, t[-1], 200)
        ax.plot(tt * 1e3, np.where(tt < v0 / a, v0 * tt - 0.5 * a * tt**2, expected) * 1e3, "-",
                label=f"theory, mu_r = {mu_r:g}")
        ax.plot(t[::10] * 1e3, x[::10] * 1e3, mk, mfc="none", label=f"graindem, mu_r = {mu_r:g}")
    _finish_figure(fig, ax, out, rec, "time [ms]", "distance rolled [mm]",
                   "T12: a sphere rolling on a plane at 0.1 m/s with rolling resistance")
    rec.notes = ("Rolling without slip with a torque mu_r R F_n against it decelerates at 5/7 mu_r g (Ai et al. "
                 "2011, model A); near rest the torque is limited to what stops the rolling within a step, so the "
                 "sphere stays at rest instead of rocking. The energy ledger books the torque's work as "
                 "dissipated_rolling: all the initial kinetic energy, 7/10 m v0^2.")
    return rec


def t13_conveyor(out: Path, quick: bool) -> Record:
    rec = Record("T13", "Moving walls: a sphere at rest on a conveyor belt, and a sphere under a piston")
    r, mu, g, belt = 0.005, 0.3, 9.81, 0.5
    k_n = 1e5
    m = 2500.0 * 4.0 / 3.0 * math.pi * r**3
    h0 = m * g / k_n
    t_roll = 2.0 * belt / (7.0 * mu * g)
    contact = {"model": "linear", "k_n": k_n, "restitution": 0.3, "k_t": k_n * 2 / 7, "mu": mu}
    data = _scenario([{"position": [0, 0, r - h0], "radius": r, "density": 2500.0}],
                     walls=[{"point": [0, 0, 0], "normal": [0, 0, 1], "velocity": [belt, 0, 0]}], contact=contact,
                     duration=1.6 * t_roll, gravity=(0, 0, -g))
    sim, recd = _run(data, every=10)
    t, vx = recd.time, recd.velocity[:, 0, 0]
    late = t > 1.1 * t_roll
    rec.checks.append(Check("speed once rolling on the belt / belt speed", float(vx[late].mean() / belt), 2.0 / 7.0,
                            0.005))
    sliding = t < 0.9 * t_roll
    rec.checks.append(Check("acceleration while slipping [m/s^2]", float(np.polyfit(t[sliding], vx[sliding], 1)[0]),
                            mu * g, 0.005))
    # a piston: a plane moving down at constant speed onto a sphere resting on the floor; once the sphere is
    # squeezed quasi-statically the two plane forces are equal and opposite, k_n h each
    speed = 1e-3
    data = _scenario([{"position": [0, 0, r], "radius": r, "density": 2500.0}],
                     walls=[{"point": [0, 0, 0], "normal": [0, 0, 1]},
                            {"point": [0, 0, 2 * r + 1e-5], "normal": [0, 0, -1], "velocity": [0, 0, -speed]}],
                     contact={"model": "linear", "k_n": k_n, "restitution": 0.3}, duration=0.03)
    sim, _ = _run(data, every=1000)
    squeeze = speed * sim.time - 1e-5  # the total overlap the piston has imposed [m]
    force = float(sim.force[0, 2])
    rec.checks.append(Check("piston: plane position at the end [m]", float(sim.walls.point[1, 2]),
                            2 * r + 1e-5 - speed * sim.time, 1e-9))
    top = sim.contacts()
    fn_top = float(top["fn_elastic"][top["j"] == -2][0])
    rec.checks.append(Check("piston: elastic force of the upper plane [N]", fn_top, 0.5 * k_n * squeeze, 0.01))
    rec.notes = (f"On a belt moving at {belt} m/s (mu = {mu}) the sphere slips at mu g until it rolls on the belt, "
                 "at 2/7 of its speed (the 5/7 rule in the belt's frame). The piston closes at 1 mm/s, so slowly "
                 "that the sphere is squeezed quasi-statically between the two planes: each carries half the "
                 f"imposed overlap, force k_n h/2; the net force on the sphere is {force:.3g} N.")
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    ax.plot(t * 1e3, np.minimum(mu * g * t, 2.0 / 7.0 * belt), "-", label="theory")
    ax.plot(t[::5] * 1e3, vx[::5], "o", mfc="none", label="graindem")
    _finish_figure(fig, ax, out, rec, "time [ms]", "sphere speed [m/s]",
                   f"T13: a sphere placed on a belt moving at {belt} m/s")
    return rec


def _launch(contact: dict, materials: list[dict], depth: float, speed: float, duration: float, dt,
            pair: bool = False, **particle):
    """A sphere of radius R_T15 pressed ``depth`` [m] into the floor (or, with ``pair``, two such spheres
    pressed into each other), leaving (speed > 0) or arriving (speed < 0) along z at ``speed`` [m/s]
    (relative, for a pair), without gravity. Returns (simulation, recorder, initial ledger)."""
    r = ADHESION_RADIUS
    if pair:
        spheres = [{"position": [0, 0, -r + 0.5 * depth], "velocity": [0, 0, -0.5 * speed], "radius": r, **particle},
                   {"position": [0, 0, r - 0.5 * depth], "velocity": [0, 0, 0.5 * speed], "radius": r, **particle}]
        walls = []
    else:
        spheres = [{"position": [0, 0, r - depth], "velocity": [0, 0, speed], "radius": r, **particle}]
        walls = [FLOOR if materials else PLAIN_FLOOR]
    data = _scenario(spheres, walls=walls, materials=materials, contact=contact, duration=duration, dt=dt)
    scenario = parse_scenario(data)
    sim = scenario.build()
    start = sim.energy_ledger()
    recorder = Recorder(every=1)
    sim.run(scenario.steps(sim.dt), [recorder])
    return sim, recorder, start


ADHESION_RADIUS = 1e-3
"""Radius of the spheres of T14 and T15 [m]."""


def _force_curve(recd: Recorder) -> tuple[np.ndarray, np.ndarray]:
    """(overlap [m], elastic force [N]) of the one contact in each recorded step it holds."""
    rows = [(c["overlap"][0], c["fn_elastic"][0]) for c in recd.contacts if len(c["overlap"])]
    return np.array(rows).reshape(-1, 2).T


def t14_linear_cohesion(out: Path, quick: bool) -> Record:
    rec = Record("T14", "Linear cohesion (attraction c pi a^2): a sphere resting on a plane, and the pull-off "
                        "force with the Hertz spring")
    r, rho, g, k_n = ADHESION_RADIUS, 2500.0, 9.81, 100.0
    m = rho * 4.0 / 3.0 * math.pi * r**3
    cohesion = 0.3 * k_n / (2.0 * math.pi * r)  # the attraction's slope 2 c pi R is 0.3 k_n
    data = _scenario([{"position": [0, 0, r - m * g / k_n], "radius": r, "density": rho}],
                     walls=[PLAIN_FLOOR], contact={"model": "linear", "k_n": k_n, "restitution": 0.3,
                                             "cohesion": cohesion}, duration=0.05, gravity=(0, 0, -g))
    sim, _ = _run(data, every=1000)
    rec.checks.append(Check("linear law: overlap at rest under its weight [m]", r - float(sim.particles.position[0, 2]),
                            analytic.cohesion_rest_overlap(k_n, cohesion, r, m * g), 0.01))
    # Hertz spring and cohesion: pushed out of the floor from three times the pull-off overlap, fast enough
    # to escape, elastic (e = 1), so the force passes through its whole attractive part
    e, nu, cohesion = 1e7, 0.3, 2e4
    materials = [{"name": "soft", "youngs_modulus": e, "poisson_ratio": nu, "density": rho}, RIGID]
    e_star = e / (1.0 - nu**2)
    h_pull, f_pull = analytic.hertz_cohesion_pull_off(e_star, cohesion, r)
    speed = 2e-4
    sim, recd, start = _launch({"model": "hertz_mindlin", "restitution": 1.0, "cohesion": cohesion}, materials,
                               3.0 * h_pull, speed, 1.5e-3, 1e-6, material="soft")
    h, f = _force_curve(recd)
    rec.checks.append(Check("Hertz + cohesion: largest tension (pull-off force) [N]", float(f.min()), f_pull, 0.01))
    h0 = 3.0 * h_pull
    potential = 0.4 * 4.0 / 3.0 * e_star * math.sqrt(r) * h0**2.5 - cohesion * math.pi * (r * h0**2 - h0**3 / 3.0)
    rec.checks.append(Check("Hertz + cohesion: speed after leaving [m/s]", float(sim.particles.velocity[0, 2]),
                            math.sqrt(speed**2 + 2.0 * potential / sim.particles.mass[0]), 0.01))
    rec.checks.append(Bound("Hertz + cohesion: energy ledger, |total - start| / start", abs(
        sim.energy_ledger()["total"] / start["total"] - 1.0), 1e-3, 0.0))
    hh = np.linspace(0.0, h.max(), 200)
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    ax.plot(hh * 1e9, (4.0 / 3.0 * e_star * math.sqrt(r) * hh**1.5 - cohesion * math.pi * (2 * r * hh - hh**2)) * 1e6,
            "-", label="theory: K h^(3/2) - c pi (2 R h - h^2)")
    ax.plot(h[::20] * 1e9, f[::20] * 1e6, "o", mfc="none", label="graindem, sphere leaving the plane")
    ax.axhline(f_pull * 1e6, color="0.5", ls=":", label="pull-off force (closed form)")
    _finish_figure(fig, ax, out, rec, "overlap [nm]", "normal force [uN]",
                   "T14: Hertz spring with linear cohesion, sphere on a plane")
    rec.notes = ("Linear cohesion (the 'simplified JKR' of LIGGGHTS): an attraction c A over the area A = pi a^2 of "
                 "the circle in which the undeformed surfaces intersect (for a sphere on a plane a^2 = 2 R h - h^2). "
                 "At rest on a plane with the linear spring, k_n h - c pi (2 R h - h^2) = m g; with the Hertz spring "
                 "the largest tension follows from F'(h) = 0, a quadratic in sqrt(h). With the linear spring the "
                 "attraction only softens the contact (it vanishes at h = 0): a sphere cannot stick.")
    return rec


def t15_jkr(out: Path, quick: bool) -> Record:
    rec = Record("T15", "JKR adhesion: pull-off force, the overlap at which the contact breaks, the work of "
                        "separation and the sticking velocity")
    r, rho, e, nu, w = ADHESION_RADIUS, 1000.0, 1e8, 0.3, 0.1
    materials = [{"name": "soft", "youngs_modulus": e, "poisson_ratio": nu, "density": rho}, RIGID]
    contact = {"model": "hertz_mindlin", "restitution": 1.0, "work_of_adhesion": w}
    e_star = e / (1.0 - nu**2)
    m = rho * 4.0 / 3.0 * math.pi * r**3
    rows = []
    for pair in (False,) if quick else (False, True):
        who = "two spheres" if pair else "sphere on a plane"
        # two spheres of the material: both compliant, E* = E / (2 (1 - nu^2)), R* = R/2
        jkr = analytic.JkrContact(0.5 * e_star if pair else e_star, 0.5 * r if pair else r, w)
        m_eff = 0.5 * m if pair else m
        v_s = jkr.sticking_velocity(m_eff)
        # from rest (zero force) outwards, fast enough to leave at 2 v_s: the force runs through the whole
        # tensile branch, and the contact breaks at delta_c
        a_rest = (4.5 * math.pi * w * jkr.r_eff**2 / jkr.e_star) ** (1.0 / 3.0)
        leave = 2.0 * v_s
        speed = math.sqrt(leave**2 + 2.0 * jkr.work(a_rest, jkr.separation_radius) / m_eff)
        sim, recd, start = _launch(contact, materials, jkr.rest_overlap, speed, 3e-4, "auto", pair, material="soft")
        h, f = _force_curve(recd)
        rows.append((who, h, f, jkr))
        relative = float(sim.particles.velocity[-1, 2] - (sim.particles.velocity[0, 2] if pair else 0.0))
        rec.checks += [
            Check(f"{who}: largest tension [N] (pull-off force 3/2 pi w R*)", float(f.min()), -jkr.pull_off_force,
                  0.01),
            Bound(f"{who}: last overlap holding [m], at least delta_c", float(h.min()), jkr.separation_overlap, 0.0,
                  upper=False),
            Check(f"{who}: speed after leaving [m/s] (work of separation)", relative, leave, 0.01),
            Bound(f"{who}: energy ledger, |total - start| / start",
                  abs(sim.energy_ledger()["total"] / start["total"] - 1.0), 1e-3, 0.0),
        ]
        # arriving just below and above the sticking velocity
        for factor in (0.97, 1.1):
            sim, recd, _ = _launch(contact, materials, -1e-3 * r, -factor * v_s, 2e-3, "auto", pair,
                                   material="soft")
            relative = float(sim.particles.velocity[-1, 2] - (sim.particles.velocity[0, 2] if pair else 0.0))
            if factor < 1.0:
                holds = len(sim.contacts()["i"])
                rec.checks.append(Check(f"{who}: arriving at {factor} v_s: still in contact at the end", float(holds),
                                        1.0, 0.0))
            else:
                rec.checks.append(Check(f"{who}: arriving at {factor} v_s: rebound speed [m/s], v_s sqrt(f^2 - 1)",
                                        relative, v_s * math.sqrt(factor**2 - 1.0), 0.01))
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    for k, (who, h, f, jkr) in enumerate(rows):
        a = np.linspace(jkr.separation_radius, 1.5 * (4.5 * math.pi * w * jkr.r_eff**2 / jkr.e_star) ** (1 / 3), 300)
        ax.plot(jkr.overlap(a) * 1e9, jkr.force(a) * 1e3, "-", color=f"C{k}", label=f"JKR theory, {who}")
        ax.plot(h[::3] * 1e9, f[::3] * 1e3, "o", mfc="none", color=f"C{k}", label=f"graindem, {who} leaving")
    _finish_figure(fig, ax, out, rec, "overlap [nm]", "normal force [mN]",
                   "T15: JKR contact pulled apart (w = 0.1 J/m^2, E = 100 MPa)")
    rec.notes = ("JKR (Johnson, Kendall and Roberts 1971): delta = a^2/R* - sqrt(2 pi w a/E*), F = 4 E* a^3/(3 R*) - "
                 "sqrt(8 pi w E* a^3). The contact forms at first touch (F = -8/9 F_c) and holds in tension down to "
                 "delta_c = -3/4 (pi^2 w^2 R*/E*^2)^(1/3); the largest tension on the way is the pull-off force "
                 "F_c = 3/2 pi w R*. Elastic spheres (e = 1) lose only the work of separation W (the potential at "
                 "delta_c, by quadrature of the curve) and stick below v_s = sqrt(2 W / m*) = 1.035 "
                 "(F_c^5 / (m*^3 E*^2 R*))^(1/6). The last overlap at which the contact holds is a step's travel "
                 "above delta_c, so delta_c is checked as a bound; the speed after leaving checks the energy it takes.")
    return rec


def t16_rotating_walls(out: Path, quick: bool) -> Record:
    rec = Record("T16", "Rotating walls: a ball on a turntable circles at 2/7 of its angular velocity; a ball "
                        "rolls to and fro in a static and in a rotating drum")
    r, rho, g, k_n = 0.005, 2500.0, 9.81, 1e4
    m = rho * 4.0 / 3.0 * math.pi * r**3
    sag = m * g / k_n
    contact = {"model": "linear", "k_n": k_n, "restitution": 0.5, "k_t": 2 / 7 * k_n, "mu": 0.5}
    # a turntable turning at spin about z; the ball starts rolling on it without slip (its contact point
    # moves with the table), so its velocity turns at 2/7 spin (Ehrlich and Tuszynski 1995, Am. J. Phys.
    # 63:351, doi:10.1119/1.17919)
    spin = 2.0
    x0 = np.array([0.05, 0.0, r - sag])
    v0 = np.array([0.0, 0.05, 0.0])
    omega0 = np.cross([0.0, 0.0, 1.0], v0 - np.cross([0.0, 0.0, spin], [x0[0], x0[1], 0.0])) / r
    data = _scenario([{"position": x0.tolist(), "velocity": v0.tolist(), "omega": omega0.tolist(), "radius": r,
                       "density": rho}], walls=[{"point": [0, 0, 0], "normal": [0, 0, 1], "omega": [0, 0, spin]}],
                     contact=contact, duration=0.5 if quick else 2.0, gravity=(0, 0, -g))
    sim, recd = _run(data, every=100)
    v = recd.velocity[:, 0, :2]
    angle = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
    rate = float(np.polyfit(recd.time, angle, 1)[0])
    turntable = (recd.time, angle)
    speed = np.linalg.norm(v, axis=1)
    rec.checks += [
        Check("turntable: rate at which the ball's velocity turns [rad/s]", rate, 2.0 / 7.0 * spin, 0.01),
        Check("turntable: largest speed / smallest", float(speed.max() / speed.min()), 1.0, 0.01),
        Bound("turntable: energy ledger (with the table's work), |total - start| / kinetic at start",
              abs(sim.energy_ledger()["total"] - _start_total(data)) / (0.5 * m * v0 @ v0), 1e-3, 0.0),
    ]
    # a drum of radius rc about the y axis; the ball starts 0.05 rad up its side, rolling with the drum's
    # surface: it rolls to and fro about the bottom with the period of a ball rolling in a cylinder,
    # 2 pi sqrt(7 (rc - r) / (5 g)), whatever the drum's spin, and spins on average at spin rc / r
    rc, start = 0.05, 0.05
    period = 2.0 * math.pi * math.sqrt(7.0 * (rc - r) / (5.0 * g))
    rows = []
    for spin in (0.0,) if quick else (0.0, 3.0):
        centre = rc - r + sag
        data = _scenario([{"position": [centre * math.sin(start), 0, -centre * math.cos(start)],
                           "omega": [0, spin * rc / r, 0], "radius": r, "density": rho}],
                         walls=[{"kind": "cylinder", "point": [0, 0, 0], "axis": [0, 1, 0], "radius": rc,
                                 "omega": [0, spin, 0]}], contact=contact, duration=4.2 * period, gravity=(0, 0, -g))
        sim, recd = _run(data, every=10)
        t, x = recd.time, recd.position[:, 0, 0]
        up = np.flatnonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))
        crossing = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
        whole = (t >= crossing[0]) & (t <= crossing[-1])
        rows.append((spin, t, x))
        swing = m * g * (rc - r) * (1.0 - math.cos(start))  # the energy of the swing [J]
        rec.checks += [
            Check(f"drum turning at {spin:g} rad/s: period of the ball's rolling [s]",
                  float(np.mean(np.diff(crossing))), period, 0.01),
            Bound(f"drum turning at {spin:g} rad/s: energy ledger, |total - start| / energy of the swing",
                  abs(sim.energy_ledger()["total"] - _start_total(data)) / swing, 1e-3, 0.0),
        ]
        if spin:
            rec.checks.append(Check(f"drum turning at {spin:g} rad/s: the ball's mean spin [rad/s]",
                                    float(recd.omega[whole, 0, 1].mean()), spin * rc / r, 0.01))
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.0), constrained_layout=True)
    t, angle = turntable
    axes[0].plot(t, angle[0] + 2.0 / 7.0 * 2.0 * (t - t[0]), "-", label="theory: 2/7 of the table's spin")
    axes[0].plot(t[::5], angle[::5], "o", mfc="none", label="graindem")
    axes[0].set(xlabel="time [s]", ylabel="direction of the ball's velocity [rad]", title="turntable at 2 rad/s")
    axes[0].legend(fontsize=8)
    axes[0].grid(alpha=0.3)
    for k, (spin, t, x) in enumerate(rows):
        amplitude = (rc - r) * start
        axes[1].plot(t, amplitude * np.sin(2 * math.pi * t / period + math.pi / 2), "-", color=f"C{k}",
                     label=f"theory (small swings), drum at {spin:g} rad/s")
        axes[1].plot(t[::40], x[::40], "o", mfc="none", color=f"C{k}", label=f"graindem, drum at {spin:g} rad/s")
    axes[1].set(xlabel="time [s]", ylabel="ball's x [m]", title="ball rolling in a drum of radius 50 mm")
    axes[1].legend(fontsize=7)
    axes[1].grid(alpha=0.3)
    rec.figure = f"{rec.name}.png"
    save_figure(fig, out / rec.figure)
    plt.close(fig)
    rec.notes = ("A ball rolling without slip on a turntable turning at Omega obeys dv/dt = 2/7 Omega x v: its "
                 "velocity turns at 2/7 Omega at constant speed. A ball rolling inside a cylinder swings about the "
                 "bottom with omega^2 = 5 g / (7 (R_c - R)) (no slip, small swings); a turning drum adds only the "
                 "steady spin Omega R_c / R at which the ball keeps up with its surface. The walls' work on the "
                 "particles is booked in the ledger as wall_work.")
    return rec


def _start_total(data: dict) -> float:
    """The ledger's total at the start of the scenario ``data``."""
    return parse_scenario(data).build().energy_ledger()["total"]


def t18_plates(out: Path, quick: bool) -> Record:
    rec = Record("T18", "Finite plates: a ball rolls over the edge of a table and leaves it at cos theta = 10/17; "
                        "spheres rest on a disc and on a rectangle, and one beside the disc falls past it")
    r, rho, g, k_n = 0.005, 2500.0, 9.81, 1e5
    m = rho * 4.0 / 3.0 * math.pi * r**3
    sag = m * g / k_n
    # a table top (a rectangle in z = 0 over x in [-0.1, 0]); the ball starts on its edge rolling at v0
    # without slip; it pivots about the edge until the contact force vanishes, where (7/10) v^2 = (7/10) v0^2
    # + g R (1 - cos) and v^2 = g R cos: cos = (10 + 7 v0^2 / (g R)) / 17. mu = 10 keeps it from slipping
    # until just before it leaves (the required friction grows without bound there).
    v0 = 0.002
    data = _scenario([{"position": [0.0, 0, r - sag], "velocity": [v0, 0, 0], "omega": [0, v0 / r, 0], "radius": r,
                       "density": rho}],
                     walls=[{"kind": "rectangle", "point": [-0.05, 0, 0], "normal": [0, 0, 1], "edge": [1, 0, 0],
                             "half_widths": [0.05, 0.05, 0]}],
                     contact={"model": "linear", "k_n": k_n, "restitution": 0.5, "k_t": 2 / 7 * k_n, "mu": 10.0},
                     duration=0.25, gravity=(0, 0, -g))
    sim, recd = _run(data, every=5)
    x, z = recd.position[:, 0, 0], recd.position[:, 0, 2]
    holding = np.flatnonzero([len(c["i"]) > 0 for c in recd.contacts])
    last = holding[-1]
    arm = math.hypot(x[last], z[last])
    cos_leave = z[last] / arm
    rec.checks.append(Check("edge: cos of the angle at which the ball leaves it", float(cos_leave),
                            (10.0 + 7.0 * v0**2 / (g * (r - sag))) / 17.0, 0.01))
    # resting: on a disc (radius 3 r, centre below the sphere's), on a rectangle; a sphere beside the disc
    # (its centre 1.2 r beyond the rim) does not touch it and falls past
    plates = [{"kind": "disc", "point": [0, 0, 0], "normal": [0, 0, 1], "radius": 3 * r},
              {"kind": "rectangle", "point": [0.1, 0, 0], "normal": [0, 0, 1], "edge": [1, 1, 0],
               "half_widths": [2 * r, 2 * r, 0]}]
    data = _scenario([{"position": [r, 0, r], "radius": r, "density": rho},
                      {"position": [0.1, 0, r], "radius": r, "density": rho},
                      {"position": [-4.2 * r, 0, r], "radius": r, "density": rho}],
                     walls=plates, contact={"model": "linear", "k_n": k_n, "restitution": 0.3}, duration=0.05,
                     gravity=(0, 0, -g))
    sim, _ = _run(data, every=1000)
    z_end = sim.particles.position[:, 2]
    rec.checks += [
        Check("disc: overlap at rest [m]", float(r - z_end[0]), sag, 0.01),
        Check("rectangle: overlap at rest [m]", float(r - z_end[1]), sag, 0.01),
        Check("beside the disc: height fallen in 0.05 s [m]", float(r - z_end[2]), 0.5 * g * 0.05**2, 0.01),
    ]
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    angle = np.degrees(np.arctan2(x, z))
    ax.plot(recd.time, angle, "-", label="graindem: angle of the centre about the edge")
    ax.axhline(math.degrees(math.acos(10.0 / 17.0)), color="0.4", ls=":", label="theory: leaves at acos(10/17)")
    ax.axvline(recd.time[last], color="C1", ls="--", label="graindem: contact ends")
    _finish_figure(fig, ax, out, rec, "time [s]", "angle from the vertical [deg]",
                   "T18: a ball rolling over the edge of a table")
    rec.notes = ("A rectangle or a disc is a thin plate: the contact point is the point of the plate closest to the "
                 "centre, on its face, or at its edge or corner for a sphere beside it. A ball rolling without slip "
                 "over an edge leaves it where gravity's normal part can no longer hold the centripetal "
                 "acceleration, cos theta = 10/17 from rest.")
    return rec


def t19_rolling_models(out: Path, quick: bool) -> Record:
    rec = Record("T19", "Rolling resistance, constant torque and EPSD: a sphere on an incline is held below "
                        "tan theta = mu_r and rolls down at 5/7 g (sin - mu_r cos) above it; EPSD's stopping distance")
    r, g, k_n, mu_r, v0 = 0.005, 9.81, 1e5, 0.05, 0.1
    m = 2500.0 * 4.0 / 3.0 * math.pi * r**3
    sag = m * g / k_n
    rows = []
    for model in ("epsd",) if quick else ("constant", "epsd"):
        contact = {"model": "linear", "k_n": k_n, "restitution": 0.5, "k_t": k_n * 2 / 7, "mu": 0.5, "mu_roll": mu_r,
                   "rolling_model": model}
        for factor in (0.8, 1.25):
            slope = math.atan(factor * mu_r)
            data = _scenario([{"position": [0, 0, r - sag * math.cos(slope)], "radius": r, "density": 2500.0}],
                             walls=[PLAIN_FLOOR], contact=contact, duration=0.3,
                             gravity=(g * math.sin(slope), 0, -g * math.cos(slope)))
            sim, recd = _run(data, every=20)
            t, vx = recd.time, recd.velocity[:, 0, 0]
            if factor < 1.0:
                rec.checks.append(Bound(f"{model}: tan theta = {factor:g} mu_r: distance rolled in 0.3 s [m]",
                                        float(abs(sim.particles.position[0, 0])), 1e-5, 0.0))
            else:
                late = t > 0.1
                rec.checks.append(Check(f"{model}: tan theta = {factor:g} mu_r: acceleration [m/s^2]",
                                        float(np.polyfit(t[late], vx[late], 1)[0]),
                                        5.0 / 7.0 * g * (math.sin(slope) - mu_r * math.cos(slope)), 0.01))
                rows.append((model, t, vx, slope))
    contact = {"model": "linear", "k_n": k_n, "restitution": 0.5, "k_t": k_n * 2 / 7, "mu": 0.5, "mu_roll": mu_r,
               "rolling_model": "epsd"}
    data = _scenario([{"position": [0, 0, r - sag], "velocity": [v0, 0, 0], "omega": [0, v0 / r, 0], "radius": r,
                       "density": 2500.0}], walls=[PLAIN_FLOOR], contact=contact,
                     duration=1.2 * v0 / (5.0 / 7.0 * mu_r * g), gravity=(0, 0, -g))
    start = _start_total(data)
    sim, _ = _run(data, every=100)
    rec.checks += [
        Check("epsd: stopping distance on a level plane [m], 7 v0^2 / (10 mu_r g)", float(sim.particles.position[0, 0]),
              7.0 * v0**2 / (10.0 * mu_r * g), 0.01),
        Bound("epsd: energy ledger, |total - start| / initial kinetic energy",
              abs(sim.energy_ledger()["total"] - start) / (0.7 * m * v0**2), 1e-3, 0.0),
    ]
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    for k, (model, t, vx, slope) in enumerate(rows):
        ax.plot(t, 5.0 / 7.0 * g * (math.sin(slope) - mu_r * math.cos(slope)) * t, "-", color=f"C{k}",
                label=f"theory, {model}")
        ax.plot(t[::5], vx[::5], "o", mfc="none", color=f"C{k}", label=f"graindem, {model}")
    _finish_figure(fig, ax, out, rec, "time [s]", "speed down the slope [m/s]",
                   "T19: rolling down an incline with tan theta = 1.25 mu_r")
    rec.notes = ("Rolling without slip against a resisting torque mu_r R F_n: held at rest while the torque gravity "
                 "needs, m g R sin theta, stays below it (tan theta < mu_r), else accelerating at "
                 "5/7 g (sin theta - mu_r cos theta). EPSD (Ai et al. 2011, model C): a rolling spring "
                 "k_r = 2.25 k_n mu_r^2 R_r^2 capped at mu_r R_r F_n, and a dashpot (eta_r = 0.3) below the cap; once "
                 "the spring is at its cap it acts as the constant torque, so the stopping distance is model A's "
                 "up to the spring's elastic rotation.")
    return rec


TESTS: dict[str, Callable[..., Record]] = dict(sorted({
    "T1": t1_two_spheres,
    "T2": t2_sphere_plane,
    "T3": t3_restitution,
    "T4": t4_oblique,
    "T5": t5_tangential_speed,
    "T6": t6_spin,
    "T7": t7_spinning_pair,
    "T8": t8_unequal_pair,
    "T9": t9_linear_convergence,
    "T10": t10_rolling,
    "T11": t11_energy_ledger,
    "T12": t12_rolling_resistance,
    "T13": t13_conveyor,
    "T14": t14_linear_cohesion,
    "T15": t15_jkr,
    "T16": t16_rotating_walls,
    "T18": t18_plates,
    "T19": t19_rolling_models,
    **verify_bulk.TESTS,
}.items(), key=lambda item: int(item[0][1:])))

FULL_ONLY = tuple(verify_bulk.TESTS)
"""Tests that ``--quick`` leaves out: bulk flows over several seeds that take minutes
(:mod:`graindem.experiments.verify_bulk`); each is called with ``(out, quick, workers)``."""


def verify(out_dir: str | Path, quick: bool = False, only: list[str] | None = None,
           workers: int | None = None) -> list[Record]:
    """Run the suite; write verification.json, the figures and report.md into out_dir. The bulk tests run their
    seeds in ``workers`` processes (default :data:`graindem.experiments.seeds.WORKERS`)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    records = []
    for name, test in TESTS.items():
        if (only and name not in only) or (quick and not only and name in FULL_ONLY):
            continue
        start = time.perf_counter()
        record = test(out, quick, workers) if name in FULL_ONLY else test(out, quick)
        record.seconds = time.perf_counter() - start
        records.append(record)
    atomic_write_json(out / "verification.json", [r.as_dict() for r in records])
    atomic_write_text(out / "report.md", _report(records, quick))
    return records


def _report(records: list[Record], quick: bool) -> str:
    left_out = f" ({', '.join(FULL_ONLY)} only in the full suite)" if quick else ""
    lines = ["# graindem verification report", "",
             f"{'Quick' if quick else 'Full'} suite{left_out}: {sum(r.passed for r in records)} of {len(records)} "
             "tests passed. Chung and Ooi (2011), Granular Matter 13:643-656, doi:10.1007/s10035-011-0277-0, and "
             "classic closed forms; expected values from `graindem.analytic` and rigid-body impact theory; bulk "
             "tests against the published data cited in each.", ""]
    for r in records:
        lines += [f"## {r.name}: {r.title}", "", f"**{'passed' if r.passed else 'FAILED'}** ({r.seconds:.1f} s)", ""]
        if r.notes:
            lines += [r.notes, ""]
        lines += ["| quantity | graindem | expected | relative error | tolerance | |", "|---|---|---|---|---|---|"]
        for c in r.checks:
            if isinstance(c, Bound):
                lines.append(f"| {c.quantity} | {c.measured:.4g} | {'at most' if c.upper else 'at least'} "
                             f"{c.expected:.4g} | | | "
                             f"{'ok' if c.passed else 'FAIL'} |")
            elif c.qualitative:
                lines.append(f"| {c.quantity} | {c.measured:.4g} | sign of {c.expected:+g} | qualitative | | "
                             f"{'ok' if c.passed else 'FAIL'} |")
            else:
                lines.append(f"| {c.quantity} | {c.measured:.6g} | {c.expected:.6g} | {c.rel_error:+.2e} | "
                             f"{c.tolerance:g} | {'ok' if c.passed else 'FAIL'} |")
        lines += ["", f"![{r.name}]({r.figure})", ""]
    return "\n".join(lines)


__all__ = ["Bound", "Check", "Record", "TESTS", "verify"]
