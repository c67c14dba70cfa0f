"""Normal impacts: elastic Hertz impacts of two spheres (T1) and of a sphere on a rigid plane (T2), the
output restitution of damped impacts against the input (T3), and the accuracy and order of the linear
spring-dashpot's head-on impact (T9).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...analytic import HertzImpact, hertz_restitution, tsuji_alpha
from ...materials import Material, effective_youngs_modulus
from ...observers import Recorder
from ..collision import crossings
from .checks import Bound, Check, Record
from .plots import _plot
from .scenarios import MATERIALS, RIGID, _hertz, _material, _run, _scenario, _sphere_on_floor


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


def t9_linear_convergence(out: Path, quick: bool) -> Record:
    from ...contact import contact_model
    from ..collision import Collision

    rec = Record("T9", "Linear spring-dashpot head-on impact (d = 5 mm glass, k_n = 3e5 N/m): accuracy and order")
    m = 2500.0 * math.pi / 6.0 * 0.005**3
    col = Collision(contact_model("linear", k_n=3e5, restitution=0.9), (0.0025, 0.0025), (m, m), (1.0, -1.0))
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
