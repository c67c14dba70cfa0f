"""graindem's pair loop against LAMMPS's contact arithmetic compiled the same way, on the same settled bed.

    .venv/bin/python benchmarks/lammps_floor.py [--particles 8000] [--energy-ledger]

The settle case runs its 6,000 steps (one thread); then, on that bed, three loops over the same candidate
pairs are timed (median of 7 x 200 calls, the contact histories restored before each call, outside the
timing):

* graindem's pair loop, as the simulation compiled it;
* ``lammps_hooke_history``: the arithmetic of LAMMPS's ``pair gran/hooke/history`` (the linear spring and
  dashpot, the shear displacement integrated, projected onto the tangent plane and cut back to the Coulomb
  limit), written as a Numba kernel over the same arrays, with graindem's branch-free scan first;
* the same without the scan (a loop that branches on every candidate, as LAMMPS's does).

What this yardstick leaves out and graindem's law does: the sub-step timing of first touch and separation
(second-order restitution and contact time), the implicit dashpot, a spring rotation that keeps its length,
a slider that shrinks the spring only, the guards, the state of each contact, the lever arms at the contact
point. What it shows is the cost of those, and how far a Numba kernel of LAMMPS's own arithmetic gets.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from numba import njit
from profile_step import median_call_ms, time_pair_loop  # this folder's: run as a script

from graindem.experiments import settle


@njit(cache=True, error_model="numpy", fastmath={"contract", "arcp", "nsz"})
def lammps_hooke_history(pairs, x, v, w, radius, inv_mass, shear, f, t, live, kn, kt, gamma_n, mu, dt, scan):
    """Forces f and torques t (n, 3) [N, N m] of the candidate pairs (P, 2) with LAMMPS's hooke/history
    arithmetic; shear (P, 3) the shear displacements [m], updated. With ``scan``, the pairs that touch are
    first listed into ``live`` (P,) without a branch, as graindem's pair loop does."""
    f[:] = 0.0
    t[:] = 0.0
    n_live = np.uint64(0)
    if scan:
        for p in range(np.uint64(0), np.uint64(pairs.shape[0])):
            i = np.uint64(pairs[p, 0])
            j = np.uint64(pairs[p, 1])
            dx, dy, dz = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2]
            rs = radius[i] + radius[j]
            touch = dx * dx + dy * dy + dz * dz < rs * rs
            live[n_live] = p
            n_live += np.uint64(touch)
            keep = 1.0 if touch else 0.0  # the shear of a pair apart is forgotten, as LAMMPS does
            for k in range(3):
                shear[p, k] *= keep
    else:
        n_live = np.uint64(pairs.shape[0])
    for q in range(np.uint64(0), n_live):
        p = np.uint64(live[q]) if scan else q
        i = np.uint64(pairs[p, 0])
        j = np.uint64(pairs[p, 1])
        dx, dy, dz = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2]
        rsq = dx * dx + dy * dy + dz * dz
        radi, radj = radius[i], radius[j]
        radsum = radi + radj
        if rsq >= radsum * radsum:
            shear[p, 0] = shear[p, 1] = shear[p, 2] = 0.0
            continue
        r = math.sqrt(rsq)
        rinv = 1.0 / r
        rsqinv = 1.0 / rsq
        vr1, vr2, vr3 = v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]
        vnnr = vr1 * dx + vr2 * dy + vr3 * dz
        vt1, vt2, vt3 = vr1 - dx * vnnr * rsqinv, vr2 - dy * vnnr * rsqinv, vr3 - dz * vnnr * rsqinv
        wr1 = (radi * w[i, 0] + radj * w[j, 0]) * rinv
        wr2 = (radi * w[i, 1] + radj * w[j, 1]) * rinv
        wr3 = (radi * w[i, 2] + radj * w[j, 2]) * rinv
        meff = 1.0 / (inv_mass[i] + inv_mass[j])
        ccel = kn * (radsum - r) * rinv - meff * gamma_n * vnnr * rsqinv
        vtr1, vtr2, vtr3 = vt1 - (dz * wr2 - dy * wr3), vt2 - (dx * wr3 - dz * wr1), vt3 - (dy * wr1 - dx * wr2)
        s1, s2, s3 = shear[p, 0] + vtr1 * dt, shear[p, 1] + vtr2 * dt, shear[p, 2] + vtr3 * dt
        shrmag = math.sqrt(s1 * s1 + s2 * s2 + s3 * s3)
        rsht = (s1 * dx + s2 * dy + s3 * dz) * rsqinv
        s1, s2, s3 = s1 - rsht * dx, s2 - rsht * dy, s3 - rsht * dz
        fs1, fs2, fs3 = -kt * s1, -kt * s2, -kt * s3
        fs = math.sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3)
        fn = mu * abs(ccel * r)
        if fs > fn:
            ratio = fn / fs if shrmag != 0.0 else 0.0
            s1, s2, s3 = s1 * ratio, s2 * ratio, s3 * ratio
            fs1, fs2, fs3 = fs1 * ratio, fs2 * ratio, fs3 * ratio
        shear[p, 0], shear[p, 1], shear[p, 2] = s1, s2, s3
        fx, fy, fz = dx * ccel + fs1, dy * ccel + fs2, dz * ccel + fs3
        tor1, tor2, tor3 = rinv * (dy * fs3 - dz * fs2), rinv * (dz * fs1 - dx * fs3), rinv * (dx * fs2 - dy * fs1)
        f[i, 0] += fx
        f[i, 1] += fy
        f[i, 2] += fz
        f[j, 0] -= fx
        f[j, 1] -= fy
        f[j, 2] -= fz
        t[i, 0] -= radi * tor1
        t[i, 1] -= radi * tor2
        t[i, 2] -= radi * tor3
        t[j, 0] -= radj * tor1
        t[j, 1] -= radj * tor2
        t[j, 2] -= radj * tor3


def time_lammps_loop(sim, scan: bool, calls: int = 200, repeats: int = 7) -> float:
    """Median milliseconds of one :func:`lammps_hooke_history` over the simulation's candidate pairs, its shear
    displacements taken from graindem's tangential springs and restored before each call."""
    p, c = sim.particles, sim.pairs
    shear0 = np.ascontiguousarray(c.history[:, 0:3])
    shear = shear0.copy()
    f = np.zeros((len(p), 3))
    t = np.zeros_like(f)
    live = np.zeros(len(c.index), np.uint32)
    args = (c.index, p.position, p.velocity, p.omega, p.radius, sim.inv_mass, shear, f, t, live, settle.K_N,
            2.0 / 7.0 * settle.K_N, settle.gamma_n(), settle.MU, sim.dt, scan)

    def restore():
        shear[:] = shear0

    return median_call_ms(lambda: lammps_hooke_history(*args), restore, calls, repeats)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--particles", type=int, default=8000)
    parser.add_argument("--energy-ledger", action="store_true", help="graindem keeps its ledger")
    args = parser.parse_args()
    sim = settle.generate(args.particles).simulation(energy_ledger=args.energy_ledger)
    sim.run(settle.STEPS)
    touching = int(np.count_nonzero(sim.pairs.state))
    print(f"N={args.particles}, the bed after {sim.step_count} steps: {len(sim.pairs.index)} candidate pairs, "
          f"{touching} touching")
    print(f"  graindem's pair loop (energy ledger {'on' if sim.ledger else 'off'}): "
          f"{time_pair_loop(sim, sim.forces.loops.pair_forces):.3f} ms")
    print(f"  LAMMPS's hooke/history arithmetic, branch-free scan first: {time_lammps_loop(sim, True):.3f} ms")
    print(f"  the same, branching on every candidate: {time_lammps_loop(sim, False):.3f} ms")


if __name__ == "__main__":
    main()
