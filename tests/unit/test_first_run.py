"""A first run on a fresh machine: which kernels compile, what the user is told, and a cache that cannot be
written (graindem.compiling, graindem.warmup, graindem._kernels.twins)."""

import logging
import os
import subprocess
import sys

import numpy as np
from numba import njit

from graindem import compiling, warmup
from graindem._kernels.contacts import ContactLoops
from graindem.experiments import settle
from graindem.neighbor import VerletList, verlet
from graindem.walls import Walls


def _state(sim):
    p = sim.particles
    return np.concatenate([p.position, p.velocity, p.omega])


def test_serial_twins_give_the_bits_of_the_parallel_kernels():
    """The serial twins are the same source with the same fast-math flags: the same arithmetic in the same
    order, so a bed settling on five walls (pairs and wall contacts, sticking and sliding) ends bit for bit
    where the parallel versions take it."""
    sims = [settle.generate(2000).simulation(parallel_kernels=parallel) for parallel in (False, True)]
    assert [s.parallel_kernels for s in sims] == [False, True]
    for sim in sims:
        sim.run(300)
    assert np.count_nonzero(sims[0].wall_contacts.state) > 0 and np.count_nonzero(sims[0].pairs.state) > 0
    assert np.array_equal(_state(sims[0]), _state(sims[1]))


def test_a_run_without_candidates_does_not_call_the_contact_loops():
    """No walls, and spheres too far apart to touch: neither loop is called (so neither is compiled), and the
    force is the weight alone."""
    from graindem import Particles, Simulation, contact_model

    particles = Particles.create([(0.0, 0.0, 0.0), (0.1, 0.0, 0.0)], 0.001, density=2500.0)
    sim = Simulation(particles, None, contact_model("linear", k_n=100.0, restitution=0.5), gravity=(0.0, 0.0, -9.81),
                     dt=1e-5)

    def refuse(*args):
        raise AssertionError("a contact loop was called without candidates")

    sim.forces.loops = ContactLoops(refuse, refuse)
    sim.run(20)
    np.testing.assert_allclose(sim.force[:, 2], -9.81 * particles.mass, rtol=1e-15)
    assert sim.forces.guard[0, 1] == -1 and sim.forces.wall_guard[0, 1] == -1


def test_a_few_particles_search_all_pairs_without_the_cell_list(monkeypatch):
    """Up to ALL_PAIRS_UP_TO particles the Verlet list asks NumPy's all-pairs search, with periodic images; above,
    the cell list; both give the same pairs."""
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 0.1, (verlet.ALL_PAIRS_UP_TO, 3))
    radius = np.full(len(x), 0.01)
    period = np.array([0.1, 0.0, 0.0])
    searched = VerletList(skin=0.005, period=period)
    searched.build(x, radius, Walls.create())
    celled = VerletList(skin=0.005, period=period)
    monkeypatch.setattr(verlet, "ALL_PAIRS_UP_TO", 0)
    celled.build(x, radius, Walls.create())
    assert len(searched.pairs) > 10 and np.array_equal(searched.pairs, celled.pairs)


def test_a_compile_is_announced_with_an_estimate_and_closed_with_its_time(caplog):
    """The first compile of a graindem kernel in a burst logs what is happening before it starts, with the
    estimate of what the run expects, and one line when the expected kernels are there."""

    def kernel(x):
        return x + 1.0

    kernel.__module__ = "graindem._kernels.test_only"
    dispatcher = njit(kernel)  # not cached: it compiles in every process
    compiling.expect([dispatcher])
    with caplog.at_level(logging.INFO, logger="graindem.compile"):
        assert dispatcher(1.0) == 2.0
    messages = [r.getMessage() for r in caplog.records if r.name == "graindem.compile"]
    assert len(messages) == 2
    assert messages[0].startswith("compiling graindem's kernels for this CPU") and "about 1 s" in messages[0]
    assert messages[1].startswith("compiled 1 kernel in ")
    compiling.expect([])


def test_a_cache_that_cannot_be_written_falls_back_to_a_temporary_one(tmp_path):
    """XDG_CACHE_HOME on a file (no folder can be made there): the kernels compile into a temporary folder for
    the process, the compile message says that they will not be kept, the run completes, and the folder is
    gone afterwards."""
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(XDG_CACHE_HOME=str(blocked), GRAINDEM_NO_WARMUP="1")
    script = (
        "import numba, graindem\n"
        "from graindem._kernels import UNWRITABLE_CACHE\n"
        "p = graindem.Particles.create([(0.0, 0.0, 0.0)], 0.001, density=2500.0)\n"
        "sim = graindem.Simulation(p, None, graindem.contact_model('linear', k_n=100.0, restitution=0.5), dt=1e-5,"
        " gravity=(0.0, 0.0, -9.81))\n"
        "sim.run(10)\n"
        "print(UNWRITABLE_CACHE)\n"
        "print(numba.config.CACHE_DIR)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    unwritable, used = done.stdout.split()
    assert unwritable.startswith(str(blocked)) and not used.startswith(str(blocked))
    assert "for this run only" in done.stderr and "cannot be written" in done.stderr
    assert not os.path.exists(used)


def test_a_warmup_job_marks_its_kind_compiled(tmp_path, monkeypatch):
    """A job compiles its kernels by a small run and leaves its mark in the cache, so that the next run does
    not start it again; another kind stays to do."""
    import numba

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))  # the marks only: the kernels are loaded
    kind = warmup.Kind(extended=False, ledger=True, parallel=False)
    assert warmup.missing([kind]) == [(kind, "pairs"), (kind, "walls")]
    warmup.main(["--job", "walls", "--extended=0", "--ledger=1", "--parallel=0"])
    assert warmup.missing([kind]) == [(kind, "pairs")]
    assert warmup.missing([warmup.Kind(False, True, False, threads=4)]) == [
        (warmup.Kind(False, True, False, threads=4), "pairs"), (warmup.Kind(False, True, False, threads=4), "walls")]
