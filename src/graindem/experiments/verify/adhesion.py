"""Adhesion: linear cohesion, a sphere resting on a plane and pulled off it with the Hertz spring (T14), and
JKR, the pull-off force, the break, the work of separation and the sticking velocity (T15).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ... import analytic
from ...observers import Recorder
from ...scenario import parse_scenario
from .checks import Bound, Check, Record
from .plots import _finish_figure, plt
from .scenarios import FLOOR, PLAIN_FLOOR, RIGID, _run, _scenario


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


def _force_curve(recd: Recorder) -> np.ndarray:
    """The overlap [m] and the elastic force [N] (the two rows) of the one contact in each recorded step it
    holds."""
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
