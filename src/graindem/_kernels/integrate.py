"""Integration primitives over particle arrays: kicks, drifts, and the total force.

``planar`` (2D) touches only the x, y components of velocities and the z component of angular
velocities, so that in 2D the z coordinate and the in-plane spin components stay exactly zero.
Fixed particles have zero inverse mass and inertia: kicks leave them alone and drifts move them with
their given velocity.

The loops over a range of particles count with unsigned integers: a signed index that Numba cannot prove
non-negative gets a test for negative (wrap-around) indices at every access.

On several threads, kicks and drifts run in one contiguous range of particles per thread (the ranges in
which the force sum, also by particle, splits its work). On one thread they run without a parallel region,
which is faster there. The measurements behind these choices are in ``docs/performance.md``.
"""

import math

import numpy as np
from numba import njit, prange

from .twins import twins


@njit(cache=True, error_model="numpy", inline="always")
def _kick_range(v, w, f_total, t_total, inv_mass, inv_inertia, tau, planar, bound, start, stop):
    """The kick of particles start ... stop - 1; with ``bound``, returns their largest |v| + tau |F|/m after it
    [m/s] (else 0: LLVM unswitches the loop into one without the two square roots a particle, a third faster)."""
    nv = 2 if planar else 3
    fastest = 0.0
    for i in range(np.uint64(start), np.uint64(stop)):
        v2 = 0.0
        a2 = 0.0
        for k in range(nv):
            a = f_total[i, k] * inv_mass[i]
            v[i, k] += tau * a
            v2 += v[i, k] * v[i, k]
            a2 += a * a
        for k in range(3):
            if planar and k < 2:
                continue
            w[i, k] += tau * t_total[i, k] * inv_inertia[i]
        if bound:
            speed = math.sqrt(v2) + tau * math.sqrt(a2)
            if speed > fastest:
                fastest = speed
    return fastest


@njit(cache=True, error_model="numpy", inline="always")
def _drift_range(x, v, dt, x_ref, start, stop):
    """The drift of particles start ... stop - 1; returns (their largest squared displacement from x_ref,
    True if their x and v are finite)."""
    worst = 0.0
    finite = True
    for i in range(np.uint64(start), np.uint64(stop)):
        d2 = 0.0
        for k in range(3):
            x[i, k] += dt * v[i, k]
            d = x[i, k] - x_ref[i, k]
            d2 += d * d
            if not (math.isfinite(x[i, k]) and math.isfinite(v[i, k])):
                finite = False
        if d2 > worst:
            worst = d2
    return worst, finite


@njit(cache=True, error_model="numpy")
def _kick_serial(v, w, f_total, t_total, inv_mass, inv_inertia, tau, planar, bound):
    return _kick_range(v, w, f_total, t_total, inv_mass, inv_inertia, tau, planar, bound, 0, v.shape[0])


@njit(cache=True, error_model="numpy", parallel=True)
def _kick_chunks(v, w, f_total, t_total, inv_mass, inv_inertia, tau, planar, bound, n_chunks):
    n = v.shape[0]
    fastest = np.zeros(n_chunks)
    for c in prange(n_chunks):
        fastest[c] = _kick_range(v, w, f_total, t_total, inv_mass, inv_inertia, tau, planar, bound,
                                 c * n // n_chunks, (c + 1) * n // n_chunks)
    return fastest.max()


@njit(cache=True, error_model="numpy")
def _drift_serial(x, v, dt, x_ref):
    return _drift_range(x, v, dt, x_ref, 0, x.shape[0])


@njit(cache=True, error_model="numpy", parallel=True)
def _drift_chunks(x, v, dt, x_ref, n_chunks):
    n = x.shape[0]
    worst = np.zeros(n_chunks)
    finite = np.ones(n_chunks, np.bool_)
    for c in prange(n_chunks):
        worst[c], finite[c] = _drift_range(x, v, dt, x_ref, c * n // n_chunks, (c + 1) * n // n_chunks)
    return worst.max(), finite.all()


def kick(v, w, f_total, t_total, inv_mass, inv_inertia, tau, planar, n_chunks=1, bound=True):
    """v += tau F/m and omega += tau T/I over a time tau [s], split into ``n_chunks`` contiguous ranges of
    particles for as many threads (the result does not depend on their number).

    Returns the largest |v| + tau |F|/m after the kick [m/s]: after the first half kick of velocity
    Verlet, an upper bound of every speed predicted for the end of the step (0 without ``bound``, for a kick
    whose bound nothing reads).
    """
    if n_chunks == 1:
        return _kick_serial(v, w, f_total, t_total, inv_mass, inv_inertia, tau, planar, bound)
    return _kick_chunks(v, w, f_total, t_total, inv_mass, inv_inertia, tau, planar, bound, n_chunks)


def integration_kernels(n_chunks: int) -> tuple:
    """The compiled kernels that :func:`kick` and :func:`drift` call on ``n_chunks`` chunks."""
    return (_kick_serial, _drift_serial) if n_chunks == 1 else (_kick_chunks, _drift_chunks)


def drift(x, v, dt, x_ref, n_chunks=1):
    """x += dt v, split as :func:`kick`. Returns (largest squared displacement from x_ref [m^2], True if
    every x and v is finite)."""
    if n_chunks == 1:
        return _drift_serial(x, v, dt, x_ref)
    return _drift_chunks(x, v, dt, x_ref, n_chunks)


@twins(cache=True, error_model="numpy")
def total_forces(f_pool, t_pool, first, mass, inv_mass, gravity):
    """Sum the per-chunk contact force and torque buffers (the C chunks of pools (C + 1, n, 3) that start
    at slot ``first``: :func:`graindem._kernels.contacts.chunk_buffer`) into chunk 0, in chunk order (the
    same result on every run), and add the weight m g of every free particle [N]. One pass per chunk (a
    pass over contiguous rows runs twice as fast as one loop over the chunks per particle); the weight is
    added in the pass of the last chunk, as (sum + chunk) + m g, the order of a pass of its own after the sums
    (``docs/performance.md``)."""
    n = f_pool.shape[1]
    slots = f_pool.shape[0]
    f_total = f_pool[first]
    t_total = t_pool[first]
    for c in range(1, slots - 2):
        f_chunk = f_pool[(first + c) % slots]
        t_chunk = t_pool[(first + c) % slots]
        for i in prange(n):
            u = np.uint64(i)
            for k in range(3):
                f_total[u, k] += f_chunk[u, k]
                t_total[u, k] += t_chunk[u, k]
    # the last chunk (none with one chunk) and the weight in one pass
    several = slots > 2
    f_last = f_pool[(first + slots - 2) % slots]
    t_last = t_pool[(first + slots - 2) % slots]
    for i in prange(n):
        u = np.uint64(i)
        s = _weight(mass, inv_mass, u)
        for k in range(3):
            f = f_total[u, k] + f_last[u, k] if several else f_total[u, k]
            f_total[u, k] = f + s * gravity[k]
            if several:
                t_total[u, k] += t_last[u, k]


@njit(cache=True, error_model="numpy", inline="always")
def _weight(mass, inv_mass, u):
    """Mass of particle u for its weight [kg]: 0 for a fixed particle."""
    return mass[u] if inv_mass[u] > 0.0 else 0.0
