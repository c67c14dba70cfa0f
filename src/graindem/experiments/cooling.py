"""The homogeneous cooling of a granular gas (Haff's law), in graindem and in LAMMPS from the same start.

N equal spheres (R = 0.5 mm, 2500 kg/m^3) fill a periodic cube at solid fraction phi (default 0.1): centres by
random sequential addition with periodic images (no overlap), velocities Maxwellian with zero total momentum,
scaled to v_rms = 1 m/s exactly, no spin, no gravity. The contact law is the linear spring-dashpot with
tension allowed (LAMMPS ``gran/hooke/history``: F_n = k_n delta - m_eff gamma_n v_n, graindem's ``linear``
model with ``c_n = gamma_n m_eff``), k_n and gamma_n given explicitly to both codes: the contact of two spheres
(m_eff = m/2) lasts t_c = t_free / 20 (t_free the Enskog mean free time at the start, :func:`enskog_frequency`)
with restitution e (:func:`graindem.analytic.stiffness_and_damping_from_contact_time`). Frictionless by
default; with ``mu > 0`` k_t = 2/7 k_n and no tangential dashpot (gamma_t = 0, LAMMPS dampflag 0).

The gas cools by Haff's law (Haff 1983, J. Fluid Mech. 134:401, doi:10.1017/S0022112083003419),

    T(t) = T0 / (1 + t / tau)^2,    T = m <|v - <v>|^2> / 3  [J],

and tau is measured as the least-squares slope of ``sqrt(T0 / T(t)) - 1 = t / tau`` through the origin, over
every sample of the run (:func:`fit_haff`). Kinetic theory (:func:`haff_time`) predicts tau for inelastic hard
spheres; the soft spheres of finite contact time cool more slowly, by about ``omega_E t_c`` at the start
(:func:`soft_sphere_haff_time`).

A run (:func:`run_cooling`) samples T at 200 instants in either code (graindem: the state between chunks of
``sim.run``; LAMMPS: the thermo output of ``ke``, ``decks/cooling.lammps``); its wall time is that of the step
loop alone (graindem: ``perf_counter`` around the chunks, after the kernels are loaded; LAMMPS: its "Loop
time"). Collisions are counted in separate runs (``count_collisions``), as contacts that began: graindem
compares the contacts that act after each step with those of the step before; LAMMPS lists every contact that
ended (``fix pair/tracker``; ``newton on``, so that a pair across the periodic boundary is held once) and adds
those still acting at the end (``compute contact/atom``). Both codes neighbour-search with the same skin (R).
:func:`run_benchmark` runs the whole benchmark for one restitution; :mod:`graindem.experiments.cooling_report`
reads the errors and wall times from its runs and draws them.
"""

from __future__ import annotations

import functools
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import analytic
from .._kernels.layout import IDLE
from ..contact import ContactModel, contact_model
from ..io import write_lammps_data
from ..observers import Observer
from ..particles import Particles
from ..simulation import Simulation
from .collision_errors import outcome
from .lammps import find_lammps, run_deck

__all__ = ["CODES", "CoolingCase", "binary_collisions", "carnahan_starling", "enskog_frequency", "fit_haff",
           "generate", "haff_time", "run_benchmark", "run_cooling", "series_label", "soft_sphere_haff_time",
           "sonine_a2"]

RADIUS = 0.5e-3  # [m]
DENSITY = 2500.0  # [kg/m^3]
V_RMS = 1.0  # [m/s], sqrt(<|v|^2>) at the start
FREE_TIMES_PER_CONTACT = 20.0
"""t_free / t_c at the start: the contact lasts a twentieth of the mean free time, so that omega_E t_c = 0.05 and
the soft spheres cool about 5 % more slowly than hard ones at the start, less as they cool: Haff's tau fitted over
one Haff time comes out about 4 % longer (:func:`soft_sphere_haff_time`)."""
SKIN = RADIUS  # [m], the neighbour skin of both codes (a dilute gas: a wide skin, few rebuilds)
SAMPLES = 200
"""Instants at which T is sampled in a run, besides t = 0."""
CODES = ("graindem", "lammps")


def carnahan_starling(phi: float) -> float:
    """Contact value of the pair correlation of hard spheres at solid fraction ``phi``,
    ``g0 = (1 - phi/2) / (1 - phi)^3`` (Carnahan and Starling 1969, J. Chem. Phys. 51:635, doi:10.1063/1.1672048)."""
    return (1.0 - 0.5 * phi) / (1.0 - phi) ** 3


def enskog_frequency(number_density: float, sigma: float, phi: float, temperature: float, mass: float) -> float:
    """Enskog collision frequency of one sphere [1/s], ``omega_E = 4 n sigma^2 g0 sqrt(pi T / m)``.

    In a Maxwellian gas the relative velocity g of two spheres has variance 2T/m per component, so
    ``<|g|> = 4 sqrt(T / (pi m))``; a sphere sweeps the cross-section pi sigma^2 and meets partners at contact
    with the density n g0 (Enskog's factor :func:`carnahan_starling`), hence ``omega_E = n g0 pi sigma^2 <|g|>``.
    n [1/m^3], sigma the diameter [m], T [J], m [kg]. The mean free time is 1 / omega_E.
    """
    g0 = carnahan_starling(phi)
    return 4.0 * number_density * sigma**2 * g0 * math.sqrt(math.pi * temperature / mass)


def haff_time(restitution: float, number_density: float, sigma: float, phi: float, temperature: float,
              mass: float) -> float:
    """Haff's time tau [s] of inelastic hard spheres of constant restitution e, at the temperature T0.

    A collision with normal relative velocity g_n = g . k (k the unit vector between the centres) takes
    ``(m_eff / 2)(1 - e^2) g_n^2 = (m / 4)(1 - e^2) g_n^2`` of kinetic energy. Pairs collide per unit volume
    and time at ``(1/2) n^2 g0 sigma^2 int dk Theta(g_n) g_n``, over molecular chaos with Maxwellian velocities,
    so the energy lost per unit volume and time is (with ``int_{g_n > 0} dk g_n^3 = pi g^3 / 2`` and
    ``<g^3> = 32 (T/m)^(3/2) / sqrt(pi)``)

        (1/2) n^2 g0 sigma^2 (pi / 2) (m / 4) (1 - e^2) <g^3> = 2 n^2 g0 sigma^2 (1 - e^2) T sqrt(pi T / m).

    With the energy density (3/2) n T this gives ``dT/dt = -zeta T``,

        zeta = (4/3) (1 - e^2) n sigma^2 g0 sqrt(pi T / m) = (1 - e^2) omega_E / 3,

    the zeroth-order (Maxwellian) cooling rate of Garzo and Dufty (1999, Phys. Rev. E 59:5895,
    doi:10.1103/PhysRevE.59.5895, their zeta* for d = 3) and of Brilliantov and Poeschel (2004, Kinetic Theory
    of Granular Gases, Oxford). As zeta grows as sqrt(T), ``dT/dt = -zeta0 T^(3/2) / T0^(1/2)`` with zeta0 the
    rate at T0, whose solution is Haff's law with ``tau = 2 / zeta0 = 6 / ((1 - e^2) omega_E(T0))``. Each
    collision then takes ``(1 - e^2) T`` on average (loss rate over collision rate). The homogeneous cooling
    state is slightly non-Maxwellian: its second Sonine coefficient a2 (:func:`sonine_a2`) multiplies zeta by
    ``1 + 3 a2 / 16`` (Garzo and Dufty 1999), a change of a few tenths of a per cent at e >= 0.7, left out here.
    """
    g0_nsigma2 = number_density * sigma**2 * carnahan_starling(phi)
    zeta0 = 4.0 / 3.0 * (1.0 - restitution**2) * g0_nsigma2 * math.sqrt(math.pi * temperature / mass)
    return 2.0 / zeta0


def sonine_a2(restitution: float) -> float:
    """Second Sonine coefficient of the homogeneous cooling state of smooth spheres in 3D,
    ``a2 = 16 (1 - e)(1 - 2 e^2) / (81 - 17 e + 30 e^2 (1 - e))`` (van Noije and Ernst 1998, Granular Matter
    1:57, doi:10.1007/s100350050009); the cooling rate is ``zeta0 (1 + 3 a2 / 16)``."""
    e = restitution
    return 16.0 * (1.0 - e) * (1.0 - 2.0 * e * e) / (81.0 - 17.0 * e + 30.0 * e * e * (1.0 - e))


def soft_sphere_haff_time(tau0: float, omega0_tc: float, times: np.ndarray) -> float:
    """tau [s] that :func:`fit_haff` finds on the cooling of soft spheres whose contacts last t_c, at the sample
    ``times`` [s]; ``tau0`` is Haff's time of hard spheres (:func:`haff_time`), ``omega0_tc`` = omega_E(T0) t_c.

    A first-order estimate: each collision takes t_c out of a sphere's free flight, so collisions come at
    ``omega_E / (1 + omega_E t_c)`` and each still takes ``(1 - e^2) T``. With ``u = sqrt(T0 / T)``,
    omega_E = omega_E0 / u and ``a = omega_E0 t_c``, Haff's ``du/dt = 1 / tau0`` becomes
    ``du/dt = u / ((u + a) tau0)``, whose solution is ``(u - 1) + a ln u = t / tau0``; it is solved for u at each
    time (Newton) and fitted as the runs are. As the gas cools, omega_E t_c falls, and so does the correction.
    """
    t = np.asarray(times, dtype=float)
    u = 1.0 + t / tau0
    for _ in range(50):
        residual = (u - 1.0) + omega0_tc * np.log(u) - t / tau0
        u -= residual / (1.0 + omega0_tc / u)
    return fit_haff(t, 1.0 / u**2)


def fit_haff(times: np.ndarray, temperature: np.ndarray) -> float:
    """tau [s] of Haff's law fitted to T(t): the least-squares slope 1/tau of ``y = sqrt(T0 / T) - 1`` against
    t through the origin, ``1/tau = sum t y / sum t^2``, T0 = T at the first time (t = 0)."""
    t = np.asarray(times, dtype=float)
    y = np.sqrt(temperature[0] / np.asarray(temperature, dtype=float)) - 1.0
    return float(np.dot(t, t) / np.dot(t, y))


@functools.lru_cache(maxsize=8)
def _initial_state(n: int, phi: float, seed: int) -> tuple[np.ndarray, np.ndarray, float]:
    """(centres (n, 3) [m], velocities (n, 3) [m/s], box side L [m]) of the gas: random sequential addition in
    the periodic cube (each candidate tested against the nearest images of the spheres placed), then
    Maxwellian velocities less their mean, scaled to ``<|v|^2> = V_RMS^2``; both from ``default_rng(seed)``."""
    side = (n * 4.0 / 3.0 * math.pi * RADIUS**3 / phi) ** (1.0 / 3.0)
    rng = np.random.default_rng(seed)
    centres = np.empty((n, 3))
    placed = 0
    sigma2 = (2.0 * RADIUS) ** 2
    while placed < n:
        x = rng.uniform(0.0, side, 3)
        d = centres[:placed] - x
        d -= side * np.round(d / side)
        if placed == 0 or np.min(np.einsum("ij,ij->i", d, d)) >= sigma2:
            centres[placed] = x
            placed += 1
    velocity = rng.standard_normal((n, 3))
    velocity -= velocity.mean(axis=0)
    velocity *= V_RMS / math.sqrt(np.mean(np.einsum("ij,ij->i", velocity, velocity)))
    return centres, velocity, side


@dataclass(frozen=True)
class CoolingCase:
    """One start of the gas and its contact law, with the constants derived from them (SI units)."""

    position: np.ndarray  # (n, 3) [m]
    velocity: np.ndarray  # (n, 3) [m/s]
    side: float  # [m], the periodic cube is [0, side)^3
    phi: float
    restitution: float
    mu: float
    seed: int

    @property
    def n(self) -> int:
        return len(self.position)

    @property
    def mass(self) -> float:
        return DENSITY * 4.0 / 3.0 * math.pi * RADIUS**3

    @property
    def temperature(self) -> float:
        """T0 = m <|v - <v>|^2> / 3 [J]."""
        return temperature(self.mass, self.velocity)

    @property
    def number_density(self) -> float:
        return self.n / self.side**3

    @property
    def collision_frequency(self) -> float:
        """omega_E at T0 [1/s] (:func:`enskog_frequency`)."""
        return enskog_frequency(self.number_density, 2.0 * RADIUS, self.phi, self.temperature, self.mass)

    @property
    def free_time(self) -> float:
        """Mean free time at the start, 1 / omega_E [s]."""
        return 1.0 / self.collision_frequency

    @property
    def contact_time(self) -> float:
        """t_c = t_free / FREE_TIMES_PER_CONTACT [s]."""
        return self.free_time / FREE_TIMES_PER_CONTACT

    @property
    def haff_time(self) -> float:
        """Haff's time of hard spheres at T0 [s] (:func:`haff_time`)."""
        return haff_time(self.restitution, self.number_density, 2.0 * RADIUS, self.phi, self.temperature,
                         self.mass)

    @functools.cached_property
    def law(self) -> dict[str, float]:
        """k_n [N/m] and gamma_n [1/s] of a contact of reduced mass m/2 lasting t_c with restitution e; k_t = 2/7
        k_n [N/m] with friction (0 without), gamma_t = 0."""
        m_eff = 0.5 * self.mass
        k_n, zeta = analytic.stiffness_and_damping_from_contact_time(self.contact_time, self.restitution, m_eff)
        k_t = 2.0 / 7.0 * k_n if self.mu > 0.0 else 0.0
        return {"k_n": k_n, "gamma_n": 2.0 * zeta * math.sqrt(k_n / m_eff), "k_t": k_t, "gamma_t": 0.0,
                "mu": self.mu}

    def contact(self) -> ContactModel:
        law = self.law
        return contact_model("linear", k_n=law["k_n"], gamma_n=law["gamma_n"], k_t=law["k_t"], gamma_t=law["gamma_t"],
                             mu=law["mu"])

    def particles(self) -> Particles:
        return Particles.create(self.position, RADIUS, velocity=self.velocity, density=DENSITY)

    def simulation(self, dt: float, correct_contact_timing: bool = True) -> Simulation:
        """graindem's simulation of the case on one thread, without the energy ledger (the peer books none)."""
        return Simulation(self.particles(), None, self.contact(), dt=dt, periodic=((0.0, self.side),) * 3,
                          skin=SKIN, energy_ledger=False, threads=1, correct_contact_timing=correct_contact_timing)

    def write_lammps(self, directory: Path) -> None:
        write_lammps_data(directory / "lammps.data", self.particles(), (0.0, 0.0, 0.0), (self.side,) * 3,
                          title=f"graindem cooling case N={self.n} phi={self.phi} seed={self.seed}")


def generate(n: int, phi: float = 0.1, restitution: float = 0.9, mu: float = 0.0, seed: int = 0) -> CoolingCase:
    """The gas of n spheres at solid fraction phi from ``seed`` (the same positions and velocities for every e
    and mu), with the contact law of restitution e and friction mu."""
    position, velocity, side = _initial_state(n, phi, seed)
    return CoolingCase(position.copy(), velocity.copy(), side, phi, restitution, mu, seed)


def temperature(mass: float, velocity: np.ndarray) -> float:
    """Granular temperature m <|v - <v>|^2> / 3 [J] of equal spheres of mass m [kg], velocities (n, 3)."""
    fluctuation = velocity - velocity.mean(axis=0)
    return mass * float(np.mean(np.einsum("ij,ij->i", fluctuation, fluctuation))) / 3.0


class _ContactStarts(Observer):
    """Counts the contacts that begin: after each step, the pairs that act and did not after the one before.
    Pairs are keyed by ``i n + j`` (the particles are not renumbered in this case)."""

    reads_contacts = False

    def __init__(self, n: int):
        super().__init__(every=1)
        self.n = n
        self.acting = np.zeros(0, np.int64)
        self.started = 0

    def fire(self, sim) -> None:
        pairs = sim.pairs
        rows = pairs.index[pairs.state != IDLE].astype(np.int64)
        keys = np.sort(rows[:, 0] * self.n + rows[:, 1])
        self.started += int(np.count_nonzero(~np.isin(keys, self.acting, assume_unique=True)))
        self.acting = keys


def _steps(case: CoolingCase, steps_per_contact: float, duration_collisions: float, samples: int) -> tuple:
    """(dt [s], steps, steps between samples): dt = t_c / steps_per_contact, and the run lasts
    ``duration_collisions`` free times, rounded to whole sampling intervals of about a ``samples``-th of it."""
    dt = case.contact_time / steps_per_contact
    wanted = duration_collisions * case.free_time / dt
    every = max(1, round(wanted / samples))
    return dt, every * max(1, round(wanted / every)), every


def _run_graindem(case: CoolingCase, dt: float, steps: int, every: int, correct_contact_timing: bool,
                  count_collisions: bool) -> dict:
    # the kernels are loaded (from the cache or compiled) by a run of two steps on a copy, outside the timing
    case.simulation(dt, correct_contact_timing).run(2)
    sim = case.simulation(dt, correct_contact_timing)
    p = sim.particles
    observers = [_ContactStarts(case.n)] if count_collisions else []
    energy0 = p.kinetic_energy() + p.rotational_energy()
    series = [temperature(case.mass, p.velocity)]
    start = time.perf_counter()
    for _ in range(steps // every):
        sim.run(every, observers)
        series.append(temperature(case.mass, p.velocity))
    loop = time.perf_counter() - start
    contacts = sim.contacts()  # run() records its last step
    overlap = contacts["overlap"][(contacts["j"] >= 0) & (contacts["overlap"] > 0.0)]
    elastic = 0.5 * case.law["k_n"] * float(np.sum(overlap**2))
    out = {"loop_seconds": loop, "temperature": series,
           "energy_dissipated": energy0 - p.kinetic_energy() - p.rotational_energy() - elastic,
           "elastic_at_end": elastic, "neighbor_builds": sim.neighbors.builds}
    if count_collisions:
        out["collisions"] = observers[0].started
        out["acting_at_end"] = len(observers[0].acting)
    return out


def _thermo_rows(log: str) -> list[list[float]]:
    """The rows of the thermo table of a LAMMPS log (after its header line, up to "Loop time")."""
    lines = log.splitlines()
    first = next(k for k, line in enumerate(lines) if line.split()[:1] == ["Step"]) + 1
    last = next(k for k in range(first, len(lines)) if lines[k].startswith("Loop time of"))
    return [[float(x) for x in line.split()] for line in lines[first:last]]


def _local_blocks(path: Path) -> list[list[str]]:
    """The entries (one string a line) of each output of a LAMMPS local dump, in order."""
    blocks: list[list[str]] = []
    lines = path.read_text().splitlines()
    for k, line in enumerate(lines):
        if line.startswith("ITEM: NUMBER OF ENTRIES"):
            count = int(lines[k + 1])
            start = k + 7  # after the count, the box (a header and three bounds) and the entries' header
            blocks.append(lines[start:start + count])
    return blocks


def _found(pattern: str, log: str) -> str:
    """The first group of ``pattern`` in a LAMMPS log, or an error with the log's end."""
    match = re.search(pattern, log)
    if match is None:
        raise RuntimeError(f"LAMMPS's log has no {pattern!r}: {log[-2000:]}")
    return match.group(1)


def _run_lammps(case: CoolingCase, dt: float, steps: int, every: int, workdir: Path, lmp: str,
                count_collisions: bool) -> dict:
    case.write_lammps(workdir)
    law = case.law
    variables = {"case": workdir, "steps": steps, "sample_every": every, "kn": law["k_n"], "kt": law["k_t"],
                 "gn": law["gamma_n"], "gt": law["gamma_t"], "mu": law["mu"], "dampflag": 0, "skin": SKIN,
                 "dt": dt, "track": int(count_collisions)}
    log = run_deck(lmp, "cooling.lammps", workdir, variables)
    loop = re.search(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", log)
    if loop is None or int(loop.group(2)) != steps:
        raise RuntimeError(f"LAMMPS ran but its log has no loop time of {steps} steps: {log[-2000:]}")
    rows = np.array(_thermo_rows(log))
    if len(rows) != steps // every + 1:
        raise RuntimeError(f"expected {steps // every + 1} thermo rows, LAMMPS wrote {len(rows)}")
    kinetic, rotational = rows[:, 1], rows[:, 2]
    # the total momentum is zero and stays so (pair forces): T = m <|v|^2> / 3 = 2 ke / (3 N)
    gaps = 2.0 * RADIUS - np.array([float(x) for x in _local_blocks(workdir / "pairs.local")[-1]])
    elastic = 0.5 * law["k_n"] * float(np.sum(gaps[gaps > 0.0] ** 2))
    out = {"loop_seconds": float(loop.group(1)), "temperature": list(2.0 * kinetic / (3.0 * case.n)),
           "energy_dissipated": float(kinetic[0] + rotational[0] - kinetic[-1] - rotational[-1]) - elastic,
           "elastic_at_end": elastic,
           "neighbor_builds": int(_found(r"Neighbor list builds = (\d+)", log))}
    if count_collisions:
        acting = int(round(rows[-1, 3] / 2.0))  # contact/atom counts each contact on both spheres
        ended = sum(len(block) for block in _local_blocks(workdir / "contacts.local"))
        out["collisions"] = ended + acting
        out["acting_at_end"] = acting
    return out


def run_cooling(code: str, n: int, phi: float, restitution: float, mu: float, steps_per_contact: float,
                duration_collisions: float, seed: int, workdir: Path | None = None, *,
                correct_contact_timing: bool = True, count_collisions: bool = False, lmp: str | None = None) -> dict:
    """One run of the cooling gas in ``code`` ("graindem" or "lammps"): n spheres at solid fraction phi from
    ``seed``, restitution e, friction mu, dt = t_c / steps_per_contact, for ``duration_collisions`` mean free
    times of the start (about as many collisions per sphere at the initial rate; fewer as the gas cools).
    graindem runs its second-order contact timing unless ``correct_contact_timing`` is false (the peer's
    scheme); LAMMPS (``lmp``, default the one on PATH) runs in ``workdir``. With ``count_collisions`` the run
    also counts the contacts that began (see the module docstring), which costs time: its wall time is not
    the code's speed.

    Returns the inputs, dt [s], t_c [s], t_free [s], steps, the sample times [s] and T [J], the fitted tau [s]
    (:func:`fit_haff`), kinetic theory's (:func:`haff_time`, :func:`soft_sphere_haff_time`), the energy
    dissipated [J] (kinetic and rotational at the start, less those at the end and less the elastic energy
    1/2 k_n delta^2 of the contacts acting at the end), the wall time of the step loop [s] and the
    particle-steps per second; with ``count_collisions`` also ``collisions`` (begun), ``acting_at_end`` and the
    energy per collision [J] (the dissipated energy over the collisions, those still acting at the end counted
    as half), also against kinetic theory's (1 - e^2) T with T averaged over the collisions (weighted by their
    rate, proportional to sqrt(T)).
    """
    if code not in CODES:
        raise ValueError(f"unknown code {code!r}; choose one of {', '.join(CODES)}")
    case = generate(n, phi, restitution, mu, seed)
    dt, steps, every = _steps(case, steps_per_contact, duration_collisions, SAMPLES)
    if code == "graindem":
        out = _run_graindem(case, dt, steps, every, correct_contact_timing, count_collisions)
    else:
        lmp = lmp or find_lammps()
        if lmp is None or workdir is None:
            raise ValueError("LAMMPS runs need the executable (lmp on PATH) and a working directory")
        out = _run_lammps(case, dt, steps, every, Path(workdir), lmp, count_collisions)
    times = np.arange(steps // every + 1) * every * dt
    series = np.array(out.pop("temperature"))
    tau0 = case.haff_time
    record = {
        "code": code, "particles": n, "phi": phi, "restitution": restitution, "mu": mu, "seed": seed,
        "steps_per_contact": steps_per_contact, "duration_collisions": duration_collisions,
        "correct_contact_timing": correct_contact_timing if code == "graindem" else False,
        "dt": dt, "contact_time": case.contact_time, "free_time": case.free_time, "steps": steps,
        "side": case.side, **case.law,
        "tau": fit_haff(times, series), "tau_kinetic_theory": tau0,
        "tau_soft_sphere_estimate": soft_sphere_haff_time(tau0, case.contact_time / case.free_time, times),
        "particle_steps_per_s": n * steps / out["loop_seconds"],
        **out, "times": times.tolist(), "temperature": series.tolist(),
    }
    if count_collisions:
        # T averaged over the collisions, which come at a rate proportional to sqrt(T)
        mean_t = float(np.sum(series**1.5) / np.sum(series**0.5))
        # a contact still acting at the end has dissipated about half of what its collision will
        per_collision = out["energy_dissipated"] / (out["collisions"] - 0.5 * out["acting_at_end"])
        record["energy_per_collision"] = per_collision
        record["energy_per_collision_over_kinetic_theory"] = per_collision / ((1.0 - restitution**2) * mean_t)
    return record


GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def binary_collisions(case: CoolingCase, steps_per_contact, nodes: int = 16,
                      phases: dict | None = None) -> dict:
    """The error that dt = t_c / N makes in the gas's tau through its binary collisions, in both schemes:
    noise-free where the cooling runs have a statistical floor.

    In a dilute gas tau depends on dt only through the outcome of each binary collision: the energy it
    dissipates and how long it lasts. In a Maxwellian gas the collisions' impact parameters b are uniform in
    u = (b / sigma)^2 in [0, 1], independently of their relative speed g, and a collision of angle theta
    (sin^2 theta = u) approaches at g_n = g cos(theta) and slides at g sin(theta). The energy a frictionless
    collision dissipates scales as g_n^2, so the dissipation averages over u with the weight 1 - u, evaluated
    by Gauss-Legendre quadrature with ``nodes`` points, each collision run in graindem in both schemes (the
    first-order one is LAMMPS's to round-off) with the first touch at ``phases`` evenly spaced fractions of a
    step (shifted from node to node), against a converged run (N = 2000), at one relative speed:
    g = sqrt(6) s ln 2, s^2 = 2 T0 / m (the energy-weighted rms of the collision kernel, ~g^5 exp(-g^2 / 2 s^2),
    times the mean of sqrt(T / T0) over one Haff time; the speed enters only through how far the line of
    centres turns in a contact). Then

        D = int (1 - u) dE_N du / int (1 - u) dE_ref du - 1   (the relative error in the energy dissipated),
        C = int t_N / t_ref du - 1                           (in the contact time),
        tau_N / tau_ref - 1 = (1 + a (1 + C)) / ((1 + a)(1 + D)) - 1,

    a = omega_E t_c ln 2: soft spheres lose a t_c of free flight per collision (:func:`soft_sphere_haff_time`),
    omega_E falling as the gas cools. ``phases`` per scheme (default 8 for graindem's, whose error is smooth in
    the phase, and 64 for the first-order one, whose error jumps with it). Returns per scheme ("graindem",
    "first_order") and N the predicted error of tau, D and C, and the quadrature's spread: half the difference
    between the predictions from the even and the odd phases."""
    from .collision import Collision

    phases = phases or {"graindem": 8, "first_order": 64}
    x, w = np.polynomial.legendre.leggauss(nodes)
    u, w = 0.5 * (x + 1.0), 0.5 * w
    g = math.sqrt(6.0 * 2.0 * case.temperature / case.mass) * math.log(2.0)
    collisions = [Collision(case.contact(), (RADIUS, RADIUS), (case.mass, case.mass),
                            (0.5 * g * math.sqrt(1.0 - uk), -0.5 * g * math.sqrt(1.0 - uk)),
                            tangential=g * math.sqrt(uk)) for uk in u]
    reference = [outcome(c, 2000, 0.0) for c in collisions]
    ref_energy = np.array([r.dissipated for r in reference])
    ref_duration = np.array([r.contact_time for r in reference])
    a = case.collision_frequency * case.contact_time * math.log(2.0)

    def tau_error(energy: np.ndarray, duration: np.ndarray) -> tuple[float, float, float]:
        d = float(np.sum(w * energy) / np.sum(w * ref_energy) - 1.0)  # each dE already carries its g_n^2
        c = float(np.sum(w * duration / ref_duration) - 1.0)
        return (1.0 + a * (1.0 + c)) / ((1.0 + a) * (1.0 + d)) - 1.0, d, c

    out: dict = {"nodes": nodes, "phases": dict(phases), "speed": g, "a": a}
    for scheme, timing in (("graindem", True), ("first_order", False)):
        rows = []
        p = phases[scheme]
        for n in steps_per_contact:
            # each node's phases shifted by a golden-ratio step: the nodes together sample nodes * p distinct
            # phases (the first-order scheme's error jumps with the phase, and a grid shared by all nodes would
            # alias those jumps)
            runs = np.array([[outcome(c, n, (k + (j * GOLDEN) % 1.0) / p, correct_timing=timing)[1:]
                              for k in range(p)] for j, c in enumerate(collisions)])  # (node, phase, [t, dE])
            error, d, c = tau_error(runs[:, :, 1].mean(axis=1), runs[:, :, 0].mean(axis=1))
            halves = [tau_error(runs[:, h::2, 1].mean(axis=1), runs[:, h::2, 0].mean(axis=1))[0] for h in (0, 1)]
            rows.append({"steps_per_contact": n, "tau_error": error, "dissipation_error": d, "contact_time_error": c,
                         "quadrature_spread": 0.5 * abs(halves[0] - halves[1])})
        out[scheme] = rows
    return out


def run_benchmark(restitution: float, n: int = 8000, phi: float = 0.1, mu: float = 0.0,
                  steps_per_contact=(5, 10, 20, 40, 80, 160, 400), first_order=(5, 10, 20, 40, 80, 160),
                  seeds: int = 3, haff_times: float = 1.0, count_duration: float = 3.0, lmp: str | None = None,
                  on_run=None) -> list[dict]:
    """Every run of the benchmark for one restitution (:func:`run_cooling` records, in the order run).

    Both codes run seed 0 at each dt = t_c / N of ``steps_per_contact`` (graindem, then LAMMPS, at each N, so
    that a busy machine slows both alike), graindem also with the peer's first-order scheme at the N of
    ``first_order``; then seeds 1 .. ``seeds`` - 1 at the finest N in both codes (the reference and the
    scatter, :func:`summarise`). Each lasts ``haff_times`` Haff times of kinetic theory, 6 / (1 - e^2) free
    times. Collisions are counted in runs of ``count_duration`` free times at the coarsest and the finest N.
    ``on_run(record)`` is called after each run (to save or print it)."""
    import tempfile

    lmp = lmp or find_lammps()
    common: dict = {"n": n, "phi": phi, "restitution": restitution, "mu": mu, "lmp": lmp}
    duration = haff_times * 6.0 / (1.0 - restitution**2)
    finest = max(steps_per_contact)
    plan: list[dict] = []
    for steps in sorted(steps_per_contact):
        plan += [{"code": "graindem", "steps_per_contact": steps, "seed": 0},
                 {"code": "lammps", "steps_per_contact": steps, "seed": 0}]
        if steps in first_order:
            plan.append({"code": "graindem", "steps_per_contact": steps, "seed": 0, "correct_contact_timing": False})
    plan += [{"code": code, "steps_per_contact": finest, "seed": seed} for seed in range(1, seeds)
             for code in CODES]
    plan = [{**p, "duration_collisions": duration} for p in plan]
    plan += [{"code": code, "steps_per_contact": steps, "seed": 0, "duration_collisions": count_duration,
              "count_collisions": True} for steps in (min(steps_per_contact), finest) for code in CODES]
    runs = []
    with tempfile.TemporaryDirectory(prefix="graindem-cooling-") as tmp:
        for kwargs in plan:
            runs.append(run_cooling(**kwargs, **common, workdir=Path(tmp)))
            if on_run is not None:
                on_run(runs[-1])
    return runs


def series_label(record: dict) -> str:
    """The name of the series a run belongs to: "lammps", "graindem", or "graindem-first-order" (graindem with
    the peer's scheme, ``correct_contact_timing = False``)."""
    if record["code"] == "graindem" and not record["correct_contact_timing"]:
        return "graindem-first-order"
    return record["code"]
