"""The triangle meshes that ship with the examples, written as binary STL in SI metres (nothing downloaded);
the surfaces are built by :mod:`graindem.experiments.shapes`, which the experiments use too.

    python examples/meshes/make_meshes.py [FOLDER]      # default: this script's folder

Every surface is built with numpy from shared vertices (welded), wound consistently, with the normals
(b - a) x (c - a) facing the grains: into the containers (towards the axis on their walls, up on their
floors) and out of the paddle. z is up; every axis of revolution is the z axis.

``hopper.stl``  conical hopper, open at the outlet and at the top
    outlet diameter D0 = 0.012 m at z = 0; cone half-angle 30 degrees from the vertical; the cone widens to
    0.060 m at z = H_CONE = (0.030 - 0.006) / tan(30 deg) = 0.041569 m (slant length 0.048 m); on top of it a
    vertical cylinder of diameter 0.060 m and height 0.050 m, up to z = 0.091569 m. 48 segments around;
    the cone's rings are spaced geometrically (each quad as long up the slope as it is wide), 3648 triangles.
``silo.stl``  flat-bottomed cylindrical silo, open at the top
    diameter 0.040 m, height 0.120 m, flat floor at z = 0 (a disc of concentric rings, 48 segments at the
    rim down to 6 round the centre). 4800 triangles.
``paddle.stl``  mixer paddle, closed (watertight)
    two crossed flat blades, each a box 0.060 m long x 0.002 m thick x 0.008 m high (along z), one along x
    and one along y, crossing at the origin and centred on it (x, y in [-0.03, 0.03], z in [-0.004, 0.004]).
    The two boxes are fused into one closed surface (their union: no faces hidden inside the other blade).
    356 triangles.
``bowl.stl``  mixer bowl, open at the top
    diameter 0.080 m, height 0.040 m, flat floor at z = 0 (concentric rings as the silo's). 1152 triangles.

The script checks what it writes: each surface's edges are shared by two triangles running through them in
opposite directions (consistent winding) except the rims of its openings, and the file on disk is binary
STL (80-byte header, triangle count, 50 bytes a triangle).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from graindem.experiments.shapes import (
    BLADE_HEIGHT,
    BLADE_LENGTH,
    BLADE_THICKNESS,
    BOWL_DIAMETER,
    BOWL_HEIGHT,
    SEGMENTS,
    SILO_DIAMETER,
    SILO_HEIGHT,
    hopper,
    open_cylinder,
    paddle,
    write_stl,
)


def check(name: str, points: np.ndarray, faces: np.ndarray, free_edges: int, grain_side=None,
          volume: float | None = None) -> None:
    """Refuse a surface that is not welded, manifold and consistently wound with ``free_edges`` rim edges;
    an open one whose normals do not face the grains (``grain_side(centroids)``: vectors pointing at them),
    a closed one whose enclosed volume (divergence theorem: positive for outward normals) is not ``volume``."""
    a, b, c = (points[faces[:, i]] for i in range(3))
    normal = np.cross(b - a, c - a)
    area = np.linalg.norm(normal, axis=1) / 2.0
    assert np.all(area > 0.0), f"{name}: a triangle without area"
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    undirected, uses = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert uses.max() <= 2, f"{name}: an edge shared by more than two triangles"
    assert np.count_nonzero(uses == 1) == free_edges, f"{name}: {np.count_nonzero(uses == 1)} free edges"
    # consistent winding: no directed edge appears twice (two faces through one edge run it opposite ways)
    assert len(np.unique(directed, axis=0)) == len(directed), f"{name}: inconsistent winding"
    assert len(np.unique(np.round(points, 12), axis=0)) == len(points), f"{name}: vertices not welded"
    if grain_side is not None:
        facing = np.einsum("ij,ij->i", normal, grain_side((a + b + c) / 3.0))
        assert np.all(facing > 0.0), f"{name}: {np.count_nonzero(facing <= 0)} normals turned away from the grains"
    if volume is not None:
        enclosed = float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
        assert math.isclose(enclosed, volume, rel_tol=1e-9), f"{name}: encloses {enclosed:.6g} m^3, not {volume:.6g}"


def _towards_axis(x: np.ndarray) -> np.ndarray:
    """Up on a floor (z = 0), towards the z axis elsewhere: the side the grains are on in a container."""
    out = np.zeros_like(x)
    floor = np.abs(x[:, 2]) < 1e-12
    out[floor, 2] = 1.0
    out[~floor, :2] = -x[~floor, :2]
    return out


def paddle_volume() -> float:
    """The union of the two blades [m^3]: two boxes less the block they share."""
    return (2.0 * BLADE_LENGTH - BLADE_THICKNESS) * BLADE_THICKNESS * BLADE_HEIGHT


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", nargs="?", type=Path, default=Path(__file__).resolve().parent,
                        help="where to write the STL files (default: this script's folder)")
    folder = parser.parse_args(argv).folder
    folder.mkdir(parents=True, exist_ok=True)
    surfaces = {
        "hopper": (hopper(), dict(free_edges=2 * SEGMENTS, grain_side=_towards_axis)),
        "silo": (open_cylinder(SILO_DIAMETER, SILO_HEIGHT), dict(free_edges=SEGMENTS, grain_side=_towards_axis)),
        "paddle": (paddle(), dict(free_edges=0, volume=paddle_volume())),
        "bowl": (open_cylinder(BOWL_DIAMETER, BOWL_HEIGHT), dict(free_edges=SEGMENTS, grain_side=_towards_axis)),
    }
    for name, ((points, faces), expect) in surfaces.items():
        check(name, points, faces, **expect)
        path = folder / f"{name}.stl"
        write_stl(path, points, faces)
        lo, hi = points.min(axis=0), points.max(axis=0)
        print(f"{path}: {len(faces)} triangles, {len(points)} vertices, "
              f"x {lo[0]:.4f}..{hi[0]:.4f} y {lo[1]:.4f}..{hi[1]:.4f} z {lo[2]:.4f}..{hi[2]:.4f} m")


if __name__ == "__main__":
    main()
