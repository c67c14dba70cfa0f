"""meshio against numpy-stl: the time to read a large STL file (binary and ASCII) and to reach a welded mesh.

    .venv/bin/pip install numpy-stl        # not a dependency of graindem: only this comparison needs it
    .venv/bin/python benchmarks/stl_readers.py [--triangles-per-side 300] [--repeats 5]

The surface is a flat patch of 2 n^2 triangles (graindem.experiments.shapes.parallelograms), written as STL
stores it: each triangle's three corners apart. Medians of the repeats [s]. docs/meshes.md has the numbers.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
import warnings
from pathlib import Path

import meshio
import numpy as np

from graindem.experiments.shapes import parallelograms
from graindem.mesh import TriangleMesh, read_mesh


def median_seconds(task, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        task()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--triangles-per-side", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    from stl import mesh as numpy_stl  # numpy-stl

    n = args.triangles_per_side
    vertices, faces = parallelograms((0.0, 0.0, 0.0), (1e-3, 0.0, 0.0), (0.0, 1e-3, 0.0), n, n)
    corners = vertices[faces].reshape(-1, 3)
    soup = np.arange(len(corners)).reshape(-1, 3)
    warnings.simplefilter("ignore", RuntimeWarning)  # meshio's test of an ASCII file for the binary layout
    with tempfile.TemporaryDirectory() as folder:
        for binary in (True, False):
            path = Path(folder) / f"patch-{'binary' if binary else 'ascii'}.stl"
            meshio.write(path, meshio.Mesh(corners, [("triangle", soup)]), file_format="stl", binary=binary)
            stl = numpy_stl.Mesh.from_file(path)

            def weld_numpy_stl(stl=stl):
                triangles = len(stl.vectors)
                return TriangleMesh.from_arrays(stl.vectors.reshape(-1, 3), np.arange(3 * triangles).reshape(-1, 3))

            row = {
                "meshio read": median_seconds(lambda path=path: meshio.read(path), args.repeats),
                "numpy-stl read": median_seconds(lambda path=path: numpy_stl.Mesh.from_file(path), args.repeats),
                "welded through meshio (read_mesh)": median_seconds(lambda path=path: read_mesh(path), args.repeats),
            }
            row["welded through numpy-stl"] = row["numpy-stl read"] + median_seconds(weld_numpy_stl, args.repeats)
            print(f"{'binary' if binary else 'ASCII'} STL, {len(faces)} triangles: "
                  + ", ".join(f"{k} {v:.3f} s" for k, v in row.items()))


if __name__ == "__main__":
    main()
