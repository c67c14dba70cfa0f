"""Determinism: the same scenario gives bit-identical results on repeated runs with the same number of
threads (with another number, contact forces are summed in another order: last bits differ)."""

import numpy as np
import pytest

from graindem import InputError
from graindem._kernels.contacts import ACTING_COST, balanced_bounds, contact_loops
from graindem._kernels.layout import IDLE
from graindem.experiments import settle


def _run(threads: int) -> np.ndarray:
    sim = settle.generate(2000).simulation(threads=threads)
    sim.run(600)
    return np.concatenate([sim.particles.position, sim.particles.velocity, sim.particles.omega])


@pytest.mark.parametrize("threads", [1, 2])
def test_repeated_runs_are_identical(threads):
    assert np.array_equal(_run(threads), _run(threads))


def test_linear_loops_equal_the_extended_ones_on_a_linear_table():
    """The contact loops compiled without the Hertz-Mindlin law, cohesion and rolling resistance, which a
    simulation whose pairs have none of them takes, give the forces of the loops that have them (the bed
    settles on the five walls, with friction: both loops run, with sticking, sliding and opening contacts).

    They are two compiled functions: where the compiler fuses a multiply and an add (the contact loops'
    ``contract`` flag) can differ between them and between CPUs, so they agree to the last bits, not bit for
    bit. The tolerance is that of the ledger-free loops below (1e-12 m after 1,500 steps), between the ~1e-15 m
    that such roundings grow to and what a missing or wrong force term would move."""
    sims = [settle.generate(2000).simulation() for _ in range(2)]
    assert sims[0].forces.loops == contact_loops(extended=False, ledger=True, parallel=False)
    sims[1].forces.loops = contact_loops(extended=True, ledger=True, parallel=False)
    for sim in sims:
        sim.run(600)
    linear, extended = sims
    assert np.count_nonzero(linear.wall_contacts.state) > 0
    np.testing.assert_allclose(extended.particles.position, linear.particles.position, rtol=0, atol=1e-12)
    for name in ("velocity", "omega"):
        reference = getattr(linear.particles, name)
        np.testing.assert_allclose(getattr(extended.particles, name), reference, rtol=0,
                                   atol=1e-12 * np.abs(reference).max() / 1e-5, err_msg=name)


def test_a_run_without_the_energy_ledger_follows_the_same_trajectory():
    """Without the ledger the contact loops leave its arithmetic out; the forces are the same but for the last
    bit where the compiler then fuses a multiply and an add that the ledger's products kept apart (first seen
    after about 100 steps of this bed, at 2e-16 of the largest force). Over 1,500 steps of settling such
    differences grow to ~1e-15 m (measured: 7e-15 m after 1,500 steps of the 8,000 bed), far below what a
    missing or wrong force term would move (a 1e-12 relative error in one contact's force, over its ~30-step
    collision, moves the particles ~1e-12 of the overlap); the tolerance, 1e-12 m, lies between the two."""
    sims = [settle.generate(2000).simulation(energy_ledger=ledger) for ledger in (True, False)]
    for sim in sims:
        sim.run(1500)
    on, off = sims
    assert np.count_nonzero(off.pairs.state) > 300  # a fifth of the particles in contact
    np.testing.assert_allclose(off.particles.position, on.particles.position, rtol=0, atol=1e-12)
    np.testing.assert_allclose(off.particles.velocity, on.particles.velocity, rtol=0,
                               atol=1e-12 * np.abs(on.particles.velocity).max() / 1e-5)
    assert off.summary()["energy_ledger"] is False
    with pytest.raises(RuntimeError, match="energy_ledger = true"):
        off.energy_ledger()
    # a checkpoint without the ledger cannot start one: what was dissipated before it is not known
    again = settle.generate(2000).simulation()
    with pytest.raises(InputError) as info:
        again.load_state(off.state())
    assert info.value.key == "energy_ledger"
    # the other way, the ledger is dropped
    quiet = settle.generate(2000).simulation(energy_ledger=False)
    quiet.load_state(on.state())
    quiet.run(10)


@pytest.mark.parametrize("chunks", [1, 2, 3, 8])
def test_pair_chunks_split_the_work_evenly(chunks):
    """Boundary c of the pair loop's chunks is the first pair whose estimated work before it reaches c / C
    of the total (as a prefix sum gives it), whichever block of the search it falls in."""
    rng = np.random.default_rng(chunks)
    for n_pairs in (0, 1, 255, 256, 257, 1000, 5000):
        state = (rng.random(n_pairs) < rng.random()).astype(np.int8) * rng.integers(1, 3, n_pairs).astype(np.int8)
        bounds = np.full(chunks + 1, -1, np.int64)
        balanced_bounds(state, bounds)
        before = np.concatenate([[0], np.cumsum(1 + ACTING_COST * (state != IDLE))])
        expected = [np.searchsorted(before[:-1] * chunks, c * before[-1]) for c in range(1, chunks)]
        assert bounds[0] == 0 and bounds[-1] == n_pairs
        if n_pairs >= 255:  # no pair outweighs a chunk: the boundaries are the prefix sum's
            assert bounds[1:-1].tolist() == expected
        assert np.all(np.diff(bounds) >= 0)
