"""Particle order and speed: the settle benchmark from its lattice order and from a shuffled order (as a flow
that has mixed for long leaves it), each without and with ``reorder_every`` (renumbered along a Morton curve
at the first neighbour rebuild and then every 1,000 steps or more).

    .venv/bin/python benchmarks/reorder.py [--sizes 8000 32000] [--steps 6000] [--out benchmarks/results]

Writes reorder.json: particle-steps per second of the time-step loop for each size and order, one thread,
and the final kinetic energy (the same bed to the chaos of the flow).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from graindem.contact import contact_model
from graindem.experiments import settle
from graindem.io.atomic import atomic_write_json
from graindem.particles import Particles
from graindem.simulation import Simulation

REORDER_EVERY = 1000


def run(n: int, steps: int, shuffled: bool, reorder_every: int) -> dict:
    case = settle.generate(n)
    order = np.random.default_rng(7).permutation(n) if shuffled else np.arange(n)
    particles = Particles.create(case.position[order], 0.5 * settle.DIAMETER, velocity=case.velocity[order],
                                 density=settle.DENSITY)
    contact = contact_model("linear", k_n=settle.K_N, gamma_n=settle.gamma_n(), k_t=2.0 / 7.0 * settle.K_N,
                            mu=settle.MU)
    sim = Simulation(particles, case.walls(), contact, dt=settle.DT, gravity=(0.0, 0.0, -settle.GRAVITY),
                     skin=settle.SKIN, reorder_every=reorder_every)
    start = time.perf_counter()
    sim.run(steps)
    loop = time.perf_counter() - start
    return {"particles": n, "steps": steps, "shuffled": shuffled, "reorder_every": reorder_every,
            "loop_seconds": loop, "particle_steps_per_s": n * steps / loop,
            "final_kinetic_energy": sim.particles.kinetic_energy()}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--sizes", type=int, nargs="+", default=[8000, 32000])
    parser.add_argument("--steps", type=int, default=settle.STEPS)
    parser.add_argument("--out", default="benchmarks/results")
    args = parser.parse_args()
    run(2000, 10, True, REORDER_EVERY)  # load the kernels
    records = []
    for n in args.sizes:
        for shuffled, every in ((False, 0), (False, REORDER_EVERY), (True, 0), (True, REORDER_EVERY)):
            record = run(n, args.steps, shuffled, every)
            records.append(record)
            print(f"N={n:6d} {'shuffled' if shuffled else 'lattice ':8s} reorder_every={every:4d}: "
                  f"{record['particle_steps_per_s']:.3e} particle-steps/s, "
                  f"final KE {record['final_kinetic_energy']:.4e} J", flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(out / "reorder.json", records)


if __name__ == "__main__":
    main()
