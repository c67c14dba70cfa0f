"""The homogeneous-cooling benchmark: error in Haff's time against wall time, graindem and LAMMPS.

    .venv/bin/python benchmarks/cooling.py [--particles 8000] [--restitution 0.9 0.7]
        [--steps-per-contact 5 10 20 40 80 160 400] [--first-order 5 10 20 40 80 160] [--seeds 3]
        [--haff-times 1] [--count-duration 3] [--out benchmarks/results] [--from-saved]

Runs :func:`graindem.experiments.cooling_report.benchmark` (what ``graindem bench --case cooling --peer lammps``
runs at its defaults) with the options given: for each restitution the dt series of both codes and of graindem
with the peer's first-order scheme, more seeds at the finest dt, the collision counts, and the restitution of a
head-on collision in graindem's two schemes averaged over its phase at each dt; it writes
``cooling-N<particles>[-mu<mu>]-e<e>.json`` (every run with its T(t), rewritten after each run, and the summary)
and ``cooling-N<particles>[-mu<mu>].png``. ``--from-saved`` summarises the runs saved in the JSON files again (with the
binary-collision prediction, a few minutes) instead of running them, and redraws the figure.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from graindem.experiments import cooling_report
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
    parser.add_argument("--from-saved", action="store_true")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if find_lammps() is None and not args.from_saved:
        sys.exit("LAMMPS is not installed (no 'lmp' on PATH): apt-get install -y lammps")
    if not args.from_saved:
        cooling_report.benchmark(args.restitution, args.particles, args.phi, args.mu, args.steps_per_contact,
                                 args.first_order, args.seeds, args.haff_times, args.count_duration, out=out,
                                 report=lambda line: print(line, flush=True))
        return
    summaries = []
    for e in args.restitution:
        path = out / f"{cooling_report.stem(args.particles, args.mu)}-e{e:g}.json"
        runs = json.loads(path.read_text())["runs"]
        summary = cooling_report.summary_of(runs, args.steps_per_contact)
        atomic_write_json(path, {"runs": runs, "summary": summary})
        summaries.append(summary)
        print(cooling_report.format_summary(summary), flush=True)
    cooling_report.plot(summaries, out / f"{cooling_report.stem(args.particles, args.mu)}.png")

if __name__ == "__main__":
    main()
