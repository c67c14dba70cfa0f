"""Rolling: sliding then rolling on a plane and on inclines (T10), rolling resistance as a constant torque
(T12), and its constant-torque and EPSD models on inclines and a level plane (T19).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .checks import Bound, Check, Record
from .plots import _finish_figure, plt
from .scenarios import PLAIN_FLOOR, _run, _scenario, _start_total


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
