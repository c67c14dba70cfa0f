"""Integration primitives over particle arrays: kicks, drifts, and the total force.

``planar`` (2D) touches only the x, y components of velocities and the z component of angular
velocities, so that in 2D the z coordinate and the in-plane spin components stay exactly zero.
Fixed particles have zero inverse mass and inertia: kicks leave them alone and drifts move them with
their given velocity.

Kicks and drifts are serial: split into chunks for threads (``parallel=True``) they ran slower here, also
on two threads (measured: a kick over 8000 particles 32 us serial, 36 us in two chunks on two threads);
they stream memory and take under a tenth of a step.
"""

import math

from numba import njit, prange


@njit(cache=True, error_model="numpy")
def kick(v, w, f_total, t_total, inv_mass, inv_inertia, tau, planar):
    """v += tau F/m and omega += tau T/I over a time tau [s].

    Returns the largest |v| + tau |F|/m after the kick [m/s]: after the first half kick of velocity
    Verlet, an upper bound of every speed predicted for the end of the step.
    """
    nv = 2 if planar else 3
    fastest = 0.0
    for i in range(v.shape[0]):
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
        bound = math.sqrt(v2) + tau * math.sqrt(a2)
        if bound > fastest:
            fastest = bound
    return fastest


@njit(cache=True, error_model="numpy")
def drift(x, v, dt, x_ref):
    """x += dt v. Returns (largest squared displacement from x_ref [m^2], True if every x and v is finite)."""
    worst = 0.0
    finite = True
    for i in range(x.shape[0]):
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


@njit(cache=True, error_model="numpy", parallel=True)
def total_forces(f_pool, t_pool, first, mass, inv_mass, gravity):
    """Sum the per-chunk contact force and torque buffers (the C chunks of pools (C + 1, n, 3) that start
    at slot ``first``: :func:`graindem._kernels.contacts.chunk_buffer`) into chunk 0, in chunk order (the
    same result on every run), and add the weight m g of every free particle [N]. One pass per chunk: a
    pass over contiguous rows ran twice as fast as one loop over the chunks per particle (8000 particles,
    two threads: 19 against 36 us)."""
    n = f_pool.shape[1]
    slots = f_pool.shape[0]
    f_total = f_pool[first]
    t_total = t_pool[first]
    for c in range(1, slots - 1):
        f_chunk = f_pool[(first + c) % slots]
        t_chunk = t_pool[(first + c) % slots]
        for i in prange(n):
            for k in range(3):
                f_total[i, k] += f_chunk[i, k]
                t_total[i, k] += t_chunk[i, k]
    for i in prange(n):
        s = mass[i] if inv_mass[i] > 0.0 else 0.0
        for k in range(3):
            f_total[i, k] += s * gravity[k]
