"""The energy ledger (T11): a box of frictional spheres settling, under the linear law and Hertz-Mindlin; the
total of kinetic, rotational, elastic, potential and dissipated energy stays constant.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...io import save_figure
from ...scenario import parse_scenario
from .checks import Bound, Record
from .plots import plt
from .scenarios import RIGID, _hertz, _scenario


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
    walls: list[dict] = [{"point": p, "normal": n} for p, n in (([0, 0, 0], [0, 0, 1]), ([0, 0, 0], [1, 0, 0]),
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
