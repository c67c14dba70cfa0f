"""Spheres against triangle meshes: the closest point of a triangle, which triangles of a mesh report a
contact, the handover of a contact's history from one triangle to the next, and the broad phase.

A triangle is a wall (shape TRIANGLE) with vertices a = point, b = a + edge, c = a + span and the unit
normal (b - a) x (c - a) / |.|. It is thin and touched from either side. The triangles of one mesh share
a ``body`` number (>= 0; -1 for every other wall), and only they are compared with one another.

**Which triangles report a contact.** A sphere near a mesh is nearest to each triangle at one point q_t.
The contacts it has with the mesh are the points where its distance to the surface is locally least; each
is reported once. Triangle t reports its point q_t unless

1. another triangle t' of the same mesh has the same closest point (|q_t' - q_t| <= eps) and a lower
   index: a contact on a shared edge or vertex belongs to the lowest-numbered triangle that holds it, or
2. another triangle t' holds q_t (its distance from q_t is at most eps/2) but is nearest to the sphere
   elsewhere: q_t is then not a local minimum of the distance (a "ghost" on the edge of a triangle
   beside the one under the sphere).

with eps = EPS_RELATIVE R_i. On a flat patch this leaves one contact however many triangles the sphere
overlaps (a face contact, or one on the edge or vertex right below it), at a concave crease two (one on
each side, each a local minimum), and beyond a convex edge one, on the edge, whose normal (x - q) / |x - q|
turns smoothly from one face's normal to the other's. The two thresholds differ by a factor of two so that
no rounding can make rules 1 and 2 both miss (no contact) or both pass (two contacts) the same pair. The
rule reads positions only, so it also holds where triangles share a vertex but not an edge; it does the work
LIGGGHTS does by giving each shared edge and vertex to one triangle (Kremmer and Favier 2001; Hu et al.
2013, Powder Technol. 241:40). A contact whose point is on the face is computed as against a plane (the
overlap R - |(x - a) . n|, the normal +-n), so that it equals a plane wall's to the last bits.

**History across triangles.** When a sphere rolls from one triangle onto its neighbour, the contact moves
from one row of the wall list to another. A row that starts to report in a step inherits the history (the
tangential spring, the rolling spring) of the nearest row of the same mesh and particle that acted in the
last step and no longer reports, if their points are within R_i of each other: friction does not reset at
an edge. LIGGGHTS copies the history between the triangles' slots in the same way (``fix
contacthistory/mesh``).
"""

import math

import numpy as np
from numba import njit, prange

from .layout import IDLE, INDEX, TRIANGLE
from .twins import twins
from .vec3 import add, axpy, dot, load, scale, sub

EPS_RELATIVE = 1e-9
"""Two closest points nearer than this many particle radii are the same contact point."""

GRID_CELLS = 2**21
"""The most cells of the broad phase's grid (16 MiB of counts), unless there are more than an eighth as many
particles (:func:`triangle_candidates`)."""

GAP_WIDTH = 7
"""Columns of the per-row geometry the mesh pass hands the wall loop: overlap h [m] (-inf: no contact),
unit normal (3), contact point on the surface q (3) [m]."""

FACE, EDGE, VERTEX = 0, 1, 2
"""Where on a triangle its closest point lies."""


@njit(cache=True, error_model="numpy", inline="always")
def closest_point(p, a, ab, ac):
    """(closest point of the triangle a, a + ab, a + ac to p, FACE / EDGE / VERTEX): the Voronoi-region
    walk of Ericson, Real-Time Collision Detection (2005), section 5.1.5."""
    ap = sub(p, a)
    d1 = dot(ab, ap)
    d2 = dot(ac, ap)
    if d1 <= 0.0 and d2 <= 0.0:
        return a, VERTEX
    bp = sub(ap, ab)
    d3 = dot(ab, bp)
    d4 = dot(ac, bp)
    if d3 >= 0.0 and d4 <= d3:
        return add(a, ab), VERTEX
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        return axpy(d1 / (d1 - d3), ab, a), EDGE
    cp = sub(ap, ac)
    d5 = dot(ab, cp)
    d6 = dot(ac, cp)
    if d6 >= 0.0 and d5 <= d6:
        return add(a, ac), VERTEX
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        return axpy(d2 / (d2 - d6), ac, a), EDGE
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:
        b = add(a, ab)
        return axpy((d4 - d3) / ((d4 - d3) + (d5 - d6)), sub(ac, ab), b), EDGE
    return p, FACE  # the projection: the caller computes it against the plane


@njit(cache=True, error_model="numpy", inline="always")
def triangle_gap(x, i, r_i, point, edge, span, normal, k):
    """(overlap h [m], unit normal from the triangle to the sphere, contact point q on the triangle [m]) of
    sphere i (radius r_i [m]) with triangle k. On the face: h = r_i - |(x - a) . n|, normal sign(...) n; on
    an edge or vertex: h = r_i - |x - q|, normal (x - q) / |x - q|."""
    p = load(x, i)
    a = load(point, k)
    q, where = closest_point(p, a, load(edge, k), load(span, k))
    if where == FACE:
        nk = load(normal, k)
        s = dot(sub(p, a), nk)
        if s < 0.0:
            return r_i + s, scale(nk, -1.0), axpy(-s, nk, p)
        return r_i - s, nk, axpy(-s, nk, p)
    d = sub(p, q)
    dist = math.sqrt(dot(d, d))
    if dist == 0.0:  # the centre on the edge: any normal will do; take the face's
        return r_i, load(normal, k), q
    return r_i - dist, scale(d, 1.0 / dist), q


@njit(cache=True, error_model="numpy", inline="always")
def _distance_to(p, point, edge, span, normal, k):
    """Distance [m] of the point p from triangle k."""
    a = load(point, k)
    q, where = closest_point(p, a, load(edge, k), load(span, k))
    if where == FACE:
        return abs(dot(sub(p, a), load(normal, k)))
    d = sub(p, q)
    return math.sqrt(dot(d, d))


@njit(cache=True, error_model="numpy", inline="always")
def _run_start(index, q):
    """The first row at or after q that begins a particle's rows (or the end of the list)."""
    n_rows = index.shape[0]
    while 0 < q < n_rows and index[q, 0] == index[q - 1, 0]:
        q += 1
    return q


@twins(cache=True, error_model="numpy")
def mesh_contacts(index, x, radius, shape, point, edge, span, normal, body, hist, state, gap, bound, n_chunks):
    """Which triangle rows of the wall list ``index`` (Q, 2) (rows (i, -1 - k), sorted) report a contact in
    this step, with their geometry in ``gap`` (Q, GAP_WIDTH) (h = -inf: no contact; rows of other walls are
    left alone), and the handover of history to rows that start to report (module docstring). ``hist`` and
    ``state`` are the wall contacts' history and state of the last step, changed in place by the handover.

    A row whose gap exceeds ``bound`` [m] (at least the largest gap at which the wall loop lets a contact act)
    takes no part: it cannot act, and it cannot be the nearer triangle that refuses a contact that can. A
    particle with fewer than two rows within the bound needs no decision at all.

    Chunks of rows are cut at particle boundaries, so each particle's rows are read and written by one
    thread: no races, and the same result for any number of chunks."""
    n_rows = index.shape[0]
    for c in prange(n_chunks):
        start = _run_start(index, c * n_rows // n_chunks)
        stop = _run_start(index, (c + 1) * n_rows // n_chunks)
        s = start
        while s < stop:
            i = index[s, 0]
            e = s
            while e < n_rows and index[e, 0] == i:
                e += 1
            _particle_rows(s, e, i, index, x, radius, shape, point, edge, span, normal, body, hist, state, gap, bound)
            s = e


@njit(cache=True, error_model="numpy")
def _particle_rows(s, e, i, index, x, radius, shape, point, edge, span, normal, body, hist, state, gap, bound):
    """The mesh pass (:func:`mesh_contacts`) over rows s to e of particle i."""
    eps = EPS_RELATIVE * radius[i]
    near = 0
    for q in range(s, e):
        k = -1 - index[q, 1]
        if shape[k] != TRIANGLE:
            continue
        h, nk, qp = triangle_gap(x, i, radius[i], point, edge, span, normal, k)
        gap[q, 0] = h
        for a in range(3):
            gap[q, 1 + a] = nk[a]
            gap[q, 4 + a] = qp[a]
        near += h > -bound
    if near < 2:
        return
    # decide every row from the closest points of all of them, then mark the refused (h = -inf)
    refused = np.zeros(e - s, np.bool_)
    for q in range(s, e):
        k = -1 - index[q, 1]
        if shape[k] != TRIANGLE or not gap[q, 0] > -bound:
            continue
        qp = (gap[q, 4], gap[q, 5], gap[q, 6])
        for q2 in range(s, e):
            k2 = -1 - index[q2, 1]
            if q2 == q or shape[k2] != TRIANGLE or body[k2] != body[k] or not gap[q2, 0] > -bound:
                continue
            d = sub((gap[q2, 4], gap[q2, 5], gap[q2, 6]), qp)
            if dot(d, d) <= eps * eps:
                if q2 < q:  # rows are sorted by wall index: the lower-numbered triangle holds the contact
                    refused[q - s] = True
                    break
            elif _distance_to(qp, point, edge, span, normal, k2) <= 0.5 * eps:
                refused[q - s] = True  # not a local minimum: k2 holds this point but is nearer elsewhere
                break
    for q in range(s, e):
        if refused[q - s]:
            gap[q, 0] = -math.inf
    # handover: a row that starts to report takes the history of the nearest one that stopped
    for q in range(s, e):
        k = -1 - index[q, 1]
        if shape[k] != TRIANGLE or refused[q - s] or state[q] != IDLE or not gap[q, 0] > -bound:
            continue
        donor = -1
        nearest = radius[i] * radius[i]
        for q2 in range(s, e):
            k2 = -1 - index[q2, 1]
            if shape[k2] != TRIANGLE or body[k2] != body[k] or not refused[q2 - s] or state[q2] == IDLE:
                continue
            d = sub((gap[q2, 4], gap[q2, 5], gap[q2, 6]), (gap[q, 4], gap[q, 5], gap[q, 6]))
            if dot(d, d) < nearest:
                nearest = dot(d, d)
                donor = q2
        if donor >= 0:
            for col in range(hist.shape[1]):
                hist[q, col] = hist[donor, col]
                hist[donor, col] = 0.0
            state[q] = state[donor]
            state[donor] = IDLE


@twins(cache=True, error_model="numpy")
def triangle_candidates(x, radius, shape, point, edge, span, normal, skin, cell):
    """(Q, 2) rows (i, -1 - k) for every particle i within ``skin`` [m] of touching triangle k, by triangle
    (the caller sorts them by particle).

    The broad phase bins the particles in a grid of cubes of side ``cell`` [m] (at least the largest radius
    plus the skin) over the box where the particles' bounding box and the triangles' (grown by that reach)
    overlap: particles elsewhere cannot touch a triangle, and grains that have left a hopper onto a wide
    catch plane do not stretch the grid. Each triangle visits the cells that its own grown bounding box
    overlaps and tests the particles in them exactly. A grid of more than GRID_CELLS cells (or 8 per particle,
    if more) takes coarser cells. Triangles are taken in parallel, each counting its rows before writing
    them, so the list is the same on every run."""
    n = x.shape[0]
    tri = np.flatnonzero(shape == TRIANGLE)
    m = tri.shape[0]
    if n == 0 or m == 0:
        return np.zeros((0, 2), INDEX)
    lo = np.empty(3)
    top = np.empty(3)
    for a in range(3):
        corners = np.concatenate((point[tri, a], point[tri, a] + edge[tri, a], point[tri, a] + span[tri, a]))
        lo[a] = max(x[:, a].min(), corners.min() - cell) - cell
        top[a] = min(x[:, a].max(), corners.max() + cell) + cell
        if top[a] <= lo[a]:
            return np.zeros((0, 2), INDEX)
    dims = np.empty(3, np.int64)
    limit = max(GRID_CELLS, 8 * n)
    while True:
        for a in range(3):
            dims[a] = int((top[a] - lo[a]) / cell) + 1
        if dims[0] * dims[1] * dims[2] <= limit:
            break
        cell *= 1.5
    n_cells = dims[0] * dims[1] * dims[2]
    # the particles inside the grid, sorted by cell (a counting sort)
    cell_of = np.full(n, -1, np.int64)
    first = np.zeros(n_cells + 1, np.int64)
    for p in range(n):
        ix = int(math.floor((x[p, 0] - lo[0]) / cell))
        iy = int(math.floor((x[p, 1] - lo[1]) / cell))
        iz = int(math.floor((x[p, 2] - lo[2]) / cell))
        if 0 <= ix < dims[0] and 0 <= iy < dims[1] and 0 <= iz < dims[2]:
            cell_of[p] = (ix * dims[1] + iy) * dims[2] + iz
            first[cell_of[p] + 1] += 1
    for c in range(n_cells):
        first[c + 1] += first[c]
    order = np.empty(first[n_cells], np.int64)
    fill = first[:-1].copy()
    for p in range(n):
        if cell_of[p] >= 0:
            order[fill[cell_of[p]]] = p
            fill[cell_of[p]] += 1
    counts = np.zeros(m + 1, np.int64)
    rows = np.empty((0, 2), INDEX)
    for t in prange(m):  # first count each triangle's rows, then write them where the counts put them
        counts[t + 1] = _near(t, tri[t], x, radius, point, edge, span, normal, skin, cell, lo, dims, first, order,
                              rows, -1)
    for t in range(m):
        counts[t + 1] += counts[t]
    rows = np.empty((counts[m], 2), INDEX)
    for t in prange(m):
        _near(t, tri[t], x, radius, point, edge, span, normal, skin, cell, lo, dims, first, order, rows, counts[t])
    return rows


@njit(cache=True, error_model="numpy")
def _near(t, k, x, radius, point, edge, span, normal, skin, cell, lo, dims, first, order, rows, base):
    """How many particles of the grid (``first``, ``order`` as :func:`triangle_candidates` builds them) are
    within ``skin`` of touching triangle k; with ``base`` >= 0 their rows are also written from row ``base``."""
    a = load(point, k)
    b = add(a, load(edge, k))
    c = add(a, load(span, k))
    lo_c = np.empty(3, np.int64)
    hi_c = np.empty(3, np.int64)
    for ax in range(3):
        low = min(a[ax], b[ax], c[ax]) - cell
        high = max(a[ax], b[ax], c[ax]) + cell
        lo_c[ax] = max(int(math.floor((low - lo[ax]) / cell)), 0)
        hi_c[ax] = min(int(math.floor((high - lo[ax]) / cell)), dims[ax] - 1)
    found = 0
    for ix in range(lo_c[0], hi_c[0] + 1):
        for iy in range(lo_c[1], hi_c[1] + 1):
            for iz in range(lo_c[2], hi_c[2] + 1):
                cc = (ix * dims[1] + iy) * dims[2] + iz
                for s in range(first[cc], first[cc + 1]):
                    p = order[s]
                    if _distance_to(load(x, p), point, edge, span, normal, k) < radius[p] + skin:
                        if base >= 0:
                            rows[base + found, 0] = p
                            rows[base + found, 1] = -1 - k
                        found += 1
    return found

