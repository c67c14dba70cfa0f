"""Luding's elasto-plastic adhesive law (T24): the restitution sqrt(k_1/k_2) of a head-on impact without damping
or adhesion, and the force-overlap loop of an adhesive impact along its three branches.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...contact.luding import LudingImpact
from .checks import Bound, Check, Record
from .plots import _finish_figure, _label_panel, plt
from .scenarios import _run, _scenario

RADIUS, DENSITY, K_LOADING = 1e-3, 2500.0, 1e3
"""The spheres of T24 [m, kg/m^3] and the loading stiffness k_1 [N/m]."""


def _impact(k_unloading: float, k_adhesive: float, speed: float, steps_per_contact: float = 50.0):
    """Two spheres meeting head-on at ``speed`` [m/s] without gravity, at dt = t_c / ``steps_per_contact`` of the
    undamped, adhesion-free impact; first touch 5.3 steps after the start (an offset inside a step). Returns
    (simulation, recorder, the closed-form impact, dt)."""
    mass = DENSITY * 4.0 / 3.0 * math.pi * RADIUS**3
    impact = LudingImpact(K_LOADING, k_unloading, k_adhesive, 0.5 * mass, 0.0, speed)
    t_c = 0.5 * math.pi * (math.sqrt(0.5 * mass / K_LOADING) + math.sqrt(0.5 * mass / k_unloading))
    dt = t_c / steps_per_contact
    gap = 5.3 * speed * dt
    spheres = [{"position": [-RADIUS - 0.5 * gap, 0, 0], "velocity": [0.5 * speed, 0, 0], "radius": RADIUS,
                "density": DENSITY},
               {"position": [RADIUS + 0.5 * gap, 0, 0], "velocity": [-0.5 * speed, 0, 0], "radius": RADIUS,
                "density": DENSITY}]
    contact = {"model": "luding", "k_loading": K_LOADING, "k_unloading": k_unloading, "k_adhesive": k_adhesive,
               "gamma_n": 0.0}
    duration = 2.5 * t_c if math.isinf(impact.contact_time) else impact.contact_time + 20.0 * dt
    sim, recorder = _run(_scenario(spheres, contact=contact, duration=duration, dt=dt))
    return sim, recorder, impact, dt


def _branches(h: np.ndarray, f: np.ndarray, k2: float, kc: float) -> tuple[np.ndarray, float]:
    """Which branch each recorded (overlap, force) lies on, 0 loading, 1 unloading or reloading, 2 adhesive, and
    the largest distance [N] of a point from its branch. delta_max follows Luding's rules step by step, written
    here apart from the kernel: it is the largest overlap reached, moved down on the adhesive branch to where
    the unloading line meets it, delta_max = delta (1 + k_c/k_2) / (1 - k_1/k_2)."""
    which = np.empty(len(h), int)
    expected = np.empty(len(h))
    delta_max = 0.0
    for k, delta in enumerate(h):
        unloading = k2 * (delta - (1.0 - K_LOADING / k2) * delta_max)
        if delta >= delta_max:
            which[k], expected[k], delta_max = 0, K_LOADING * delta, delta
        elif unloading > -kc * delta:
            which[k], expected[k] = 1, unloading
        else:
            which[k], expected[k] = 2, -kc * delta
            delta_max = delta * (1.0 + kc / k2) / (1.0 - K_LOADING / k2)
    return which, float(np.abs(expected - f).max())


def t24_luding(out: Path, quick: bool) -> Record:
    rec = Record("T24", "Luding's elasto-plastic adhesive law: restitution sqrt(k_1/k_2), and the three branches of "
                        "the force-overlap loop")
    fig, (ax_e, ax_loop) = plt.subplots(1, 2, figsize=(9.6, 4.0), constrained_layout=True)
    ratios = (1.0, 2.0, 4.0) if quick else (1.0, 1.5, 2.0, 4.0, 8.0)
    measured = []
    for ratio in ratios:
        sim, _, impact, _ = _impact(ratio * K_LOADING, 0.0, 0.1)
        v = sim.particles.velocity
        e = float((v[1, 0] - v[0, 0]) / 0.1)
        measured.append(e)
        # second order in dt with the contact timing: within 1e-3 at t_c / 50 (the target)
        rec.checks.append(Check(f"restitution, k_2/k_1 = {ratio:g} (no damping, no adhesion)", e,
                                math.sqrt(1.0 / ratio), 1e-3))
        rec.checks.append(Check(f"closed form of the impact solver, k_2/k_1 = {ratio:g}", impact.restitution,
                                math.sqrt(1.0 / ratio), 1e-6))
    grid = np.linspace(1.0, max(ratios), 100)
    ax_e.plot(grid, 1.0 / np.sqrt(grid), "-", label="sqrt(k_1 / k_2)")
    ax_e.plot(ratios, measured, "o", mfc="none", label="graindem, dt = t_c / 50")

    # an adhesive impact that sticks: loading, unloading from the plastic overlap, the adhesive branch, and the
    # oscillation about the rest overlap that follows, reloading along k_2 from each new delta_max
    k2, kc = 4.0 * K_LOADING, 0.5 * K_LOADING
    sim, recorder, _, _ = _impact(k2, kc, 0.1)
    rows = [(c["overlap"][0], c["fn_elastic"][0]) for c in recorder.contacts if len(c["overlap"]) and
            c["overlap"][0] > 0.0]
    h, f = np.array(rows).T
    which, worst = _branches(h, f, k2, kc)
    peak = float(np.abs(f).max())
    for k, name in enumerate(("loading", "unloading or reloading", "adhesive")):
        rec.checks.append(Bound(f"steps on the {name} branch", float(np.count_nonzero(which == k)), 3.0, 0.0,
                                upper=False))
    rec.checks.append(Bound("largest distance of a step from its branch / peak force", worst / peak, 1e-9, 0.0))
    top = float(h.max())
    hh = np.linspace(0.0, top, 50)
    ax_loop.plot(hh * 1e6, K_LOADING * hh * 1e3, "-", lw=1, label="loading k_1 delta")
    ax_loop.plot(hh * 1e6, k2 * (hh - (1 - K_LOADING / k2) * top) * 1e3, "-", lw=1,
                 label="unloading k_2 (delta - delta_0)")
    ax_loop.plot(hh * 1e6, -kc * hh * 1e3, "-", lw=1, label="adhesive -k_c delta")
    ax_loop.plot(h * 1e6, f * 1e3, ".", ms=3, label="graindem, one step each")
    ax_loop.set_ylim(1.3 * float(f.min()) * 1e3, 1.1 * peak * 1e3)
    _label_panel(ax_loop, "overlap [um]", "normal force [mN]", legend_size=7)
    _finish_figure(fig, ax_e, out, rec, "k_2 / k_1", "restitution",
                   "T24: Luding's law, restitution and force-overlap loop (k_2 = 4 k_1, k_c = k_1 / 2)")
    rec.notes = ("Luding (2008), Granular Matter 10:235: loading along k_1, unloading and reloading along k_2 from "
                 "the plastic overlap delta_0 = (1 - k_1/k_2) delta_max kept in the contact's history, and the "
                 "adhesive branch -k_c delta. Without damping or adhesion a head-on impact loads along k_1 to "
                 "v0 sqrt(m/k_1) and unloads along k_2, so e = sqrt(k_1/k_2). Two spheres of 1 mm at 0.1 m/s, "
                 "dt = t_c/50, first touch 5.3 steps in; the loop's points are each step's elastic force at t_n. The "
                 "adhesive impact sticks: after the adhesive branch the contact oscillates about its rest overlap, "
                 "reloading along k_2 from each new delta_max.")
    return rec
