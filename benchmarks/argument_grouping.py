"""What grouping the contact loops' arguments would cost: the dispatch of one call to a compiled function with the
pair loop's 29 arrays given one by one, against the same arrays in two named tuples and a tuple (bodies,
contacts, the rest), built per call or once. The loops' bodies would be the same (the tuples unpacked before the
parallel loop); the difference is Numba's typing of the arguments at every call, twice per step.

    .venv/bin/python benchmarks/argument_grouping.py

Prints microseconds per call, three rounds (docs/performance.md).
"""

import time
from typing import NamedTuple

import numpy as np
from numba import njit

ARRAYS = [np.zeros((8000, 3)) for _ in range(20)] + [np.zeros(8000) for _ in range(9)]
CALLS = 20000


@njit
def flat(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, a22,
         a23, a24, a25, a26, a27, a28):
    return a0[0, 0] + a28[0]


class Bodies(NamedTuple):
    x: np.ndarray
    v: np.ndarray
    w: np.ndarray
    f_prev: np.ndarray
    t_prev: np.ndarray
    radius: np.ndarray
    inv_mass: np.ndarray
    inv_inertia: np.ndarray
    material: np.ndarray


class Contacts(NamedTuple):
    index: np.ndarray
    history: np.ndarray
    state: np.ndarray
    live: np.ndarray
    report: np.ndarray


@njit
def grouped(bodies, contacts, rest):
    return bodies.x[0, 0] + contacts.index[0, 0] + rest[0][0, 0]


def per_call(call) -> float:
    start = time.perf_counter()
    for _ in range(CALLS):
        call()
    return (time.perf_counter() - start) / CALLS * 1e6


def main() -> None:
    bodies, contacts, rest = Bodies(*ARRAYS[:9]), Contacts(*ARRAYS[9:14]), tuple(ARRAYS[14:])
    flat(*ARRAYS)
    grouped(bodies, contacts, rest)
    for _ in range(3):
        one_by_one = per_call(lambda: flat(*ARRAYS))
        built = per_call(lambda: grouped(Bodies(*ARRAYS[:9]), Contacts(*ARRAYS[9:14]), tuple(ARRAYS[14:])))
        kept = per_call(lambda: grouped(bodies, contacts, rest))
        print(f"one by one {one_by_one:.1f} us, grouped and built per call {built:.1f} us, grouped once {kept:.1f} us")


if __name__ == "__main__":
    main()
