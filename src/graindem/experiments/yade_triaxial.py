"""YADE as the peer code of the drained triaxial test (:mod:`graindem.experiments.triaxial`): the same sample, the
same particles and contact parameters, sheared by YADE's ``TriaxialStressController`` and by graindem's servo
walls (:class:`graindem.servo.StressBox`), read the same way (:func:`graindem.experiments.triaxial.angles`).

For each seed, graindem prepares ``Sample(particles=N, seed=s)`` (:func:`~graindem.experiments.triaxial.prepare`:
isotropic compaction to p0 without friction, re-equilibration with mu = 0.5); the prepared sample (centres,
radii, velocities, spins, the six walls' planes) goes to a file that ``decks/triaxial_yade.py`` reads. From that
state graindem shears (:func:`~graindem.experiments.triaxial.shear`); YADE rebuilds the spheres and six
frictionless walls, re-equilibrates at p0 on all three axes under its stress controller (until the three wall
stresses are within 1 % of p0 and YADE's unbalanced force is below 1 %, at least ``SETTLE_MIN`` steps), then the
z walls close at the same axial strain rate (``stressMask = 3``, ``goal3 = -rate``) while x and y hold p0, to the
same logarithmic axial strain. Both record every 500 steps; strains are logarithmic, compression positive, from
the start of the shear.

The contact law in YADE is ``ViscElMat`` + ``Ip2_ViscElMat_ViscElMat_ViscElPhys`` +
``Law2_ScGeom_ViscElPhys_Basic`` with kn, ks, cn, cs given per material. Ip2 combines two materials in series,
x = x1 x2 / (x1 + x2) for kn, ks, cn and cs alike (``contactParameterCalculation``, pkg/dem/ViscoelasticPM.cpp),
and takes the smaller friction angle; a contact's parameters are set once, when it forms. So:

* k_n: every material (spheres and walls) has kn = 2 k_n: every contact has k_n = 2e5 N/m, as in graindem.
* k_t: ks = 2 k_t = k_n: every contact has k_t = k_n / 2.
* normal dashpot: graindem's is c_n = 2 zeta sqrt(k_n m_ij), m_ij the reduced mass (m_i against a wall),
  zeta = -ln e / sqrt(pi^2 + ln^2 e) = 0.358 for e = 0.3 (the tension-allowed law,
  :class:`graindem.contact.damping.ViscousDamping`). YADE's explicit cn is one number per material, so each
  sphere has its own material with cn_i = 2 zeta sqrt(2 k_n m_i): the series of two is exactly graindem's for two
  equal masses and 4.3 % above it for the most unequal pair (mass ratio 1.2^3 / 0.8^3 = 3.4). The walls'
  material has cn_w = cn(m50) / (sqrt 2 - 1), exact for a sphere of the median mass against a wall and within
  +9 % / -8 % for the smallest and largest sphere.
* tangential dashpot: none in either (graindem's gamma_t = 0; YADE cs = 0).
* friction: frictionAngle = atan(0.5) for the spheres, 0 for the walls (frictionless walls in both).
* NewtonIntegrator damping = 0 (no numerical damping), no gravity, dt = graindem's ``sim.dt`` (t_c / 20).

What differs and could not be matched: YADE's ViscEl law clips the total normal force at zero (no attraction from
the dashpot while a contact opens); graindem's linear law lets it turn tensile just before separation. The
Coulomb limit is mu |F_n| of the total normal force in both, and only the spring gives way when it slides. The
tangential springs start at zero in YADE (the prepared state carries positions, velocities and spins, not the
contacts' history), which is why YADE re-equilibrates before it shears. The servo laws differ by design: YADE
moves a stress-controlled wall each step by (1 - stressDamping)(F - goal A)/K_wall + 0.8 times its last
displacement, capped at max_vel dt before the 0.8 memory (stressDamping = 0.25, YADE's default; K_wall the sum
of k_n of its contacts; max_vel set to graindem's cap, 2 rate, times half the mean side), and ramps the strain-
controlled walls to their speed with strainDamping = 0.99 (default); graindem's law is in :mod:`graindem.servo`.
Time integration: YADE's leapfrog, graindem's velocity Verlet.

YADE is Debian's ``apt-get install -y yade`` (``/usr/bin/yade``, Yade 2023.02a), run as
``yade -n -x -j1 decks/triaxial_yade.py SAMPLE.npz OUT.csv OUT.json`` (one thread).

    python -m graindem.experiments.yade_triaxial DIR [--particles N] [--seeds 1 2 3] [--strain 0.25]

writes, per seed, ``DIR/seed<s>/`` (the sample file, both codes' rows as CSV, YADE's log), and
``DIR/yade_triaxial.json`` and ``DIR/yade_triaxial.png`` (``--plot-only`` redraws the figure from DIR).

Measured (600 spheres, sigma3 = 100 kPa, 25 % axial strain, seeds 1-3; ``examples/triaxial/yade_triaxial.json``
and ``.png``), graindem / YADE per seed: peak 28.01 / 28.15, 26.17 / 26.32, 25.19 / 26.52 deg; mean over the
last quarter 17.74 / 17.23, 18.66 / 19.65, 19.73 / 19.10 deg; dilatancy at the peak 15.1 / 16.2, 13.2 / 9.7,
13.6 / 12.8 deg. Mean +- standard error: peak 26.5 +- 0.8 (graindem) and 27.0 +- 0.6 deg (YADE), late angle
18.7 +- 0.6 and 18.7 +- 0.7 deg, dilatancy 14.0 +- 0.6 and 12.9 +- 1.9 deg; the differences of the means
(0.5, -0.05, -1.1 deg) are below the seed-to-seed standard deviations (1.0-1.4, 1.0-1.3, 1.0-3.3 deg). YADE's
re-equilibration ran to its cap of 40,000 steps in all three (its unbalanced force stayed at 0.014, the wall
stresses within 2.5 % of p0). Wall clock of the shear (557,000 steps of 2.25e-7 s), one thread each, on a 2-core
machine that other jobs shared: graindem 195-231 s, YADE 315-329 s (plus 36-44 s re-equilibrating).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

from .. import analytic
from ..io import atomic_write_text
from .triaxial import Sample, angles, prepare, shear

__all__ = ["DECK", "find_yade", "write_sample", "run_yade", "yade_rows", "compare", "load_runs", "plot", "summarise"]

DECK = Path(__file__).resolve().parent / "decks" / "triaxial_yade.py"
"""The YADE script."""
EVERY = 500
"""Steps between two recorded rows, in both codes (the default of :func:`~graindem.experiments.triaxial.shear`)."""
SETTLE_MIN, SETTLE_MAX = 2000, 40000
"""The fewest and most steps of YADE's re-equilibration at p0 before the shear."""


def find_yade() -> str | None:
    """The YADE executable on PATH (``yade``, Debian's package), or None."""
    return shutil.which("yade")


def write_sample(path: str | Path, sim, servo, sample: Sample, axial_strain: float, every: int = EVERY) -> None:
    """The prepared sample of ``sim`` (a :class:`StressBox` with six walls) and the test's parameters as an .npz
    that ``decks/triaxial_yade.py`` reads (its header lists the keys)."""
    p = sim.particles
    walls = sim.walls.point[servo.walls]  # (3, 2, 3): per axis its lower and upper wall
    axes = np.arange(3)
    np.savez(path, position=p.position, velocity=p.velocity, omega=p.omega, radius=p.radius, mass=p.mass,
             lo=walls[axes, 0, axes], hi=walls[axes, 1, axes], k_n=sample.k_n, k_t=sample.k_t_ratio * sample.k_n,
             zeta_n=analytic.damping_ratio_from_restitution(sample.restitution, False), mu=sample.mu,
             density=sample.density, dt=sim.dt, p0=sample.p0, rate=sample.rate, strain=axial_strain,
             every=every, max_rate=2.0 * sample.rate, settle_min=SETTLE_MIN, settle_max=SETTLE_MAX)


def run_yade(workdir: str | Path, sample_path: str | Path, yade: str | None = None) -> dict:
    """Run the deck on ``sample_path`` in ``workdir``; returns ``rows`` (:func:`yade_rows`), YADE's own summary
    (``settle``, ``shear`` steps and wall clock, ...) and ``wall_clock_s`` of the subprocess. Raises RuntimeError
    when YADE is not installed or fails."""
    exe = yade or find_yade()
    if exe is None:
        raise RuntimeError("YADE is not on PATH: apt-get install -y yade")
    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    csv, summary = work / "yade.csv", work / "yade.json"
    env = dict(os.environ, OMP_NUM_THREADS="1", DISPLAY="")
    start = time.perf_counter()
    done = subprocess.run([exe, "-n", "-x", "-j1", str(DECK), str(Path(sample_path).resolve()), str(csv.resolve()),
                           str(summary.resolve())], capture_output=True, text=True, cwd=work, env=env)
    wall = time.perf_counter() - start
    (work / "yade.log").write_text(done.stdout + done.stderr)
    if done.returncode != 0 or not csv.exists():
        raise RuntimeError(f"YADE failed (exit {done.returncode}): {(done.stderr or done.stdout)[-2000:]}")
    return {**json.loads(summary.read_text()), "rows": yade_rows(csv), "wall_clock_s": wall}


def yade_rows(csv: str | Path) -> list[dict]:
    """YADE's rows in the reading of :func:`~graindem.experiments.triaxial.angles`: axial and volumetric strain,
    sigma_x, y, z, sigma_axial (z), sigma_lateral (the mean of x and y), q_over_p."""
    data = np.genfromtxt(csv, delimiter=",", names=True)
    names = data.dtype.names or ()
    rows = []
    for r in data:
        row = {k: float(r[k]) for k in names}
        row["sigma_axial"] = row["sigma_z"]
        row["sigma_lateral"] = 0.5 * (row["sigma_x"] + row["sigma_y"])
        rows.append(row)
    return rows


def _reading(rows: list[dict]) -> dict:
    a = angles(rows)
    return {k: a[k] for k in ("phi_peak", "phi_critical", "phi_critical_std", "psi_peak", "strain_at_peak")}


def compare(sample: Sample, axial_strain: float, workdir: str | Path) -> dict:
    """One seed: graindem prepares ``sample``, then graindem and YADE shear it (module docstring); the angles of
    each, their wall clock and rows."""
    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    sim, servo, prepared = prepare(sample)
    prepare_wall = time.perf_counter() - start
    write_sample(work / "sample.npz", sim, servo, sample, axial_strain)
    start = time.perf_counter()
    ours = shear(sim, servo, sample, axial_strain, every=EVERY)
    ours_wall = time.perf_counter() - start
    columns = ["axial_strain", "volumetric_strain", "sigma_x", "sigma_y", "sigma_z", "q_over_p", "porosity"]
    np.savetxt(work / "graindem.csv", np.array([[r[c] for c in columns] for r in ours]), delimiter=",",
               header=",".join(columns), comments="")
    peer = run_yade(work, work / "sample.npz")
    return {
        "seed": sample.seed, "particles": sample.particles, "dt": sim.dt,
        "prepared": {"porosity": prepared["porosity"], "coordination": prepared["coordination"],
                     "wall_clock_s": prepare_wall},
        "graindem": {**_reading(ours), "steps": len(ours) * EVERY - EVERY, "wall_clock_s": ours_wall, "rows": ours},
        "yade": {**_reading(peer["rows"]), "settle": peer["settle"], "steps": peer["shear"]["steps"],
                 "wall_clock_s": peer["shear"]["wall_clock_s"], "process_wall_clock_s": peer["wall_clock_s"],
                 "yade_version": peer["yade_version"], "rows": peer["rows"]},
    }


def summarise(runs: list[dict]) -> dict:
    """Mean, seed-to-seed standard deviation and standard error of each angle per code; the difference of the
    means with its standard error and the per-seed differences (YADE - graindem)."""
    out: dict = {}
    for key in ("phi_peak", "phi_critical", "psi_peak"):
        entry: dict = {}
        for code in ("graindem", "yade"):
            v = np.array([r[code][key] for r in runs])
            std = float(np.std(v, ddof=1)) if len(v) > 1 else math.nan
            entry[code] = {"mean": float(v.mean()), "std": std, "standard_error": std / math.sqrt(len(v))}
        d = np.array([r["yade"][key] - r["graindem"][key] for r in runs])
        entry["difference"] = {"mean": float(d.mean()), "per_seed": d.tolist(),
                               "standard_error": math.hypot(entry["graindem"]["standard_error"],
                                                            entry["yade"]["standard_error"])}
        out[key] = entry
    return out


def load_runs(workdir: str | Path) -> list[dict]:
    """The runs of a finished :func:`main` from ``workdir`` (its JSON and each seed's CSV rows), for :func:`plot`."""
    work = Path(workdir)
    summary = json.loads((work / "yade_triaxial.json").read_text())
    runs = []
    for r in summary["runs"]:
        seed = work / f"seed{r['seed']}"
        data = np.genfromtxt(seed / "graindem.csv", delimiter=",", names=True)
        ours = [{k: float(row[k]) for k in data.dtype.names or ()} for row in data]
        runs.append({**r, "graindem": {**r["graindem"], "rows": ours},
                     "yade": {**r["yade"], "rows": yade_rows(seed / "yade.csv")}})
    return runs


def plot(runs: list[dict], out: Path) -> None:
    """q/p and volumetric strain against axial strain, both codes, one line per seed and code."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import save_figure

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True, constrained_layout=True)
    for k, r in enumerate(runs):
        colour = f"C{k}"
        for code, style in (("graindem", "-"), ("yade", "--")):
            rows = r[code]["rows"]
            ea = [row["axial_strain"] for row in rows]
            label = f"{'graindem' if code == 'graindem' else 'YADE'}, seed {r['seed']}"
            top.plot(ea, [row["q_over_p"] for row in rows], style, color=colour, lw=1.0, label=label)
            bottom.plot(ea, [row["volumetric_strain"] for row in rows], style, color=colour, lw=1.0, label=label)
    top.set_ylabel("q / p [-]")
    bottom.set_ylabel("volumetric strain (compression +) [-]")
    bottom.set_xlabel("axial strain ln(L0 / L) [-]")
    top.legend(fontsize=7, ncol=2)
    n = runs[0]["particles"]
    top.set_title(f"drained triaxial, {n} spheres, sigma3 = 100 kPa, the same prepared samples:\n"
                  "graindem servo walls (solid), YADE TriaxialStressController (dashed)", fontsize=9)
    save_figure(fig, out / "yade_triaxial.png")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="the triaxial test of one sample in graindem and in YADE")
    parser.add_argument("workdir", type=Path)
    parser.add_argument("--particles", type=int, default=600)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--strain", type=float, default=0.25, help="axial strain at the end (logarithmic)")
    parser.add_argument("--plot-only", action="store_true",
                        help="redraw DIR/yade_triaxial.png from the rows a finished run left in DIR/seed<s>/")
    args = parser.parse_args(argv)
    if args.plot_only:
        plot(load_runs(args.workdir), args.workdir)
        return 0
    if find_yade() is None:
        raise SystemExit("YADE is not on PATH: apt-get install -y yade")
    out: Path = args.workdir
    out.mkdir(parents=True, exist_ok=True)
    runs = []
    for seed in args.seeds:
        r = compare(Sample(particles=args.particles, seed=seed), args.strain, out / f"seed{seed}")
        runs.append(r)
        for code in ("graindem", "yade"):
            c = r[code]
            print(f"seed {seed} {code}: phi_peak {c['phi_peak']:.2f} deg at {c['strain_at_peak']:.3f}, phi_cs "
                  f"{c['phi_critical']:.2f} deg, psi {c['psi_peak']:.2f} deg, {c['wall_clock_s']:.0f} s", flush=True)
    plot(runs, out)
    summary = {"particles": args.particles, "seeds": args.seeds, "axial_strain": args.strain,
               "runs": [{k: ({kk: vv for kk, vv in v.items() if kk != "rows"} if isinstance(v, dict) else v)
                         for k, v in r.items()} for r in runs],
               "summary": summarise(runs)}
    atomic_write_text(out / "yade_triaxial.json", json.dumps(summary, indent=1) + "\n")
    for key, entry in summary["summary"].items():
        g, y = entry["graindem"], entry["yade"]
        print(f"{key}: graindem {g['mean']:.2f} +- {g['standard_error']:.2f}, YADE {y['mean']:.2f} +- "
              f"{y['standard_error']:.2f} deg (mean +- standard error)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
