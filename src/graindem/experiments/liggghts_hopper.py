"""LIGGGHTS as the peer code of the mesh-wall hopper: run ``decks/hopper_mesh.liggghts`` on a hopper read from
STL (``examples/meshes/hopper.stl``) and measure its discharge rate.

The deck fills the hopper's cylindrical top with a loose cloud of spheres (``fix insert/pack``), lets them
settle on a plane closing the outlet (z = 0), removes the plane and counts every ``every`` steps the spheres
whose centres are still above z = 0; spheres falling below z = -0.05 m leave the box and are deleted. The
contact law is LIGGGHTS' Hertz-Mindlin (``model hertz tangential history``) from E, nu, the restitution e
and the friction mu, for sphere-sphere and sphere-wall contacts alike, without rolling friction.

The rate W [kg/s] is the slope of the discharged mass (N0 - N_above) m against time, fitted while between
15 % and 50 % of the N0 spheres have passed z = 0 (the window of :mod:`graindem.experiments.hopper`).
The bulk density rho_b [kg/m^3] is that of the settled bed: the volume of the spheres (exactly, sphere by
sphere) between z = 2 d and 2 d under the bed's top (the 99th percentile of the centres' heights) over the
hopper's volume there, times the solid density.

Beverloo's rate for a conical hopper multiplies the flat-floor correlation (Beverloo, Leniger and van de Velde
1961, C = 0.58, k = 1.5 after Nedderman 1992, :func:`graindem.experiments.hopper.beverloo`) by Rose and
Tanaka's (1956) hopper factor in the form Nedderman gives it (Nedderman, Tuzun, Savage and Houlsby 1982,
Chem. Eng. Sci. 37:1597; Nedderman 1992, ch. 10):

    F = (tan theta tan phi_d)^(-0.35)  for theta < 90 deg - phi_d,  F = 1 otherwise,

theta the hopper's half-angle from the vertical and phi_d the angle of the stagnant-zone boundary to the
horizontal in a flat-bottomed bin, taken here as 45 deg (so F = (tan theta)^-0.35, 1.21 for 30 deg); the
factor is sensitive to phi_d (phi_d = 60 deg gives F = 1 for theta = 30 deg).

LIGGGHTS is Debian's ``apt-get install -y liggghts`` (``/usr/bin/liggghts``, LIGGGHTS-PUBLIC 3.8.0); it runs
on one core. Its ``-screen none`` crashes on reading an STL file (it prints the progress to a closed
screen), so the screen output goes to ``screen.txt`` in the working directory.

    python -m graindem.experiments.liggghts_hopper DIR [--stl examples/meshes/hopper.stl] [--n 3000]

Measured with the defaults (3000 spheres of 2 mm, 0.4 s of settling, 1.5 s of discharge; the run is
deterministic): W = 27.3 g/s (window 0.19 to 0.59 s; the hopper is empty at 1.3 s), solid fraction of the
settled bed 0.571 (rho_b = 1426 kg/m^3), Beverloo 19.9 g/s flat, 24.1 g/s with F = 1.21: W / Beverloo = 1.13.
Wall clock on one core of a 2-core machine that another job shared: 47 s settling, 137 to 150 s discharging.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import time
from importlib import resources
from pathlib import Path

import numpy as np

__all__ = ["find_liggghts", "run_liggghts", "bed_solid_fraction", "beverloo_conical"]

OUTLET = 0.012  # D0 of examples/meshes/hopper.stl [m]
HALF_ANGLE = 30.0  # its cone's half-angle from the vertical [degrees]
TOP = 0.060  # the diameter of its cylindrical top [m]
STAGNANT_ANGLE = 45.0  # phi_d of Rose and Tanaka's factor [degrees] (module docstring)


def find_liggghts() -> str | None:
    """The LIGGGHTS executable on PATH (``liggghts``, Debian's package; ``lmp_auto`` of a source build), or None."""
    return shutil.which("liggghts") or shutil.which("lmp_auto")


def run_liggghts(workdir: str | Path, stl_path: str | Path, n_particles: int = 3000, *, duration: float = 1.5,
                 settle: float = 0.4, diameter: float = 0.002, density: float = 2500.0, dt: float = 1.0e-5,
                 every: int = 1000, seed: int = 15485863, liggghts: str | None = None, **variables) -> dict:
    """Fill, settle (``settle`` [s] simulated) and discharge (``duration`` [s]) ``n_particles`` spheres of
    ``diameter`` [m] and ``density`` [kg/m^3] in the hopper of ``stl_path`` (metres), with LIGGGHTS in
    ``workdir``, time step ``dt`` [s], a count every ``every`` steps; further deck variables (E, nu, e, mu,
    fillr, fillz0, fillz1: the deck's header) as keywords.

    Returns ``time_s`` (from the outlet's opening), ``remaining`` (spheres above z = 0 at those times, the
    first row the settled bed at t = 0), ``atoms`` (those not yet deleted), ``rate_kg_per_s`` and its
    ``window_s``, ``discharged_kg`` (N0 - remaining) m, ``solid_fraction`` and ``bulk_density_kg_per_m3`` of
    the settled bed (:func:`bed_solid_fraction`, for the hopper of examples/meshes), and the wall clock [s]:
    ``wall_clock_s`` of the whole subprocess, ``settle_wall_s`` and ``discharge_wall_s`` of its two runs (the
    log's loop times). A failed run raises RuntimeError with the end of its output."""
    exe = liggghts or find_liggghts()
    if exe is None:
        raise RuntimeError("LIGGGHTS is not on PATH: apt-get install -y liggghts")
    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    stl = Path(stl_path).resolve()
    if not stl.is_file() or re.search(r"\s", str(stl)):
        raise ValueError(f"{str(stl)!r}: give an existing STL file whose path has no spaces (LIGGGHTS splits it)")
    deck = resources.files("graindem.experiments").joinpath("decks/hopper_mesh.liggghts")
    values = {"stl": stl, "n": int(n_particles), "seed": int(seed), "d": diameter, "rho": density, "dt": dt,
              "tsettle": settle, "tdischarge": duration, "every": int(every), "counts": "counts.txt",
              "settled": "settled.txt", **variables}
    command = [exe, "-in", str(deck), "-log", "log.liggghts", "-screen", "screen.txt"]
    for name, value in values.items():
        command += ["-var", name, repr(float(value)) if isinstance(value, float) else str(value)]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, cwd=work, env=env)
    wall = time.perf_counter() - start
    log = (work / "log.liggghts").read_text() if (work / "log.liggghts").exists() else ""
    if done.returncode != 0:
        raise RuntimeError(f"LIGGGHTS failed (exit {done.returncode}): {(done.stderr or log)[-2000:]}")
    loops = [float(x) for x in re.findall(r"^Loop time of ([0-9.eE+-]+)", log, flags=re.M)]

    rows = np.loadtxt(work / "counts.txt", comments="#", ndmin=2)
    settled = np.loadtxt(work / "settled.txt", skiprows=9, ndmin=2)
    n0 = len(settled)
    t = np.concatenate([[0.0], rows[:, 0]])
    remaining = np.concatenate([[np.count_nonzero(settled[:, 3] > 0.0)], rows[:, 1]]).astype(int)
    atoms = np.concatenate([[n0], rows[:, 2]]).astype(int)
    mass = density * math.pi / 6.0 * diameter**3
    passed = n0 - remaining
    window = (passed >= 0.15 * n0) & (passed <= 0.5 * n0)
    if window.sum() < 3:
        raise ValueError("the run is too short: fewer than three counts while 15 to 50 % of the spheres passed")
    slope, _ = np.polyfit(t[window], passed[window] * mass, 1)
    phi = bed_solid_fraction(settled[:, 1:4], 0.5 * diameter)
    return {"time_s": t.tolist(), "remaining": remaining.tolist(), "atoms": atoms.tolist(),
            "discharged_kg": (passed * mass).tolist(), "n_particles": n0, "particle_mass_kg": mass,
            "rate_kg_per_s": float(slope), "window_s": [float(t[window][0]), float(t[window][-1])],
            "solid_fraction": phi, "bulk_density_kg_per_m3": phi * density,
            "wall_clock_s": wall, "settle_wall_s": loops[0] if loops else None,
            "discharge_wall_s": loops[-1] if len(loops) > 1 else None}


def bed_solid_fraction(centres: np.ndarray, radius: float, outlet: float = OUTLET, half_angle: float = HALF_ANGLE,
                       top: float = TOP) -> float:
    """Solid fraction of a settled bed (centres (n, 3) [m] of spheres of ``radius`` [m]) in the conical hopper
    (outlet diameter, half-angle [degrees], cylinder diameter): the spheres' volume between z = 4 radius
    and 4 radius under the 99th percentile of the centres' heights (exact sphere-slab intersections), over
    the hopper's volume between those heights."""
    z = centres[:, 2]
    lo, hi = 4.0 * radius, float(np.percentile(z, 99.0)) - 4.0 * radius
    if hi <= lo:
        raise ValueError("the bed is too shallow to measure its density")

    def below(h: np.ndarray) -> np.ndarray:  # each sphere's volume under the plane z = h
        u = np.clip(h - z, -radius, radius)
        return math.pi * (radius**2 * (u + radius) - (u**3 + radius**3) / 3.0)

    solid = float(np.sum(below(np.full_like(z, hi)) - below(np.full_like(z, lo))))
    heights = np.linspace(lo, hi, 2001)
    r = np.minimum(0.5 * outlet + heights * math.tan(math.radians(half_angle)), 0.5 * top)
    return solid / float(np.trapezoid(math.pi * r**2, heights))


def beverloo_conical(bulk_density: float, orifice: float, diameter: float, half_angle: float,
                     stagnant_angle: float = STAGNANT_ANGLE, g: float = 9.81) -> dict:
    """Beverloo's rate for a flat floor and with Rose and Tanaka's factor for a conical hopper (module
    docstring): ``flat_kg_per_s``, ``factor``, ``conical_kg_per_s``."""
    from .hopper import beverloo

    flat = beverloo(bulk_density, orifice, diameter, g)
    theta, phi_d = math.radians(half_angle), math.radians(stagnant_angle)
    factor = (math.tan(theta) * math.tan(phi_d)) ** -0.35 if theta < math.pi / 2 - phi_d else 1.0
    return {"flat_kg_per_s": flat, "factor": factor, "conical_kg_per_s": flat * factor}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="the LIGGGHTS hopper discharge against Beverloo")
    parser.add_argument("workdir", type=Path)
    parser.add_argument("--stl", type=Path, default=Path("examples/meshes/hopper.stl"))
    parser.add_argument("--n", type=int, default=3000)
    parser.add_argument("--duration", type=float, default=1.5, help="simulated discharge [s]")
    args = parser.parse_args(argv)
    result = run_liggghts(args.workdir, args.stl, args.n, duration=args.duration)
    result["beverloo"] = beverloo_conical(result["bulk_density_kg_per_m3"], OUTLET, 0.002, HALF_ANGLE)
    (args.workdir / "result.json").write_text(json.dumps(result, indent=1))
    summary = {k: v for k, v in result.items() if not isinstance(v, list) or k == "window_s"}
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
