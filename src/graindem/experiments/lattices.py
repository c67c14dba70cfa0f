"""Regular packings with closed-form answers, loaded between servo-controlled frictionless walls.

Face-centred cubic array loaded along a cube axis (Thornton 1979, Geotechnique 29:441,
doi:10.1680/geot.1979.29.4.441): each sphere has 4 contacts in the lateral plane and 8 at 45 degrees to the
load axis z. With the normal force N and tangential force T on an inclined contact and N_h on a lateral one,
statics over the unit cell gives sigma_z / sigma_x = 2 (N + T) / (N - T + N_h); the array fails when the
lateral contacts have unloaded (N_h = 0) and the inclined ones slide (T = mu N)::

    (sigma_1 / sigma_3) at failure = 2 (1 + mu) / (1 - mu)           (mu < 1)

for rigid spheres, and for deformable ones to first order in overlap over diameter. :func:`fcc_failure` loads a
cube of n^3 lattice sites (the sites with an even sum of indices) at constant lateral stress.

Simple cubic packing of Hertz spheres under isotropic pressure p (:func:`hertz_cubic`): a column of n spheres
along each axis carries F = p (L/n)^2 through every contact (the box's face L^2 holds n^2 columns; L -> n d as
p -> 0, so F -> p d^2). Each sphere-sphere contact closes by delta_pp and each end one against a wall by
delta_pw, from F = (4/3) E* sqrt(R*) delta^(3/2) with R* = R/2 and E* = E / (2 (1 - nu^2)) between spheres,
R* = R and E* = E / (1 - nu^2) against a rigid wall (Johnson 1985, Contact Mechanics, eq. 4.22)::

    L = n d - (n - 1) delta_pp(F) - 2 delta_pw(F),    eps_v = 3 ln(n d / L)

solved for L by fixed-point iteration.
"""

from __future__ import annotations

import math

import numpy as np

from ..contact import contact_model
from ..lab import love_weber
from ..materials import Material
from ..particles import Particles
from ..protocol import Converged, Stage, run_stages
from ..servo import Servo, StressBox, StressCell, box_walls
from ..simulation import Simulation
from ..timestep import contact_types, quasi_static_time_step
from ..walls import Walls
from .triaxial import SLOW

DIAMETER = 1.0e-3
DENSITY = 2650.0


def _dt(particles: Particles, walls, model) -> float:
    """The quasi-static step of the packing (:func:`graindem.timestep.quasi_static_time_step`) [s]."""
    return quasi_static_time_step(contact_types(particles, walls, model, SLOW))


def thornton_ratio(mu: float) -> float:
    """sigma_1 / sigma_3 at the failure of an FCC array loaded along a cube axis (module docstring)."""
    return 2.0 * (1.0 + mu) / (1.0 - mu)


def fcc_sites(layers: int, diameter: float) -> np.ndarray:
    """(n, 3) centres [m] of the FCC sites (i, j, k), i + j + k even, 0 <= i, j, k < ``layers``, spaced
    diameter / sqrt(2) along the cube axes (neighbours touch along the face diagonals)."""
    step = diameter / math.sqrt(2.0)
    ijk = np.array([(i, j, k) for i in range(layers) for j in range(layers) for k in range(layers)
                    if (i + j + k) % 2 == 0], dtype=float)
    return (ijk * step) + 0.5 * diameter


def fcc_failure(mu: float, layers: int = 6, sigma3: float = 1.0e5, k_n: float = 1.0e7,
                strain: float = 4.0e-3, rate: float = 0.5, boundary: str = "cell") -> dict:
    """Load an FCC cube of ``layers``^3 sites (d = 1 mm, linear springs k_n [N/m], k_t = k_n / 2, friction mu) to
    sigma3 [Pa] on every axis, then compress along z at ``rate`` [1/s] with sigma3 held on x and y, to the axial
    ``strain``. ``boundary``: "cell", a periodic cell (``layers`` even) whose every sphere is alike, or "walls",
    frictionless walls, against which the outer spheres lack the neighbours that would hold their tangential
    forces (the ratio falls short of Thornton's once mu > 0). Returns the largest sigma_z / sigma_3 reached,
    Thornton's ratio and the series (axial strain, stress ratio)."""
    x = fcc_sites(layers, DIAMETER)
    particles = Particles.create(x, 0.5 * DIAMETER, density=DENSITY)
    mass = DENSITY * math.pi / 6.0 * DIAMETER**3
    servo: Servo
    if boundary == "cell":
        if layers % 2:
            raise ValueError("a periodic FCC cell needs an even number of layers")
        period = layers * DIAMETER / math.sqrt(2.0)
        model = contact_model("linear", k_n=k_n, restitution=0.2, k_t=0.5 * k_n, mu=mu, reference_mass=mass)
        sim = Simulation(particles, None, model, dt=_dt(particles, Walls.create(), model), gravity=(0.0, 0.0, 0.0),
                         skin=0.05 * DIAMETER, periodic=[(0.0, period)] * 3)
        servo = StressCell(sim, {a: ("stress", sigma3) for a in "xyz"}, max_rate=10.0 * rate)
    else:
        side = (layers - 1) * DIAMETER / math.sqrt(2.0) + DIAMETER
        model = contact_model("linear", k_n=k_n, restitution=0.2, k_t=0.5 * k_n, mu=mu,
                              pair_overrides=((0, 1, (("mu", 0.0),)),), reference_mass=mass)
        walls = box_walls([0.0] * 3, [side] * 3, 3, material=1)
        sim = Simulation(particles, walls, model, dt=_dt(particles, walls, model), gravity=(0.0, 0.0, 0.0),
                         skin=0.05 * DIAMETER)
        servo = StressBox(sim, {a: ("stress", sigma3) for a in "xyz"}, max_rate=10.0 * rate)
    until = Converged(stress_error=1e-3, unbalanced=1e-3, hold=200, check_every=20)
    run_stages(sim, [Stage("isotropic", until=until, max_time=0.05)], servo=servo)
    servo.reset_strain(sim)
    servo.set_controls({"x": ("stress", sigma3), "y": ("stress", sigma3), "z": ("strain_rate", rate)})
    servo.max_rate = 10.0 * rate
    series = []
    while servo.strain(sim)[2] < strain:
        sim.run(100, [servo])
        s = servo.stress
        series.append((float(servo.strain(sim)[2]), float(s[2] / (0.5 * (s[0] + s[1])))))
    ratios = np.array([r for _, r in series])
    return {"mu": mu, "ratio": float(ratios.max()), "thornton": thornton_ratio(mu), "boundary": boundary,
            "error": float(ratios.max() / thornton_ratio(mu) - 1.0), "series": series, "particles": len(x)}


def hertz_overlap(force: float, e_star: float, r_star: float) -> float:
    """The Hertz overlap [m] under the normal ``force`` [N]: delta = (3 F / (4 E* sqrt(R*)))^(2/3)."""
    return (3.0 * force / (4.0 * e_star * math.sqrt(r_star))) ** (2.0 / 3.0)


def hertz_cubic_closed_form(pressure: float, n: int, diameter: float, youngs: float, poisson: float) -> dict:
    """The box side L [m], the contact force F [N] and the volumetric strain of a simple cubic packing of n^3
    Hertz spheres under ``pressure`` [Pa] between rigid walls (module docstring)."""
    r = 0.5 * diameter
    e_pp, e_pw = youngs / (2.0 * (1.0 - poisson**2)), youngs / (1.0 - poisson**2)
    length = n * diameter
    for _ in range(100):
        force = pressure * (length / n) ** 2
        new = n * diameter - (n - 1) * hertz_overlap(force, e_pp, 0.5 * r) - 2.0 * hertz_overlap(force, e_pw, r)
        if abs(new - length) < 1e-15 * length:
            break
        length = new
    return {"length": length, "force": pressure * (length / n) ** 2, "volumetric_strain": 3.0 * math.log(n * diameter
                                                                                                           / length)}


def hertz_cubic(pressure: float = 1.0e6, n: int = 5, youngs: float = 7.0e10, poisson: float = 0.25) -> dict:
    """A simple cubic packing of n^3 frictionless glass-like Hertz spheres (d = 1 mm) compressed isotropically by
    servo walls to ``pressure`` [Pa]; returns the measured and closed-form side, contact force and volumetric strain,
    and the Love-Weber and boundary mean stresses. Frictionless: with friction, the outer layers, which the walls
    move first, hang on their neighbours by tangential forces and the contact forces are no longer uniform."""
    grid = (np.arange(n) + 0.5) * DIAMETER
    x = np.array([(a, b, c) for a in grid for b in grid for c in grid])
    glass = Material("glass", density=DENSITY, youngs_modulus=youngs, poisson_ratio=poisson)
    model = contact_model("hertz_mindlin", materials=(glass, Material("wall", rigid=True)), restitution=0.3)
    particles = Particles.create(x, 0.5 * DIAMETER, density=DENSITY)
    # dt = 'auto' (t_c / 50 at the impact speed of the walls' cap): a loaded Hertz contact is stiffer than a
    # light one, and t_c / 20 of a slow impact is too long a step for it
    sim = Simulation(particles, box_walls([0.0] * 3, [n * DIAMETER] * 3, 3, material=1), model,
                     gravity=(0.0, 0.0, 0.0), skin=0.05 * DIAMETER)
    servo = StressBox(sim, {a: ("stress", pressure) for a in "xyz"}, max_rate=5.0)
    until = Converged(stress_error=1e-4, unbalanced=1e-4, hold=500, check_every=50)
    run_stages(sim, [Stage("isotropic", until=until, max_time=0.05)], servo=servo)
    c = sim.contacts()
    pairs = c["j"] >= 0
    force = float(np.mean(c["fn_elastic"][pairs] + c["fn_damping"][pairs]))
    contact, _ = love_weber(sim, servo.volume(sim))
    strain = float(np.sum(servo.strain(sim)))
    exact = hertz_cubic_closed_form(float(np.mean(servo.stress)), n, DIAMETER, youngs, poisson)
    return {"stress": servo.stress.tolist(), "pressure": pressure, "length": float(np.mean(servo.lengths(sim))),
            "force": force, "volumetric_strain": strain, "exact": exact,
            "love_weber": float(np.trace(contact) / 3.0), "boundary": float(np.mean(servo.stress)),
            "contact_forces": (c["fn_elastic"] + c["fn_damping"]).tolist(), "pairs": pairs.tolist(),
            "force_error": force / exact["force"] - 1.0,
            "strain_error": strain / exact["volumetric_strain"] - 1.0}
