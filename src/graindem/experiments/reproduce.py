"""Reproduction of the seed paper: "Damping Force Effect with Respect to Time and Displacement of Two
Identical Spheres using Discrete Element Method" (Oleena S H), section VI.

Two identical spheres (d = 5 mm) collide head-on under the linear spring-dashpot law, k_n = 3e5 N/m:
set-up A, both at 1 m/s towards each other; set-up B, one at 1 m/s into one at rest. For each particle the
elastic and damping normal forces are plotted against its displacement (the paper's Figs. 2-3) and against
time (Figs. 4-5), simulation against the closed form, once with the paper's mass of 10 kg (unphysical:
the spheres pass through each other) and once with glass (2500 kg/m^3). The paper's conclusion 3 (the
effect of the time step) becomes a convergence study of restitution, contact time and peak damping force
for each integrator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

from ..contact import contact_model  # noqa: E402
from ..errors import UnphysicalContactError  # noqa: E402
from ..io import atomic_write_json, atomic_write_text, save_figure  # noqa: E402
from .collision import Collision, CollisionResult  # noqa: E402

DIAMETER = 0.005  # [m], the paper
RADIUS = 0.5 * DIAMETER
PAPER_MASS = 10.0  # [kg], the paper: a density of 1.5e8 kg/m^3 for this diameter
K_N = 3.0e5  # [N/m], the paper's "3 x 10^5 units"
SPEED = 1.0  # [m/s]
GLASS_DENSITY = 2500.0  # [kg/m^3], the physically consistent set
DEFAULT_RESTITUTION = 0.9  # the paper states no damping; an explicit, documented choice
STEPS_PER_CONTACT = 50  # dt = t_c / 50, as dt = "auto"
GAP = 0.1 * RADIUS  # initial surface gap [m] (the paper's 5 m, 5 cm, 10 cm and 10 m are inconsistent)
SETUPS = {
    "A": ("two spheres at 1 m/s towards each other", (SPEED, -SPEED)),
    "B": ("one sphere at 1 m/s into one at rest", (SPEED, 0.0)),
}
STUDY_INTEGRATORS = {
    # label: (integrator, correct_contact_timing)
    "velocity Verlet (graindem)": ("velocity_verlet", True),
    "velocity Verlet, LAMMPS/LIGGGHTS/YADE scheme": ("velocity_verlet", False),
    "symplectic Euler": ("symplectic_euler", False),
    "explicit Euler": ("euler", False),
}


def glass_mass() -> float:
    """Mass of a 5 mm glass sphere [kg]."""
    return GLASS_DENSITY * math.pi / 6.0 * DIAMETER**3


@dataclass
class Case:
    """One set-up with one parameter set, simulated."""

    setup: str
    parameters: str  # "physical" or "paper"
    collision: Collision
    result: CollisionResult
    dt: float
    stop_message: str | None  # what the guard says without allow_unphysical


def _collision(mass: float, setup: str, restitution: float) -> Collision:
    contact = contact_model("linear", k_n=K_N, restitution=restitution)
    return Collision(contact, (RADIUS, RADIUS), (mass, mass), SETUPS[setup][1])


def _run_case(setup: str, parameters: str, restitution: float) -> Case:
    mass = glass_mass() if parameters == "physical" else PAPER_MASS
    collision = _collision(mass, setup, restitution)
    dt = collision.impact().contact_time / STEPS_PER_CONTACT
    stop_message = None
    try:
        collision.simulate(dt, GAP, dimension=2)
    except UnphysicalContactError as exc:
        stop_message = str(exc)
    result = collision.simulate(dt, GAP, dimension=2, allow_unphysical=stop_message is not None)
    return Case(setup, parameters, collision, result, dt, stop_message)


# ------------------------------------------------------------------------------------------------ figures
def _particle_forces(case: Case) -> dict[str, np.ndarray]:
    """x-components of the sampled point forces on each particle, and their displacements."""
    rec = case.result.recorder
    t = rec.time
    fel = np.zeros((len(t), 2))
    fd = np.zeros((len(t), 2))
    for k, c in enumerate(rec.contacts):
        for m in range(len(c["i"])):
            nx = c["normal"][m, 0]
            fel[k, 0] += c["fn_elastic"][m] * nx
            fd[k, 0] += c["fn_damping"][m] * nx
    fel[:, 1] = -fel[:, 0]
    fd[:, 1] = -fd[:, 0]
    disp = rec.position[:, :, 0] - rec.position[0, :, 0]
    return {"t": t, "elastic": fel, "damping": fd, "displacement": disp}


def _theory(case: Case, t: np.ndarray) -> dict[str, np.ndarray]:
    """The closed form at times t: forces on each particle (x) and displacements."""
    col = case.collision
    impact = col.impact()
    tau = t - GAP / col.approach_speed
    h = impact.overlap(tau)
    el = impact.elastic_force(tau)
    dp = impact.damping_force(tau)
    v_cm = 0.5 * (col.velocity[0] + col.velocity[1])
    # equal masses: each centre moves half the change of the centre distance r = 2R - h about the centre
    # of mass, r(0) = 2R + gap
    half_change = 0.5 * ((2 * RADIUS - h) - (2 * RADIUS + GAP))
    disp = np.stack([v_cm * t - half_change, v_cm * t + half_change], axis=1)
    # particle 1 is on the left: the normal from 2 to 1 is -x
    return {"elastic": np.stack([-el, el], axis=1), "damping": np.stack([-dp, dp], axis=1),
            "displacement": disp}


def _plot_case(case: Case, out: Path) -> list[str]:
    sim = _particle_forces(case)
    acting = np.flatnonzero((sim["elastic"][:, 0] != 0.0) | (sim["damping"][:, 0] != 0.0))
    t0 = GAP / case.collision.approach_speed
    t_c = case.collision.impact().contact_time
    t_end = sim["t"][acting[-1]] if acting.size else t0 + t_c
    tt = np.linspace(t0, max(t0 + t_c, t_end), 600)
    th = _theory(case, tt)
    stride = max(1, acting.size // 45)
    marks = acting[::stride]
    title = f"set-up {case.setup} ({SETUPS[case.setup][0]}), {case.parameters} parameters"
    files = []
    for kind, xlabel in (("displacement", "displacement of the particle along x [mm]"), ("time", "time [ms]")):
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
        for p, ax in enumerate(axes):
            x_sim = sim["displacement"][marks, p] * 1e3 if kind == "displacement" else sim["t"][marks] * 1e3
            x_th = th["displacement"][:, p] * 1e3 if kind == "displacement" else tt * 1e3
            ax.plot(x_th, th["elastic"][:, p], "-", color="C0", label="elastic, theory")
            ax.plot(x_th, th["damping"][:, p], "-", color="C3", label="damping, theory")
            ax.plot(x_sim, sim["elastic"][marks, p], "o", mfc="none", color="C0", label="elastic, graindem")
            ax.plot(x_sim, sim["damping"][marks, p], "s", mfc="none", color="C3", label="damping, graindem")
            ax.set_xlabel(xlabel)
            ax.set_ylabel("normal force on the particle, x component [N]")
            ax.set_title(f"particle {p + 1}")
            ax.grid(alpha=0.3)
            ax.axhline(0.0, color="k", lw=0.5)
        axes[0].legend(fontsize=8)
        fig.suptitle(title, fontsize=10)
        name = f"forces_vs_{kind}_{case.setup}_{case.parameters}.png"
        save_figure(fig, out / name)
        plt.close(fig)
        files.append(name)
    return files


def _plot_pass_through(case: Case, out: Path) -> str:
    rec = case.result.recorder
    fig, ax = plt.subplots(figsize=(6.5, 4), constrained_layout=True)
    ax.plot(rec.time * 1e3, rec.position[:, 0, 0] * 1e3, label="particle 1 centre")
    ax.plot(rec.time * 1e3, rec.position[:, 1, 0] * 1e3, label="particle 2 centre")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("x [mm]")
    ax.set_title(f"set-up {case.setup} with the paper's m = 10 kg: the centres cross", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend()
    name = f"pass_through_{case.setup}.png"
    save_figure(fig, out / name)
    plt.close(fig)
    return name


# ------------------------------------------------------------------------------------------ time-step study
def time_step_study(restitution: float, quick: bool) -> dict:
    """Relative errors of restitution, contact time and peak damping force against N = t_c/dt for each
    integrator, set-up A with glass; worst over offsets of first touch within a step."""
    collision = _collision(glass_mass(), "A", restitution)
    impact = collision.impact()
    exact = {"restitution": impact.restitution, "contact_time": impact.contact_time,
             "peak_damping_force": impact.peak_damping_force}
    ns = [10, 20, 50, 100, 200, 500, 1000] if quick else [10, 14, 20, 30, 50, 70, 100, 150, 200, 300, 500, 700,
                                                          1000]
    offsets = [0.0, 0.5] if quick else [0.0, 0.25, 0.5, 0.75]
    study: dict = {"N": ns, "offsets": offsets, "exact": exact, "integrators": {}}
    for label, (integrator, timing) in STUDY_INTEGRATORS.items():
        errors: dict[str, list[float]] = {q: [] for q in exact}
        for n in ns:
            dt = impact.contact_time / n
            worst = dict.fromkeys(exact, 0.0)
            for off in offsets:
                r = collision.simulate(dt, (5.0 + off) * collision.approach_speed * dt, integrator=integrator,
                                       correct_contact_timing=timing, dimension=2)
                measured = {"restitution": r.restitution, "contact_time": r.contact_time,
                            "peak_damping_force": r.peak_damping_force}
                for q in exact:
                    err = abs(measured[q] / exact[q] - 1.0)
                    worst[q] = max(worst[q], err if math.isfinite(err) else math.inf)
            for q in exact:
                errors[q].append(worst[q])
        study["integrators"][label] = {"errors": errors, "order": {q: fitted_order(ns, errors[q]) for q in exact}}
    return study


def fitted_order(ns: list[int], errors: list[float], n_min: int = 50) -> float:
    """Least-squares slope p of log(error) = c - p log(N) over N >= n_min."""
    pts = [(math.log(n), math.log(e)) for n, e in zip(ns, errors, strict=True) if n >= n_min and 0 < e < math.inf]
    if len(pts) < 2:
        return math.nan
    x, y = np.array(pts).T
    return float(-np.polyfit(x, y, 1)[0])


def _plot_study(study: dict, out: Path) -> str:
    titles = {"restitution": "restitution e", "contact_time": "contact time t_c",
              "peak_damping_force": "peak damping force"}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
    markers = "osd^"
    for ax, q in zip(axes, titles, strict=True):
        for (label, data), mk in zip(study["integrators"].items(), markers, strict=True):
            err = np.array(data["errors"][q])
            ok = err > 1e-13  # a sample that is exact to round-off has no place on a log axis
            ax.loglog(np.array(study["N"])[ok], err[ok], mk + "-", mfc="none",
                      label=f"{label} (order {data['order'][q]:.2f})")
        n = np.array(study["N"], dtype=float)
        ax.loglog(n, 1.0 / n, "k:", lw=0.8, label="slope 1")
        ax.loglog(n, 1.0 / n**2, "k--", lw=0.8, label="slope 2")
        ax.set_xlabel("steps per contact N = t_c / dt")
        ax.set_ylabel("relative error (worst over offsets)")
        ax.set_title(titles[q])
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    name = "time_step_study.png"
    save_figure(fig, out / name)
    plt.close(fig)
    return name


# ------------------------------------------------------------------------------------------------ report
def _rel(measured: float, expected: float) -> float:
    return measured / expected - 1.0 if expected else math.nan


def _case_rows(case: Case) -> list[tuple[str, float, float, str]]:
    imp = case.collision.impact()
    r = case.result
    return [
        ("restitution e [-]", r.restitution, imp.restitution, ""),
        ("contact time t_c [s]", r.contact_time, imp.contact_time, ""),
        ("maximum overlap [m]", r.max_overlap, imp.max_overlap, "sampled"),
        ("peak elastic force [N]", r.peak_elastic_force, imp.peak_elastic_force, "sampled"),
        ("peak damping force [N]", r.peak_damping_force, imp.peak_damping_force, "sampled; at first touch"),
    ]


def reproduce(out_dir: str | Path = "results", quick: bool = False,
              restitution: float = DEFAULT_RESTITUTION, progress: bool = False) -> Path:
    """Run the paper's experiments and write figures, ``results.json`` and ``report.md`` into out_dir;
    ``progress`` shows a bar over the stages on a terminal."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs = [(s, p) for p in ("physical", "paper") for s in SETUPS]
    with tqdm(total=len(runs) + 1, desc="reproduce", unit="stage", disable=None if progress else True) as bar:
        cases = []
        for setup, parameters in runs:
            bar.set_postfix_str(f"set-up {setup}, {parameters} parameters")
            cases.append(_run_case(setup, parameters, restitution))
            bar.update()
        bar.set_postfix_str("time-step study")
        study = time_step_study(restitution, quick)
        bar.update()
    figures = {(c.setup, c.parameters): _plot_case(c, out) for c in cases}
    pass_through = {c.setup: _plot_pass_through(c, out) for c in cases if c.parameters == "paper"}
    study_png = _plot_study(study, out)

    numbers = {
        "restitution_input": restitution,
        "cases": [
            {
                "setup": c.setup, "parameters": c.parameters, "dt": c.dt,
                "mass": c.collision.mass[0], "m_eff": c.collision.reduced_mass,
                "quantities": [{"name": n, "measured": m, "expected": e, "rel_error": _rel(m, e)}
                               for n, m, e, _ in _case_rows(c)],
                "guard": c.stop_message,
                "warnings": c.result.simulation.warnings,
            }
            for c in cases
        ],
        "time_step_study": study,
    }
    atomic_write_json(out / "results.json", numbers)
    report = out / "report.md"
    atomic_write_text(report, _report_text(cases, figures, pass_through, study, study_png, restitution))
    return report


def _report_text(cases, figures, pass_through, study, study_png, restitution) -> str:
    m_glass = glass_mass()
    paper_density = PAPER_MASS / (math.pi / 6.0 * DIAMETER**3)
    lines = [
        "# Reproduction of the seed paper: two identical spheres, linear spring-dashpot",
        "",
        "Generated by `graindem reproduce`. Paper: Oleena S H, *Damping Force Effect with Respect to Time and "
        "Displacement of Two Identical Spheres using Discrete Element Method*, section VI.",
        "",
        "## What the paper states, and what is unphysical in it",
        "",
        f"- d = {DIAMETER} m, m = {PAPER_MASS:g} kg, k_n = 3e5 (\"units\"; read here as N/m), 1 m/s. "
        f"A 5 mm sphere of 10 kg has a density of **{paper_density:.3g} kg/m^3**, about "
        f"{paper_density / 7850:.0f} times that of steel: no material is that dense.",
        f"- With that mass, omega0 = sqrt(k_n/m_eff) = {math.sqrt(K_N / (PAPER_MASS / 2)):.4g} rad/s and the "
        "maximum overlap is about v/omega0: "
        + ", ".join(
            f"set-up {c.setup}: {c.collision.impact().max_overlap:.4g} m = "
            f"{c.collision.impact().max_overlap / DIAMETER:.3g} d"
            for c in cases if c.parameters == "paper"
        )
        + ". An overlap larger than the diameter means that in set-up A the centres cross: the normal flips and "
        "the spheres pass through each other. LAMMPS, LIGGGHTS and YADE do this silently and report a negative "
        "restitution; graindem stops with a diagnosis (below) unless `allow_unphysical` is set, as it is for "
        "the paper-parameter figures here, which show the artefact.",
        "- The paper gives no damping coefficient. graindem makes it an explicit parameter: "
        f"**e = {restitution:g}** (`graindem reproduce` default), converted exactly to the dashpot of each "
        "contact.",
        "- The paper's initial positions are inconsistent (5 m, 5 cm, 10 cm and 10 m in different places, for "
        f"the same experiment). Only the gap before contact matters; here the surfaces start {GAP * 1e3:g} mm "
        "apart in every run.",
        "- Its figures are not in the text. What is reproduced is what the text describes: elastic and damping "
        "normal force against displacement (Figs. 2-3) and against time (Figs. 4-5), for each particle, in "
        "set-up A (both at 1 m/s) and B (one at rest).",
        f"- The physically consistent set used for the main figures keeps d and k_n and uses glass, "
        f"{GLASS_DENSITY:g} kg/m^3 (m = {m_glass:.4g} kg). Its maximum overlap is "
        f"{cases[0].collision.impact().max_overlap / RADIUS:.3g} R (A).",
        "- Its claim that \"the particle rebounds to the original position\" holds only for e = 1: with "
        "damping the rebound speed is e times the approach speed.",
        "",
        "All runs: 2D (centres in the plane z = 0), velocity Verlet with graindem's contact-timing treatment, "
        f"dt = t_c/{STEPS_PER_CONTACT} (the value `dt = \"auto\"` picks).",
        "",
        "## Measured against the closed form",
        "",
        "Restitution from the velocities after separation; contact time from interpolated zero crossings of "
        "the overlap computed from the positions; peaks from the force samples at whole steps (the damping "
        "force peaks at first touch, between two samples, so its sampled peak is low by O(dt)).",
        "",
        "| set-up | parameters | quantity | graindem | closed form | relative error |",
        "|---|---|---|---|---|---|",
    ]
    for c in cases:
        for name, m, e, note in _case_rows(c):
            tag = f" ({note})" if note else ""
            lines.append(f"| {c.setup} | {c.parameters} | {name}{tag} | {m:.6g} | {e:.6g} | {_rel(m, e):+.2e} |")
    lines += ["", "With the paper's parameters the closed form itself describes interpenetrating spheres; the "
              "rows are listed to show the artefact, not as a verification.", ""]
    lines += ["## Figures", ""]
    for c in cases:
        for f in figures[(c.setup, c.parameters)]:
            lines.append(f"![{f}]({f})")
        lines.append("")
    for f in pass_through.values():
        lines.append(f"![{f}]({f})")
    lines += ["", "## What the guard says with the paper's parameters", ""]
    for c in cases:
        if c.parameters == "paper":
            lines += [f"Set-up {c.setup}:", "", "> " + (c.stop_message or "no stop"), ""]
    lines += [
        "## Time-step study (the paper's conclusion 3)",
        "",
        f"Set-up A, glass, e = {restitution:g}; dt = t_c/N; each error is the worst over offsets "
        f"{study['offsets']} of first touch within a step; orders fitted over N >= 50.",
        "",
        f"![time-step study]({study_png})",
        "",
        "| integrator | order: restitution | order: contact time | order: peak damping force "
        "| error at N = 50: restitution | contact time |",
        "|---|---|---|---|---|---|",
    ]
    n50 = study["N"].index(50)
    for label, data in study["integrators"].items():
        o, err = data["order"], data["errors"]
        lines.append(
            f"| {label} | {o['restitution']:.2f} | {o['contact_time']:.2f} | {o['peak_damping_force']:.2f} | "
            f"{err['restitution'][n50]:.2e} | {err['contact_time'][n50]:.2e} |"
        )
    lines += [
        "",
        "The paper's conclusion 3 (\"the decrease in time step damping force also decreases\") concerns the "
        "peak damping force. That peak is the dashpot force at first touch, c_n v0, where the force jumps from "
        "zero; a sample at whole steps sees it only if the first step in contact still carries the approach "
        "velocity. The schemes that evaluate the dashpot with the velocity of before the contact (LAMMPS-style "
        "velocity Verlet, symplectic Euler) therefore sample it exactly at every dt; graindem's first sample in "
        "contact comes after up to one step of deceleration, so its sampled peak converges at first order. "
        "This is a property of sampling, not of the collision. The collision itself - restitution and contact "
        "time - converges at second order with graindem's treatment of first touch and separation inside a "
        "step, and only at first order with the scheme of LAMMPS, LIGGGHTS and YADE (the dashpot sees a "
        "half-step-old velocity and contacts switch on and off at whole steps). Symplectic Euler gives the "
        "same collision as that scheme: it is the same leapfrog, with the velocity stored half a step later.",
        "",
    ]
    return "\n".join(lines)
