# YADE script (YADE's own Python, not graindem's): the drained triaxial test of graindem.experiments.triaxial on a
# sample that graindem prepared, through YADE's TriaxialStressController. Driven by
# graindem.experiments.yade_triaxial, which documents the mapping of the contact law and what was measured:
#
#     yade -n -x -j1 triaxial_yade.py SAMPLE.npz OUT.csv OUT.json
#
# SAMPLE.npz (written by graindem.experiments.yade_triaxial.write_sample): position, velocity, omega (N, 3) [m,
# m/s, 1/s], radius, mass (N,), lo, hi (3,) the planes of the six walls [m], and the scalars k_n, k_t, zeta_n,
# mu, density, dt, p0, rate, strain, every, max_rate, settle_min, settle_max.
#
# The contact law is ViscElMat / Ip2_ViscElMat_ViscElMat_ViscElPhys / Law2_ScGeom_ViscElPhys_Basic with kn, ks, cn,
# cs given explicitly per material. Ip2 combines two materials' values in series, x = x1 x2 / (x1 + x2)
# (contactParameterCalculation in pkg/dem/ViscoelasticPM.cpp), so every material has kn = 2 k_n and ks = 2 k_t,
# which gives k_n and k_t to every sphere-sphere and sphere-wall contact. graindem's dashpot is c_n = 2 zeta
# sqrt(k_n m_ij) with m_ij the pair's reduced mass (m_i against a wall): each sphere gets its own material with
# cn_i = 2 zeta sqrt(2 k_n m_i), whose series gives exactly that for two equal masses (and within 4.3 % for the
# extreme mass ratio 3.4 of d = d50 (1 +- 0.2)); the walls' material has cn_w = cn(m50) / (sqrt 2 - 1), exact for a
# sphere of the mean mass against a wall. No tangential dashpot (cs = 0, as graindem's gamma_t = 0). Friction:
# tan(frictionAngle) = mu for the spheres, 0 for the walls (Ip2 takes the smaller angle). NewtonIntegrator damping
# 0, no gravity, dt that of graindem.
import json
import math
import sys
import time

import numpy as np
import yade  # type: ignore[import-not-found]
from yade import utils, wrapper

O = wrapper.Omega()  # noqa: E741 - YADE's own name for the scene
args = [a for a in sys.argv[1:] if not a.startswith("-")]
sample_path, csv_path, json_path = args[-3:]
S = np.load(sample_path)
k_n, k_t, zeta, mu = (float(S[k]) for k in ("k_n", "k_t", "zeta_n", "mu"))
density, dt, p0, rate = (float(S[k]) for k in ("density", "dt", "p0", "rate"))
target_strain, every, max_rate = float(S["strain"]), int(S["every"]), float(S["max_rate"])
settle_min, settle_max = int(S["settle_min"]), int(S["settle_max"])
pos, vel, omega, radius, mass = S["position"], S["velocity"], S["omega"], S["radius"], S["mass"]
lo, hi = S["lo"], S["hi"]
n = len(radius)

O.reset()
O.dt = dt
# the walls: six boxes of zero thickness on the planes, ids 0..5 = x-, x+, y-, y+, z-, z+ (TriaxialStressController's
# left, right, bottom, top, back, front), twice the sample's side across so that they cover it to the end
mass50 = float(np.median(mass))
wall_cn = 2.0 * zeta * math.sqrt(2.0 * k_n * mass50) / (math.sqrt(2.0) - 1.0)
wall_mat = O.materials.append(wrapper.ViscElMat(kn=2.0 * k_n, ks=2.0 * k_t, cn=wall_cn, cs=0.0, frictionAngle=0.0,
                                        density=density, label="walls"))
centre = 0.5 * (lo + hi)
side = float(np.max(hi - lo))
for axis in range(3):
    for plane in (lo[axis], hi[axis]):
        c = centre.copy()
        c[axis] = plane
        ext = np.full(3, side)
        ext[axis] = 0.0
        O.bodies.append(utils.box(center=tuple(c), extents=tuple(ext), fixed=True, wire=True, material=wall_mat))
friction = math.atan(mu)
for i in range(n):
    m = O.materials.append(wrapper.ViscElMat(kn=2.0 * k_n, ks=2.0 * k_t, cn=2.0 * zeta * math.sqrt(2.0 * k_n * mass[i]),
                                      cs=0.0, frictionAngle=friction, density=density))
    b = O.bodies.append(utils.sphere(tuple(pos[i]), float(radius[i]), material=m))
    O.bodies[b].state.vel = tuple(vel[i])
    O.bodies[b].state.angVel = tuple(omega[i])

triax = wrapper.TriaxialStressController(internalCompaction=False, thickness=0.0, stressMask=7, goal1=-p0, goal2=-p0,
                                 goal3=-p0, max_vel=0.5 * max_rate * float(np.mean(hi - lo)),
                                 wall_left_id=0, wall_right_id=1, wall_bottom_id=2, wall_top_id=3, wall_back_id=4,
                                 wall_front_id=5)
O.engines = [
    wrapper.ForceResetter(),
    wrapper.InsertionSortCollider([wrapper.Bo1_Sphere_Aabb(), wrapper.Bo1_Box_Aabb()]),
    wrapper.InteractionLoop([wrapper.Ig2_Sphere_Sphere_ScGeom(), wrapper.Ig2_Box_Sphere_ScGeom()],
                            [wrapper.Ip2_ViscElMat_ViscElMat_ViscElPhys()],
                            [wrapper.Law2_ScGeom_ViscElPhys_Basic()]),
    triax,
    wrapper.NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
]


def lengths():
    b = O.bodies
    return np.array([b[1].state.pos[0] - b[0].state.pos[0], b[3].state.pos[1] - b[2].state.pos[1],
                     b[5].state.pos[2] - b[4].state.pos[2]])


def stresses():
    """Compression positive [Pa]: per axis the mean of its two walls' normal forces over the face."""
    L = lengths()
    area = np.prod(L) / L
    out = np.zeros(3)
    for k in range(3):
        f_lo = O.forces.f(2 * k, sync=True)[k]  # the particles push the lower wall towards -e_k
        f_hi = O.forces.f(2 * k + 1, sync=True)[k]
        out[k] = 0.5 * (-f_lo + f_hi) / area[k]
    return out


# re-equilibrate at p0 on all three axes (graindem's criteria: stress within 1 %, unbalanced force below 1 %)
start = time.time()
settled = 0
while True:
    O.run(100, True)
    s = stresses()
    if O.iter >= settle_min and np.max(np.abs(s - p0)) < 0.01 * p0 and utils.unbalancedForce() < 0.01:
        break
    if O.iter >= settle_max:
        break
settle_steps, settle_wall = O.iter, time.time() - start
settle_state = {"steps": settle_steps, "wall_clock_s": settle_wall, "sigma": stresses().tolist(),
                "unbalanced": utils.unbalancedForce(), "porosity": float(triax.porosity)}

# shear: z walls at the constant strain rate (goal3 < 0: compression), x and y hold p0
L0 = lengths()
triax.stressMask = 3
triax.goal3 = -rate
rows: list[list[float]] = []


def record():
    L = lengths()
    eps = np.log(L0 / L)
    s = stresses()
    p = float(np.mean(s))
    q = math.sqrt(0.5 * ((s[0] - s[1]) ** 2 + (s[1] - s[2]) ** 2 + (s[2] - s[0]) ** 2))
    rows.append([O.iter - settle_steps, O.time, eps[2], float(eps.sum()), eps[0], eps[1], s[0], s[1], s[2],
                 q / p if p > 0 else float("nan"), float(triax.porosity), utils.unbalancedForce()])


start = time.time()
record()
while rows[-1][2] < target_strain:
    O.run(every, True)
    record()
shear_wall = time.time() - start
header = ("step,time,axial_strain,volumetric_strain,strain_x,strain_y,sigma_x,sigma_y,sigma_z,q_over_p,porosity,"
          "unbalanced")
np.savetxt(csv_path, np.array(rows), delimiter=",", header=header, comments="")
with open(json_path, "w") as f:
    json.dump({"yade_version": yade.config.version, "particles": n, "dt": dt, "settle": settle_state,
               "shear": {"steps": O.iter - settle_steps, "wall_clock_s": shear_wall},
               "wall_cn": wall_cn, "max_vel": triax.max_vel, "stressDamping": triax.stressDamping,
               "strainDamping": triax.strainDamping}, f, indent=1)
print(f"settled in {settle_steps} steps ({settle_wall:.1f} s), sheared {O.iter - settle_steps} steps in "
      f"{shear_wall:.1f} s")
