"""The homogeneous-cooling benchmark: error in Haff's time against wall time, graindem and LAMMPS.

    .venv/bin/python benchmarks/cooling.py [--particles 8000] [--restitution 0.9 0.7]
        [--steps-per-contact 5 10 20 40 80 160 400] [--first-order 5 10 20 40 80 160] [--seeds 3]
        [--haff-times 1] [--count-duration 3] [--out benchmarks/results] [--plot-only]

For each restitution e (:mod:`graindem.experiments.cooling`): both codes run the gas from seed 0 at every
dt = t_c / N of ``--steps-per-contact`` (graindem, then LAMMPS, at each N, so that a busy machine slows both
alike), graindem also with the peer's first-order scheme at the N of ``--first-order``; then seeds 1 ..
``--seeds`` - 1 at the finest N in both codes, which give the reference tau (graindem's mean) and the scatter
of one run. Each run lasts ``--haff-times`` Haff times of kinetic theory, 6 / (1 - e^2) mean free times.
Collisions are counted in separate runs of ``--count-duration`` free times at the coarsest and the finest N
(counting costs time, so these are not timed). Writes ``cooling-N<particles>-e<e>.json`` (every run, with its
T(t), and the summary; rewritten after each run) and ``cooling-N<particles>.png``; ``--plot-only`` redraws the
figure and the summary from the JSON files.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from graindem.experiments import cooling
from graindem.experiments.lammps import find_lammps
from graindem.io.atomic import atomic_write_json


def run_one(runs: list[dict], path: Path, label: str, **kwargs) -> None:
    """One run of :func:`cooling.run_cooling`, appended to ``runs`` and saved, with a line of progress."""
    load = os.getloadavg()[0]
    record = cooling.run_cooling(**kwargs)
    record["load_average_before"] = load
    runs.append(record)
    atomic_write_json(path, {"runs": runs})
    extra = f", {record['collisions']} collisions" if "collisions" in record else ""
    print(f"  {label:<21} N = {kwargs['steps_per_contact']:>5g} seed {kwargs['seed']}: tau = {record['tau']:.6e} s, "
          f"loop {record['loop_seconds']:7.2f} s ({record['particle_steps_per_s']:.3g} particle-steps/s){extra}",
          flush=True)


def benchmark(e: float, args: argparse.Namespace, path: Path, lmp: str) -> list[dict]:
    """Every run of one restitution; returns their records."""
    runs: list[dict] = []
    common = {"n": args.particles, "phi": args.phi, "restitution": e, "mu": args.mu, "lmp": lmp}
    duration = args.haff_times * 6.0 / (1.0 - e * e)
    finest = max(args.steps_per_contact)
    with tempfile.TemporaryDirectory(prefix="graindem-cooling-") as tmp:
        work = Path(tmp)
        for steps in sorted(args.steps_per_contact):
            run_one(runs, path, "graindem", code="graindem", steps_per_contact=steps,
                    duration_collisions=duration, seed=0, **common)
            run_one(runs, path, "lammps", code="lammps", steps_per_contact=steps, duration_collisions=duration,
                    seed=0, workdir=work, **common)
            if steps in args.first_order:
                run_one(runs, path, "graindem-first-order", code="graindem", steps_per_contact=steps,
                        duration_collisions=duration, seed=0, correct_contact_timing=False, **common)
        for seed in range(1, args.seeds):
            for code in ("graindem", "lammps"):
                run_one(runs, path, code, code=code, steps_per_contact=finest, duration_collisions=duration,
                        seed=seed, workdir=work, **common)
        for steps in (min(args.steps_per_contact), finest):
            for code in ("graindem", "lammps"):
                run_one(runs, path, f"{code} (counting)", code=code, steps_per_contact=steps,
                        duration_collisions=args.count_duration, seed=0, workdir=work, count_collisions=True,
                        **common)
    return runs


def report(s: dict) -> str:
    """The summary of one restitution as text."""
    lines = [f"e = {s['restitution']:g}, N = {s['particles']}, phi = {s['phi']:g}, run of "
             f"{s['duration_collisions']:.3g} free times; reference (graindem, {s['reference_steps']:g} steps per "
             f"contact, {s['tau_at_reference']['graindem']['n']} seeds): tau = {s['tau_reference']:.6e} s",
             f"  scatter of one run {100 * s['scatter_relative']:.2f} %, error bar {100 * s['error_bar']:.2f} %, "
             f"floor {100 * s['floor']:.2f} %",
             f"  kinetic theory (hard spheres) {s['tau_kinetic_theory']:.6e} s: reference "
             f"{100 * s['reference_over_kinetic_theory']:+.2f} %; soft-sphere estimate "
             f"{s['tau_soft_sphere_estimate']:.6e} s: {100 * s['reference_over_soft_sphere_estimate']:+.2f} %"]
    if "lammps_minus_graindem_at_reference" in s:
        d = s["lammps_minus_graindem_at_reference"]
        lines.append(f"  LAMMPS - graindem at the reference: {100 * d['relative']:+.2f} % +- {100 * d['sem']:.2f} %")
    for label, series in s["series"].items():
        points = ", ".join(f"{p['steps_per_contact']:g}: {100 * p['error']:+.2f} % ({p['wall_seconds']:.1f} s)"
                           for p in series["points"])
        lines.append(f"  {label}: {points}")
        for target, at in series["wall_time_at"].items():
            value = "" if at["seconds"] is None else f" {at['seconds']:.3g} s"
            lines.append(f"    {100 * float(target):g} % error: {at['kind']}{value}")
    for target, r in s.get("wall_time_ratio_lammps_over_graindem", {}).items():
        value = "" if r["ratio"] is None else f" {r['ratio']:.3g}"
        lines.append(f"  wall time LAMMPS / graindem at {100 * float(target):g} %: {r['kind']}{value}")
    for label, rows in s["collisions"].items():
        for c in rows:
            lines.append(f"  {label} N = {c['steps_per_contact']:g}: {c['collisions']} collisions in "
                         f"{c['duration_collisions']:g} free times ({c['acting_at_end']} acting at the end), "
                         f"{c['energy_per_collision']:.5e} J each = {c['energy_per_collision_over_kinetic_theory']:.4f}"
                         " (1 - e^2) <T>")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--particles", type=int, default=8000)
    parser.add_argument("--phi", type=float, default=0.1)
    parser.add_argument("--mu", type=float, default=0.0)
    parser.add_argument("--restitution", type=float, nargs="+", default=[0.9, 0.7])
    parser.add_argument("--steps-per-contact", type=float, nargs="+", default=[5, 10, 20, 40, 80, 160, 400])
    parser.add_argument("--first-order", type=float, nargs="*", default=[5, 10, 20, 40, 80, 160])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--haff-times", type=float, default=1.0)
    parser.add_argument("--count-duration", type=float, default=3.0)
    parser.add_argument("--out", default="benchmarks/results")
    parser.add_argument("--plot-only", action="store_true")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    lmp = find_lammps()
    if lmp is None and not args.plot_only:
        sys.exit("LAMMPS is not installed (no 'lmp' on PATH): apt-get install -y lammps")
    summaries = []
    for e in args.restitution:
        path = out / f"cooling-N{args.particles}-e{e:g}.json"
        if args.plot_only:
            runs = json.loads(path.read_text())["runs"]
        else:
            print(f"e = {e:g}:", flush=True)
            start = time.perf_counter()
            runs = benchmark(e, args, path, lmp)
            print(f"  ({time.perf_counter() - start:.0f} s)", flush=True)
        summary = cooling.summarise(runs, max(args.steps_per_contact))
        atomic_write_json(path, {"runs": runs, "summary": summary})
        summaries.append(summary)
        print(report(summary), flush=True)
    cooling.plot(summaries, out / f"cooling-N{args.particles}.png")


if __name__ == "__main__":
    main()
