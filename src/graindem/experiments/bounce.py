"""Balls bouncing on a plane: a benchmark whose answer depends on every single collision.

1,000 spheres dropped from different heights onto the plane z = 0 under gravity, far enough apart never to
touch each other, bounce k = 10 times. Their apex heights after each bounce follow from the exact solution of
the linear spring-dashpot contact under gravity (:func:`rebound_speed`) and of the free flights between, so
the error of a code after k bounces is the accumulated error of k collisions, each from a different
first-touch offset within a step. graindem and LAMMPS (``decks/bounce.lammps``: gran/hooke, wall/gran
hooke, nve/sphere, gravity) run the same balls from the same state at a series of steps per contact, and
the error is set against the wall time of the time-step loop.

The contact is soft on purpose (t_c = 5 ms, overlaps up to a few per cent of the radius), so that a flight
lasts tens of contact times rather than thousands and the finest runs stay affordable; the errors depend
on the steps per contact alone, so the comparison holds for stiff balls with the same N. At the small
heights of the last bounces the static overlap g / omega_0^2 is a few per cent of the largest overlap, so
gravity changes the restitution, and the exact solution includes it.

What a code measured: each ball's energy per unit mass E = g (z - R) + v_z^2 / 2 [m^2/s^2] in the free
flights (exact under velocity Verlet with constant gravity, in both codes), from samples of z and v_z every
10 ms of simulated time (:data:`SAMPLE_EVERY`); the apex height after bounce k is H_k = E_k / g [m] and the
time of that apex t_s + v_z / g [s] from the first free sample of its flight.
"""

from __future__ import annotations

import dataclasses
import math
import re
import statistics
import tempfile
import time
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from .. import analytic
from ..contact import contact_model
from ..io import write_lammps_data
from ..particles import Particles
from ..simulation import Simulation
from ..walls import Walls
from .convergence import target_crossing
from .lammps import run_deck

__all__ = ["BounceCase", "benchmark", "errors", "exact_apexes", "fixed_cost", "interpolated_time", "measure_apexes",
           "plot", "rebound_speed", "run_graindem", "run_lammps"]

GRAVITY = 9.81  # [m/s^2]


def rebound_speed(v: float, k_n: float, gamma_n: float, mass: float, g: float = GRAVITY) -> tuple[float, float]:
    """(rebound speed [m/s], contact time [s]) of a sphere of ``mass`` [kg] hitting a plane at speed ``v``
    [m/s] under gravity g [m/s^2], with the linear law F = k_n h + gamma_n m hdot and tension allowed (the
    contact ends where h returns to 0, as in graindem without no_tension and in LAMMPS's gran/hooke).

    With h the overlap: h'' + gamma_n h' + omega_0^2 h = g, h(0) = 0, h'(0) = v, omega_0^2 = k_n / m. So
    h = h_s + exp(-beta t) (A cos omega_d t + B sin omega_d t), h_s = g / omega_0^2, beta = gamma_n / 2,
    omega_d = sqrt(omega_0^2 - beta^2), A = -h_s, B = (v + beta A) / omega_d; the contact ends at the first
    root of h after the start (found by bisection to round-off), and the rebound speed is -h' there."""
    w0 = math.sqrt(k_n / mass)
    beta = 0.5 * gamma_n
    if beta >= w0:
        raise ValueError("over-damped contact: no rebound")
    wd = math.sqrt(w0 * w0 - beta * beta)
    hs = g / (w0 * w0)
    a, b = -hs, (v - beta * hs) / wd

    def h(t: float) -> float:
        return hs + math.exp(-beta * t) * (a * math.cos(wd * t) + b * math.sin(wd * t))

    def hdot(t: float) -> float:
        c, s = math.cos(wd * t), math.sin(wd * t)
        return math.exp(-beta * t) * ((b * wd - beta * a) * c - (a * wd + beta * b) * s)

    # h > 0 from just after the start until the end, which lies within one period of omega_d: the first sign
    # change on a grid of that period brackets it
    ts = np.linspace(0.0, 2.0 * math.pi / wd, 201)[1:]
    hs_t = hs + np.exp(-beta * ts) * (a * np.cos(wd * ts) + b * np.sin(wd * ts))
    k = int(np.flatnonzero(hs_t <= 0.0)[0])
    end = brentq(h, ts[k - 1], ts[k], xtol=1e-16, rtol=1e-15, maxiter=200)
    return -hdot(end), end


@dataclass(frozen=True)
class BounceCase:
    """The balls: ``n`` spheres of radius ``radius`` [m] and density ``density`` [kg/m^3] on a square grid of
    spacing 3 radii, dropped from rest with their lowest point at heights drawn uniformly in ``heights`` [m]
    (seeded), onto the plane z = 0; linear law with contact time ``contact_time`` [s] and restitution
    ``restitution`` (both of a collision without gravity), frictionless."""

    n: int = 1000
    radius: float = 0.01
    density: float = 2500.0
    heights: tuple[float, float] = (0.02, 0.05)
    contact_time: float = 5e-3
    restitution: float = 0.9
    bounces: int = 10
    seed: int = 1

    @property
    def mass(self) -> float:
        return self.density * 4.0 / 3.0 * math.pi * self.radius**3

    @property
    def stiffness(self) -> tuple[float, float]:
        """(k_n [N/m], gamma_n [1/s]) of the wall contact (m_eff = m): c_n = gamma_n m = 2 zeta sqrt(k_n m)."""
        k_n, zeta = analytic.stiffness_and_damping_from_contact_time(self.contact_time, self.restitution, self.mass)
        return k_n, 2.0 * zeta * math.sqrt(k_n / self.mass)

    def drop_heights(self) -> np.ndarray:
        return np.random.default_rng(self.seed).uniform(*self.heights, self.n)

    def particles(self) -> Particles:
        side = math.ceil(math.sqrt(self.n))
        k = np.arange(self.n)
        spacing = 3.0 * self.radius
        position = np.column_stack([(k % side + 0.5) * spacing, (k // side + 0.5) * spacing,
                                    self.radius + self.drop_heights()])
        return Particles.create(position, self.radius, density=self.density)

    @property
    def side(self) -> float:
        """The width of the grid [m]."""
        return math.ceil(math.sqrt(self.n)) * 3.0 * self.radius

    def duration(self) -> float:
        """Until the last ball's apex after the last bounce, and 10 ms more [s]."""
        return float(exact_apexes(self)[1][:, -1].max()) + 0.01


@cache
def exact_apexes(case: BounceCase) -> tuple[np.ndarray, np.ndarray]:
    """(heights [m], times [s]) of each ball's apex after bounces 1 ... k, each (n, k), exact."""
    k_n, gamma_n = case.stiffness
    g = GRAVITY
    heights = np.empty((case.n, case.bounces))
    times = np.empty((case.n, case.bounces))
    for i, h0 in enumerate(case.drop_heights()):
        v = math.sqrt(2.0 * g * h0)
        t = v / g  # the fall
        for b in range(case.bounces):
            v, t_c = rebound_speed(v, k_n, gamma_n, case.mass, g)
            t += t_c + v / g
            heights[i, b] = 0.5 * v * v / g
            times[i, b] = t
            t += v / g
    return heights, times


def measure_apexes(case: BounceCase, t: np.ndarray, z: np.ndarray, vz: np.ndarray, dt: float
                   ) -> tuple[np.ndarray, np.ndarray]:
    """(heights [m], times [s]) of each ball's apex after bounces 1 ... k from samples at times t (T,) of the
    centre heights z and vertical velocities vz (T, n) (module docstring). A sample is free when the ball is
    clear of the plane by more than a step's travel; its energy E is constant in a flight, to round-off, and
    falls by a fifth or so at each bounce, so a new flight begins at each free sample whose E differs from the
    last free one's by more than 1e-6 (however many samples, if any, fell in the contact)."""
    g = GRAVITY
    clear = z - case.radius > 2.0 * np.abs(vz) * dt + g * dt * dt
    energy = g * (z - case.radius) + 0.5 * vz * vz
    heights = np.full((case.n, case.bounces), np.nan)
    times = np.full((case.n, case.bounces), np.nan)
    for i in range(case.n):
        free = np.flatnonzero(clear[:, i])
        e = energy[free, i]
        flight = np.concatenate([[0], np.cumsum(np.abs(np.diff(e)) > 1e-6 * e[:-1])])
        for b in range(case.bounces):
            s = free[flight == b + 1]
            if s.size:
                heights[i, b] = energy[s[0], i] / g
                times[i, b] = t[s[0]] + vz[s[0], i] / g
    return heights, times


SAMPLE_EVERY = 0.01
"""Seconds between samples of the balls' heights and velocities: a few in every flight (the shortest, after
the last bounce from the lowest drop, lasts 40 ms), few enough that writing them costs neither code much."""


def _every(dt: float) -> int:
    """Steps between samples."""
    return max(1, round(SAMPLE_EVERY / dt))


def run_graindem(case: BounceCase, steps_per_contact: float, *, correct_contact_timing: bool = True) -> dict:
    """One graindem run at dt = t_c / ``steps_per_contact``: the apexes and the wall time of the step loop
    (the kernels loaded and the initial forces computed before the clock starts)."""
    k_n, gamma_n = case.stiffness
    contact = contact_model("linear", k_n=k_n, gamma_n=gamma_n, mu=0.0)
    dt = case.contact_time / steps_per_contact
    walls = Walls.create([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]])
    sim = Simulation(case.particles(), walls, contact, dt=dt, gravity=(0.0, 0.0, -GRAVITY), energy_ledger=False,
                     correct_contact_timing=correct_contact_timing, skin=case.radius)
    every = _every(dt)
    chunks = math.ceil(case.duration() / (every * dt))
    t, z, vz = [], [], []

    def sample() -> None:
        # in the order of the ids: the simulation renumbers its particles now and then
        by_id = np.argsort(sim.particles.ids, kind="stable")
        t.append(sim.time)
        z.append(sim.particles.position[by_id, 2])
        vz.append(sim.particles.velocity[by_id, 2])

    sample()
    start = time.perf_counter()
    for _ in range(chunks):
        sim.run(every)
        sample()
    loop = time.perf_counter() - start
    heights, times = measure_apexes(case, np.array(t), np.array(z), np.array(vz), dt)
    return {"code": "graindem", "N": steps_per_contact, "dt": dt, "steps": sim.step_count, "loop_seconds": loop,
            "heights": heights, "times": times}


def run_lammps(case: BounceCase, steps_per_contact: float, lmp: str, workdir: Path) -> dict:
    """One LAMMPS run of the case at dt = t_c / ``steps_per_contact`` (``decks/bounce.lammps``), sampled by a
    dump at the same interval as graindem; the wall time is LAMMPS's "Loop time" (its step loop, dump
    included as graindem's sampling is)."""
    k_n, gamma_n = case.stiffness
    dt = case.contact_time / steps_per_contact
    every = _every(dt)
    steps = math.ceil(case.duration() / (every * dt)) * every
    write_lammps_data(workdir / "lammps.data", case.particles(), (0.0, 0.0, -case.radius),
                      (case.side, case.side, case.radius + case.heights[1] + 2.0 * case.radius),
                      title=f"graindem bounce case N={case.n}")
    log = run_deck(lmp, "bounce.lammps", workdir, {"case": str(workdir), "kn": k_n, "gn": gamma_n, "g": GRAVITY,
                                                   "dt": dt, "steps": steps, "every": every,
                                                   "skin": case.radius})
    found = re.search(r"Loop time of ([0-9.eE+-]+)", log)
    if found is None:
        raise RuntimeError(f"LAMMPS ran but its log has no loop time: {log[-2000:]}")
    loop = float(found.group(1))
    t, z, vz = _read_dump(workdir / "bounce.dump", case.n, dt)
    heights, times = measure_apexes(case, t, z, vz, dt)
    return {"code": "lammps", "N": steps_per_contact, "dt": dt, "steps": steps, "loop_seconds": loop,
            "heights": heights, "times": times}


def _read_dump(path: Path, n: int, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times [s], z [m] and v_z [m/s] (T, n) in the order of the atom ids from a dump of "id z vz" rows."""
    lines = path.read_text().splitlines()
    frame = n + 9
    frames = len(lines) // frame
    t = np.array([int(lines[f * frame + 1]) * dt for f in range(frames)])
    rows = np.array([lines[f * frame + 9 + k].split() for f in range(frames) for k in range(n)], dtype=np.float64)
    rows = rows.reshape(frames, n, 3)
    order = np.argsort(rows[:, :, 0], axis=1, kind="stable")
    rows = np.take_along_axis(rows, order[:, :, None], axis=1)
    return t, rows[:, :, 1], rows[:, :, 2]


def errors(case: BounceCase, run: dict) -> dict:
    """A run's relative errors after the last bounce: worst and root-mean-square over the balls, in apex height
    and in apex time (the time from the release)."""
    heights, times = exact_apexes(case)
    eh = run["heights"][:, -1] / heights[:, -1] - 1.0
    et = run["times"][:, -1] / times[:, -1] - 1.0
    return {"height_worst": float(np.nanmax(np.abs(eh))) if np.isfinite(eh).all() else math.inf,
            "height_rms": float(np.sqrt(np.mean(eh**2))),
            "time_worst": float(np.nanmax(np.abs(et))) if np.isfinite(et).all() else math.inf}


def interpolated_time(runs: list[dict], target: float, key: str = "height_worst") -> float:
    """Wall time [s] from which a code's error ``key`` stays at most ``target``, the runs in the order of their
    N (:func:`graindem.experiments.convergence.target_crossing`)."""
    runs = sorted(runs, key=lambda r: r["N"])
    return target_crossing([r["loop_seconds"] for r in runs], [r[key] for r in runs], target)


def fixed_cost(lmp: str | None, steps: int = 20000) -> dict:
    """Wall time per step [s] of each code's step loop on one ball (what a step costs beyond its particles):
    a ball bouncing at dt = t_c / 50, ``steps`` steps."""
    case = BounceCase(n=1, heights=(0.03, 0.03), bounces=1)
    dt = case.contact_time / 50.0
    n = steps / (case.duration() / dt)
    out = {"graindem": run_graindem(case, 50.0 * n)["loop_seconds"] / steps}
    if lmp is not None:
        with tempfile.TemporaryDirectory() as tmp:
            out["lammps"] = run_lammps(case, 50.0 * n, lmp, Path(tmp))["loop_seconds"] / steps
    return out


GRAINDEM_NS = (10, 14, 20, 28, 40, 57, 80)
"""Steps per contact of graindem's runs in ``graindem bench --case bounce``."""
FIRST_ORDER_NS = (50, 200)
"""... of graindem's runs in the peers' first-order scheme (the same errors as LAMMPS's: a cross-check)."""
LAMMPS_NS = (50, 100, 200, 400, 800, 1600, 3200)
"""... of LAMMPS's runs."""


def benchmark(case: BounceCase, graindem_ns=GRAINDEM_NS, lammps_ns=LAMMPS_NS, repeats: int = 3,
              lmp: str | None = None, first_order_ns=FIRST_ORDER_NS, targets=(1e-2, 1e-3)) -> dict:
    """The bouncing balls in graindem (at ``graindem_ns`` steps per contact; with ``first_order_ns``, also in
    its first-order mode, the peers' scheme) and in LAMMPS (``lammps_ns``), ``repeats`` times each, the codes
    alternating at each N; per run the errors after the last bounce (:func:`errors`) and the median wall time of
    the step loop over the repeats. Then the wall time each code needs for each target error in the worst
    ball's height, and their ratio LAMMPS / graindem."""
    series: dict[str, list[dict]] = {"graindem": [], "graindem first-order": [], "lammps": []}
    plan = [("graindem", n) for n in graindem_ns] + [("graindem first-order", n) for n in first_order_ns]
    plan += [("lammps", n) for n in lammps_ns] if lmp is not None else []
    walls: dict[tuple[str, float], list[float]] = {}
    results: dict[tuple[str, float], dict] = {}
    for _ in range(repeats):
        for code, n in plan:
            if code == "lammps" and lmp is not None:  # planned only with lmp
                with tempfile.TemporaryDirectory() as tmp:
                    run = run_lammps(case, n, lmp, Path(tmp))
            else:
                run = run_graindem(case, n, correct_contact_timing=code == "graindem")
            walls.setdefault((code, n), []).append(run["loop_seconds"])
            results[code, n] = run
    for (code, n), run in results.items():
        series[code].append({"N": n, "dt": run["dt"], "steps": run["steps"],
                             "loop_seconds": statistics.median(walls[code, n]), "loop_seconds_all": walls[code, n],
                             **errors(case, run)})
    needed = {code: {f"{t:g}": interpolated_time(runs, t) for t in targets} for code, runs in series.items() if runs}
    ratio = ({f"{t:g}": needed["lammps"][f"{t:g}"] / needed["graindem"][f"{t:g}"] for t in targets}
             if "lammps" in needed else {})
    return {"case": dataclasses.asdict(case), "duration_s": case.duration(), "repeats": repeats, "series": series,
            "wall_time_for_error": needed, "lammps_over_graindem": ratio, "fixed_cost_per_step_s": fixed_cost(lmp)}


def plot(record: dict, path: Path) -> None:
    """Worst and rms error in the apex height after the last bounce against wall time, one curve per code."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import save_figure

    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    for (code, runs), colour in zip(record["series"].items(), ("C0", "C2", "C1"), strict=True):
        if not runs:
            continue
        t = [r["loop_seconds"] for r in runs]
        ax.loglog(t, [r["height_worst"] for r in runs], "o-", color=colour, label=f"{code}: worst ball")
        ax.loglog(t, [r["height_rms"] for r in runs], "s:", color=colour, mfc="none", label=f"{code}: rms")
        for r in runs:
            ax.annotate(f"{r['N']:g}", (r["loop_seconds"], r["height_worst"]), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
    ax.axhline(1e-3, color="k", lw=0.6, ls="--")
    c = record["case"]
    ax.set_xlabel("wall time of the step loop [s]")
    ax.set_ylabel(f"relative error of the apex height after bounce {c['bounces']}")
    ax.set_title(f"{c['n']} balls bouncing on a plane, e = {c['restitution']:g} (labels: steps per contact)",
                 fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    save_figure(fig, path)
    plt.close(fig)


def format_record(record: dict) -> str:
    """A human-readable summary of :func:`benchmark`'s record."""
    c = record["case"]
    lines = [f"bouncing balls: {c['n']} balls, e = {c['restitution']:g}, t_c = {c['contact_time']:g} s, "
             f"{c['bounces']} bounces, {record['duration_s']:.3f} s simulated; median of {record['repeats']} "
             "(error: relative, of the apex height after the last bounce, worst ball / rms)"]
    for code, runs in record["series"].items():
        for r in runs:
            lines.append(f"  {code:22s} N = {r['N']:6g}  {r['steps']:8d} steps  {r['loop_seconds']:8.3f} s  "
                         f"error {r['height_worst']:.3e} / {r['height_rms']:.3e}")
    for target, ratio in record["lammps_over_graindem"].items():
        times = ", ".join(f"{code} {v[target]:.3g} s" for code, v in record["wall_time_for_error"].items())
        lines.append(f"  error {target}: {times}; LAMMPS / graindem = {ratio:.3g}")
    cost = record["fixed_cost_per_step_s"]
    lines.append("  fixed cost per step (one ball): " + ", ".join(f"{k} {1e6 * v:.2f} us" for k, v in cost.items()))
    return "\n".join(lines)
