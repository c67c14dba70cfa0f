"""Carry contact histories across neighbour-list rebuilds: a linear merge of two sorted contact lists.

Contacts are rows (i, j) with j = -1 - k for wall k, sorted by their key (:func:`contact_key`). The merge
computes the keys as it goes: a rebuild then makes no key arrays, which at 32,000 particles took a fifth
of the carrying time and two arrays of the list's length at the rebuild's peak memory.
"""

import numpy as np
from numba import njit

from .contacts import ACTING, IDLE
from .law import ACTIVE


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


@njit(cache=True, error_model="numpy")
def active_rows(index, history):
    """(index, history) of the contacts whose history is active, in their order: what a rebuild carries
    over, so that the old and the new history never exist in full at once."""
    kept = 0
    for c in range(index.shape[0]):
        kept += history[c, ACTIVE] != 0.0
    kept_index = np.empty((kept, 2), np.int64)
    kept_history = np.empty((kept, history.shape[1]))
    row = 0
    for c in range(index.shape[0]):
        if history[c, ACTIVE] != 0.0:
            kept_index[row, 0] = index[c, 0]
            kept_index[row, 1] = index[c, 1]
            for k in range(history.shape[1]):
                kept_history[row, k] = history[c, k]
            row += 1
    return kept_index, kept_history


@njit(cache=True, error_model="numpy")
def carry_rows(old_index, old_history, new_index, n):
    """(history, state) of the contacts ``new_index``: each active row of ``old_history`` copied to the row
    of the same contact and marked ACTING, every other row zero and IDLE (a new candidate cannot be
    touching: it was farther apart than the skin). Both lists are sorted by key, ``n`` is above every
    particle and wall index. The rows are written once, without zeroing the array first."""
    width = old_history.shape[1]
    history = np.empty((new_index.shape[0], width))
    state = np.empty(new_index.shape[0], np.int8)
    a = 0
    n_old = old_index.shape[0]
    old_key = contact_key(old_index[0, 0], old_index[0, 1], n) if n_old else 0
    for b in range(new_index.shape[0]):
        key = contact_key(new_index[b, 0], new_index[b, 1], n)
        while a < n_old and old_key < key:
            a += 1
            if a < n_old:
                old_key = contact_key(old_index[a, 0], old_index[a, 1], n)
        carried = a < n_old and old_key == key and old_history[a, ACTIVE] != 0.0
        for k in range(width):
            history[b, k] = old_history[a, k] if carried else 0.0
        state[b] = ACTING if carried else IDLE
    return history, state
