"""Walls that move or end: a conveyor belt and a piston (T13), a turntable and a rotating drum (T16), and
finite plates, a table's edge, a disc and a rectangle (T18).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...io import save_figure
from .checks import Bound, Check, Record
from .plots import _finish_figure, plt
from .scenarios import _run, _scenario, _start_total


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
    plates: list[dict] = [{"kind": "disc", "point": [0, 0, 0], "normal": [0, 0, 1], "radius": 3 * r},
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
