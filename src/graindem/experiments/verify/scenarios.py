"""The scenarios the tests of ``graindem verify`` are built from: the materials of Chung and Ooi (2011), the
data of a scenario (what a TOML file holds), a run with a recorder, the Hertz-Mindlin contact, the rigid
floor, a sphere dropped onto it, and the ledger's total at the start of a scenario.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from ...observers import Recorder
from ...scenario import parse_scenario

MATERIALS = {
    # name: (Young's modulus [Pa], Poisson ratio, density [kg/m^3]), as in Chung and Ooi (2011)
    "glass": (4.8e10, 0.20, 2800.0),
    "limestone": (2.0e10, 0.25, 2500.0),
    "aluminium alloy": (7.0e10, 0.33, 2700.0),
    "magnesium alloy": (4.0e10, 0.35, 1800.0),
    "alumina": (3.8e11, 0.23, 4000.0),
    "cast iron": (1.0e11, 0.25, 7000.0),
    "steel": (2.08e11, 0.30, 7850.0),
    "polyethylene": (1.0e9, 0.40, 1400.0),
    "nylon": (2.5e9, 0.40, 1000.0),
    "copper": (1.2e11, 0.35, 8900.0),
}


def _material(name: str) -> dict[str, Any]:
    e, nu, rho = MATERIALS[name]
    return {"name": name, "youngs_modulus": e, "poisson_ratio": nu, "density": rho}


def _scenario(particles: list[dict], *, walls: Sequence[dict] = (), materials: Sequence[dict] = (), contact: dict,
              duration: float, gravity=(0.0, 0.0, 0.0), dimension: int = 3, dt="auto") -> dict:
    return {
        "simulation": {"dimension": dimension, "dt": dt, "duration": duration, "gravity": list(gravity)},
        "contact": contact,
        "material": list(materials),
        "particle": particles,
        "wall": list(walls),
    }


def _run(data: dict, every: int = 1):
    scenario = parse_scenario(data)
    sim = scenario.build()
    recorder = Recorder(every=every)
    sim.run(scenario.steps(sim.dt), [recorder])
    return sim, recorder


def _hertz(e: float, mu: float = 0.0, no_tension: bool = False) -> dict:
    return {"model": "hertz_mindlin", "restitution": e, "mu": mu, "no_tension": no_tension}


RIGID: dict[str, Any] = {"name": "rigid wall", "rigid": True}
FLOOR = {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "material": "rigid wall"}
PLAIN_FLOOR = {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}  # for laws without materials


def _sphere_on_floor(material: str, radius: float, v: tuple[float, float, float], contact: dict,
                     omega=(0.0, 0.0, 0.0), gap_fraction: float = 0.02):
    """A sphere of ``material`` a small gap above the rigid floor z = 0, moving with v, spinning with omega;
    run until well after the rebound. Returns (simulation, recorder)."""
    vn = -v[2]
    gap = gap_fraction * radius
    # the number of steps comes from the contact time once dt is known; the scenario needs a duration
    data = _scenario([{"position": [0.0, 0.0, radius + gap], "velocity": list(v), "omega": list(omega),
                       "radius": radius, "material": material}], walls=[FLOOR],
                     materials=[_material(material), RIGID], contact=contact, duration=1.0)
    scenario = parse_scenario(data)
    sim = scenario.build()
    t_c = sim.contact_types[0].contact_time
    steps = int(math.ceil((gap / vn + 2.0 * t_c) / sim.dt))
    recorder = Recorder(every=1)
    sim.run(steps, [recorder])
    return sim, recorder


def _start_total(data: dict) -> float:
    """The ledger's total at the start of the scenario ``data``."""
    return parse_scenario(data).build().energy_ledger()["total"]
