"""VTK files for ParaView through meshio (no system VTK): one ``.vtu`` per frame and a ``.pvd`` collection
that lists the frames with their times.

Particles are a point cloud (VTK_VERTEX cells) with point data; the contact network is a set of lines
(VTK_LINE cells) between contacting centres, or from a centre to its contact point on a wall, with cell
data. In ParaView: open ``particles.pvd``, apply the *Glyph* filter with glyph type *Sphere*, scale by
the ``radius`` array with scale factor 2 (a VTK sphere glyph has unit diameter); open ``contacts.pvd``
and colour by ``normal_force``, or apply *Tube* with radius by that array.

Every file goes through a temporary name and an atomic rename: a viewer never reads half a frame.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np
from numpy.typing import NDArray

from .atomic import atomic_write_text, replacing

__all__ = ["PvdCollection", "write_vtu"]


def write_vtu(path: str | Path, points: NDArray, cells: list[tuple[str, NDArray]], point_data: dict | None = None,
              cell_data: dict | None = None) -> None:
    """Write one VTK unstructured grid (``.vtu``, zlib-compressed binary) atomically.

    ``cells`` is a list of (cell type, connectivity), e.g. ``("vertex", (n, 1))`` or ``("line", (m, 2))``;
    ``cell_data`` maps a name to one array per cell block.
    """
    mesh = meshio.Mesh(np.asarray(points, dtype=np.float64), cells, point_data=point_data or {},
                       cell_data=cell_data or {})
    with replacing(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


class PvdCollection:
    """A ParaView ``.pvd`` file listing frames (time [s], file name relative to the collection), rewritten
    atomically after each frame so that it is complete at any moment."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.frames: list[tuple[float, str]] = []

    def add(self, time: float, file_name: str) -> None:
        self.frames.append((float(time), file_name))
        entries = "\n".join(f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(name)}/>'
                            for t, name in self.frames)
        atomic_write_text(self.path, '<?xml version="1.0"?>\n'
                                     '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
                                     f"  <Collection>\n{entries}\n  </Collection>\n</VTKFile>\n")
