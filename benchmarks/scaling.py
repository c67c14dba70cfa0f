"""Scaling study: throughput and peak memory of the settle benchmark against N and threads.

    .venv/bin/python benchmarks/scaling.py [--steps 2000] [--sizes 8000 32000 128000] [--out benchmarks/results]

Writes scaling.json and scaling.png (particle-steps per second and nanoseconds per particle-step against
N, for 1 and 2 threads; array memory per particle). Each point is one run of graindem's own bench
(:func:`graindem.experiments.bench.run_graindem`: without the energy ledger, as the bench), in a fresh process
per thread count so that the thread pool is set once.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from graindem.io.atomic import atomic_write_json, save_figure  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--sizes", type=int, nargs="+", default=[8000, 32000, 128000])
    parser.add_argument("--out", default="benchmarks/results")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    records = []
    for threads in (1, 2):
        for n in args.sizes:
            # the throughput from an untraced run, the memory from a traced one (the tracer slows the loop)
            code = ("import json, sys; from graindem.experiments.bench import run_graindem; "
                    f"timed = run_graindem({n}, {args.steps}, {threads}); "
                    f"traced = run_graindem({n}, {args.steps}, {threads}, trace_memory=True); "
                    "print(json.dumps({**timed, 'peak_memory_bytes': traced['peak_memory_bytes']}))")
            line = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
            record = json.loads(line.stdout.strip().splitlines()[-1])
            records.append(record)
            print(f"N={n} threads={threads}: {record['particle_steps_per_s']:.3e} particle-steps/s, "
                  f"{record['peak_memory_bytes'] / n:.0f} B/particle", flush=True)
    atomic_write_json(out / "scaling.json", records)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    for threads, marker in ((1, "o"), (2, "s")):
        rs = [r for r in records if r["threads"] == threads]
        n = [r["particles"] for r in rs]
        axes[0].semilogx(n, [1e9 / r["particle_steps_per_s"] for r in rs], marker + "-", label=f"{threads} thread(s)")
        axes[1].semilogx(n, [r["peak_memory_bytes"] / r["particles"] for r in rs], marker + "-",
                         label=f"{threads} thread(s)")
    axes[0].set_ylabel("cost per particle-step [ns]")
    axes[1].set_ylabel("peak array memory per particle [B]")
    for ax in axes:
        ax.set_xlabel("particles N")
        ax.grid(alpha=0.3, which="both")
        ax.legend()
    fig.suptitle(f"settle benchmark, first {args.steps} steps", fontsize=10)
    save_figure(fig, out / "scaling.png")


if __name__ == "__main__":
    main()
