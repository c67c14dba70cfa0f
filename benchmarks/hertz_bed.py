"""Throughput of a Hertz-Mindlin bed: the settle case's 8,000 spheres with a soft Hertz-Mindlin material
(E = 5 MPa, nu = 0.3, e = 0.5, mu = 0.5; dt = 2e-5 s), 3,000 steps of settling, then 2,000 timed steps of the
bed (about 19,000 contacts). To weigh a change of the Hertz law, run it alternately against a worktree of the
commit before::

    git worktree add ../before <commit>
    for k in 1 2 3 4; do
        PYTHONPATH=../before/src .venv/bin/python benchmarks/hertz_bed.py before
        .venv/bin/python benchmarks/hertz_bed.py after
    done
"""

import logging
import sys
import time

from graindem.contact import contact_model
from graindem.experiments import settle
from graindem.materials import Material
from graindem.simulation import Simulation

SOFT = Material("soft", density=settle.DENSITY, youngs_modulus=5e6, poisson_ratio=0.3)


def simulation(case: settle.SettleCase) -> Simulation:
    contact = contact_model("hertz_mindlin", materials=(SOFT,), restitution=0.5, mu=0.5)
    return Simulation(case.particles(), case.walls(), contact, dt=2e-5, gravity=(0.0, 0.0, -settle.GRAVITY),
                      skin=settle.SKIN, energy_ledger=False)


if __name__ == "__main__":
    logging.disable(logging.WARNING)
    case = settle.generate(8000)
    simulation(case).run(2)  # the kernels loaded (compiled or from the cache) outside the timing
    sim = simulation(case)
    sim.run(3000)
    start = time.perf_counter()
    sim.run(2000)
    loop = time.perf_counter() - start
    share = sim.timings["forces"] / sum(sim.timings.values())
    label = sys.argv[1] if len(sys.argv) > 1 else "graindem"
    print(f"{label}: {8000 * 2000 / loop:.4g} particle-steps/s, forces {share:.3f} of the step, "
          f"{int((sim.pairs.state != 0).sum())} pair contacts")
