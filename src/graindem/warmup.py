"""Compiling ahead: the kernels of a kind of run, compiled into the cache by small runs in parallel processes.

A kind of run (:class:`Kind`) is what selects compiled versions: whether its contact loops carry the laws beyond
the linear one, whether it keeps the energy ledger, the parallel or the serial kernels
(:mod:`graindem._kernels.twins`) and one or several threads. Each kind compiles as two jobs that share
little: one of 40 particles without walls (the pair loop and the cell list) and one of a particle on a wall (the
wall loop). Each job runs in a process of its own (``python -m graindem.warmup``, so that no script of the
user's is imported again), the jobs of all kinds at once up to ``jobs`` processes, and a job that has finished
leaves a mark in the cache directory so that the next run does not start it again.

``graindem warmup`` compiles :data:`TYPICAL` (``make install`` calls it); :class:`graindem.Simulation` warms its
own kind the same way when its kernels are not in the cache yet (two processes where the machine has two cores),
so that a first run waits for the longest job rather than the sum. For a cluster whose nodes have different CPUs,
run ``graindem warmup`` once on a node of each type: the cache keeps one entry per CPU.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numba

from ._kernels import UNWRITABLE_CACHE

_numba_config: Any = numba.config  # Numba sets its settings at run time (from the environment): unseen by mypy

JOBS = ("pairs", "walls")
"""The two jobs of a kind: the pair loop with the cell list, the wall loop."""


@dataclass(frozen=True)
class Kind:
    """What selects the compiled versions of a run's kernels."""

    extended: bool  # Hertz-Mindlin, cohesion or rolling resistance in some pair's law
    ledger: bool  # the energy ledger is kept
    parallel: bool  # the parallel versions, not the serial twins
    threads: int = 1

    def label(self) -> str:
        """A short description, e.g. ``linear, ledger, serial, 1 thread``."""
        return (f"{'extended' if self.extended else 'linear'}, {'ledger' if self.ledger else 'no ledger'}, "
                f"{'parallel' if self.parallel else 'serial'}, {self.threads} thread{'s' if self.threads > 1 else ''}")


TYPICAL = tuple(Kind(extended, True, parallel) for parallel in (False, True) for extended in (False, True))
"""What ``graindem warmup`` compiles by default: both laws with the ledger (a scenario's default), on one thread,
serial for small systems and parallel for large ones."""


def _mark(kind: Kind, job: str) -> Path:
    """The file that says this job of this kind has been compiled for this CPU into the current cache."""
    import llvmlite.binding as llvm

    cpu = _numba_config.CPU_NAME or llvm.get_host_cpu_name()
    features = _numba_config.CPU_FEATURES or llvm.get_host_cpu_features().flatten()
    # the number of threads selects compiled versions only by being one or more
    versions = (kind.extended, kind.ledger, kind.parallel, kind.threads > 1)
    tag = hashlib.sha256(f"{cpu} {features} {versions} {job}".encode()).hexdigest()[:16]
    return Path(_numba_config.CACHE_DIR) / "warm" / f"{job}-{tag}"


def cache_dir() -> str:
    """The directory of the kernel cache this process uses."""
    return str(_numba_config.CACHE_DIR)


def missing(kinds: Iterable[Kind]) -> list[tuple[Kind, str]]:
    """The jobs of these kinds that have not left their mark (:func:`_mark`) in the cache."""
    return [(k, job) for k in kinds for job in JOBS if not _mark(k, job).exists()]


def run_job(kind: Kind, job: str) -> None:
    """Compile one job of ``kind`` in this process: a few steps of a small run that calls its kernels."""
    import numpy as np

    from .contact import contact_model
    from .materials import Material
    from .particles import Particles
    from .simulation import Simulation
    from .walls import Walls

    radius = 0.001
    if job == "pairs":  # a loose cubic lattice of 40 spheres (more than the all-pairs search takes), gaps within skin
        grid = np.stack(np.meshgrid(np.arange(4), np.arange(5), np.arange(2), indexing="ij"), -1).reshape(-1, 3)
        particles = Particles.create(grid * 2.1 * radius, radius, density=2500.0)
        walls = Walls.create()
    else:  # a sphere just above a floor, within skin of it
        particles = Particles.create([(0.0, 0.0, 1.05 * radius)], radius, density=2500.0)
        walls = Walls.create([(0.0, 0.0, 0.0)], [(0.0, 0.0, 1.0)])
    if kind.extended:
        contact = contact_model("hertz_mindlin", materials=(Material("glass", 2500.0, 1e7, 0.3),), restitution=0.5,
                                mu=0.3)
    else:
        contact = contact_model("linear", k_n=100.0, restitution=0.5, k_t=28.0, mu=0.3)
    sim = Simulation(particles, walls, contact, gravity=(0.0, 0.0, -9.81), dt=1e-6, threads=kind.threads,
                     energy_ledger=kind.ledger, parallel_kernels=kind.parallel)
    for _ in range(2):
        sim.step()
    mark = _mark(kind, job)
    mark.parent.mkdir(parents=True, exist_ok=True)
    mark.touch()


def warm(kinds: Iterable[Kind], jobs: int, report: Callable[[str], None] | None = None) -> int:
    """Compile the jobs of ``kinds`` not yet marked, in up to ``jobs`` processes at once; ``report`` gets a line
    as each job ends. Returns how many jobs ran. A job that fails raises RuntimeError with its output."""
    todo = missing(kinds)
    if not todo or UNWRITABLE_CACHE is not None:
        return 0
    env = {**os.environ, "GRAINDEM_NO_WARMUP": "1"}  # a job's own simulation compiles in its own process
    # each job's output goes to a file of its own: a pipe read only at the end would block a job that
    # writes more than the pipe holds
    running: list[tuple[subprocess.Popen, IO[str], Kind, str, float]] = []
    done = 0
    while todo or running:
        while todo and len(running) < max(1, jobs):
            kind, job = todo.pop(0)
            command = [sys.executable, "-m", "graindem.warmup", "--job", job, *_flags(kind)]
            # (two threads compile what any number more would: the versions differ by one or several)
            output: IO[str] = tempfile.TemporaryFile("w+")
            process = subprocess.Popen(command, env=env, stdout=output, stderr=subprocess.STDOUT, text=True)
            running.append((process, output, kind, job, time.perf_counter()))
        for entry in list(running):
            process, output, kind, job, started = entry
            if process.poll() is None:
                continue
            running.remove(entry)
            output.seek(0)
            text = output.read()
            output.close()
            if process.returncode != 0:
                for other, *_ in running:
                    other.kill()
                raise RuntimeError(f"compiling the {job} kernels ({kind.label()}) failed:\n{text}")
            done += 1
            if report is not None:
                report(f"compiled the {job} kernels ({kind.label()}) in {time.perf_counter() - started:.0f} s")
        time.sleep(0.05)
    return done


def job_seconds(kind: Kind, job: str) -> float:
    """About how long a job compiles with a cold cache (:data:`graindem.compiling.COMPILE_SECONDS`), with the
    start of its process."""
    from .compiling import COMPILE_SECONDS

    suffix = "" if kind.parallel else "_serial"
    names = ["pair_forces", "find_pairs"] if job == "pairs" else ["wall_forces"]
    small = ["active_rows", "carry_rows", "total_forces"]
    return 2.0 + sum(COMPILE_SECONDS.get(n + suffix, 1.0) for n in names) + sum(
        COMPILE_SECONDS.get(n + suffix, 1.0) for n in small)


def _flags(kind: Kind) -> list[str]:
    return [f"--extended={int(kind.extended)}", f"--ledger={int(kind.ledger)}",
            f"--parallel={int(kind.parallel)}", f"--threads={min(kind.threads, 2)}"]


def default_jobs() -> int:
    """Processes to compile in: the CPUs this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def enabled() -> bool:
    """Whether a simulation warms its kernels in other processes (not inside a warm-up job, nor with
    ``GRAINDEM_NO_WARMUP=1``)."""
    return os.environ.get("GRAINDEM_NO_WARMUP", "") in ("", "0")


def main(argv: Sequence[str] | None = None) -> int:
    """One job, as :func:`warm` starts it: ``python -m graindem.warmup --job pairs --extended=0 ...``."""
    parser = argparse.ArgumentParser(prog="python -m graindem.warmup")
    parser.add_argument("--job", choices=JOBS, required=True)
    for flag in ("extended", "ledger", "parallel"):
        parser.add_argument(f"--{flag}", type=int, choices=(0, 1), required=True)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args(argv)
    run_job(Kind(bool(args.extended), bool(args.ledger), bool(args.parallel), args.threads), args.job)
    return 0


if __name__ == "__main__":
    sys.exit(main())
