"""The homogeneous-cooling benchmark: error in Haff's time against wall time, graindem and LAMMPS.

    .venv/bin/python benchmarks/cooling.py [--particles 8000] [--restitution 0.9 0.7]
        [--steps-per-contact 5 10 20 40 80 160 400] [--first-order 5 10 20 40 80 160] [--seeds 3]
        [--haff-times 1] [--count-duration 3] [--out benchmarks/results] [--plot-only]

Runs :func:`graindem.experiments.cooling.run_benchmark` for each restitution (the dt series of both codes and
of graindem with the peer's first-order scheme, more seeds at the finest dt, the collision counts), measures
the restitution of a head-on collision in graindem's two schemes averaged over its phase at each dt
(:func:`graindem.experiments.cooling.head_on`), and writes
``cooling-N<particles>-e<e>.json`` (every run with its T(t), rewritten after each run, and the summary of
:func:`graindem.experiments.cooling.summarise`) and ``cooling-N<particles>.png``; ``--plot-only`` redraws the
figure and the summaries from the JSON files.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from graindem.experiments import cooling
from graindem.experiments.lammps import find_lammps
from graindem.io.atomic import atomic_write_json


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
    if find_lammps() is None and not args.plot_only:
        sys.exit("LAMMPS is not installed (no 'lmp' on PATH): apt-get install -y lammps")
    summaries = []
    for e in args.restitution:
        path = out / f"cooling-N{args.particles}-e{e:g}.json"
        if args.plot_only:
            runs = json.loads(path.read_text())["runs"]
        else:
            print(f"e = {e:g}:", flush=True)
            start = time.perf_counter()
            runs = []

            def save(record: dict, runs=runs, path=path) -> None:
                # the load of the machine when the run ended: it shares its cores
                record["load_average"] = os.getloadavg()[0]
                runs.append(record)
                atomic_write_json(path, {"runs": runs})
                label = cooling.series_label(record) + (" (counting)" if "collisions" in record else "")
                counted = f", {record['collisions']} collisions" if "collisions" in record else ""
                print(f"  {label:<30} N = {record['steps_per_contact']:>5g} seed {record['seed']}: "
                      f"tau = {record['tau']:.6e} s, loop {record['loop_seconds']:7.2f} s "
                      f"({record['particle_steps_per_s']:.3g} particle-steps/s){counted}", flush=True)

            cooling.run_benchmark(e, args.particles, args.phi, args.mu, args.steps_per_contact, args.first_order,
                                  args.seeds, args.haff_times, args.count_duration, on_run=save)
            print(f"  ({time.perf_counter() - start:.0f} s)", flush=True)
        summary = cooling.summarise(runs, max(args.steps_per_contact))
        # the dissipation of one collision averaged over its phase: noise-free, what the errors in tau follow
        case = cooling.generate(args.particles, args.phi, e, args.mu)
        summary["head_on"] = [cooling.head_on(case, steps, timing) for timing in (True, False)
                              for steps in sorted(args.steps_per_contact)]
        atomic_write_json(path, {"runs": runs, "summary": summary})
        summaries.append(summary)
        print(cooling.format_summary(summary), flush=True)
    cooling.plot(summaries, out / f"cooling-N{args.particles}.png")


if __name__ == "__main__":
    main()
