"""The surfaces of the mesh examples and experiments, built with numpy: a conical hopper, a flat-bottomed silo,
a mixer's bowl and paddle (``examples/meshes/make_meshes.py`` writes them as the STL files that ship with the
examples; the experiments write and read them back, so that they go through the STL reader).

Every surface is made of shared vertices (welded), wound consistently, with the normals (b - a) x (c - a)
facing the grains: into the containers (towards the axis on their walls, up on their floors) and out of the
paddle. z is up; every axis of revolution is the z axis. Dimensions in metres:

* hopper: outlet diameter D0 = 0.012 at z = 0, cone half-angle 30 degrees from the vertical, widening to
  0.060 at z = HOPPER_CONE = 0.041569; on it a vertical cylinder of diameter 0.060 and height 0.050. Open at
  the outlet and the top; 48 segments around, the cone's rings spaced geometrically; 3648 triangles.
* silo: diameter 0.040, height 0.120, flat floor at z = 0 (concentric rings); open top; 4800 triangles.
* bowl: diameter 0.080, height 0.040, the silo's floor; 1152 triangles.
* paddle: two crossed blades, each a box 0.060 long, 0.002 thick and 0.008 high (along z), along x and y,
  crossing at the origin, fused into one closed surface; 356 triangles.
"""

from __future__ import annotations

import math
from pathlib import Path

import meshio
import numpy as np

SEGMENTS = 48
"""Segments around every surface of revolution."""

HOPPER_OUTLET = 0.012  # D0 [m]
HOPPER_HALF_ANGLE = 30.0  # [degrees] from the vertical
HOPPER_DIAMETER = 0.060  # of the cone's top and of the cylinder [m]
HOPPER_CYLINDER = 0.050  # height of the cylinder [m]
HOPPER_CONE = (HOPPER_DIAMETER - HOPPER_OUTLET) / 2.0 / math.tan(math.radians(HOPPER_HALF_ANGLE))  # [m]

SILO_DIAMETER, SILO_HEIGHT = 0.040, 0.120  # [m]
BOWL_DIAMETER, BOWL_HEIGHT = 0.080, 0.040  # [m]
BLADE_LENGTH, BLADE_THICKNESS, BLADE_HEIGHT = 0.060, 0.002, 0.008  # [m]


def parallelograms(origin, u, v, nu: int, nv: int) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) of a flat patch of nu x nv parallelograms origin + i u + j v [m], each split along its
    diagonal, wound so that the normal is u x v (a triangulated floor, wall or incline)."""
    o, du, dv = (np.asarray(x, dtype=np.float64) for x in (origin, u, v))
    vertices = np.array([o + i * du + j * dv for j in range(nv + 1) for i in range(nu + 1)])
    faces = []
    for j in range(nv):
        for i in range(nu):
            a = j * (nu + 1) + i
            faces += [[a, a + 1, a + nu + 2], [a, a + nu + 2, a + nu + 1]]
    return vertices, np.array(faces)


def revolve(profile: list[tuple[float, float, int]]) -> tuple[np.ndarray, np.ndarray]:
    """A surface of revolution about z: ``profile`` is its rings in order, each (r [m], z [m], segments), a
    ring with r = 0 being one vertex. Consecutive rings are stitched by walking round both in angle, so rings
    of different segment counts join without gaps; the triangles' normals are t x e_theta, t the profile's
    direction (towards the axis on a wall climbed upwards, up on a floor walked outwards)."""
    points: list[np.ndarray] = []
    loops: list[tuple[np.ndarray, np.ndarray]] = []
    for r, z, n in profile:
        start = sum(len(p) for p in points)
        if r == 0.0:
            points.append(np.array([[0.0, 0.0, z]]))
            loops.append((np.array([start]), np.array([0.0])))
            continue
        angle = 2.0 * math.pi * np.arange(n) / n
        points.append(np.column_stack([r * np.cos(angle), r * np.sin(angle), np.full(n, z)]))
        loops.append((start + np.arange(n), angle))
    faces = []
    for (a, angle_a), (b, angle_b) in zip(loops[:-1], loops[1:], strict=True):
        faces += _stitch(a, angle_a, b, angle_b)
    return np.concatenate(points), np.array(faces, dtype=np.int64)


def _stitch(a: np.ndarray, angle_a: np.ndarray, b: np.ndarray, angle_b: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles between loop ``a`` and the next loop ``b`` of a profile (vertex indices and their angles,
    increasing from 0), each wound (a_i, b_j, next): at each step advance along whichever loop's next vertex
    comes first in angle; a loop of one vertex (the axis) is a fan's hub."""
    na, nb = len(a), len(b)
    if na == 1:
        return [(a[0], b[j], b[(j + 1) % nb]) for j in range(nb)]
    if nb == 1:
        return [(a[i], b[0], a[(i + 1) % na]) for i in range(na)]
    next_a = np.append(angle_a[1:], 2.0 * math.pi)
    next_b = np.append(angle_b[1:], 2.0 * math.pi)
    faces, i, j = [], 0, 0
    while i < na or j < nb:
        if j == nb or (i < na and next_a[i] <= next_b[j]):
            faces.append((a[i], b[j % nb], a[(i + 1) % na]))
            i += 1
        else:
            faces.append((a[i % na], b[j], b[(j + 1) % nb]))
            j += 1
    return faces


def _rings_up(r: float, z0: float, z1: float, n: int) -> list[tuple[float, float, int]]:
    """Rings of a vertical wall of radius ``r`` from z0 to z1, spaced about as far apart as the segments
    (2 pi r / n), the first at z0 left out (it is the ring below's last)."""
    k = max(1, round((z1 - z0) / (2.0 * math.pi * r / n)))
    return [(r, z0 + (z1 - z0) * i / k, n) for i in range(1, k + 1)]


def _floor(radius: float, n: int) -> list[tuple[float, float, int]]:
    """Rings of a flat disc at z = 0 from the centre out to ``radius`` (its rim the last ring, of ``n``
    segments), spaced about as far apart as the rim's segments, segments in proportion to the radius."""
    k = max(1, round(radius / (2.0 * math.pi * radius / n)))
    return [(0.0, 0.0, 1)] + [(radius * i / k, 0.0, max(6, round(n * i / k / 6) * 6)) for i in range(1, k + 1)]


def hopper() -> tuple[np.ndarray, np.ndarray]:
    """The conical hopper with its cylinder on top, open at both ends (the module docstring's dimensions)."""
    r0, r1, n = HOPPER_OUTLET / 2.0, HOPPER_DIAMETER / 2.0, SEGMENTS
    sin = math.sin(math.radians(HOPPER_HALF_ANGLE))
    # up the slope each ring is one segment (2 pi r / n) further on: r grows by (1 + 2 pi sin / n) a ring
    k = max(1, round(math.log(r1 / r0) / math.log(1.0 + 2.0 * math.pi * sin / n)))
    radii = r0 * (r1 / r0) ** (np.arange(k + 1) / k)
    cone = [(float(r), float((r - r0) / (r1 - r0) * HOPPER_CONE), n) for r in radii]
    return revolve(cone + _rings_up(r1, HOPPER_CONE, HOPPER_CONE + HOPPER_CYLINDER, n))


def open_cylinder(diameter: float, height: float) -> tuple[np.ndarray, np.ndarray]:
    """A cylinder with a flat floor at z = 0, open at the top (the silo and the bowl)."""
    r = diameter / 2.0
    return revolve(_floor(r, SEGMENTS) + _rings_up(r, 0.0, height, SEGMENTS))


def paddle() -> tuple[np.ndarray, np.ndarray]:
    """The two crossed blades, fused: the boundary of the union of cells of a grid whose lines run along
    every edge of both boxes, each boundary quad split in two, wound outwards."""
    half, thin = BLADE_LENGTH / 2.0, BLADE_THICKNESS / 2.0
    arm = np.linspace(thin, half, 8)  # 7 cells of 4.1 mm along each arm
    lines = np.concatenate([-arm[::-1], arm])  # x and y grid lines; the middle cell is the crossing
    zs = np.linspace(-BLADE_HEIGHT / 2.0, BLADE_HEIGHT / 2.0, 3)
    m, mz = len(lines) - 1, len(zs) - 1
    centre = (lines[:-1] + lines[1:]) / 2.0
    in_arm = np.abs(centre) < thin  # the cell row/column inside the other blade's thickness
    solid = np.zeros((m + 2, m + 2, mz + 2), bool)  # padded by one empty cell all round
    solid[1:-1, 1:-1, 1:-1] = (in_arm[:, None] | in_arm[None, :])[:, :, None]
    node = np.arange((m + 1) ** 2 * (mz + 1)).reshape(m + 1, m + 1, mz + 1)
    gx, gy, gz = np.meshgrid(lines, lines, zs, indexing="ij")
    points = np.column_stack([gx.ravel(), gy.ravel(), gz.ravel()])
    faces = []
    for axis in range(3):
        step = np.zeros(3, int)
        step[axis] = 1
        other = [d for d in range(3) if d != axis]
        for cell in np.argwhere(solid):
            for sign in (1, -1):
                if solid[tuple(cell + sign * step)]:
                    continue
                # the face between this cell and the empty one: its four nodes, cell index - 1 for the padding
                corner = cell - 1 + (step if sign > 0 else 0)
                u, v = np.eye(3, dtype=int)[other[0]], np.eye(3, dtype=int)[other[1]]
                quad = [node[tuple(corner)], node[tuple(corner + u)], node[tuple(corner + u + v)],
                        node[tuple(corner + v)]]
                # u x v is +axis when (axis, u, v) is cyclic; wind the quad so its normal is sign * axis
                cyclic = (other[0] - axis) % 3 == 1
                if cyclic != (sign > 0):
                    quad = quad[::-1]
                faces += [(quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])]
    used, which = np.unique(np.array(faces), return_inverse=True)
    return points[used], which.reshape(-1, 3)


def write_stl(path: Path, points: np.ndarray, faces: np.ndarray) -> Path:
    """Binary STL by meshio; check that it is binary (84 + 50 bytes a triangle) and reads back."""
    meshio.write(path, meshio.Mesh(points, [("triangle", faces)]), file_format="stl", binary=True)
    size = path.stat().st_size
    assert size == 84 + 50 * len(faces), f"{path}: {size} bytes is not binary STL of {len(faces)} triangles"
    assert int.from_bytes(path.read_bytes()[80:84], "little") == len(faces)
    back = meshio.read(path)
    assert sum(len(block.data) for block in back.cells if block.type == "triangle") == len(faces)
    return path
