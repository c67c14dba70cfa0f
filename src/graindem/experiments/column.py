"""The collapse of a 2D granular column (``examples/column_collapse``): runout against the experiments.

A column of discs (d = 1 mm +-20 %, 2500 kg/m^3, linear law, e = 0.5, mu = 0.5 between discs and with the
floor) settles between two walls; then the right-hand wall is taken away (a second simulation from the
settled state without it: the gate is lifted in no time) and the column collapses and spreads along the
floor. The runout L_f is the far end of the connected deposit; with the column's initial width L0 and
height H0 (aspect ratio a = H0/L0) the normalised runout is (L_f - L0)/L0.

Experiments on quasi-2D columns (Lube, Huppert, Sparks and Freundt 2005, Phys. Rev. E 72:041301,
doi:10.1103/PhysRevE.72.041301) give (L_f - L0)/L0 = 1.2 a for a < 1.8 and 1.9 a^(2/3) for a > 2.8, for
several materials whose data scatter about these fits by about 20 %; Lajeunesse, Monnier and Homsy (2005,
Phys. Fluids 17:103302) report the same linear law at small a. The collapse is chaotic, so :func:`study` runs
each case from SEEDS random fills and gives the mean and spread of the runout over them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..contact import ContactModel, contact_model
from ..generate import random_fill
from ..io import save_figure
from ..particles import Particles
from ..simulation import Simulation
from ..walls import Walls
from .seeds import Spread, run_seeds

DIAMETER = 1.0e-3
DENSITY = 2500.0
GRAVITY = (0.0, -9.81, 0.0)
SEEDS = 4
"""Seeds of the random fill (1, 2, ...) of each case of the study."""


def contact(mu_roll: float = 0.0) -> ContactModel:
    """The contact law of discs and floor: linear, e = 0.5, k_t = 2/7 k_n, mu = 0.5, rolling resistance mu_r."""
    return contact_model("linear", k_n=50.0, restitution=0.5, k_t=50.0 * 2.0 / 7.0, mu=0.5, mu_roll=mu_roll)


def lube(aspect: float) -> float:
    """Lube et al. (2005): (L_f - L0)/L0 against a (between the two regimes, the larger of the two)."""
    return 1.2 * aspect if aspect < 1.8 else (1.9 * aspect ** (2.0 / 3.0) if aspect > 2.8 else
                                              max(1.2 * aspect, 1.9 * aspect ** (2.0 / 3.0)))


def settled_column(width: float, height: float, seed: int = 1, mu_roll: float = 0.0) -> Particles:
    """Discs filled at random into [0, width] x [0, 1.4 height] and settled between two walls."""
    rng = np.random.default_rng(seed)
    area = 0.55 * width * 1.4 * height
    diameters: list[float] = []
    while sum(math.pi / 4 * d**2 for d in diameters) < area:
        diameters.append(rng.uniform(0.8, 1.2) * DIAMETER)
    centres, radii = random_fill([0.0, 0.0, 0.0], [width, 1.4 * height, 0.0], np.array(diameters), 2, seed,
                                 partial=True)
    particles = Particles.create(centres, radii, density=DENSITY)
    walls = Walls.create([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [width, 0.0, 0.0]], [[0, 1, 0], [1, 0, 0], [-1, 0, 0]])
    sim = Simulation(particles, walls, contact(mu_roll), gravity=GRAVITY, dimension=2, skin=0.2 * DIAMETER)
    for _ in range(100):
        sim.run(2000)
        if sim.particles.kinetic_energy() < 1e-9 * sim.particles.mass.sum() * 9.81 * height:
            break
    out = sim.particles.copy()
    out.velocity[:] = 0.0
    out.omega[:] = 0.0
    return out


def runout(particles: Particles) -> float:
    """The far end [m] of the connected deposit: discs sorted along x until a gap of more than a diameter."""
    x = np.sort(particles.position[:, 0] + particles.radius)
    gaps = np.flatnonzero(np.diff(x) > DIAMETER)
    return float(x[gaps[0]] if gaps.size else x[-1])


def collapse(aspect: float, width: float = 20 * DIAMETER, seed: int = 1, mu_roll: float = 0.0) -> dict:
    """Settle a column of aspect ratio about ``aspect``, release it, and return its runout."""
    column = settled_column(width, aspect * width, seed, mu_roll)
    height = float(np.max(column.position[:, 1] + column.radius))
    walls = Walls.create([[0, 0, 0], [0, 0, 0]], [[0, 1, 0], [1, 0, 0]])
    sim = Simulation(column.copy(), walls, contact(mu_roll), gravity=GRAVITY, dimension=2, skin=0.2 * DIAMETER)
    scale = sim.particles.mass.sum() * 9.81 * height
    for _ in range(200):
        sim.run(2000)
        if sim.particles.kinetic_energy() < 1e-6 * scale:  # at rest: the deposit no longer changes
            break
    a = height / width
    measured = (runout(sim.particles) - width) / width
    return {"aspect": a, "runout": measured, "lube": lube(a), "ratio": measured / lube(a),
            "particles": len(column), "simulated_s": sim.time, "initial": column, "final": sim.particles}


ROLLING = 0.2
"""Rolling resistance of the example's discs: free discs roll on without end, natural grains do not."""
CASES = ((1.0, 0.0), (0.5, ROLLING), (1.0, ROLLING), (2.0, ROLLING))
"""(aspect ratio, mu_r) of the example's collapses."""


def study(cases=CASES, seeds: int = SEEDS, workers: int | None = None, width: float = 20 * DIAMETER) -> list[dict]:
    """Each (aspect ratio, mu_r) of ``cases`` collapsed from seeds 1 to ``seeds`` (in ``workers`` processes), the
    columns ``width`` [m] wide; per case the mean and spread over the seeds
    (:class:`~graindem.experiments.seeds.Spread`) of the aspect ratio, the runout and its ratio to Lube et al.'s
    fit."""
    runs = run_seeds(collapse, [{"aspect": a, "mu_roll": m, "seed": k, "width": width} for a, m in cases
                                for k in range(1, seeds + 1)], workers)
    rows = []
    for k, (a, mu_roll) in enumerate(cases):
        mine = runs[k * seeds:(k + 1) * seeds]
        rows.append({"case_aspect": a, "mu_roll": mu_roll,
                     **{q: Spread.of(r[q] for r in mine).as_dict() for q in ("aspect", "runout", "ratio")},
                     "runs": mine})
    return rows


def main(argv: list[str] | None = None) -> int:
    """``python -m graindem.experiments.column OUT``: the collapses of :data:`CASES`, figures and numbers."""
    import json
    import sys

    from ..plot import plot_snapshot

    out = Path((argv if argv is not None else sys.argv[1:])[0])
    out.mkdir(parents=True, exist_ok=True)
    rows = study()
    plot_runout(rows, out / "runout.png")
    for row in rows:
        first = row["runs"][0]
        tag = f"a{row['case_aspect']:g}_mur{row['mu_roll']:g}"
        plot_snapshot(first["final"].position, first["final"].radius, first["initial"].position[:, 1] * 1e3,
                      out / f"deposit_{tag}.png", title=f"deposit, a = {first['aspect']:.2f}, "
                      f"mu_r = {row['mu_roll']:g} (seed 1)", colour_label="initial height [mm]")
        print(f"a = {row['case_aspect']:g}, mu_r = {row['mu_roll']:g}: runout {Spread.of(row['runout']['values']):.3g}"
              f", ratio to Lube et al. {Spread.of(row['ratio']['values']):.3g}")
    numbers = [{k: v for k, v in row.items() if k != "runs"} for row in rows]
    (out / "column.json").write_text(json.dumps(numbers, indent=1))
    return 0


def plot_runout(rows: list[dict], path: Path) -> None:
    """The runout of each seed and its mean +- std over seeds against the aspect ratio, with Lube et al.'s fit."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    a = np.linspace(0.3, 3.5, 200)
    fit = np.array([lube(x) for x in a])
    ax.plot(a, fit, "k-", label="Lube et al. 2005")
    ax.fill_between(a, 0.8 * fit, 1.2 * fit, color="0.85", label="their scatter, +-20 %")
    for mu_roll, marker in ((0.0, "s"), (ROLLING, "o")):
        chosen = [r for r in rows if r["mu_roll"] == mu_roll]
        for r in chosen:
            ax.plot(r["aspect"]["values"], r["runout"]["values"], ".", color="0.5")
        ax.errorbar([r["aspect"]["mean"] for r in chosen], [r["runout"]["mean"] for r in chosen],
                    yerr=[r["runout"]["std"] for r in chosen], fmt=marker, mfc="none", capsize=3,
                    label=f"graindem, mu_r = {mu_roll:g}: mean +- std over seeds")
    ax.set_xlabel("aspect ratio a = H0/L0 [-]")
    ax.set_ylabel("normalised runout (L_f - L0)/L0 [-]")
    ax.set_title("collapse of a 2D column of discs (mu = 0.5)", fontsize=10)
    ax.legend(fontsize=8)
    save_figure(fig, path)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
