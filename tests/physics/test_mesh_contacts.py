"""Triangle-mesh walls against the walls they stand for.

A triangulated flat patch must act as the plane it lies in: one contact wherever the sphere touches it (on a
face, an edge, or a vertex shared by six triangles), computed as against the plane, with the tangential
spring handed from triangle to triangle as the contact point moves across their edges. A concave crease must
act as the two planes that meet there, a convex edge as the edge itself (one contact, normal from the edge
point to the centre), and a turning mesh as a turning plane.

The references are the plane walls of :class:`graindem.walls.Walls` and closed forms of rigid-body
mechanics. Where a mesh and a plane are compared, the only difference between the two computations is the
rounding of the closest-point formulas on edges and vertices (an ulp of the coordinates, 1e-16 relative, in
a step), so their forces agree to ROUNDING = 1e-12 relative: that rounding carried through a few thousand
steps stays below 1e-13, while a missing, doubled or reset contact changes a force by O(1). Meshes whose
vertices are turned (an incline, a tilting plate) lie in their plane only to the rounding of the turned
coordinates, and are compared to PLACED and TURNED instead (their derivations are with them).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from graindem import Particles, Simulation, contact_model
from graindem.experiments.shapes import parallelograms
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
def acting(sim: Simulation) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The contacts of the last step in an order that does not depend on how the walls are numbered: by
    particle, partner (every wall counts as -1) and normal. Returns (i, partner, wall j as reported, force on i,
    normal)."""
    c = sim.contacts()
    partner = np.where(c["j"] >= 0, c["j"], -1)
    n = c["normal"]
    order = np.lexsort((n[:, 2], n[:, 1], n[:, 0], partner, c["i"]))
    return c["i"][order], partner[order], c["j"][order], c["force"][order], n[order]


def run_together(a: Simulation, b: Simulation, steps: int) -> dict:
    """Step two simulations side by side. Per step: the contacts of each (:func:`acting`), and the contact
    forces on particle 0 summed, of each."""
    out: dict = {"a": [], "b": [], "fa": [], "fb": [], "na": [], "walls": []}
    for _ in range(steps):
        a.step()
        b.step()
        ca, cb = acting(a), acting(b)
        out["a"].append(ca)
        out["b"].append(cb)
        out["fa"].append(ca[3][ca[0] == 0].sum(axis=0))
        out["fb"].append(cb[3][cb[0] == 0].sum(axis=0))
        out["na"].append(np.count_nonzero(ca[0] == 0))
        out["walls"].append(tuple(int(j) for j in ca[2][(ca[0] == 0) & (ca[2] < 0)]))
    for key in ("fa", "fb", "na"):
        out[key] = np.array(out[key])
    return out


def assert_same_history(hist: dict, tolerance: float = ROUNDING) -> None:
    """In every step the same contacts (particles and partners), each with the same force vector to
    ``tolerance`` of the largest contact force of the run."""
    scale = max(np.abs(cb[3]).max(initial=0.0) for cb in hist["b"])
    assert scale > 0.0
    for step, (ca, cb) in enumerate(zip(hist["a"], hist["b"], strict=True)):
        assert np.array_equal(ca[0], cb[0]) and np.array_equal(ca[1], cb[1]), f"step {step + 1}"
        assert np.abs(ca[3] - cb[3]).max(initial=0.0) <= tolerance * scale, f"step {step + 1}"


def assert_same_state(a: Simulation, b: Simulation, length: float, tolerance: float = ROUNDING) -> None:
    """Positions (to ``tolerance`` of ``length``), velocities (of the largest speed, or of the surface speed
    of the largest spin) and spins (of that speed over ``length``) agree."""
    pa, pb = a.particles, b.particles
    speed = max(np.abs(pb.velocity).max(), np.abs(pb.omega).max() * length)
    assert np.abs(pa.position - pb.position).max() <= tolerance * length
    assert np.abs(pa.velocity - pb.velocity).max() <= tolerance * speed
    assert np.abs(pa.omega - pb.omega).max() <= tolerance * speed / length


def mesh_walls_reporting(sim: Simulation, walls: list[tuple]) -> list[int]:
    """The triangles (wall indices) that reported particle 0's contacts, in the order they took over."""
    rows = set(sim.mesh_rows[0])
    out: list[int] = []
    for step in walls:
        for j in step:
            assert -1 - j in rows
            if not out or out[-1] != -1 - j:
                out.append(-1 - j)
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
        assert len(set(mesh_walls_reporting(a, hist["walls"]))) >= 2


@pytest.mark.parametrize("feature", ["face", "edge", "vertex"])
@pytest.mark.parametrize("case", list(HERTZ_CASES))
def test_hertz_drop_on_a_triangulated_floor_is_the_plane_wall(case, feature):
    """Hertz-Mindlin (Tsuji damping, no tension, a rigid floor): the force history, the rebound velocity and
    the spin are the plane wall's to ROUNDING, whether the sphere lands on a face, an edge or a vertex; where it
    moves or spins along the floor, the contact point crosses from triangle to triangle during the impact."""
    (e_mod, nu, rho), radius, v, w, e, mu = HERTZ_CASES[case]
    materials = (Material("sphere", rho, e_mod, nu), Material("rigid wall", rigid=True))
    law = contact_model("hertz_mindlin", materials=materials, restitution=e, mu=mu, no_tension=True)
    a, b, steps = drop_pair(law, radius, rho, v, w, feature, material=1)
    check_drop(a, b, steps, radius, crosses=feature != "face" and bool(np.any(v[:2]) or np.any(w[:2])))


@pytest.mark.parametrize("feature", ["face", "edge", "vertex"])
@pytest.mark.parametrize("case", list(LINEAR_CASES))
def test_linear_drop_on_a_triangulated_floor_is_the_plane_wall(case, feature):
    """The same impacts with the linear spring-dashpot and its tangential spring."""
    radius, v, w = LINEAR_CASES[case]
    law = contact_model("linear", k_n=1e5, restitution=0.8, mu=0.3, k_t=2.0 / 7.0 * 1e5)
    a, b, steps = drop_pair(law, radius, 2500.0, v, w, feature, material=0)
    check_drop(a, b, steps, radius, crosses=feature != "face" and bool(np.any(v[:2]) or np.any(w[:2])))


# ------------------------------------------------------------------------------------------------ 2. rolling
# A glass sphere of radius 5 mm on the linear law; the floor triangulated in squares of R/2 (so that the
# contact point crosses an edge every few hundred steps).
R, RHO, K_N, MU = 0.005, 2500.0, 1e5, 0.3
K_T = 2.0 / 7.0 * K_N
MASS = RHO * 4.0 / 3.0 * math.pi * R**3
H0 = MASS * G / K_N  # the static overlap under the sphere's weight [m]
LEVER = R - 0.5 * H0  # the lever arm of the contact: graindem puts the contact point at R - h/2 from the centre
ROLLING = contact_model("linear", k_n=K_N, restitution=0.3, mu=MU, k_t=K_T)
WEIGHT = 1e-10
"""How well a sphere started at the static overlap carries its weight: its height R - H0 is rounded to
ulp(R) / 2 = 4e-19 m, 3.4e-12 of H0 = 1.3e-7 m, and so its normal force is m g to that; after that the
integrator keeps it there (the normal dashpot damps what the rounding excites). 1e-10 is 30 times that."""
PLACED = 1e-9
"""The agreement of a mesh placed at an angle (an incline) with the plane it lies in: turning rounds its
vertices to an ulp of their coordinates (|x| < 2 cm: 3.5e-18 m), so each triangle's plane lies that far
from the exact one; on the overlap H0 = 1.2e-7 m that is 3e-11 of the normal force, and 1e-9 leaves a
margin of 30 for the few triangles the contact crosses."""
TURNED = 1e-8
"""The same for a mesh turned again in every step (a tilting plate): each turn rounds the vertices anew, so
after k steps they stray from the plane of the turned normal by some sqrt(k) ulps (a random walk): at
k = 2000, 45 x 3.5e-18 m = 1.6e-16 m, 1.2e-9 of H0; 1e-8 leaves a margin of 8."""


def rolling_pair(positions, velocities, slip: float = 0.0, mesh: TriangleMesh | None = None):
    """(mesh run, plane run): spheres at the static overlap on the floor (``mesh``, by default grid(32, R/2):
    8 cm across), rolling without slip with the horizontal ``velocities`` (spin v / (R - h/2) about the
    horizontal axis across v: the contact point at R - h/2 below the centre stands still), or with the spin
    short by the fraction ``slip``."""
    v = np.asarray(velocities, dtype=np.float64).reshape(-1, 3)
    spin = np.stack([-v[:, 1], v[:, 0], np.zeros(len(v))], axis=1) / LEVER * (1.0 - slip)

    def build(with_mesh: bool) -> Simulation:
        p = Particles.create(positions, R, velocity=v, omega=spin, density=RHO)
        if with_mesh:
            return Simulation(p, None, ROLLING, meshes=[MeshWall(mesh or grid(32, R / 2))], dt="auto",
                              gravity=(0.0, 0.0, -G))
        return Simulation(p, floor_plane(), ROLLING, dt="auto", gravity=(0.0, 0.0, -G))

    return build(True), build(False)


def normal_forces(hist: dict) -> np.ndarray:
    """(steps,) the normal part of the contact force on particle 0 (one contact)."""
    return np.array([float(c[3][0] @ c[4][0]) for c in hist["a"]])


def tangential_forces(hist: dict) -> np.ndarray:
    """(steps, 3) the tangential part of the contact force on particle 0 (one contact)."""
    f = np.array([c[3][0] for c in hist["a"]])
    n = np.array([c[4][0] for c in hist["a"]])
    return f - np.einsum("sk,sk->s", f, n)[:, None] * n


@pytest.mark.parametrize("start, direction", [
    ((0.0011, 0.0007), 0.35),  # across faces, edges and diagonals at a generic angle
    ((-0.004, -0.004), math.pi / 4),  # along the diagonal edges, through vertices shared by six triangles
    ((-0.004, 0.0), 0.0),  # along a line of edges parallel to x, through vertices
], ids=["generic", "along_diagonals", "along_edges"])
def test_rolling_across_a_triangulated_floor_keeps_its_weight_and_its_speed(start, direction):
    """Rolling without slip at 0.3 m/s on a flat floor: no force but the weight's reaction, so the normal force
    is m g in every step and the speed stays what it was, across every edge; step for step the plane wall's."""
    v = 0.3 * np.array([math.cos(direction), math.sin(direction), 0.0])
    a, b = rolling_pair([[start[0], start[1], R - H0]], [v])
    hist = run_together(a, b, 3000)
    assert np.all(hist["na"] == 1)
    assert len(mesh_walls_reporting(a, hist["walls"])) >= 3  # it crossed at least two edges
    assert np.abs(normal_forces(hist) / (MASS * G) - 1.0).max() <= WEIGHT
    # no tangential force acts (the contact point does not move), so the speed is constant to its rounding
    assert np.linalg.norm(a.particles.velocity[0]) == pytest.approx(0.3, rel=ROUNDING)
    assert_same_history(hist)
    assert_same_state(a, b, R)


def test_a_loaded_tangential_spring_is_handed_over_at_every_edge():
    """Rolling with the spin 0.2 % short: the contact point first slips at 6e-4 m/s, which the tangential spring
    takes up; with no tangential dashpot it then oscillates about pure rolling at omega_t = sqrt(3.5 k_t / m),
    with an amplitude of sqrt(k_t m / 3.5) 6e-4 m/s = 2e-3 N, half the Coulomb limit, so it sticks throughout.
    Each step changes that force by at most its amplitude times omega_t dt (pi/50 = 0.06 of it); a spring
    reset at an edge would change it by up to its whole amplitude. Where the contact moves to another triangle
    the force must change no more than in the steps between, and be the plane wall's in every step."""
    v = 0.3 * np.array([math.cos(0.35), math.sin(0.35), 0.0])
    a, b = rolling_pair([[0.0011, 0.0007, R - H0]], [v], slip=2e-3)
    hist = run_together(a, b, 3000)
    assert np.all(hist["na"] == 1)
    ft = tangential_forces(hist)
    assert np.linalg.norm(ft, axis=1).max() < MU * MASS * G  # sticking throughout: the spring alone acts
    assert np.linalg.norm(ft, axis=1).max() > 0.3 * MU * MASS * G  # and it is loaded
    change = np.linalg.norm(np.diff(ft, axis=0), axis=1)
    walls = [w[0] for w in hist["walls"]]
    crossing = np.array([walls[k + 1] != walls[k] for k in range(len(walls) - 1)])
    assert np.count_nonzero(crossing) >= 3
    assert change[crossing].max() <= change[~crossing].max()
    assert_same_history(hist)
    assert_same_state(a, b, R)


def test_three_spheres_rolling_and_colliding_on_a_triangulated_floor_are_the_plane_walls():
    """Three spheres rolling (one with a loaded spring) on a finer mesh (R/4) until they meet: each particle's
    rows are decided apart from the others', and the pair contacts are unaffected."""
    mesh = grid(32, R / 4)
    positions = [[-0.012, -0.0071, R - H0], [0.0, -0.012, R - H0], [0.009, 0.006, R - H0]]
    a, b = rolling_pair(positions, [[0.7, 0.3, 0.0], [0.1, 0.8, 0.0], [-0.5, -0.5, 0.0]], slip=2e-3, mesh=mesh)
    hist = run_together(a, b, 2000)
    assert any(np.any(c[1] >= 0) for c in hist["a"])  # the spheres collided
    assert len(mesh_walls_reporting(a, hist["walls"])) >= 5
    assert_same_history(hist)
    assert_same_state(a, b, R)


@pytest.mark.parametrize("start, velocity", [
    ((-0.004, 0.0007), (0.3, -0.02)),  # across the long edge beside the T vertex
    ((-0.004, 0.0), (0.3, 0.0)),  # through the T vertex itself
    ((0.0005, -0.004), (0.0, 0.3)),  # along the long edge, past the T vertex
], ids=["beside", "through", "along"])
def test_rolling_over_a_t_junction_is_the_plane_wall(start, velocity):
    """A mesh that is not conforming: the edge x = 0 of the left square's two triangles has, in its middle,
    the vertex of the three triangles fanned over the right square (a T-junction, as CAD exports leave). The
    triangles there share a vertex but no edge; the choice of the reporting triangle reads positions only, so
    the sphere still meets one contact, with the loaded spring handed over, step for step as on the plane."""
    length = 0.01
    mesh = TriangleMesh.from_arrays(
        [[-length, -length, 0.0], [0.0, -length, 0.0], [0.0, length, 0.0], [-length, length, 0.0],
         [0.0, 0.0, 0.0], [length, -length, 0.0], [length, length, 0.0]],
        [[0, 1, 2], [0, 2, 3], [1, 5, 4], [5, 6, 4], [6, 2, 4]], name="tee")
    a, b = rolling_pair([[start[0], start[1], R - H0]], [[velocity[0], velocity[1], 0.0]], slip=2e-3, mesh=mesh)
    hist = run_together(a, b, 3000)
    assert np.all(hist["na"] == 1)
    assert len(mesh_walls_reporting(a, hist["walls"])) >= 2
    assert_same_history(hist)
    assert_same_state(a, b, R)


THETA = math.radians(20.0)  # tan = 0.36: below 7/2 mu = 1.05 (rolling) and 7/4 mu (the start, below)
SLOPE_AXIS = np.array([0.0, 1.0, 0.0])


def test_rolling_down_a_triangulated_incline_at_five_sevenths_of_g_sin_theta():
    """An incline of 20 degrees made by turning the floor mesh about y. A sphere rolling without slip down a
    slope accelerates at 5/7 g sin(theta) (I = 2/5 m R^2) while tan(theta) < 7/2 mu. It starts rolling at
    0.05 m/s with an unloaded tangential spring, which then oscillates about its share 2/7 m g sin(theta) of
    the weight (peak 4/7 m g sin(theta), below mu m g cos(theta) while tan(theta) < 7/4 mu: it sticks). That
    oscillation moves the speed by 2/7 g sin(theta) / omega_t = 1e-4 m/s about its mean, 1e-3 of the 0.15 m/s
    gained, which a linear fit over its 85 periods averages to far below the 0.5 % asked; the lever arm
    R - h/2 changes 5/7 by 2e-5. The normal force is m g cos(theta), and the run the plane incline's, both to
    PLACED."""
    normal = np.array([math.sin(THETA), 0.0, math.cos(THETA)])
    down = np.array([math.cos(THETA), 0.0, -math.sin(THETA)])  # the x axis of the floor, turned
    h0 = MASS * G * math.cos(THETA) / K_N
    start = (R - h0) * normal - 0.004 * down
    mesh = grid(8, R / 2).placed(axis=SLOPE_AXIS, angle=THETA)
    assert np.allclose(mesh.normals(), normal, rtol=0.0, atol=1e-15)
    v0 = 0.05 * down
    spin = np.cross(normal, v0) / (R - 0.5 * h0)

    def build(with_mesh: bool) -> Simulation:
        p = Particles.create([start], R, velocity=[v0], omega=[spin], density=RHO)
        if with_mesh:
            return Simulation(p, None, ROLLING, meshes=[MeshWall(mesh)], dt="auto", gravity=(0.0, 0.0, -G))
        return Simulation(p, Walls.create([[0.0, 0.0, 0.0]], [normal]), ROLLING, dt="auto", gravity=(0.0, 0.0, -G))

    a, b = build(True), build(False)
    times, speeds = [], []
    hist: dict = {"a": [], "b": [], "walls": []}
    for _ in range(8000):
        a.step()
        b.step()
        ca = acting(a)
        hist["a"].append(ca)
        hist["b"].append(acting(b))
        hist["walls"].append(tuple(int(j) for j in ca[2]))
        times.append(a.time)
        speeds.append(float(a.particles.velocity[0] @ down))
    assert all(len(c[0]) == 1 for c in hist["a"])
    assert len(mesh_walls_reporting(a, hist["walls"])) >= 3
    assert np.abs(normal_forces(hist) / (MASS * G * math.cos(THETA)) - 1.0).max() <= PLACED
    acceleration = np.polyfit(times, speeds, 1)[0]
    assert acceleration == pytest.approx(5.0 / 7.0 * G * math.sin(THETA), rel=5e-3)
    assert_same_history(hist, PLACED)
    assert_same_state(a, b, R, PLACED)


# ------------------------------------------------------------------------------------------------ 3. at rest
def locked_sphere(position) -> Particles:
    """A sphere whose rotation is locked (moment of inertia 1e30 times 2/5 m R^2). Under a tangential body load
    a free sphere on a flat floor rolls away (the friction force has a torque about its centre); a locked one
    is held by the tangential spring alone, a block on a slope."""
    p = Particles.create([position], R, density=RHO)
    return Particles(position=p.position, velocity=p.velocity, omega=p.omega, radius=p.radius, mass=p.mass,
                     inertia=p.inertia * 1e30)


@pytest.mark.parametrize("load, mesh_centre", [
    ((1.0, 0.0), (0.0, -R / 4)),  # across the edge x = 0 between two squares, towards +x
    ((-1.0, 0.0), (0.0, -R / 4)),  # across it towards -x
    ((0.6, -0.8), (0.0, -R / 4)),  # across it at an angle
    ((0.0, 1.0), (0.0, -R / 4)),  # along it: the contact point stays on the edge, shared by two triangles
    ((0.6, 0.8), (0.0, 0.0)),  # through the vertex at the origin, shared by six triangles
], ids=["across", "across_back", "across_oblique", "along", "through_vertex"])
def test_a_sphere_held_by_friction_across_an_edge_settles_to_f_over_k_t_and_does_not_creep(load, mesh_centre):
    """A constant tangential load F = mu m g / 2 (gravity tilted by F/m), on a locked sphere standing on the
    middle of an edge (or a vertex) of a grid of side R/2 centred there: the sphere starts F/(2 k_t) before
    the edge, so that the contact point crosses it halfway, while the spring is half loaded, and settles at
    F/(2 k_t) beyond it: a displacement F/k_t from the start, with the spring force F. A spring reset at the
    crossing would add F/(2 k_t) more (a creep by steps). The tangential dashpot gamma_t = omega_t (damping
    ratio 1/2) damps the oscillation as exp(-omega_t t / 2): by the first look (2000 steps, 15 ms) to 2e-16;
    the displacement (its coordinates start near 0, so their ulps are tiny) and the spring are sums of the
    steps' increments, exact to 1e-13. Hence 1e-9 for the settled values, and for the creep between the looks
    at 2000 and 4000 steps 1e-12 of F/k_t. (A free sphere under this load would roll away; see locked_sphere.)"""
    omega_t = math.sqrt(K_T / MASS)
    law = contact_model("linear", k_n=K_N, restitution=0.3, mu=MU, k_t=K_T, gamma_t=omega_t)
    d = np.array([load[0], load[1], 0.0])
    force = 0.5 * MU * MASS * G
    start = -0.5 * force / K_T * d + [0.0, 0.0, R - H0]
    mesh = grid(4, R / 2, centre=mesh_centre)
    sim = Simulation(locked_sphere(start), None, law, meshes=[MeshWall(mesh)], dt="auto",
                     gravity=force / MASS * d + [0.0, 0.0, -G])
    x0 = sim.particles.position[0].copy()
    walls, looks, spring = [], [], []
    for step in range(1, 4001):
        sim.step()
        i, _, j, f, n = acting(sim)
        assert len(i) == 1
        walls.append(tuple(int(k) for k in j))
        if step in (2000, 4000):
            looks.append(sim.particles.position[0] - x0)
            spring.append(f[0] - (f[0] @ n[0]) * n[0])
    if load != (0.0, 1.0):  # it crossed the edge (or the vertex) onto another triangle
        assert len(mesh_walls_reporting(sim, walls)) >= 2
    for displacement, ft in zip(looks, spring, strict=True):
        assert np.linalg.norm(displacement - force / K_T * d) <= 1e-9 * force / K_T
        assert np.linalg.norm(ft + force * d) <= 1e-9 * force  # the spring holds the load
    assert np.linalg.norm(looks[1] - looks[0]) <= 1e-12 * force / K_T


# ------------------------------------------------------------------------------------------------ 4. creases
def joined(*parts, name: str) -> TriangleMesh:
    """One mesh of several patches, welded where their vertices coincide."""
    vertices, faces, offset = [], [], 0
    for v, f in parts:
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    return TriangleMesh.from_arrays(np.concatenate(vertices), np.concatenate(faces), name=name)


H = R  # the side of the corner's and the box's triangles
FLOOR_PATCH = ((0.0, -2 * H, 0.0), (H, 0.0, 0.0), (0.0, H, 0.0), 4, 4)  # z = 0, 0 <= x <= 4H: normal +z
WALL_PATCH = ((0.0, -2 * H, 0.0), (0.0, H, 0.0), (0.0, 0.0, H), 4, 4)  # x = 0, 0 <= z <= 4H: normal +x


@pytest.mark.parametrize("spin", [(0.0, 0.0, 0.0), (30.0, -50.0, 20.0)], ids=["no_spin", "spin"])
@pytest.mark.parametrize("build", ["one_mesh", "two_meshes", "mesh_floor_plane_wall"])
def test_a_concave_corner_is_two_plane_walls(build, spin):
    """A sphere thrown into the 90-degree corner between a floor z = 0 and a wall x = 0 (each triangulated,
    the crease shared): two contacts, one on each face, each a local minimum of the distance, with the forces
    of the two plane walls. The corner as one mesh, as two meshes, and as a floor mesh beside a plane wall
    (which shifts the triangles' wall indices)."""
    law = contact_model("linear", k_n=K_N, restitution=0.8, mu=MU, k_t=K_T)
    floor_mesh = joined(parallelograms(*FLOOR_PATCH), name="floor")
    wall_mesh = joined(parallelograms(*WALL_PATCH), name="wall")
    planes = Walls.create([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    walls, meshes = {
        "one_mesh": (None, [joined(parallelograms(*FLOOR_PATCH), parallelograms(*WALL_PATCH), name="corner")]),
        "two_meshes": (None, [floor_mesh, wall_mesh]),
        "mesh_floor_plane_wall": (Walls.create([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]]), [floor_mesh]),
    }[build]
    gap = 0.02 * R

    def sphere() -> Particles:
        return Particles.create([[R + gap, 0.3 * H, R + gap]], R, velocity=[[-0.5, 0.2, -0.7]], omega=[spin],
                                density=RHO)

    a = Simulation(sphere(), walls, law, meshes=[MeshWall(m) for m in meshes], dt="auto", gravity=(0.0, 0.0, -G))
    b = Simulation(sphere(), planes, law, dt="auto", gravity=(0.0, 0.0, -G))
    hist = run_together(a, b, 300)
    assert hist["na"].max() == 2 and hist["na"][-1] == 0
    assert np.count_nonzero(hist["na"] == 2) >= 20
    assert_same_history(hist)
    for ca, cb in zip(hist["a"], hist["b"], strict=True):  # and the same normals
        assert np.abs(ca[4] - cb[4]).max(initial=0.0) <= ROUNDING
    assert_same_state(a, b, R)


BOX = (((-4 * H, -2 * H, 0.0), (H, 0.0, 0.0), (0.0, H, 0.0), 4, 4),  # the top z = 0, x <= 0: normal +z
       ((0.0, -2 * H, -4 * H), (0.0, H, 0.0), (0.0, 0.0, H), 4, 4))  # the side x = 0, z <= 0: normal +x


@pytest.mark.parametrize("angle, y0, spin", [
    (math.pi / 4, 0.3 * H, (0.0, 0.0, 0.0)),  # on the middle of an edge of the crease, diagonally
    (0.5, 0.0, (10.0, -40.0, 5.0)),  # on a vertex of the crease (shared by five triangles), off the diagonal
    (1.2, H, (0.0, 30.0, 0.0)),  # on another vertex, steeply, spinning about the edge
], ids=["diagonal_on_edge", "on_vertex", "steep_spinning"])
def test_a_sphere_pressing_on_a_convex_edge_has_one_contact_along_x_minus_q(angle, y0, spin):
    """A sphere pushed onto the convex edge of a box (its top and one side, triangulated), from the region
    beyond both faces: the point nearest to the centre is q = (0, y, 0) on the edge, and every triangle that
    holds it (two to six) has it as its closest point; the mesh reports it once, with normal (x - q)/|x - q|
    and overlap R - |x - q|, to the rounding of the closest-point formulas (1e-16; ROUNDING asked)."""
    law = contact_model("linear", k_n=K_N, restitution=0.8, mu=MU, k_t=K_T)
    box = joined(*(parallelograms(*p) for p in BOX), name="box")
    d = np.array([math.cos(angle), 0.0, math.sin(angle)])
    p = Particles.create([[0.0, y0, 0.0] + (R + 0.02 * R) * d], R, velocity=[-0.5 * d + [0.0, 0.1, 0.0]],
                         omega=[spin], density=RHO)
    sim = Simulation(p, None, law, meshes=[MeshWall(box)], dt="auto")
    touching = 0
    for _ in range(150):
        sim.step()
        c = sim.contacts()
        assert len(c["i"]) <= 1
        if len(c["i"]) == 0:
            continue
        touching += 1
        x = sim.particles.position[0]
        offset = x - [0.0, x[1], 0.0]
        assert np.abs(c["normal"][0] - offset / np.linalg.norm(offset)).max() <= ROUNDING
        # (with the contact-timing correction a contact about to close acts already, at a small negative overlap)
        assert abs(c["overlap"][0] - (R - np.linalg.norm(offset))) <= ROUNDING * R
    assert touching >= 20
    assert len(sim.contacts()["i"]) == 0  # it has bounced off


def test_a_sphere_pressing_on_a_box_corner_has_one_contact_at_the_vertex():
    """The corner of a box (three faces meeting at the origin, each triangulated): a sphere pushed onto it from
    beyond all three faces touches the vertex, held by triangles of every face, once, along (x - 0)/|x|."""
    law = contact_model("linear", k_n=K_N, restitution=0.8, mu=MU, k_t=K_T)
    corner = joined(parallelograms((-2 * H, -2 * H, 0.0), (H, 0.0, 0.0), (0.0, H, 0.0), 2, 2),  # z = 0, x, y <= 0
                    parallelograms((0.0, -2 * H, -2 * H), (0.0, H, 0.0), (0.0, 0.0, H), 2, 2),  # x = 0, y, z <= 0
                    parallelograms((-2 * H, 0.0, -2 * H), (0.0, 0.0, H), (H, 0.0, 0.0), 2, 2),  # y = 0, x, z <= 0
                    name="box corner")
    d = np.array([1.0, 0.8, 1.3]) / np.linalg.norm([1.0, 0.8, 1.3])
    p = Particles.create([(R + 0.02 * R) * d], R, velocity=[-0.5 * d], density=RHO)
    sim = Simulation(p, None, law, meshes=[MeshWall(corner)], dt="auto")
    touching = 0
    for _ in range(150):
        sim.step()
        c = sim.contacts()
        assert len(c["i"]) <= 1
        if len(c["i"]):
            touching += 1
            x = sim.particles.position[0]
            assert np.abs(c["normal"][0] - x / np.linalg.norm(x)).max() <= ROUNDING
    assert touching >= 20


def test_rolling_over_a_convex_edge_turns_the_normal_smoothly():
    """A sphere rolling at 0.1 m/s off the top of the box pivots about its edge until it leaves it (a rigid
    sphere rolling without slip at 47.8 degrees from the vertical, cos = 10/17 (1 + 7 v^2 / (10 g R)); earlier
    where it slips): one contact in every step until then, the face's normal +z while its centre is above the
    top, (x - q)/|x - q| once it is beyond the edge, and no jump between them: a unit normal (x - q)/|x - q|
    changes in a step by at most 2 |dx| / (R - h)."""
    box = joined(*(parallelograms(*p) for p in BOX), name="box")
    p = Particles.create([[-0.1 * R, 0.3 * H, R - H0]], R, velocity=[[0.1, 0.0, 0.0]],
                         omega=[[0.0, 0.1 / LEVER, 0.0]], density=RHO)
    sim = Simulation(p, None, ROLLING, meshes=[MeshWall(box)], dt="auto", gravity=(0.0, 0.0, -G))
    previous_normal, previous_x, beyond = None, sim.particles.position[0].copy(), 0
    for _ in range(6000):
        sim.step()
        c = sim.contacts()
        x = sim.particles.position[0].copy()
        if len(c["i"]) == 0:
            break
        assert len(c["i"]) == 1
        n = c["normal"][0]
        if x[0] > 0.0:
            beyond += 1
            offset = x - [0.0, x[1], 0.0]
            assert np.abs(n - offset / np.linalg.norm(offset)).max() <= ROUNDING
        else:
            assert np.abs(n - [0.0, 0.0, 1.0]).max() <= ROUNDING
        if previous_normal is not None:
            assert np.linalg.norm(n - previous_normal) <= 2.0 * np.linalg.norm(x - previous_x) / (R - c["overlap"][0])
        previous_normal, previous_x = n, x
    assert len(sim.contacts()["i"]) == 0  # it has left the edge
    assert beyond >= 1000
    assert math.degrees(math.atan2(x[0], x[2])) > 30.0  # having turned well over it


# ------------------------------------------------------------------------------------------------ 5. turning
def test_a_turntable_mesh_drags_the_sphere_as_a_turning_plane_and_it_rolls_on_a_circle_at_two_sevenths():
    """A plate (grid(12, 2 mm)) turning at 20 rad/s about the vertical axis through its centre, a sphere set on
    it at rest 7.5 mm from the axis. The plate's surface slides under the sphere and friction drags it, as a
    plane wall turning with the same omega about the same centre would, step for step. Once it sticks, a
    sphere rolling without slip on a turntable moves so that dv/dt = 2/7 Omega z x v: its velocity turns at
    2/7 Omega (I = 2/5 m R^2; Routh's problem). The contact's compliance and the lever arm R - h/2 change that
    by (2/7 Omega / omega_t)^2 = 4e-7 and h/R = 3e-5; 1e-3 leaves a margin of 30. The contact point keeps up
    with the plate: the spring holds it still at the velocities the forces are computed with (those of the
    half step), and the second half kick then moves it by (1/m + R^2/I) |F_t| dt/2 = 3.5 |F_t|/m dt/2 against
    the plate; twice that is allowed at the end of a step."""
    omega, r0 = 20.0, 0.0075
    omega_t = math.sqrt(3.5 * K_T / MASS)
    law = contact_model("linear", k_n=K_N, restitution=0.3, mu=MU, k_t=K_T, gamma_t=omega_t)

    def build(with_mesh: bool) -> Simulation:
        p = Particles.create([[r0, 0.0, R - H0]], R, density=RHO)
        if with_mesh:
            plate = MeshWall(grid(12, 0.002), omega=(0.0, 0.0, omega), centre=(0.0, 0.0, 0.0))
            return Simulation(p, None, law, meshes=[plate], dt="auto", gravity=(0.0, 0.0, -G))
        plane = floor_plane(omega=[[0.0, 0.0, omega]], centre=[[0.0, 0.0, 0.0]])
        return Simulation(p, plane, law, dt="auto", gravity=(0.0, 0.0, -G))

    a, b = build(True), build(False)
    hist: dict = {"a": [], "b": [], "walls": []}
    times, velocities, slips, tangential = [], [], [], []
    for _ in range(5000):
        a.step()
        b.step()
        ca = acting(a)
        hist["a"].append(ca)
        hist["b"].append(acting(b))
        hist["walls"].append(tuple(int(j) for j in ca[2]))
        p = a.particles
        n = ca[4][0]
        lever = R - 0.5 * a.contacts()["overlap"][0]
        point = p.position[0] - lever * n
        slips.append(np.linalg.norm(p.velocity[0] + np.cross(p.omega[0], -lever * n)
                                    - np.cross([0.0, 0.0, omega], point)))
        tangential.append(np.linalg.norm(ca[3][0] - (ca[3][0] @ n) * n))
        times.append(a.time)
        velocities.append(p.velocity[0].copy())
    assert all(len(c[0]) == 1 for c in hist["a"])
    assert len(mesh_walls_reporting(a, hist["walls"])) >= 3  # the plate's edges passed under the contact
    assert_same_history(hist)
    assert_same_state(a, b, R)
    tangential, slips, velocities = np.array(tangential), np.array(slips), np.array(velocities)
    stuck = int(np.argmax(tangential < 0.99 * MU * MASS * G))  # the end of the sliding phase
    assert 0 < stuck < 2500
    late = slice(stuck + 500, None)
    assert np.all(slips[late] <= 2.0 * 3.5 * tangential[late] / MASS * 0.5 * a.dt)
    heading = np.unwrap(np.arctan2(velocities[late, 1], velocities[late, 0]))
    assert np.polyfit(np.array(times)[late], heading, 1)[0] == pytest.approx(2.0 / 7.0 * omega, rel=1e-3)


@pytest.mark.parametrize("omega", [(0.0, 3.0, 0.0), (1.0, 2.0, 0.0)], ids=["about_y", "about_xy"])
def test_a_tilting_mesh_is_a_tilting_plane(omega):
    """A plate tilting about a horizontal axis through its centre (a see-saw) under a sphere that starts at rest:
    its triangles are turned every step, as the plane's normal and point are; the plate drops away under the
    sphere at first, then the sphere rolls down it, and the run is the plane's to TURNED."""
    def build(with_mesh: bool) -> Simulation:
        p = Particles.create([[0.0041, 0.0013, R - H0]], R, density=RHO)
        if with_mesh:
            plate = MeshWall(grid(8, 0.004), omega=omega, centre=(0.0, 0.0, 0.0))
            return Simulation(p, None, ROLLING, meshes=[plate], dt="auto", gravity=(0.0, 0.0, -G))
        plane = floor_plane(omega=[omega], centre=[[0.0, 0.0, 0.0]])
        return Simulation(p, plane, ROLLING, dt="auto", gravity=(0.0, 0.0, -G))

    a, b = build(True), build(False)
    hist = run_together(a, b, 2000)
    assert hist["na"].max() == 1 and np.count_nonzero(hist["na"]) > 1500  # (the plate drops away at first)
    assert len(mesh_walls_reporting(a, hist["walls"])) >= 2
    assert np.linalg.norm(a.particles.velocity[0]) > 0.005  # it rolls
    assert_same_history(hist, TURNED)
    assert_same_state(a, b, R, TURNED)
