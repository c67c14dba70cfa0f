"""What the particles do to each mesh: its force and torque, and per triangle the force, the normal and shear
stress and the number of contacts; the mesh as a ParaView series with them.

From the contacts acting in the last recorded step (:meth:`graindem.simulation.Simulation.contacts`): a
contact of particle i with triangle t pushes the triangle with -f (f the force on i [N]) at the contact point
x_c = x_i - (R_i - h/2) n. Per triangle of area A_t [m^2]:

    normal stress  sigma_n = sum (f . n) / A_t          [Pa] (positive: the particles press on it)
    shear stress   tau     = |sum (f - (f . n) n)| / A_t [Pa]

with n the contact's normal (from the triangle to the particle). The mesh's torque is about its reference
point (:attr:`graindem.mesh.MeshWall.reference`, default the point it turns about); rolling-resistance torques
are not included, as for other walls (:func:`graindem.observers.contact_statistics`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .io.vtk import PvdCollection, write_vtu
from .observers import Observer

if TYPE_CHECKING:
    from .simulation import Simulation

__all__ = ["MeshLoad", "mesh_loads", "MeshVtkWriter"]


@dataclass
class MeshLoad:
    """The load of the particles on one mesh in one step (module docstring)."""

    name: str
    force: NDArray[np.float64]  # (3,) [N]
    torque: NDArray[np.float64]  # (3,) about the reference point [N m]
    triangle_force: NDArray[np.float64]  # (T, 3) [N]
    normal_stress: NDArray[np.float64]  # (T,) [Pa]
    shear_stress: NDArray[np.float64]  # (T,) [Pa]
    contacts: NDArray[np.int64]  # (T,) contacts with h > 0 (the loads include those acting at h <= 0)


def mesh_loads(sim: Simulation, contacts: dict | None = None) -> list[MeshLoad]:
    """The load on each of ``sim``'s meshes, from ``contacts`` (default: ``sim.contacts(walls_only=True)``)."""
    c = sim.contacts(walls_only=True) if contacts is None else contacts
    p, wl = sim.particles, sim.walls
    # every contact that acted: with the contact-timing correction one that touches within the next half step
    # acts for that part of it with a slightly negative overlap (it counts in the loads, not in the counts)
    on_wall = c["j"] < 0
    k = -1 - c["j"][on_wall]
    i = c["i"][on_wall]
    f = c["force"][on_wall]
    n = c["normal"][on_wall]
    touching = c["overlap"][on_wall] > 0.0
    point = p.position[i] - (p.radius[i] - 0.5 * c["overlap"][on_wall])[:, None] * n
    pressing = np.einsum("ij,ij->i", f, n)
    out = []
    for placed, rows in zip(sim.meshes, sim.mesh_rows, strict=True):
        mine = (k >= rows.start) & (k < rows.stop)
        t = k[mine] - rows.start
        count = len(rows)
        area = 0.5 * np.linalg.norm(np.cross(wl.edge[rows.start:rows.stop], wl.span[rows.start:rows.stop]), axis=1)
        force = np.zeros((count, 3))
        np.add.at(force, t, -f[mine])
        normal = np.zeros(count)
        np.add.at(normal, t, pressing[mine])
        tangential = np.zeros((count, 3))
        np.add.at(tangential, t, f[mine] - pressing[mine, None] * n[mine])
        reference = (wl.centre[rows.start] if placed.reference is None
                     else np.asarray(placed.reference, dtype=np.float64))
        out.append(MeshLoad(placed.name, force.sum(axis=0),
                            np.cross(point[mine] - reference, -f[mine]).sum(axis=0), force, normal / area,
                            np.linalg.norm(tangential, axis=1) / area,
                            np.bincount(t[touching[mine]], minlength=count)))
    return out


class MeshVtkWriter(Observer):
    """ParaView series of each mesh, ``DIR/vtk/NAME_STEP.vtu`` listed in ``NAME.pvd`` beside the particles'
    series: the triangles where they are, with cell data ``force`` [N], ``normal_stress`` [Pa], ``shear_stress``
    [Pa] and ``contacts``. With ``average`` = N > 1 it samples N times per frame (every ``every`` / N steps,
    or ``interval`` / N seconds) and writes the means of the N samples (the contact counts too)."""

    def __init__(self, directory: str | Path, names: list[str], every: int = 1, interval: float | None = None,
                 average: int = 1):
        average = max(int(average), 1)
        super().__init__(max(every // average, 1), None if interval is None else interval / average)
        self.average = average
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.series = [PvdCollection(self.directory.parent / f"{name}.pvd") for name in names]
        self._sums: list[list[NDArray]] | None = None
        self._samples = 0

    def fire(self, sim: Simulation) -> None:
        loads = mesh_loads(sim)
        fields = [[m.triangle_force, m.normal_stress, m.shear_stress, m.contacts.astype(np.float64)] for m in loads]
        self._sums = fields if self._sums is None else [[a + b for a, b in zip(s, f, strict=True)]
                                                        for s, f in zip(self._sums, fields, strict=True)]
        self._samples += 1
        if self._samples < self.average and sim.step_count > 0:
            return
        wl = sim.walls
        for load, rows, sums, series in zip(loads, sim.mesh_rows, self._sums, self.series, strict=True):
            a = wl.point[rows.start:rows.stop]
            corners = np.stack([a, a + wl.edge[rows.start:rows.stop], a + wl.span[rows.start:rows.stop]], axis=1)
            name = f"{load.name}_{sim.step_count:09d}.vtu"
            mean = [s / self._samples for s in sums]
            write_vtu(self.directory / name, corners.reshape(-1, 3),
                      [("triangle", np.arange(3 * len(a)).reshape(-1, 3))],
                      cell_data={"force": [mean[0]], "normal_stress": [mean[1]], "shear_stress": [mean[2]],
                                 "contacts": [mean[3]]})
            series.add(sim.time, f"{self.directory.name}/{name}")
        self._sums = None
        self._samples = 0
