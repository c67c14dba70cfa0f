"""Walls from CAD: triangle meshes read from STL (or any surface format meshio reads), welded, checked, placed
and moved as rigid bodies.

A mesh enters a simulation as one wall of shape TRIANGLE per triangle (:class:`graindem.walls.Walls`), all
with the mesh's ``body`` number, material and motion, so it goes through the same contact laws, materials,
per-pair overrides and energy ledger as every other wall. Which triangles report a contact with a sphere
that touches several is decided over the whole mesh (:mod:`graindem._kernels.triangles`): one contact on a
flat patch, two at a concave crease, one with a smoothly turning normal beyond a convex edge.

Reading goes through meshio (already graindem's VTK writer): it reads binary and ASCII STL, and OBJ, PLY,
OFF and the rest of what CAD tools export, to the same arrays, and it was the quicker way to a welded mesh
than numpy-stl for both kinds of STL (docs/meshes.md). The welding and the checks below are graindem's own,
because their tolerances are relative to the mesh and their messages name the triangle and the fix.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError
from .walls import TRIANGLE, Walls, rotate

__all__ = ["TriangleMesh", "MeshWall", "MeshQuality", "read_mesh"]

WELD_RELATIVE = 1e-6
"""Vertices closer than this fraction of the mesh's bounding-box diagonal are one vertex (STL stores each
triangle's corners apart, in single precision: 6e-8 relative)."""

SLIVER_QUALITY = 0.01
"""A triangle whose quality 4 sqrt(3) A / (a^2 + b^2 + c^2) (1 for an equilateral one) is below this is a sliver."""


@dataclass(eq=False)
class TriangleMesh:
    """A surface of triangles: ``vertices`` (V, 3) [m] and ``faces`` (T, 3) rows of vertex indices."""

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    name: str = "mesh"

    @classmethod
    def from_arrays(cls, vertices: ArrayLike, faces: ArrayLike, name: str = "mesh", *,
                    weld: float = WELD_RELATIVE) -> TriangleMesh:
        """A mesh from arrays, its vertices welded (``weld`` a fraction of the bounding-box diagonal; 0: none)."""
        v = np.array(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.array(faces, dtype=np.int64).reshape(-1, 3)
        if len(f) == 0:
            raise InputError(f"mesh {name!r} has no triangles", key="mesh")
        if f.min() < 0 or f.max() >= len(v) or not np.all(np.isfinite(v)):
            raise InputError(f"mesh {name!r}: faces must index its {len(v)} vertices, all finite", key="mesh")
        mesh = cls(v, f, name)
        return mesh.welded(weld * mesh.size) if weld > 0.0 else mesh

    @property
    def size(self) -> float:
        """The diagonal of the bounding box [m]."""
        return float(np.linalg.norm(np.ptp(self.vertices[np.unique(self.faces)], axis=0)))

    def welded(self, tolerance: float) -> TriangleMesh:
        """Vertices within ``tolerance`` [m] of one another merged (each group to its first vertex), and
        vertices no face uses dropped."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components
        from scipy.spatial import cKDTree

        n = len(self.vertices)
        pairs = cKDTree(self.vertices).query_pairs(tolerance, output_type="ndarray")
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        count, label = connected_components(graph, directed=False)
        first = np.full(count, n)
        np.minimum.at(first, label, np.arange(n))
        root = first[label]  # each vertex to the first of its group
        used, faces = np.unique(root[self.faces], return_inverse=True)
        return TriangleMesh(self.vertices[used], faces.reshape(-1, 3), self.name)

    def placed(self, scale: float = 1.0, axis: ArrayLike = (0.0, 0.0, 1.0), angle: float = 0.0,
               offset: ArrayLike = (0.0, 0.0, 0.0)) -> TriangleMesh:
        """The mesh scaled by ``scale`` (1e-3 for a file in mm), turned by ``angle`` [rad] about ``axis``
        through the origin, then moved by ``offset`` [m]."""
        if not scale > 0.0:
            raise InputError(f"mesh {self.name!r}: the scale must be > 0 (1e-3 for a file in mm)", key="scale")
        v = self.vertices * scale
        if angle != 0.0:
            u = np.asarray(axis, dtype=np.float64)
            if not np.linalg.norm(u) > 0.0:
                raise InputError(f"mesh {self.name!r}: the rotation axis must not be zero", key="rotation_axis")
            v = rotate(v, np.broadcast_to(u / np.linalg.norm(u), v.shape), np.full(len(v), angle))
        return TriangleMesh(v + np.asarray(offset, dtype=np.float64), self.faces.copy(), self.name)

    # ---------------------------------------------------------------- geometry
    def corners(self) -> tuple[NDArray, NDArray, NDArray]:
        """The (T, 3) first, second and third vertex of every triangle [m]."""
        v = self.vertices[self.faces]
        return v[:, 0], v[:, 1], v[:, 2]

    def areas(self) -> NDArray[np.float64]:
        """(T,) area of each triangle [m^2]."""
        a, b, c = self.corners()
        return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)

    def normals(self) -> NDArray[np.float64]:
        """(T, 3) unit normals (b - a) x (c - a) / |.|, by the winding (zeros for a triangle with no area)."""
        a, b, c = self.corners()
        n = np.cross(b - a, c - a)
        length = np.linalg.norm(n, axis=1)
        return np.divide(n, length[:, None], out=np.zeros_like(n), where=length[:, None] > 0.0)

    def edges(self) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
        """(unique undirected edges (E, 2) as sorted vertex pairs, for each face's edge ab, bc, ca (T, 3) the
        row of its edge, how many faces use each edge (E,))."""
        f = self.faces
        directed = np.stack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]], axis=1)  # (T, 3, 2)
        undirected = np.sort(directed, axis=2).reshape(-1, 2)
        unique, which, uses = np.unique(undirected, axis=0, return_inverse=True, return_counts=True)
        return unique, which.reshape(-1, 3), uses

    def quality(self, particle_radius: float | None = None, domain: ArrayLike | None = None) -> MeshQuality:
        """What is wrong with the mesh, before any work starts (:class:`MeshQuality`)."""
        return MeshQuality.of(self, particle_radius, domain)

    def walls(self, body: int, material: int = 0, *, velocity: ArrayLike = (0.0, 0.0, 0.0),
              omega: ArrayLike = (0.0, 0.0, 0.0), centre: ArrayLike | None = None,
              belt: ArrayLike = (0.0, 0.0, 0.0)) -> Walls:
        """Its triangles as walls of shape TRIANGLE with the mesh's ``body`` number, one material, and one
        rigid motion: ``velocity`` [m/s], ``omega`` [rad/s] about ``centre`` [m] (default: the centre of the
        bounding box) and a conveyor surface velocity ``belt`` [m/s]."""
        a, b, c = self.corners()
        t = len(self.faces)
        turn_about = self.centre() if centre is None else np.asarray(centre, dtype=np.float64)
        normal = self.normals()
        flat = np.flatnonzero(~(np.linalg.norm(normal, axis=1) > 0.0))
        if flat.size:
            raise InputError(f"mesh {self.name!r}: triangle {int(flat[0])} has no area (its corners "
                             f"{self.vertices[self.faces[flat[0]]].tolist()} are on a line); remove it from "
                             "the mesh", key="mesh")
        return Walls.create(a, normal, velocity=np.tile(velocity, (t, 1)), material=material, shape=TRIANGLE,
                            edge=b - a, span=c - a, omega=np.tile(omega, (t, 1)),
                            centre=np.tile(turn_about, (t, 1)), belt=np.tile(belt, (t, 1)), body=body)

    def centre(self) -> NDArray[np.float64]:
        """The centre of the bounding box [m]."""
        v = self.vertices[np.unique(self.faces)]
        return 0.5 * (v.min(axis=0) + v.max(axis=0))


def read_mesh(path: str | Path, name: str | None = None, *, weld: float = WELD_RELATIVE) -> TriangleMesh:
    """The triangles of a surface file (binary or ASCII STL, OBJ, PLY, OFF, ... by meshio), welded."""
    import meshio

    path = Path(path)
    if not path.is_file():
        raise InputError(f"no mesh file {str(path)!r}: give the path of an STL file, relative to the scenario",
                         key="file")
    try:
        with warnings.catch_warnings():  # meshio tests an ASCII file for the binary layout with an overflow
            warnings.simplefilter("ignore", RuntimeWarning)
            data = meshio.read(path)
    except Exception as error:  # meshio raises its own ReadError and whatever its parsers do
        raise InputError(f"cannot read {str(path)!r} as a surface mesh: {error}", key="file") from None
    triangles = [block.data for block in data.cells if block.type == "triangle"]
    if not triangles:
        kinds = sorted({block.type for block in data.cells})
        raise InputError(f"{str(path)!r} holds no triangles (cells: {kinds}); export the surface triangulated",
                         key="file")
    return TriangleMesh.from_arrays(data.points, np.concatenate(triangles), name or path.stem, weld=weld)


@dataclass
class MeshQuality:
    """The findings of a mesh's check: ``errors`` stop a run before it starts, ``warnings`` are printed.
    Each names the triangle (or edge) and the fix."""

    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    free_edges: int = 0
    triangles: int = 0

    @classmethod
    def of(cls, mesh: TriangleMesh, particle_radius: float | None, domain: ArrayLike | None) -> MeshQuality:
        """Degenerate and sliver triangles, duplicates, non-manifold and free edges, seams left open, winding,
        a bounding box that does not fit the domain (the mm/m mistake), triangles small against the particles.
        ``domain`` is (2, 3) the lower and upper corner of where the particles are [m] (a factor of 1000 between
        its size and the mesh's is an error, of 100 a warning)."""
        out = cls(triangles=len(mesh.faces))
        name = mesh.name
        areas = mesh.areas()
        a, b, c = mesh.corners()
        squares = (np.sum((b - a) ** 2, axis=1) + np.sum((c - b) ** 2, axis=1) + np.sum((a - c) ** 2, axis=1))
        degenerate = np.flatnonzero(areas <= 1e-12 * mesh.size ** 2)
        if degenerate.size:
            out.errors.append(f"mesh {name!r}: {degenerate.size} triangle(s) without area, the first triangle "
                              f"{int(degenerate[0])} (corners on a line, or merged by the welding): remove them in "
                              "the CAD export")
        quality = np.divide(4.0 * np.sqrt(3.0) * areas, squares, out=np.zeros_like(areas), where=squares > 0)
        slivers = np.flatnonzero((quality < SLIVER_QUALITY) & (areas > 1e-12 * mesh.size ** 2))
        if slivers.size:
            worst = int(slivers[np.argmin(quality[slivers])])
            out.warnings.append(f"mesh {name!r}: {slivers.size} sliver triangle(s), the worst {worst} (quality "
                                f"{quality[worst]:.2g} of an equilateral's 1): contacts on them are right but cost "
                                "time; remesh with a better aspect ratio")
        _, first, copies = np.unique(np.sort(mesh.faces, axis=1), axis=0, return_index=True, return_counts=True)
        if np.any(copies > 1):
            out.errors.append(f"mesh {name!r}: triangle {int(first[np.argmax(copies > 1)])} appears "
                              f"{int(copies.max())} times: remove the duplicates")
        unique, which, uses = mesh.edges()
        out.free_edges = int(np.count_nonzero(uses == 1))
        if np.any(uses > 2):
            e = int(np.flatnonzero(uses > 2)[0])
            out.warnings.append(f"mesh {name!r}: {int(np.count_nonzero(uses > 2))} edge(s) shared by more than two "
                                f"triangles (non-manifold), the first between vertices {unique[e].tolist()}: each "
                                "contact is still counted once, but check the CAD model")
        _open_seams(mesh, unique, uses, out)
        _winding(mesh, which, uses, out)
        if domain is not None:
            lo, hi = np.asarray(domain, dtype=np.float64).reshape(2, 3)
            extent = float(np.linalg.norm(hi - lo))
            ratio = mesh.size / extent if extent > 0.0 else 1.0
            scale = (f"mesh {name!r} is {mesh.size:.3g} m across, the particles fill {extent:.3g} m: a file in mm "
                     "needs scale = 1e-3 (in inches 0.0254)")
            if not 1e-3 < ratio < 1e3:  # a factor of a thousand is the mm mistake
                out.errors.append(scale)
            elif not 1e-2 < ratio < 1e2:
                out.warnings.append(scale)
        if particle_radius is not None and particle_radius > 0.0:
            longest = np.sqrt(np.max(np.stack([np.sum((b - a) ** 2, 1), np.sum((c - b) ** 2, 1),
                                               np.sum((a - c) ** 2, 1)]), axis=0))
            small = np.count_nonzero(longest < 0.2 * particle_radius)
            if small > 0.5 * len(longest):
                out.warnings.append(f"mesh {name!r}: {small} of {len(longest)} triangles are shorter than a fifth "
                                    f"of the smallest particle radius ({particle_radius:.3g} m): each sphere meets "
                                    "dozens of them, which costs time for no accuracy; coarsen the mesh")
        return out

    def raise_errors(self, key: str) -> None:
        """Refuse the mesh if it has errors (an InputError under ``key``)."""
        if self.errors:
            raise InputError("; ".join(self.errors), key=key)


def _open_seams(mesh: TriangleMesh, unique: NDArray, uses: NDArray, out: MeshQuality) -> None:
    """Free edges whose ends lie near other free edges' ends but were not welded: an open seam that a sphere
    can fall through."""
    from scipy.spatial import cKDTree

    free = unique[uses == 1]
    if len(free) == 0:
        return
    ends = np.unique(free.ravel())
    tree = cKDTree(mesh.vertices[ends])
    near = tree.query_pairs(1e-3 * mesh.size, output_type="ndarray")
    if len(near):
        a, b = ends[near[0]]
        gap = float(np.linalg.norm(mesh.vertices[a] - mesh.vertices[b]))
        out.warnings.append(f"mesh {mesh.name!r}: {len(near)} pair(s) of open-edge vertices lie within 1e-3 of the "
                            f"mesh's size of each other, the first {int(a)} and {int(b)} ({gap:.3g} m apart): an "
                            f"unwelded seam; pass weld = {2 * gap / mesh.size:.2g} (a fraction of the size) to "
                            "close it")


def _winding(mesh: TriangleMesh, which: NDArray, uses: NDArray, out: MeshQuality) -> None:
    """Two triangles that run through their shared edge in the same direction have opposite windings."""
    f = mesh.faces
    directed = np.stack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]], axis=1).reshape(-1, 2)
    edge = which.ravel()
    forward = directed[:, 0] < directed[:, 1]
    shared = uses[edge] == 2
    # on a consistently wound manifold edge one face runs forward and the other backward
    ups = np.bincount(edge[shared & forward], minlength=len(uses))
    bad = np.flatnonzero((uses == 2) & (ups != 1))
    if bad.size:
        face = int(np.flatnonzero(edge == bad[0])[0] // 3)
        out.warnings.append(f"mesh {mesh.name!r}: {bad.size} edge(s) between triangles of opposite winding, the "
                            f"first at triangle {face}: contacts are two-sided and unaffected, but outward normals in "
                            "the outputs are not; fix the orientation in the CAD export")


@dataclass(eq=False)
class MeshWall:
    """A mesh placed in a simulation: its material (row of the material table) and rigid motion.

    Attributes
    ----------
    mesh : the triangles, where they are at t = 0
    material : row of the material table
    velocity : translation [m/s]
    omega : angular velocity about ``centre`` [rad/s] (superposed on the translation; the centre moves with it)
    centre : the point it turns about [m]; default the centre of its bounding box
    belt : a conveyor's surface velocity [m/s]: the particles are dragged, the mesh stays
    displacement : instead of ``velocity``, (times (T,) [s], displacements (T, 3) [m]): its position as a
        table, linear between rows; its velocity is the slope of the same interpolation
    reference : the point its torque is reported about [m]; default ``centre``
    """

    mesh: TriangleMesh
    material: int = 0
    velocity: ArrayLike = (0.0, 0.0, 0.0)
    omega: ArrayLike = (0.0, 0.0, 0.0)
    centre: ArrayLike | None = None
    belt: ArrayLike = (0.0, 0.0, 0.0)
    displacement: tuple[ArrayLike, ArrayLike] | None = None
    reference: ArrayLike | None = None

    @property
    def name(self) -> str:
        return self.mesh.name

    def walls(self, body: int) -> Walls:
        """Its triangles as walls (:meth:`TriangleMesh.walls`)."""
        return self.mesh.walls(body, self.material, velocity=self.velocity, omega=self.omega, centre=self.centre,
                               belt=self.belt)
