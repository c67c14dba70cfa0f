"""Triangle-mesh walls against the walls they stand for.

A triangulated flat patch must act as the plane it lies in: one contact wherever the sphere touches it (on a
face, an edge, or a vertex shared by six triangles), computed as against the plane, with the tangential
spring handed from triangle to triangle as the contact point moves across their edges. A concave crease must
act as the two planes that meet there, a convex edge as the edge itself (one contact, normal from the edge
point to the centre), and a turning mesh as a turning plane.

The references are the plane walls of :class:`graindem.walls.Walls` and closed forms of rigid-body
mechanics. Where a mesh and a plane are compared, the only difference between the two computations is the
rounding of the closest-point formulas on edges and vertices (a few ulps of the coordinates, 1e-16
relative), so their forces agree to 1e-12 relative: four orders of magnitude of margin for that rounding to
be carried through a few hundred or thousand steps, and eight orders below any physical effect of a
wrongly chosen contact (a missing, doubled or reset contact changes the force by O(1)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from graindem import Particles, Simulation, contact_model
from graindem.materials import Material
from graindem.mesh import MeshWall, TriangleMesh
from graindem.walls import Walls

G = 9.81  # [m/s^2]
ROUNDING = 1e-12  # the relative agreement of a mesh with the plane it triangulates (module docstring)


# ------------------------------------------------------------------------------------------------ meshes
def grid(n: int, h: float, name: str = "floor", centre=(0.0, 0.0)) -> TriangleMesh:
    """An n x n grid of squares of side h in the plane z = 0, vertex (0, 0) at ``centre`` + the middle of the
    grid, each square split along its diagonal from (i, j) to (i + 1, j + 1) into two triangles wound
    counter-clockwise (normal +z). Every interior vertex is then shared by six triangles; with n even the
    vertex at the centre is interior. Coordinates are multiples of h, so the normals come out exactly +z."""
    ticks = (np.arange(n + 1) - n // 2) * h
    vertices = np.array([[centre[0] + x, centre[1] + y, 0.0] for y in ticks for x in ticks])
    faces = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            b, c, d = a + 1, a + n + 2, a + n + 1
            faces += [[a, b, c], [a, c, d]]
    return TriangleMesh.from_arrays(vertices, faces, name=name)


def floor_plane(**motion) -> Walls:
    return Walls.create([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], **motion)


# ------------------------------------------------------------------------------------------------ runs
def summed_force(sim: Simulation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(total contact force on particle 0 in the last step, the walls j that reported, their normals)."""
    c = sim.contacts()
    mine = c["i"] == 0
    return c["force"][mine].sum(axis=0), c["j"][mine], c["normal"][mine]


def run_together(a: Simulation, b: Simulation, steps: int) -> dict:
    """Step two simulations side by side; per step the summed contact force on particle 0 of each, the
    number of contacts of each and the walls that reported in ``a``."""
    fa, fb, na, nb, walls = [], [], [], [], []
    for _ in range(steps):
        a.step()
        b.step()
        f, j, _ = summed_force(a)
        fa.append(f)
        na.append(len(j))
        walls.append(tuple(j))
        f, j, _ = summed_force(b)
        fb.append(f)
        nb.append(len(j))
    return {"fa": np.array(fa), "fb": np.array(fb), "na": np.array(na), "nb": np.array(nb), "walls": walls}


def assert_same_history(hist: dict) -> None:
    """The same number of contacts in every step, and the same summed force to ROUNDING of its largest."""
    assert np.array_equal(hist["na"], hist["nb"])
    scale = np.abs(hist["fb"]).max()
    assert scale > 0.0
    assert np.abs(hist["fa"] - hist["fb"]).max() <= ROUNDING * scale


def assert_same_state(a: Simulation, b: Simulation, length: float) -> None:
    """Positions (to ROUNDING of ``length``), velocities (of the largest speed, or of the surface speed of the
    largest spin) and spins (of the largest spin, or the largest speed over ``length``) agree."""
    pa, pb = a.particles, b.particles
    speed = max(np.abs(pb.velocity).max(), np.abs(pb.omega).max() * length)
    assert np.abs(pa.position - pb.position).max() <= ROUNDING * length
    assert np.abs(pa.velocity - pb.velocity).max() <= ROUNDING * speed
    assert np.abs(pa.omega - pb.omega).max() <= ROUNDING * speed / length


def mesh_walls_reporting(sim: Simulation, walls: list[tuple]) -> set[int]:
    """The triangles of mesh 0 (by wall index) that reported a contact in any of the steps ``walls``."""
    rows = sim.mesh_rows[0]
    out = {-1 - j for step in walls for j in step}
    assert out <= set(rows)
    return out


# ------------------------------------------------------------------------------------------------ 1. drops
# The impacts of Chung and Ooi (2011) as graindem verify runs them (src/graindem/experiments/verify): T2 the
# elastic normal impact of an aluminium sphere on a rigid plane, T4 the oblique impact of an alumina sphere,
# T5 an oblique impact at constant normal speed (steel), T6 a spinning sphere hitting the plane. Each with
# Hertz-Mindlin as there, and the same kinematics with the linear spring-dashpot.
HERTZ_CASES = {
    # name: (material (E [Pa], nu, density [kg/m^3]), R [m], velocity [m/s], spin [rad/s], restitution, mu)
    "T2_normal": ((7.0e10, 0.33, 2700.0), 0.10, (0.0, 0.0, -0.2), (0.0, 0.0, 0.0), 1.0, 0.0),
    "T4_oblique": ((3.8e11, 0.23, 4000.0), 0.0025, (3.9 * math.sin(0.6), 0.0, -3.9 * math.cos(0.6)),
                   (0.0, 0.0, 0.0), 0.98, 0.092),
    "T5_oblique": ((2.08e11, 0.30, 7850.0), 1e-5, (4.0, 3.0, -5.0), (0.0, 0.0, 0.0), 1.0, 0.3),
    "T6_spin": ((7.0e10, 0.33, 2700.0), 0.10, (0.0, 0.0, -0.2), (0.0, 5.0, 0.0), 0.5, 0.4),
}
LINEAR_CASES = {
    # name: (R [m], velocity [m/s], spin [rad/s]), density 2500 kg/m^3, k_n = 1e5 N/m, e = 0.8, mu = 0.3
    "normal": (0.005, (0.0, 0.0, -1.0), (0.0, 0.0, 0.0)),
    "oblique": (0.005, (0.8, 0.5, -1.0), (0.0, 0.0, 0.0)),
    "spin": (0.005, (0.0, 0.0, -1.0), (-150.0, 300.0, 40.0)),
}


def where_it_lands(feature: str, h: float) -> np.ndarray:
    """The point of the grid (:func:`grid`, side h) under the sphere at first touch: the centroid of the
    triangle (0, 0), (h, 0), (h, h); the middle of the edge x = 0 from (0, 0) to (0, h) between two squares;
    or the vertex at the origin, shared by six triangles."""
    return {"face": np.array([2.0 * h / 3.0, h / 3.0]), "edge": np.array([0.0, 0.4 * h]),
            "vertex": np.array([0.0, 0.0])}[feature]


def drop_pair(law, radius: float, density: float, velocity, spin, feature: str, material: int):
    """(mesh run, plane run, steps): a sphere a gap of 2 % of its radius above the floor (as graindem verify's
    impacts), placed so that it would first touch at ``feature`` of a grid of side R; with the tangential
    travel of half a contact time still ahead, so that an oblique contact point passes the feature in the
    middle of the impact (and crosses edges there). The steps run until the contact has ended."""
    v = np.asarray(velocity, dtype=np.float64)
    gap = 0.02 * radius
    t_touch = gap / -v[2]

    def build(mesh: bool, xy) -> Simulation:
        p = Particles.create([[xy[0], xy[1], radius + gap]], radius, velocity=[v], omega=[spin], density=density)
        if mesh:
            return Simulation(p, None, law, meshes=[MeshWall(grid(4, radius), material=material)], dt="auto",
                              gravity=(0.0, 0.0, -G))
        return Simulation(p, floor_plane(material=material), law, dt="auto", gravity=(0.0, 0.0, -G))

    probe = build(False, (0.0, 0.0))
    t_c = probe.contact_types[0].contact_time
    xy = where_it_lands(feature, radius) - v[:2] * (t_touch + 0.5 * t_c)
    a, b = build(True, xy), build(False, xy)
    assert a.dt == b.dt
    return a, b, int(math.ceil((t_touch + 1.5 * t_c) / a.dt)) + 10


def check_drop(a: Simulation, b: Simulation, steps: int, radius: float, crosses: bool) -> None:
    hist = run_together(a, b, steps)
    assert hist["na"].max() == 1 and hist["na"][-1] == 0  # one contact throughout, and the sphere has left
    assert_same_history(hist)
    assert_same_state(a, b, radius)
    if crosses:  # the contact point went from triangle to triangle: the handover was exercised
        assert len(mesh_walls_reporting(a, hist["walls"])) >= 2


@pytest.mark.parametrize("feature", ["face", "edge", "vertex"])
@pytest.mark.parametrize("case", list(HERTZ_CASES))
def test_hertz_drop_on_a_triangulated_floor_is_the_plane_wall(case, feature):
    (e_mod, nu, rho), radius, v, w, e, mu = HERTZ_CASES[case]
    materials = (Material("sphere", rho, e_mod, nu), Material("rigid wall", rigid=True))
    law = contact_model("hertz_mindlin", materials=materials, restitution=e, mu=mu, no_tension=True)
    a, b, steps = drop_pair(law, radius, rho, v, w, feature, material=1)
    check_drop(a, b, steps, radius, crosses=v[0] != 0.0 and feature != "face")


@pytest.mark.parametrize("feature", ["face", "edge", "vertex"])
@pytest.mark.parametrize("case", list(LINEAR_CASES))
def test_linear_drop_on_a_triangulated_floor_is_the_plane_wall(case, feature):
    radius, v, w = LINEAR_CASES[case]
    law = contact_model("linear", k_n=1e5, restitution=0.8, mu=0.3, k_t=2.0 / 7.0 * 1e5)
    a, b, steps = drop_pair(law, radius, 2500.0, v, w, feature, material=0)
    check_drop(a, b, steps, radius, crosses=v[0] != 0.0 and feature != "face")
