"""Fingerprints of small runs of every contact law and boundary: for a refactoring that must keep the bits.

Each case is a scenario (the interface that stays the same from version to version): a small frictional pile of
36 spheres falling onto a floor for 2,000 steps of dt = "auto" (t_c/50), or spheres sheared in a periodic box,
with the energy ledger. Printed per case: the SHA-1 of the positions, velocities and spins, and of the ledger's
values. Compare two versions of the code by running this with each one's sources first on the path:

    PYTHONPATH=<other tree>/src .venv/bin/python benchmarks/fingerprints.py > before.txt
    .venv/bin/python benchmarks/fingerprints.py > after.txt && diff before.txt after.txt

A case whose contact model the version does not have is printed as absent.
"""

from __future__ import annotations

import copy
import hashlib

import numpy as np

from graindem import InputError, parse_scenario

MATERIALS = [{"name": "glass", "density": 2500.0, "youngs_modulus": 1e7, "poisson_ratio": 0.25},
             {"name": "floor", "rigid": True}]

CONTACTS = {
    "linear": {"model": "linear", "k_n": 75.0, "restitution": 0.5, "k_t": 21.4, "mu": 0.5},
    "linear-rolling-cohesion": {"model": "linear", "k_n": 2e3, "restitution": 0.6, "k_t": 600.0, "gamma_t": 5.0,
                                "mu": 0.3, "mu_roll": 0.1, "cohesion": 50.0},
    "hertz-epsd": {"model": "hertz_mindlin", "restitution": 0.7, "mu": 0.4, "mu_roll": 0.05,
                   "rolling_model": "epsd"},
    "hertz-jkr": {"model": "hertz_mindlin", "restitution": 0.7, "mu": 0.4, "work_of_adhesion": 0.5},
    "hertz-cohesion": {"model": "hertz_mindlin", "restitution": 0.7, "mu": 0.4, "cohesion": 2e3},
    "luding": {"model": "luding", "k_loading": 75.0, "k_unloading": 300.0, "k_adhesive": 20.0, "gamma_n": 5.0,
               "k_t": 21.4, "mu": 0.5},
}


def _pile(contact: dict) -> dict:
    rng = np.random.default_rng(5)
    particles = []
    for k in range(36):
        x, y, z = (k % 3) * 1.05e-3, ((k // 3) % 3) * 1.05e-3, (k // 9) * 1.05e-3 + 6e-4
        particles.append({"position": [x, y, z], "velocity": rng.normal(0.0, 0.05, 3).tolist(), "radius": 5e-4,
                          "material": "glass"})
    return {"simulation": {"dt": "auto", "steps": 2000,
                           "gravity": [0.0, 0.0, -9.81]},
            "contact": contact, "material": copy.deepcopy(MATERIALS), "particle": particles,
            "wall": [{"point": [0, 0, 0], "normal": [0, 0, 1], "material": "floor"}]}


def _sheared() -> dict:
    rng = np.random.default_rng(7)
    side = 6e-3
    spacing = side / 4
    particles = [{"position": [(k % 4 + 0.5) * spacing, (k // 4 % 4 + 0.5) * spacing, (k // 16 + 0.5) * spacing],
                  "velocity": rng.normal(0.0, 0.02, 3).tolist(), "radius": 6e-4, "material": "glass"}
                 for k in range(64)]
    return {"simulation": {"dt": 2e-5, "steps": 2000, "periodic_x": [0.0, side], "periodic_y": [0.0, side],
                           "periodic_z": [0.0, side], "shear_rate": 5.0},
            "contact": CONTACTS["linear"], "material": copy.deepcopy(MATERIALS), "particle": particles}


def fingerprint(data: dict) -> tuple[str, str]:
    """(SHA-1 of the state, SHA-1 of the ledger's values) after the run of ``data``."""
    scenario = parse_scenario(data)
    sim = scenario.build()
    sim.run(scenario.steps(sim.dt))
    p = sim.particles
    state = np.concatenate([p.position.ravel(), p.velocity.ravel(), p.omega.ravel()])
    ledger = np.array(sorted(sim.energy_ledger().items()), dtype=object)[:, 1].astype(float)
    return hashlib.sha1(state.tobytes()).hexdigest()[:16], hashlib.sha1(ledger.tobytes()).hexdigest()[:16]


def main() -> None:
    cases = {name: _pile(contact) for name, contact in CONTACTS.items()}
    cases["lees-edwards"] = _sheared()
    for name, data in cases.items():
        try:
            state, ledger = fingerprint(data)
        except InputError as exc:
            print(f"{name:26s} absent ({exc})")
            continue
        print(f"{name:26s} state {state}  ledger {ledger}")


if __name__ == "__main__":
    main()
