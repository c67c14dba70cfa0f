"""Where a particle meets a wall: the overlap and normal of a sphere against a plane or inside a cylinder,
and the candidate particle-wall contacts of the neighbour list."""

import math

import numpy as np
from numba import njit

from .layout import CYLINDER, INDEX, PLANE, RECTANGLE, TRIANGLE
from .vec3 import axpy, cross, dot, load, scale, sub


@njit(cache=True, error_model="numpy", inline="always")
def wall_gap(x, i, r_i, point, normal, shape, size, edge, k):
    """(overlap h [m], unit normal from the wall to the particle) of sphere i (radius r_i [m]) with wall k:

    * a plane through point[k] with normal[k]: h = r_i - (x - p) . n;
    * a cylinder of radius size[k, 0] about the axis through point[k] along normal[k], with the particle
      inside: h = r_i + rho - R (rho the distance of the centre from the axis; the normal points back
      towards the axis);
    * a rectangle (half-widths size[k] along edge[k] and normal x edge) or a disc (radius size[k, 0])
      centred on point[k] in the plane of normal[k]: a thin plate; h = r_i - |x - q| with q the point of
      the plate closest to the centre (on its face, or its edge or corner for a sphere beside it)."""
    d = sub(load(x, i), load(point, k))
    nk = load(normal, k)
    kind = shape[k]
    if kind == PLANE:
        return r_i - dot(d, nk), nk
    along = dot(d, nk)
    radial = axpy(-along, nk, d)
    rho = math.sqrt(dot(radial, radial))
    if kind == CYLINDER:
        if rho == 0.0:  # on the axis: every direction is as far from the wall; take one across the axis
            across = (nk[1], -nk[0], 0.0) if abs(nk[2]) < 0.9 else (0.0, nk[2], -nk[1])
            return r_i - size[k, 0], scale(across, -1.0 / math.sqrt(dot(across, across)))
        return r_i + rho - size[k, 0], scale(radial, -1.0 / rho)
    # a plate: the offset from its closest point, in its plane and along its normal
    if kind == RECTANGLE:
        ek = load(edge, k)
        fk = cross(nk, ek)
        u = dot(radial, ek)
        v = dot(radial, fk)
        beyond = axpy(u - min(max(u, -size[k, 0]), size[k, 0]), ek,
                      scale(fk, v - min(max(v, -size[k, 1]), size[k, 1])))
    else:
        beyond = scale(radial, 1.0 - size[k, 0] / rho) if rho > size[k, 0] else (0.0, 0.0, 0.0)
    offset = axpy(along, nk, beyond)
    gap = math.sqrt(dot(offset, offset))
    if gap == 0.0:  # the centre on the plate: push it off along the normal
        return r_i, nk
    return r_i - gap, scale(offset, 1.0 / gap)


@njit(cache=True, error_model="numpy")
def wall_candidates(x, radius, point, normal, shape, size, edge, skin):
    """(Q, 2) rows (i, -1 - k) (:data:`graindem._kernels.layout.INDEX`) for every particle i closer than skin to
    touching wall k, sorted by (i, k); triangles are left to :func:`graindem._kernels.triangles.triangle_candidates`.

    A plane, the common wall, takes a loop of its own with its gap written out (the plane case of
    :func:`wall_gap`): through the general function, whose other shapes return a normal too, the search took
    14 times as long (1.9 ms per rebuild for 8000 particles and five planes)."""
    n = x.shape[0]
    walls = np.flatnonzero(shape != TRIANGLE)  # a mesh's: graindem._kernels.triangles.triangle_candidates
    m = walls.shape[0]
    near = np.zeros((n, m), np.bool_)
    count = 0
    for w in range(m):
        k = walls[w]
        if shape[k] == PLANE:
            pk = load(point, k)
            nk = load(normal, k)
            for i in range(n):
                if radius[i] - dot(sub(load(x, i), pk), nk) > -skin:
                    near[i, w] = True
                    count += 1
        else:
            for i in range(n):
                h, _ = wall_gap(x, i, radius[i], point, normal, shape, size, edge, k)
                if h > -skin:
                    near[i, w] = True
                    count += 1
    out = np.empty((count, 2), INDEX)
    q = 0
    for i in range(n):
        for w in range(m):
            if near[i, w]:
                out[q, 0] = i
                out[q, 1] = -1 - walls[w]
                q += 1
    return out
