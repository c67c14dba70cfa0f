"""The linked-cell broad phase against its brute-force twin, on random polydisperse configurations."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from graindem._kernels.cells import find_pairs
from graindem._kernels.history import active_rows, carry_rows
from graindem._kernels.layout import ACTING, IDLE, INDEX, NHIST, XI
from graindem.neighbor import VerletList, brute_force_pairs, cell_list_pairs, remap_history


@st.composite
def configurations(draw):
    dimension = draw(st.sampled_from([2, 3]))
    n = draw(st.integers(min_value=0, max_value=120))
    seed = draw(st.integers(min_value=0, max_value=2**32 - 1))
    rng = np.random.default_rng(seed)
    size = draw(st.floats(min_value=0.01, max_value=10.0))
    spread = draw(st.floats(min_value=0.0, max_value=0.9))
    x = rng.uniform(-size, size, (n, 3))
    if dimension == 2:
        x[:, 2] = 0.0
    # clustered sometimes, to get many pairs and cells with many particles
    if draw(st.booleans()):
        x *= 0.05
    mean_r = size * draw(st.floats(min_value=0.001, max_value=0.2))
    radius = mean_r * (1.0 + spread * rng.uniform(-1.0, 1.0, n))
    skin = mean_r * draw(st.floats(min_value=0.0, max_value=0.5)) + 1e-300
    return x, radius, skin


@settings(max_examples=150, deadline=None)
@given(configurations())
def test_cell_list_equals_brute_force(config):
    x, radius, skin = config
    expected = brute_force_pairs(x, radius, skin)
    assert np.array_equal(cell_list_pairs(x, radius, skin), expected)
    # shared by threads: the same list, in the same order (3 chunks even on fewer cores)
    assert np.array_equal(cell_list_pairs(x, radius, skin, threads=3), expected)


@settings(max_examples=150, deadline=None)
@given(configurations(), st.lists(st.booleans(), min_size=3, max_size=3), st.floats(min_value=-1.0, max_value=1.0))
def test_periodic_cell_list_equals_brute_force(config, axes, shift):
    """Periodic along any of the axes (a box [lo, lo + L) holding every centre, L = 2 size), against the
    nearest-image brute force; also with centres just outside the box (they drift there between rebuilds)."""
    x, radius, skin = config
    size = max(float(np.abs(x).max(initial=0.0)), 1e-3)
    period = np.where(axes, 2.0 * size * 1.0001, 0.0)
    if not np.any(period[:2] > 0):  # 2D configurations have z = 0: make sure some periodic axis is in play
        period[0] = 2.0 * size * 1.0001
    lo = np.full(3, -size * 1.00005)
    moved = x + np.where(period > 0.0, 0.02 * shift * size, 0.0)
    expected = brute_force_pairs(moved, radius, skin, period)
    assert np.array_equal(cell_list_pairs(moved, radius, skin, box_lo=lo, period=period), expected)
    assert np.array_equal(cell_list_pairs(moved, radius, skin, box_lo=lo, period=period, threads=2), expected)


@settings(max_examples=100, deadline=None)
@given(st.integers(min_value=0, max_value=2**31), st.floats(min_value=0.0, max_value=1.0), st.integers(3, 9),
       st.integers(3, 9))
@example(seed=429, offset=0.25, nx=8, ny=4)  # 12 particles: the widened cells of a sparse box kept 1 row along y
def test_lees_edwards_cell_list_equals_brute_force(seed, offset, nx, ny):
    """A box periodic along x, y and z whose images along y slide by an offset along x: the shifted rows
    of cells against the brute force over sheared images (boxes of 3 to 9 cut-offs along x and y)."""
    rng = np.random.default_rng(seed)
    r, skin = 0.05, 0.02
    cut = 2 * r + skin
    period = np.array([nx * cut * 1.001, ny * cut * 1.001, 4 * cut * 1.001])
    n = int(rng.integers(2, 120))
    x = rng.uniform(-0.02, 1.02, (n, 3)) * period  # some just outside the box
    radius = np.full(n, r)
    shear = np.array([offset * period[0], 1.0])
    expected = brute_force_pairs(x, radius, skin, period, shear_offset=shear[0])
    for threads in (1, 2):
        got = cell_list_pairs(x, radius, skin, box_lo=np.zeros(3), period=period, shear=shear, threads=threads)
        assert np.array_equal(got, expected)


@pytest.mark.parametrize("threads", [1, 2])
def test_small_capacity_hint_still_finds_every_pair(threads):
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, (300, 3)) * 0.2
    radius = np.full(300, 0.03)
    pairs = cell_list_pairs(x, radius, 0.01, capacity_hint=1, threads=threads)
    assert np.array_equal(pairs, brute_force_pairs(x, radius, 0.01))
    assert len(pairs) > 8 * 300  # more than the default first buffer: the overflow path ran


def test_a_pair_buffer_without_a_row_per_chunk_is_refused():
    """Each chunk writes its pairs into its share of the buffer and keeps a spare slot there; a share of no
    rows would put that slot outside the buffer."""
    x = np.array([[0.0, 0.0, 0.0], [0.05, 0.0, 0.0], [0.1, 0.0, 0.0]])
    radius = np.full(3, 0.03)
    args = (x, radius, 0.01, np.zeros(3), np.full(3, 0.08), np.array([2, 1, 1]), np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="a row for each chunk"):
        find_pairs.serial(*args, np.empty((1, 2), INDEX), 2)
    count, needed = find_pairs.serial(*args, np.empty((2, 2), INDEX), 2)
    assert needed > 2  # too small, but said so: the caller retries with this capacity


def test_history_carried_by_pair_key():
    """Active rows follow their pair; rows of pairs that left the list, or were idle, are not carried."""
    old = np.array([[0, 1], [0, 3], [2, 3], [3, 4]])
    history = np.zeros((4, NHIST))
    history[:, XI] = [1.0, 2.0, 3.0, 4.0]
    state = np.array([ACTING, ACTING, ACTING, IDLE], np.int8)
    new = np.array([[0, 1], [1, 2], [2, 3], [3, 4]])
    carried, carried_state = remap_history(old, history, state, new, 5)
    assert carried[:, XI].tolist() == [1.0, 0.0, 3.0, 0.0]
    assert carried_state.tolist() == [ACTING, IDLE, ACTING, IDLE]


def test_wall_pairs_share_the_key_space():
    old = np.array([[0, -1], [0, -2], [1, -1]])
    history = np.zeros((3, NHIST))
    history[:, XI] = [1.0, 2.0, 3.0]
    carried, _ = remap_history(old, history, np.full(3, ACTING, np.int8), np.array([[0, -2], [1, -1], [1, -2]]), 3)
    assert carried[:, XI].tolist() == [2.0, 3.0, 0.0]


def test_rebuild_after_half_the_skin():
    v = VerletList(skin=0.2)
    assert not v.needs_rebuild(0.099**2)
    assert v.needs_rebuild(0.101**2)


@pytest.mark.parametrize("seed", range(5))
def test_wall_candidates_match_a_brute_force_over_every_wall_shape(seed):
    from graindem.neighbor.verlet import wall_candidates
    from graindem.walls import CYLINDER, DISC, PLANE, RECTANGLE, Walls

    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.05, 0.05, (3000, 3))
    radius = rng.uniform(0.001, 0.003, 3000)
    walls = Walls.create([[0, 0, -0.03], [0.02, 0, 0], [0, 0, 0], [0, 0.01, 0], [0, -0.02, 0.01]],
                         rng.normal(size=(5, 3)), shape=[PLANE, PLANE, CYLINDER, RECTANGLE, DISC],
                         size=[[0, 0], [0, 0], [0.045, 0], [0.02, 0.01], [0.015, 0]], edge=rng.normal(size=(5, 3)))
    skin = 0.002
    rows = [tuple(row) for row in wall_candidates(x, radius, walls, skin).tolist()]
    assert rows == sorted(rows, key=lambda row: (row[0], -1 - row[1]))  # by (i, k): the keys the remap merges
    found = set(rows)
    i, k = np.nonzero(radius[:, None] - walls.distance(x) > -skin)
    assert found == {(a, -1 - b) for a, b in zip(i.tolist(), k.tolist(), strict=True)}
    assert len(found) > 100


@pytest.mark.parametrize("chunks", [2, 3, 7])
def test_histories_carried_in_chunks_as_in_one(chunks):
    """The merge and the compaction split into ranges (one per thread) give what one range gives, also
    when a range starts between the rows of one particle or past the end of the old list."""
    rng = np.random.default_rng(chunks)
    n = 60
    every = np.array([(i, j) for i in range(n) for j in range(i + 1, n)])
    old = every[np.sort(rng.choice(len(every), 400, replace=False))]
    new = every[np.sort(rng.choice(len(every), 300, replace=False))]
    history = rng.random((len(old), NHIST))
    state = np.where(rng.random(len(old)) < 0.5, ACTING, IDLE).astype(np.int8)
    one_history, one_state = carry_rows.serial(old, history, state, new, n, 1)
    for carry in carry_rows:  # the serial twin and the parallel version give the same rows
        history_c, state_c = carry(old, history, state, new, n, chunks)
        assert np.array_equal(one_history, history_c) and np.array_equal(one_state, state_c)
    assert one_state.sum() > 0 and np.all(one_history[one_state == IDLE] == 0.0)
    for active in active_rows:
        for a, b in zip(active_rows.serial(old, history, state, 1), active(old, history, state, chunks), strict=True):
            assert np.array_equal(a, b)
    assert np.array_equal(active_rows.parallel(old, history, state, chunks)[0], old[state != IDLE])


def test_an_uneven_split_over_threads_searches_once(monkeypatch):
    """The pair buffer is shared out by ranges of particles: with the dense half of a system first, a buffer
    sized from the total pair count would overflow that half's share and repeat every search."""
    import graindem.neighbor.cell_list as cell_list
    from graindem.walls import Walls

    rng = np.random.default_rng(5)
    dense = rng.uniform(0.0, 0.3, (300, 3))
    sparse = rng.uniform(0.0, 3.0, (300, 3))
    x = np.concatenate([dense, sparse])
    radius = np.full(len(x), 0.02)
    searches = []
    inner = cell_list.find_pairs
    counted = inner._replace(parallel=lambda *args: searches.append(1) or inner.parallel(*args))
    monkeypatch.setattr(cell_list, "find_pairs", counted)
    v = VerletList(skin=0.01, threads=2)
    v.build(x, radius, Walls.create())  # the first search, without a list to size from, may run twice
    first = len(searches)
    for _ in range(4):
        v.build(x, radius, Walls.create())
    assert np.array_equal(v.pairs, brute_force_pairs(x, radius, 0.01))
    assert (v.pairs[:, 0] < 300).mean() > 0.9
    assert len(searches) - first == 4
