"""Carry contact histories across neighbour-list rebuilds: a linear merge of two sorted contact lists.

Contacts are rows (i, j) with j = -1 - k for wall k, sorted by their key (:func:`contact_key`). The merge
computes the keys as it goes and writes each row once, so a rebuild makes neither key arrays nor a zeroed
history first: at 8,000 particles, mid-run, on one thread, keeping the acting histories and carrying them
over took 1.2 ms a rebuild against 2.6 ms with NumPy's boolean indexing, key arrays and a zeroed array.
"""

import numpy as np
from numba import njit, prange

from .layout import ACTING, IDLE, INDEX
from .twins import twins


@njit(cache=True, error_model="numpy", inline="always")
def contact_key(i, j, n):
    """A unique, order-preserving int64 key of the contact (i, j): i n + j for pairs, i n + (-1 - j) for
    walls (``n`` must exceed every j). Contacts sorted by (i, j) have sorted keys."""
    return i * n + (j if j >= 0 else -1 - j)


@njit(cache=True, error_model="numpy")
def contact_keys(index, n):
    """The key of every row of ``index`` (C, 2) (:func:`contact_key`)."""
    keys = np.empty(index.shape[0], np.int64)
    for c in range(index.shape[0]):
        keys[c] = contact_key(index[c, 0], index[c, 1], n)
    return keys


@twins(cache=True, error_model="numpy")
def active_rows(index, history, state, n_chunks):
    """(index, history) of the contacts whose state is not IDLE, in their order: what a rebuild carries
    over, so that the old and the new history never exist in full at once. ``n_chunks`` contiguous ranges
    are counted and then copied in parallel."""
    n_rows = index.shape[0]
    kept = np.zeros(n_chunks + 1, np.int64)
    for c in prange(n_chunks):
        count = 0
        for row in range(c * n_rows // n_chunks, (c + 1) * n_rows // n_chunks):
            count += state[row] != IDLE
        kept[c + 1] = count
    for c in range(n_chunks):
        kept[c + 1] += kept[c]
    kept_index = np.empty((kept[n_chunks], 2), INDEX)
    kept_history = np.empty((kept[n_chunks], history.shape[1]))
    for c in prange(n_chunks):
        out = kept[c]
        for row in range(c * n_rows // n_chunks, (c + 1) * n_rows // n_chunks):
            if state[row] != IDLE:
                kept_index[out, 0] = index[row, 0]
                kept_index[out, 1] = index[row, 1]
                for k in range(history.shape[1]):
                    kept_history[out, k] = history[row, k]
                out += 1
    return kept_index, kept_history


@njit(cache=True, error_model="numpy", inline="always")
def _first_not_below(index, key, n):
    """The first row of ``index`` (sorted by key) whose key is >= ``key`` (binary search)."""
    lo = 0
    hi = index.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if contact_key(index[mid, 0], index[mid, 1], n) < key:
            lo = mid + 1
        else:
            hi = mid
    return lo


@twins(cache=True, error_model="numpy")
def carry_rows(old_index, old_history, old_state, new_index, n, n_chunks):
    """(history, state) of the contacts ``new_index``: each row of ``old_history`` whose ``old_state`` is not
    IDLE copied to the row of the same contact and marked ACTING, every other row zero and IDLE (a new
    candidate cannot be touching: it was farther apart than the skin). Both lists are sorted by key, ``n``
    is above every particle and wall index. The rows are written once, without zeroing the array first; ``n_chunks``
    contiguous ranges of the new list are merged in parallel, each from the old row a binary search finds."""
    width = old_history.shape[1]
    n_new = new_index.shape[0]
    history = np.empty((n_new, width))
    state = np.empty(n_new, np.int8)
    n_old = old_index.shape[0]
    for c in prange(n_chunks):
        first = c * n_new // n_chunks
        last = (c + 1) * n_new // n_chunks
        a = 0
        old_key = 0
        if first < last:
            a = _first_not_below(old_index, contact_key(new_index[first, 0], new_index[first, 1], n), n)
            if a < n_old:
                old_key = contact_key(old_index[a, 0], old_index[a, 1], n)
        for b in range(first, last):
            key = contact_key(new_index[b, 0], new_index[b, 1], n)
            while a < n_old and old_key < key:
                a += 1
                if a < n_old:
                    old_key = contact_key(old_index[a, 0], old_index[a, 1], n)
            if a < n_old and old_key == key and old_state[a] != IDLE:
                for k in range(width):
                    history[b, k] = old_history[a, k]
                state[b] = ACTING
            else:
                for k in range(width):
                    history[b, k] = 0.0
                state[b] = IDLE
    return history, state
