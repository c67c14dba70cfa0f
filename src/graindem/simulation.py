"""The simulation: owns the state, the contact law, the neighbour list and the force buffers; ``step()``
advances one time step and checks the physics guards; ``run()`` fires observers on their triggers.

One step of velocity Verlet (the default) with rotation::

    v += dt/2 F/m;  omega += dt/2 T/I                 # half kick with the force at t_n
    x += dt v                                         # drift; rebuild neighbours if moved > skin/2
    F, T = gravity + contacts(x, v, F_previous)       # forces at t_n+1 (dashpots implicit per contact)
    v += dt/2 F/m;  omega += dt/2 T/I                 # second half kick

``euler`` (forward: drift with v_n, then kick with F_n) and ``symplectic_euler`` (kick, then drift) are
first-order schemes kept for the time-step study; they evaluate the dashpots at the current velocity.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from . import analytic, compiling, warmup
from ._kernels.cells import find_pairs
from ._kernels.contacts import (
    balanced_bounds,
    contact_loops,
    rolling_work,
    worst_contact,
    worst_overlap,
)
from ._kernels.history import active_rows, carry_rows
from ._kernels.integrate import drift, integration_kernels, kick, total_forces
from ._kernels.layout import (
    ACTING,
    CROSSED_ROW,
    DISSIPATED_ADHESION,
    DISSIPATED_ROLLING,
    FN_DAMPING,
    FN_ELASTIC,
    FORCE,
    IDLE,
    INDEX,
    NENERGY,
    NGUARD,
    NHIST,
    NHIST_ROLLING,
    NORMAL,
    NREPORT,
    ODD_COLUMNS,
    OVERLAP,
    STORED,
    VIMPACT,
    WALL_WORK,
    WORST,
    WORST_ROW,
)
from ._kernels.surfaces import wall_candidates as wall_candidates_kernel
from ._kernels.twins import use_parallel
from .contact import ContactModel
from .errors import InputError, NonFiniteStateError, UnphysicalContactError, UnstableError
from .neighbor import VerletList
from .neighbor.order import morton_order
from .neighbor.verlet import ALL_PAIRS_UP_TO, pair_keys
from .particles import Particles
from .portable import require as require_portable
from .walls import CYLINDER, PLANE, Walls

__all__ = ["Simulation", "ContactType", "contact_kinds", "contact_types", "INTEGRATORS"]

log = logging.getLogger("graindem")

INTEGRATORS = ("velocity_verlet", "euler", "symplectic_euler")

DT_AUTO_DIVISOR = 50.0
"""dt = "auto" gives t_c / 50 of the shortest contact."""
DT_WARN_DIVISOR = 10.0
"""A warning is logged when dt > t_c / 10."""
DT_REFUSE_DIVISOR = 3.0
"""dt > t_c / 3 is refused unless ``allow_large_dt``."""
ENERGY_CHECK_EVERY = 50
"""Steps between checks of the energy ledger."""
ENERGY_GROWTH_LIMIT = 0.25
"""Stop when the ledger's total grows by more than this fraction of the energy in motion or lost so far
(kinetic, rotational, elastic and dissipated): far beyond the integrator's error (1e-4 to 1e-3 with the
linear law) and the ledger's own (a few percent in single Hertz-Mindlin impacts with friction), while an
instability, which grows without bound, passes it within a few oscillations."""


@dataclass(frozen=True)
class ContactType:
    """Derived constants of one kind of contact (the lightest of its kind), for summaries and dt."""

    kind: str  # "particle-particle" or "particle-wall"
    m_eff: float  # reduced mass [kg]
    r_eff: float  # effective radius [m]
    contact_time: float  # [s] at impact_speed; inf when the contact never ends (over-damped with tension)
    restitution: float  # [-]
    elastic_contact_time: float  # the same contact without damping [s]
    impact_speed: float  # [m/s] the speed it was evaluated at (the linear law does not depend on it)
    rayleigh_time: float  # [s] Rayleigh time of the particle (Hertz-Mindlin), nan for the linear law

    @property
    def time_scale(self) -> float:
        """The time dt = 'auto' divides by 50: the contact time (the undamped one where the contact never
        ends), and for Hertz-Mindlin at most 10 Rayleigh times, so that dt <= 0.2 T_R."""
        t = self.contact_time if math.isfinite(self.contact_time) else self.elastic_contact_time
        if math.isfinite(self.rayleigh_time):
            t = min(t, 10.0 * self.rayleigh_time)
        return t

    def as_dict(self) -> dict[str, float | str]:
        return {
            "kind": self.kind,
            "m_eff": self.m_eff,
            "r_eff": self.r_eff,
            "contact_time": self.contact_time,
            "restitution": self.restitution,
            "impact_speed": self.impact_speed,
            "rayleigh_time": self.rayleigh_time,
        }


def _lightest(particles: Particles) -> list[int]:
    free = np.flatnonzero(~particles.fixed)
    return [int(i) for i in free[np.argsort(particles.mass[free], kind="stable")[:2]]]


def contact_kinds(particles: Particles, walls: Walls) -> list[tuple[str, float]]:
    """The lightest contact of each kind that can occur, as (kind, reduced mass [kg]): between the two
    lightest free particles (or a free and a fixed one), and between the lightest free particle and a
    wall. The lightest contact is the shortest one."""
    return [(kind, m_eff) for kind, m_eff, *_ in _contact_kinds(particles, walls)]


def _contact_kinds(particles: Particles, walls: Walls) -> list[tuple[str, float, float, int, int]]:
    """(kind, m_eff, r_eff, material a, material b) of the lightest contact of each kind."""
    light = _lightest(particles)
    m, r, mat = particles.mass, particles.radius, particles.material
    kinds: list[tuple[str, float, float, int, int]] = []
    if len(light) == 2:
        i, j = light
        kinds.append(("particle-particle", analytic.reduced_mass(m[i], m[j]), r[i] * r[j] / (r[i] + r[j]),
                      int(mat[i]), int(mat[j])))
    elif len(light) == 1 and particles.fixed.any():
        i = light[0]
        j = int(np.flatnonzero(particles.fixed)[0])
        kinds.append(("particle-particle", float(m[i]), r[i] * r[j] / (r[i] + r[j]), int(mat[i]), int(mat[j])))
    if light:
        i = light[0]
        for k in sorted(set(walls.material.tolist())):
            kinds.append(("particle-wall", float(m[i]), float(r[i]), int(mat[i]), int(k)))
    return kinds


def expected_impact_speed(particles: Particles, gravity: NDArray[np.float64]) -> float:
    """The largest impact speed to expect [m/s]: twice the fastest particle (a head-on collision) or the
    speed of a fall through the extent of the particles along gravity, at least 1 mm/s."""
    v = 2.0 * float(np.sqrt((particles.velocity**2).sum(axis=1)).max(initial=0.0))
    g = float(np.linalg.norm(gravity))
    if g > 0.0 and len(particles):
        along = particles.position @ (gravity / g)
        v = max(v, math.sqrt(2.0 * g * (float(along.max() - along.min()) + 2.0 * float(particles.radius.max()))))
    return max(v, 1e-3)


def contact_types(particles: Particles, walls: Walls, contact: ContactModel,
                  impact_speed: float = 1.0) -> list[ContactType]:
    """Derived constants of the lightest contact of each kind; of the particle-wall kinds (one per wall
    material) only the shortest is kept."""
    out: dict[str, ContactType] = {}
    for kind, m_eff, r_eff, a, b in _contact_kinds(particles, walls):
        impact = contact.collision(m_eff, r_eff, impact_speed, a, b)
        elastic = contact.elastic_contact_time(m_eff, r_eff, impact_speed, a, b)
        i = _lightest(particles)[0]
        radius = float(particles.radius[i])
        rayleigh = contact.rayleigh_time(radius, float(particles.mass[i]) / (4.0 / 3.0 * math.pi * radius**3),
                                         int(particles.material[i]))
        t = ContactType(kind, m_eff, r_eff, impact.contact_time, impact.restitution, elastic, impact_speed,
                        rayleigh)
        if kind not in out or t.time_scale < out[kind].time_scale:
            out[kind] = t
    return list(out.values())


def _periodic_box(periodic: Iterable | None, dimension: int, cutoff: float) -> tuple[NDArray, NDArray]:
    """(lower corner (3,), period (3,), 0 where not periodic) [m] from (lo, hi) or None per axis; the period
    must exceed twice the largest cut-off (a contact with two images of the same particle is not modelled)."""
    lo, period = np.zeros(3), np.zeros(3)
    if periodic is None:
        return lo, period
    axes = list(periodic)
    if len(axes) != 3:
        raise InputError(f"give (lo, hi) or None for each of x, y, z; got {len(axes)} entries", key="periodic")
    for k, bounds in enumerate(axes):
        if bounds is None:
            continue
        name = f"periodic_{'xyz'[k]}"
        if dimension == 2 and k == 2:
            raise InputError("dimension = 2 moves centres in the plane z = 0: z cannot be periodic", key=name)
        a, b = (float(v) for v in bounds)
        if not b - a > 2.0 * cutoff:
            raise InputError(f"the period {b - a!r} m must exceed twice the largest cut-off (diameter + skin, "
                             f"{cutoff:.4g} m): widen the box", key=name)
        lo[k], period[k] = a, b - a
    return lo, period


def auto_time_step(types: list[ContactType]) -> float:
    """t_c / 50 of the shortest contact [s]."""
    if not types:
        raise InputError("dt = 'auto' needs at least one possible contact; give dt in seconds", key="dt")
    return min(t.time_scale for t in types) / DT_AUTO_DIVISOR


def _resolve_threads(threads: int | None) -> int:
    """Set Numba's thread count. One thread must be set too: otherwise each parallel region wakes idle
    OpenMP workers, which costs milliseconds per step on small systems (measured: 4 ms for two spheres)."""
    if threads is None:
        threads = 1
    if not isinstance(threads, int) or threads < 1:
        raise InputError(f"must be a whole number >= 1, got {threads!r}", key="threads")
    available = numba.config.NUMBA_NUM_THREADS
    if threads > available:
        raise InputError(f"{threads} threads asked for, {available} available", key="threads")
    numba.set_num_threads(threads)
    return threads


# Checkpoints written before the history kept only what the next step reads had rows of 17 columns (24 with
# rolling resistance): an ACTIVE flag (column 7, now the state alone) and the overlap, the two point forces
# and the tangential force (columns 10-15, now the report). The columns of such a row that the history keeps,
# in its order, by the width of the current rows.
_EARLIER_HISTORY = {NHIST: (17, [*range(7), 8, 9, 16]), NHIST_ROLLING: (24, [*range(7), 8, 9, *range(16, 24)])}


def _history_columns(history: NDArray[np.float64], width: int) -> NDArray[np.float64]:
    """A copy of a checkpoint's history in the columns of :mod:`graindem._kernels.layout`, rows of ``width``."""
    if history.shape[1] == width:
        return history.copy()
    earlier, columns = _EARLIER_HISTORY[width]
    if history.shape[1] != earlier:
        raise InputError(f"its contact histories have {history.shape[1]} columns, this graindem reads {width} "
                         f"(or {earlier} of earlier versions): restart with the graindem that wrote it",
                         key="--restart")
    return history[:, columns]


def _no_contacts(guard: NDArray[np.float64], energy: NDArray[np.float64]) -> None:
    """Write into a contact loop's guard and energy rows what the loop writes for a list of no contacts (the
    loop is not called then): no overlap, no contact holding it, none crossed, no energy."""
    guard[:, WORST] = 0.0
    guard[:, WORST_ROW] = -1.0
    guard[:, CROSSED_ROW] = -1.0
    energy[:] = 0.0


_NO_REPORT = np.empty((0, NREPORT))
"""What the contact loops get for a report in the steps that do not record one (they do not write it)."""


class _ContactArrays:
    """Candidate contacts (rows (i, j), j = -1 - k for wall k) with their history and state; remapped by
    contact key when the neighbour list is rebuilt. ``live`` is the pair loop's work space
    (:func:`graindem._kernels.contacts.pair_forces`), ``report`` what each contact did in the last step that
    recorded it (:meth:`reporting`), for outputs."""

    def __init__(self, index: NDArray[np.int32], history: NDArray[np.float64], state: NDArray[np.int8]):
        self.index = index
        self.history = history
        self.state = state
        self.live = np.empty(len(index), np.uint32)
        self.report = np.empty((0, NREPORT))

    def reporting(self) -> NDArray[np.float64]:
        """The report, a row for each contact (:data:`graindem._kernels.layout.NREPORT` columns), for the
        contact loops to write in this step: allocated when the list has changed since the last one."""
        if len(self.report) != len(self.index):
            self.report = np.empty((len(self.index), NREPORT))
        return self.report

    def keep_acting(self, threads: int, parallel: bool) -> None:
        """Drop the rows of the contacts that do not act (a rebuild carries only the others over), so that
        the old and the new history do not both exist in full (the peak memory of a rebuild). ``parallel``
        picks the compiled version (:mod:`graindem._kernels.twins`)."""
        self.index, self.history = active_rows.pick(parallel)(self.index, self.history, self.state, threads)
        self.state = np.full(len(self.index), ACTING, np.int8)
        self.live = np.empty(len(self.index), np.uint32)

    def remapped(self, index: NDArray[np.int32], n: int, threads: int, parallel: bool) -> _ContactArrays:
        """The contacts ``index`` (sorted by key, ``n`` above every particle and wall index), with the
        histories of those that act carried over."""
        carry = carry_rows.pick(parallel)
        return _ContactArrays(index, *carry(self.index, self.history, self.state, index, n, threads))

    def renumbered(self, new_index: NDArray[np.int64], n: int) -> _ContactArrays:
        """The same contacts after the particles were renumbered (particle k is now ``new_index[k]``),
        sorted again by their key (:func:`graindem.neighbor.verlet.pair_keys`, ``n`` above every particle and
        wall index). A pair whose i would exceed its j swaps the two, and the history's vectors on i or of i
        relative to j change sign (:data:`graindem._kernels.layout.ODD_COLUMNS`)."""
        i = new_index[self.index[:, 0]]
        j = self.index[:, 1]
        j = np.where(j >= 0, new_index[np.maximum(j, 0)], j)
        swap = (j >= 0) & (i > j)
        history = self.history.copy()
        odd = [k for k in ODD_COLUMNS if k < history.shape[1]]
        history[np.ix_(swap, odd)] *= -1.0
        index = np.stack([np.where(swap, j, i), np.where(swap, i, j)], axis=1).astype(INDEX)
        rows = np.argsort(pair_keys(index, n), kind="stable")
        return _ContactArrays(index[rows], history[rows], self.state[rows])


class Simulation:
    """A DEM simulation of spheres and planes.

    Parameters
    ----------
    particles : the spheres (modified in place as the simulation runs)
    walls : planes and cylinders (:class:`Walls`), or None; moved and turned in place as they move
    contact : the contact model (:class:`graindem.contact.ContactModel`, e.g. ``contact_model("linear", ...)``)
    dt : time step [s], or "auto" (t_c / 50 of the shortest contact)
    gravity : body acceleration [m/s^2], shape (3,)
    dimension : 2 (centres in the plane z = 0, spin about z only) or 3
    integrator : one of :data:`INTEGRATORS`
    correct_contact_timing : treat first touch and separation inside a step and give the dashpots the
        full-step velocity (second order; velocity Verlet only). False reproduces the scheme of LAMMPS,
        LIGGGHTS and YADE (first order in restitution and contact time).
    skin : Verlet skin [m]; default 0.1 of the smallest diameter
    max_overlap_fraction : stop when an overlap exceeds this fraction of the smaller radius
    max_initial_overlap : refuse a start where particles overlap by more than this fraction of the smaller
        radius, or a particle's centre lies behind a wall
    allow_unphysical : log unphysical contacts (overlap too large, centres crossing) instead of stopping
    allow_large_dt : accept dt > t_c / 3
    threads : threads for the pair loop (default 1). Results are bit-identical between runs with the same
        number of threads; a different number sums the contact forces in another order, which changes the
        last bits (and, in a chaotic granular flow, eventually the trajectories).
    expected : particles that will be added during the run (:meth:`add_particles`, e.g. by an inlet):
        their contacts enter the time step and the derived contact constants
    periodic : per axis x, y, z either None or (lo, hi) [m]: the box is periodic along that axis with
        period hi - lo; contacts act across it between nearest images, and centres are wrapped back into
        [lo, hi) at each neighbour rebuild (in between they may stray out by less than half the skin)
    wall_displacement : {wall index: (times (T,) [s], displacements (T, 3) [m])}: walls whose position is
        given as a table, point(t) = point + d(t), linear between the rows and held after the last; their
        velocity is the slope of the table
    shear_rate : Lees-Edwards simple shear [1/s]: the images one period up along y slide along x at
        shear_rate L_y, so that the steady flow is u_x = shear_rate y (needs periodic x and y); the
        boundary's work is booked in the ledger as ``wall_work``
    reorder_every : renumber the particles along a Morton curve of the neighbour cells
        (:func:`graindem.neighbor.order.morton_order`) at the first neighbour rebuild, and then at the first
        rebuild at least this many steps after the last renumbering; 0 = never. For flows that mix, in which
        the particles' order decays towards random and the contact loops slow down. The particles keep
        their ``ids``; ``particles`` and the arrays of this class are in the current order, outputs in the
        order of ids. Only the order of sums changes (the last bits of the forces).
    energy_ledger : book where the energy goes (:meth:`energy_ledger`: dissipation by kind, elastic energy,
        the work of walls) and stop a run whose total grows (the energy guard). False leaves the ledger's
        arithmetic out of the contact loops (about a tenth of their time on a dense bed) for runs that read no
        energies, as LAMMPS books none unless asked. The trajectory is the same but for the last bits (the
        compiler fuses a multiply and an add that the ledger's products kept apart), the guards on overlaps and
        non-finite states still watch the run, and :meth:`energy_ledger` raises.
    portable : insist on the portable mode (:mod:`graindem.portable`): the same bits on every x86-64 CPU
        with the same package versions and threads. It is set when the process starts (``graindem run``
        restarts itself in it; ``graindem portable -- python script.py`` for a script), so this only
        checks that the process is in it, and refuses to start otherwise.
    parallel_kernels : use the kernels compiled as parallel regions (True) or their serial twins (False), which
        give the same bits; by default the parallel ones on several threads or from 4,000 particles, where their
        speed counts for more than their longer first compile (:mod:`graindem._kernels.twins`).
    """

    def __init__(
        self,
        particles: Particles,
        walls: Walls | None,
        contact: ContactModel,
        *,
        dt: float | str = "auto",
        gravity: Iterable[float] = (0.0, 0.0, 0.0),
        dimension: int = 3,
        integrator: str = "velocity_verlet",
        correct_contact_timing: bool = True,
        skin: float | None = None,
        max_overlap_fraction: float = 0.5,
        max_initial_overlap: float = 0.1,
        allow_unphysical: bool = False,
        allow_large_dt: bool = False,
        threads: int | None = None,
        expected: Particles | None = None,
        periodic: Iterable | None = None,
        wall_displacement: dict | None = None,
        shear_rate: float = 0.0,
        reorder_every: int = 0,
        energy_ledger: bool = True,
        portable: bool = False,
        parallel_kernels: bool | None = None,
    ):
        if portable:
            require_portable("simulation.portable")
        self.portable = bool(portable)
        """Whether the run was asked to be portable (the ``portable`` parameter, checked at the start)."""
        self.particles = particles
        self.walls = walls if walls is not None else Walls.create()
        self.contact = contact
        self.gravity = np.array(gravity, dtype=np.float64).reshape(3)
        if dimension not in (2, 3):
            raise InputError(f"must be 2 or 3, got {dimension!r}", key="dimension")
        self.dimension = dimension
        if integrator not in INTEGRATORS:
            raise InputError(f"must be one of {', '.join(INTEGRATORS)}; got {integrator!r}", key="integrator")
        self.integrator = integrator
        self.correct_contact_timing = bool(correct_contact_timing) and integrator == "velocity_verlet"
        self.ledger = bool(energy_ledger)
        """Whether the energy ledger is kept (the ``energy_ledger`` parameter)."""
        if not 0.0 < max_overlap_fraction:
            raise InputError("must be > 0", key="max_overlap_fraction")
        self.max_overlap_fraction = float(max_overlap_fraction)
        self.allow_unphysical = bool(allow_unphysical)
        self.warnings: list[str] = []
        if dimension == 2:
            self._check_planar()

        everyone = particles if expected is None else particles.concatenate(expected)
        self.impact_speed = expected_impact_speed(everyone, self.gravity)
        self.contact_types = contact_types(everyone, self.walls, contact, self.impact_speed)
        self.dt = auto_time_step(self.contact_types) if dt == "auto" else float(dt)
        self._check_time_step(allow_large_dt)

        n = len(particles)
        n_materials = int(max(everyone.material.max(initial=0), self.walls.material.max(initial=0))) + 1
        self.table = contact.table(n_materials)
        self.inv_mass = particles.inverse_mass
        self.inv_inertia = particles.inverse_inertia
        self.threads = _resolve_threads(threads)
        self.parallel_kernels = use_parallel(self.threads, n) if parallel_kernels is None else bool(parallel_kernels)
        """Whether the run uses the kernels compiled as parallel regions or their serial twins (the
        ``parallel_kernels`` parameter; by default :func:`graindem._kernels.twins.use_parallel`)."""
        # force and torque buffers [slot, particle, component]: one per chunk of the contact loops and one
        # more. After the reduction the total is in slot _slot; the slot before it holds the previous total,
        # which the contact law reads, while the next step's chunks write the others
        # (:func:`graindem._kernels.contacts.chunk_buffer`)
        self._f_pool = np.zeros((self.threads + 1, n, 3))
        self._t_pool = np.zeros((self.threads + 1, n, 3))
        self._slot = 0
        self._guard = np.zeros((self.threads, NGUARD))
        self._wall_guard = np.zeros((self.threads, NGUARD))
        self._energy = np.zeros((self.threads, NENERGY))
        self._wall_energy = np.zeros((self.threads, NENERGY))
        # energy ledger: dissipation summed over every force evaluation (each covers one step, centred on
        # it); the first and the last count half, so the ledger at t_n is second order
        self._dissipation_sum = np.zeros(STORED)
        # the first evaluation's dissipation, which the ledger counts half; zeros throughout without the ledger
        self._dissipation_first: np.ndarray | None = None if self.ledger else np.zeros(STORED)
        self._dissipation_last = np.zeros(STORED)
        self._elastic_energy = 0.0
        self._bounds = np.zeros(self.threads + 1, np.int64)
        # what the contact loops need: compiled without the laws beyond the linear one when no pair has them (the
        # same forces, faster), predicted spins only for tangential dashpots, rolling columns only with rolling
        self.flags = contact.flags(self.table, float(everyone.radius.max(initial=0.0)))
        """What the contact loops need (:class:`graindem.contact.KernelFlags`)."""
        self._spin = self.flags.spin
        self._rolling = self.flags.rolling
        extended = self.flags.extended
        self._loops = contact_loops(extended, self.ledger, self.parallel_kernels)
        self._adhesion_range = self.flags.adhesion_range

        # walls whose point follows a table of displacements (piecewise linear in time) from where they start
        self._wall_displacement = {int(k): (np.asarray(t, float), np.asarray(d, float).reshape(-1, 3))
                                   for k, (t, d) in (wall_displacement or {}).items()}
        self._wall_origin = self.walls.point.copy()
        for k, (t, d) in self._wall_displacement.items():
            start = np.array([np.interp(0.0, t, d[:, a]) for a in range(3)])
            self.walls.point[k] += start
            self.walls.centre[k] += start
        wl = self.walls
        self._walls_move = bool(np.any(wl.velocity != 0.0) or np.any(wl.omega != 0.0) or self._wall_displacement)
        self._turning = ~wl.keeps_shape()  # walls that turn out of their place
        self._closing = None  # the walls' closing speed [m/s] when it does not change from step to step
        self._wall_travel = 0.0
        if skin is None:
            skin = 0.2 * float(particles.radius.min()) if n else 1.0
        cutoff = 2.0 * float(particles.radius.max(initial=0.0)) + skin  # the widest candidate pair [m]
        self.box_lo, self.period = _periodic_box(periodic, dimension, cutoff)
        # Lees-Edwards simple shear, u_x = shear_rate y: (offset [m], velocity [m/s]) along x of the images one
        # period up along y, and the kinetic energy the boundary's wraps have changed [J]
        self.shear = np.array([0.0, float(shear_rate) * self.period[1]])
        self._shear_travel = 0.0
        self._shear_energy = 0.0
        if shear_rate != 0.0:
            if not (math.isfinite(shear_rate) and self.period[0] > 0.0 and self.period[1] >= 3.0 * cutoff):
                raise InputError(
                    f"Lees-Edwards shear needs a finite rate and a box periodic along x and y, at least three "
                    f"cut-offs ({3.0 * cutoff:.4g} m) high along y; set periodic_x and periodic_y", key="shear_rate")
        # potential energy of the wraps: moving a centre by a period along gravity changes -m g . x without work
        self._wrap_energy = 0.0
        if self._adhesion_range >= skin:
            raise InputError(
                f"must exceed the range of the JKR adhesion, {self._adhesion_range:.4g} m (a formed contact holds "
                f"until its overlap is -delta_c): set skin to at least {2.0 * self._adhesion_range:.3g} m",
                key="simulation.skin")
        self.neighbors = VerletList(skin, self.threads, self.box_lo, self.period, self.parallel_kernels)
        if not (isinstance(reorder_every, (int, np.integer)) and reorder_every >= 0):
            raise InputError(f"must be a whole number of steps >= 0 (0 = never), got {reorder_every!r}",
                             key="simulation.reorder_every")
        self.reorder_every = int(reorder_every)
        self._cell = cutoff  # [m] the side of the cells the renumbering orders
        self._reordered_at = -1  # step of the last renumbering (-1: none yet)
        # rows with the rolling columns only where some pair has rolling resistance
        width = self.flags.history_width
        self.pairs = _ContactArrays(np.zeros((0, 2), INDEX), np.zeros((0, width)), np.zeros(0, np.int8))
        self.wall_contacts = _ContactArrays(np.zeros((0, 2), INDEX), np.zeros((0, width)), np.zeros(0, np.int8))
        self._reach = 0.0
        if not (self._wall_displacement or self._turning.any()):
            self._closing = self._closing_speed()
        self.time = 0.0
        self.step_count = 0
        used = self._kernels_used()
        both = len(self.walls) and len(particles) > ALL_PAIRS_UP_TO  # the two jobs of graindem.warmup, no more
        if both and any(not k.overloads for k in used) and warmup.enabled() and warmup.default_jobs() > 1:
            # two processes compile the pair and the wall kernels at once (once per machine: graindem.warmup)
            compiling.warm_ahead(warmup.Kind(extended, self.ledger, self.parallel_kernels, self.threads),
                                 min(2, warmup.default_jobs()))
        compiling.expect(used)
        self._rebuild_neighbors()
        self._check_start(max_initial_overlap)

        self.timings = {"neighbors": 0.0, "forces": 0.0, "integration": 0.0}
        """Wall-clock seconds spent in each phase of the steps so far (neighbour rebuilds, contact and body
        forces, the rest: kicks, drifts, guards)."""
        self._rebuild_seconds = 0.0
        # the energy guard needs an integrator that does not create energy by itself: forward Euler does in every
        # oscillation (kept for time-step studies). What moving walls, driven particles and sheared boundaries
        # bring in is booked in the ledger (wall_work), so the guard watches those runs too.
        self._energy_guard = self.integrator != "euler" and self.ledger
        self._reported: set[tuple] = set()  # (i, j, crossed) already logged
        self._inserted_energy = 0.0
        self.inlet_state: dict[str, float] = {}
        """Counters of inlets (:mod:`graindem.inlet`), kept here so that checkpoints carry them."""
        # the contact report is that of step _recorded_at (-1: none); add_particles keeps it in _held_report
        self._held_report: dict[str, NDArray] | None = None
        self._compute_forces(correct_timing=False, record=True)
        self._recorded_at = 0
        self._check_contacts(*self._last_guard)
        self._energy_start = self.energy_ledger() if self.ledger else None
        self._energy_scale = 0.0

    def _kernels_used(self) -> list:
        """The compiled kernels that the steps of this run call (what :mod:`graindem.compiling` counts)."""
        par = self.parallel_kernels
        used = [self._loops.pair_forces, active_rows.pick(par), carry_rows.pick(par), total_forces.pick(par),
                *integration_kernels(self.threads)]
        if len(self.walls):
            used += [self._loops.wall_forces, wall_candidates_kernel]
        if len(self.particles) > ALL_PAIRS_UP_TO:
            used.append(find_pairs.pick(par))
        if self._rolling and self.ledger:
            used.append(rolling_work.pick(par))
        return used

    # ---------------------------------------------------------------- set-up checks
    def _check_planar(self) -> None:
        p = self.particles
        checks = [
            ("position", p.position[:, 2], "every particle's z must be 0"),
            ("velocity", p.velocity[:, 2], "every particle's vz must be 0"),
            ("omega", p.omega[:, :2], "only omega_z may be non-zero"),
            ("gravity", self.gravity[2:], "gravity must lie in the xy plane"),
            ("wall.normal", self.walls.normal[self.walls.shape != CYLINDER, 2],
             "wall normals must lie in the xy plane (a plate then meets it in a segment)"),
            ("wall.axis", self.walls.normal[self.walls.shape == CYLINDER, :2], "a cylinder's axis must be along z"),
            ("wall.edge", self.walls.edge[:, 2], "a rectangle's edge must lie in the xy plane"),
            ("wall.velocity", self.walls.velocity[:, 2], "wall velocities must lie in the xy plane"),
            ("wall.omega", self.walls.omega[:, :2], "walls may turn about z only"),
        ]
        for key, values, rule in checks:
            if np.any(values != 0.0):
                raise InputError(f"dimension = 2 moves centres in the plane z = 0: {rule}", key=key)

    def _check_time_step(self, allow_large_dt: bool) -> None:
        if not (math.isfinite(self.dt) and self.dt > 0.0):
            raise InputError(f"must be a finite number of seconds > 0 or 'auto', got {self.dt!r}", key="dt")
        if not self.contact_types:
            return
        shortest = min(self.contact_types, key=lambda t: t.time_scale)
        t_c = shortest.time_scale
        ratio = t_c / self.dt
        if self.dt > t_c / DT_REFUSE_DIVISOR and not allow_large_dt:
            raise InputError(
                f"dt = {self.dt:.4g} s is t_c/{ratio:.3g} of the {shortest.kind} contact (t_c = {t_c:.4g} s); "
                f"above t_c/{DT_REFUSE_DIVISOR:g} the contact is resolved by too few steps to be stable. "
                f"Use dt <= {t_c / DT_WARN_DIVISOR:.4g} s (t_c/10), dt = 'auto' (t_c/50), or force it with "
                "allow_large_dt = true.",
                key="dt",
            )
        if self.dt > t_c / DT_WARN_DIVISOR:
            self._warn(
                f"dt = {self.dt:.4g} s is t_c/{ratio:.3g} of the {shortest.kind} contact (t_c = {t_c:.4g} s): "
                "fewer than 10 steps per contact; restitution and contact time will be inaccurate"
            )

    def _check_start(self, max_initial_overlap: float) -> None:
        p, wl = self.particles, self.walls
        pairs = self.neighbors.pairs
        if len(pairs):
            ratio, worst, depth = worst_overlap(pairs, p.position, p.radius, self.period, self.shear)
            if ratio > max_initial_overlap:
                a, b = int(pairs[worst, 0]), int(pairs[worst, 1])
                raise InputError(
                    f"particles {p.ids[a]} and {p.ids[b]} overlap by {depth:.4g} m at the start, {ratio:.3g} of the "
                    f"smaller radius (limit {max_initial_overlap:g}): the contact would start with a large "
                    "force. Move them apart, or raise simulation.max_initial_overlap if this is intended.",
                    key="particle")
        if len(wl) and len(p):
            distance = wl.distance(p.position)
            behind = np.argwhere(distance < 0.0)
            if behind.size:
                a, k = (int(x) for x in behind[0])
                raise InputError(
                    f"particle {p.ids[a]} at {p.position[a].tolist()} lies behind wall {k} (its centre is "
                    f"{-distance[a, k]:.4g} m on the outer side of the plane through {wl.point[k].tolist()} with "
                    f"normal {wl.normal[k].tolist()}): normals point into the domain. Move the particle or flip "
                    "the wall's normal.", key="particle")

    def _warn(self, message: str) -> None:
        self.warnings.append(message)
        log.warning(message)

    # ---------------------------------------------------------------- the step
    def _rebuild_neighbors(self, renumber: bool = True) -> None:
        """Rebuild the neighbour lists, carrying the histories over; renumber the particles first when
        ``reorder_every`` says so and ``renumber`` allows it."""
        p, wl = self.particles, self.walls
        self._wall_travel = 0.0
        self._shear_travel = 0.0
        if np.any(self.period > 0.0):
            self._wrap_into_box()
        self.pairs.keep_acting(self.threads, self.parallel_kernels)
        self.wall_contacts.keep_acting(self.threads, self.parallel_kernels)
        if renumber and self.reorder_every and (self._reordered_at < 0 or
                                   self.step_count - self._reordered_at >= self.reorder_every):
            self._reorder()
        self.neighbors.build(p.position, p.radius, wl, self.shear)
        n = max(len(p), len(wl), 1)
        self.pairs = self.pairs.remapped(self.neighbors.pairs, n, self.threads, self.parallel_kernels)
        self.wall_contacts = self.wall_contacts.remapped(self.neighbors.wall_pairs, n, self.threads,
                                                         self.parallel_kernels)
        self._bounds[-1] = self.pairs.index.shape[0]  # one thread: one chunk of every pair

    def _reorder(self) -> None:
        """Renumber the particles along a Morton curve (``reorder_every``): every per-particle array, the
        forces of this and the last step, and the contacts that act (renumbered, i < j kept)."""
        p = self.particles
        order = morton_order(p.position, self._cell)
        new_index = np.empty_like(order)
        new_index[order] = np.arange(len(order))
        p.permute(order)
        self.inv_mass = p.inverse_mass
        self.inv_inertia = p.inverse_inertia
        self._f_pool[:] = self._f_pool[:, order]
        self._t_pool[:] = self._t_pool[:, order]
        n = max(len(p), len(self.walls), 1)
        self.pairs = self.pairs.renumbered(new_index, n)
        self.wall_contacts = self.wall_contacts.renumbered(new_index, n)
        self._reordered_at = self.step_count

    def _wrap_into_box(self) -> None:
        """Centres back into [lo, lo + L) along the periodic axes (contacts and histories are unchanged:
        they act between nearest images). With Lees-Edwards shear a centre that leaves through the top
        (bottom) comes back at the bottom (top) moved by the offset along x, -shear[0] (+shear[0]), and
        slowed (sped up) along x by the boundary's speed: the kinetic energy this changes is booked with
        the boundary's work."""
        p = self.particles
        if self.shear[1] != 0.0:
            up = np.floor((p.position[:, 1] - self.box_lo[1]) / self.period[1])
            crossing = (up != 0.0) & ~p.fixed
            if np.any(crossing):
                before = p.kinetic_energy()
                p.position[crossing, 0] -= up[crossing] * self.shear[0]
                p.velocity[crossing, 0] -= up[crossing] * self.shear[1]
                self._shear_energy += p.kinetic_energy() - before
        periodic = self.period > 0.0
        length = np.where(periodic, self.period, 1.0)
        shift = np.where(periodic, -np.floor((p.position - self.box_lo) / length) * length, 0.0)
        moved = np.any(shift != 0.0, axis=1) & ~p.fixed
        if np.any(moved):
            self._wrap_energy += float(np.sum(p.mass[moved] * (shift[moved] @ self.gravity)))
        p.position += shift

    @property
    def force(self) -> NDArray[np.float64]:
        """(n, 3) total force on each particle in the last step [N]."""
        return self._f_pool[self._slot]

    @property
    def torque(self) -> NDArray[np.float64]:
        """(n, 3) total torque on each particle about its centre in the last step [N m]."""
        return self._t_pool[self._slot]

    def _previous_slot(self) -> int:
        """The slot of the force and torque pools that holds the previous step's totals."""
        return (self._slot - 1) % self._f_pool.shape[0]

    def _compute_forces(self, correct_timing: bool, record: bool) -> None:
        """Total force and torque at the current positions; the previous ones are kept (in the pools' slot
        before the current one) because the contact law reads them. With ``record``, the contact loops also
        write what each contact did into its list's report (for :meth:`contacts`)."""
        p, wl = self.particles, self.walls
        f_prev, t_prev = self.force, self.torque
        self._slot = first = (self._slot + 1) % self._f_pool.shape[0]
        f_pool, t_pool = self._f_pool, self._t_pool
        c = self.pairs
        if self.threads > 1:
            balanced_bounds(c.state, self._bounds)
        loops = self._loops
        # a loop without candidates has nothing to do, and a run that never has any (no walls, one particle)
        # nothing to compile: what it would write for none is written here
        if len(c.index):
            loops.pair_forces(c.index, p.position, p.velocity, p.omega, f_prev, t_prev, p.radius, self.inv_mass,
                              self.inv_inertia, p.material, self.table, c.history, c.state, correct_timing, self.dt,
                              self._reach, self._adhesion_range, self._spin, self._bounds, f_pool, t_pool, first,
                              self._guard, self._energy, self.period, self.shear, c.live,
                              c.reporting() if record else _NO_REPORT, record)
        else:
            for chunk in range(self.threads):  # the buffers that the pair loop clears and the wall loop adds to
                f_pool[(first + chunk) % f_pool.shape[0]] = 0.0
                t_pool[(first + chunk) % t_pool.shape[0]] = 0.0
            _no_contacts(self._guard, self._energy)
        c = self.wall_contacts
        if len(c.index):
            loops.wall_forces(c.index, p.position, p.velocity, p.omega, f_prev, t_prev, p.radius, self.inv_mass,
                              self.inv_inertia, p.material, wl.point, wl.normal, wl.shape, wl.size, wl.edge,
                              wl.velocity, wl.omega, wl.centre, wl.material, self.table, c.history, c.state,
                              correct_timing, self.dt, self._reach, self._adhesion_range, self._spin, f_pool,
                              t_pool, first, self._wall_guard, self._wall_energy,
                              c.reporting() if record else _NO_REPORT, record)
        else:
            _no_contacts(self._wall_guard, self._wall_energy)
        total_forces.pick(self.parallel_kernels)(f_pool, t_pool, first, p.mass, self.inv_mass, self.gravity)
        self._last_guard = (worst_contact(self._guard), worst_contact(self._wall_guard))
        if not self.ledger:
            return
        energy = (self._energy + self._wall_energy).sum(axis=0)
        if self._rolling:
            # the force loops booked what EPSD springs gave up; here the work of every rolling torque
            for c in (self.pairs, self.wall_contacts):
                work = rolling_work.pick(self.parallel_kernels)
                dissipated, driven = work(c.index, p.omega, self.torque, self.inv_inertia, p.material, wl.material,
                                          wl.omega, self.table, c.history, c.state, self.dt, self.threads)
                energy[DISSIPATED_ROLLING] += dissipated
                energy[WALL_WORK] += driven
        self._dissipation_last = energy[:STORED]
        if self._dissipation_first is None:
            self._dissipation_first = self._dissipation_last.copy()
        self._dissipation_sum += self._dissipation_last
        self._elastic_energy = float(energy[STORED])

    def step(self, record: bool = True) -> None:
        """Advance one time step dt and check the guards. ``record``: keep what each contact did in this step,
        for :meth:`contacts` (:meth:`run` asks for it only in the steps after which an output reads it)."""
        self._recorded_at = -1
        self._held_report = None
        p = self.particles
        planar = self.dimension == 2
        dt = self.dt
        clock = time.perf_counter
        t0 = clock()
        if self.integrator == "velocity_verlet":
            fastest = kick(p.velocity, p.omega, self.force, self.torque, self.inv_mass, self.inv_inertia, 0.5 * dt,
                           planar, self.threads)
            # no contact whose gap exceeds this can close within half a step
            self._reach = dt * fastest
            t1 = self._drift(dt)
            self._compute_forces(self.correct_contact_timing, record)
            t2 = clock()
            kick(p.velocity, p.omega, self.force, self.torque, self.inv_mass, self.inv_inertia, 0.5 * dt, planar,
                 self.threads, bound=False)
        else:
            t1 = t0
            if self.integrator == "euler":
                t1 = self._drift(dt)
            # no bound: the reach it sets is read only with correct_contact_timing, that is velocity Verlet
            kick(p.velocity, p.omega, self.force, self.torque, self.inv_mass, self.inv_inertia, dt, planar,
                 self.threads, bound=False)
            if self.integrator == "symplectic_euler":
                t1 = self._drift(dt)
            self._compute_forces(False, record)
            t2 = clock()
        self.time = (self.step_count + 1) * dt
        self.step_count += 1
        if record:
            self._recorded_at = self.step_count
        self._check_contacts(*self._last_guard)
        if self._energy_guard and self.step_count % ENERGY_CHECK_EVERY == 0:
            self._check_energy()
        t3 = clock()
        timings = self.timings
        timings["forces"] += t2 - t1
        timings["integration"] += (t3 - t0) - (t2 - t1) - self._rebuild_seconds
        timings["neighbors"] += self._rebuild_seconds
        self._rebuild_seconds = 0.0

    def _drift(self, dt: float) -> float:
        """Drift, check finiteness, rebuild the neighbour list if due; returns the clock after."""
        p = self.particles
        moved2, finite = drift(p.position, p.velocity, dt, self.neighbors.reference_position, self.threads)
        if not finite:
            self._stop_non_finite()
        if self._walls_move:
            # the neighbour list must also be rebuilt before a wall has closed half the skin on a particle
            self._wall_travel += dt * self._move_walls(dt)
            moved2 = (math.sqrt(moved2) + self._wall_travel) ** 2
        if self.shear[1] != 0.0:
            # Lees-Edwards: the images above and below slide along x; a pair across the boundary closes by
            # at most the two displacements and the slide
            self.shear[0] = (self.shear[0] + dt * self.shear[1]) % self.period[0]
            self._shear_travel += dt * abs(self.shear[1])
            moved2 = (math.sqrt(moved2) + self._wall_travel + 0.5 * self._shear_travel) ** 2
        if self.neighbors.needs_rebuild(moved2):
            start = time.perf_counter()
            self._rebuild_neighbors()
            self._rebuild_seconds = time.perf_counter() - start
        return time.perf_counter()

    def _move_walls(self, dt: float) -> float:
        """Move the walls through this step (velocity, displacement tables, turning); returns how fast a
        wall's surface may have closed on a particle in it [m/s] (:meth:`_closing_speed`)."""
        wl = self.walls
        t_next = (self.step_count + 1) * dt
        targets = {}
        for k, (times, disp) in self._wall_displacement.items():
            targets[k] = self._wall_origin[k] + np.array([np.interp(t_next, times, disp[:, a]) for a in range(3)])
            wl.velocity[k] = (targets[k] - wl.point[k]) / dt
        wl.point += dt * wl.velocity
        wl.centre += dt * wl.velocity
        for k, target in targets.items():
            wl.point[k] = target
        if self._turning.any():
            wl.turn(dt, self._turning)
        if self._closing is None or targets:
            return self._closing_speed()
        return self._closing

    def _closing_speed(self) -> float:
        """How fast a wall's surface may close on a particle [m/s]: a plane moves along its normal, a
        cylinder across its axis (motion within the surface only drags the particles, as a conveyor belt
        does), and a wall that turns out of its place moves at most |omega| times the particles' reach
        from its centre."""
        wl, p = self.walls, self.particles
        along = np.einsum("ij,ij->i", wl.velocity, wl.normal)
        across = np.linalg.norm(wl.velocity - along[:, None] * wl.normal, axis=1)
        # a plate's edge moves with every part of its velocity
        speed = np.select([wl.shape == PLANE, wl.shape == CYLINDER], [np.abs(along), across],
                          np.linalg.norm(wl.velocity, axis=1))
        if np.any(self._turning) and len(p):
            reach = np.array([np.max(np.linalg.norm(p.position - c, axis=1)) for c in wl.centre[self._turning]])
            speed[self._turning] += np.linalg.norm(wl.omega[self._turning], axis=1) * (reach + p.radius.max())
        return float(speed.max(initial=0.0))

    def run(self, steps: int, observers: Iterable = (), should_stop: Callable[[], bool] | None = None) -> int:
        """Advance ``steps`` steps, firing each observer whose trigger is due (also before the first
        step when the simulation has not moved yet). ``should_stop`` is asked after every step; when it
        says yes the run ends there. Returns the number of steps done. The contacts are recorded
        (:meth:`contacts`) in the last step and in those after which an observer that reads them fires."""
        observers = list(observers)
        readers = [obs for obs in observers if obs.reads_contacts]
        if self.step_count == 0:
            for obs in observers:
                obs.maybe_fire(self)
        steps = int(steps)
        for done in range(steps):
            self.step(record=done == steps - 1 or any(obs.due_after_next_step(self) for obs in readers))
            for obs in observers:
                obs.maybe_fire(self)
            if should_stop is not None and should_stop():
                return done + 1
        return steps

    # ---------------------------------------------------------------- guards
    def _check_contacts(self, pair_guard: tuple, wall_guard: tuple) -> None:
        worst, worst_p, crossed_p = pair_guard
        if crossed_p >= 0:
            self._unphysical_pair(crossed_p, crossed=True, ratio=math.nan)
        elif worst > self.max_overlap_fraction:
            self._unphysical_pair(worst_p, crossed=False, ratio=worst)
        worst, worst_q, crossed_q = wall_guard
        if crossed_q >= 0:
            self._unphysical_wall(crossed_q, crossed=True, ratio=math.nan)
        elif worst > self.max_overlap_fraction:
            self._unphysical_wall(worst_q, crossed=False, ratio=worst)

    def _unphysical_pair(self, p: int, crossed: bool, ratio: float) -> None:
        c = self.pairs
        i, j = (int(k) for k in c.index[p])
        r = self.particles.radius
        m_eff = 1.0 / (self.inv_mass[i] + self.inv_mass[j])
        ids = self.particles.ids
        self._unphysical((ids[i], ids[j], crossed), f"particles {ids[i]} and {ids[j]}", ratio,
                         float(min(r[i], r[j])), m_eff, float(r[i] * r[j] / (r[i] + r[j])),
                         (int(self.particles.material[i]), int(self.particles.material[j])),
                         float(c.history[p, VIMPACT]), crossed, "their centres have crossed")

    def _unphysical_wall(self, q: int, crossed: bool, ratio: float) -> None:
        c = self.wall_contacts
        i, j = (int(k) for k in c.index[q])
        r = float(self.particles.radius[i])
        materials = (int(self.particles.material[i]), int(self.walls.material[-1 - j]))
        who = self.particles.ids[i]
        self._unphysical((who, j, crossed), f"particle {who} and wall {-1 - j}", ratio, r,
                         float(self.particles.mass[i]), r, materials, float(c.history[q, VIMPACT]), crossed,
                         "its centre has passed through the wall")

    def _unphysical(self, key: tuple, who: str, ratio: float, r_min: float, m_eff: float,
                    r_eff: float, materials: tuple[int, int], v_impact: float, crossed: bool,
                    crossing_text: str) -> None:
        """Stop (or with ``allow_unphysical`` warn, once per contact) on a contact whose centres crossed or
        whose overlap is ``ratio`` [-] of the smaller radius ``r_min`` [m], above the limit."""
        if self.allow_unphysical and key in self._reported:
            return
        v = max(v_impact, 0.0)
        expected = self.contact.collision(m_eff, r_eff, v, *materials).max_overlap if v > 0.0 else math.nan
        what = crossing_text if crossed else (
            f"its overlap {ratio * r_min:.4g} m is {ratio:.3g} of the smaller radius "
            f"(limit {self.max_overlap_fraction:g})"
        )
        message = (
            f"Unphysical contact between {who} at t = {self.time:.6g} s (step {self.step_count}): {what}. "
            f"For a reduced mass of {m_eff:.4g} kg and an impact speed of {v:.4g} m/s the {self.contact.name} "
            f"law predicts a maximum overlap of {expected:.4g} m = {expected / r_min:.3g} radii of {r_min:.4g} m: "
            "the contact is far too soft for this mass and speed."
        )
        if v > 0.0:
            message += " To keep the overlap below 0.1 R, " + self.contact.advice(m_eff, r_eff, v, 0.1 * r_min,
                                                                                   *materials) + "."
        if self.allow_unphysical:
            self._reported.add(key)
            self._warn(message + " (allow_unphysical is set: continuing)")
            return
        raise UnphysicalContactError(
            message + " To study the artefact anyway, set allow_unphysical = true (--allow-unphysical)."
        )

    def _check_energy(self) -> None:
        ledger = self.energy_ledger()
        moving = ledger["kinetic"] + ledger["rotational"] + ledger["elastic"]
        lost = sum(value for key, value in ledger.items() if key.startswith("dissipated_"))
        start = self._energy_start
        self._energy_scale = max(self._energy_scale, moving + lost,
                                 start["kinetic"] + start["rotational"] + start["elastic"])
        growth = ledger["total"] - start["total"]
        if growth > ENERGY_GROWTH_LIMIT * self._energy_scale and growth > 0.0:
            cause = self._time_step_diagnosis()
            message = (
                f"The total energy has grown by {growth:.4g} J since the start ({growth / self._energy_scale:.3g} of "
                f"the energy in motion or dissipated) by t = {self.time:.6g} s (step {self.step_count}), beyond what "
                f"walls, driven particles and inlets bring in: the integration is unstable. Likely cause: {cause}. "
                "Lower dt (dt = 'auto' gives t_c/50) or check the stiffness and masses.")
            if self.allow_unphysical:
                if ("energy",) not in self._reported:
                    self._reported.add(("energy",))
                    self._warn(message + " (allow_unphysical is set: continuing)")
                return
            raise UnstableError(message)

    def _time_step_diagnosis(self) -> str:
        """dt against the shortest contact, for the diagnoses of an unstable run."""
        if not self.contact_types:
            return f"dt = {self.dt:.4g} s"
        shortest = min(self.contact_types, key=lambda t: t.time_scale)
        return f"dt = {self.dt:.4g} s is t_c/{shortest.time_scale / self.dt:.3g} of the {shortest.kind} contact"

    def _stop_non_finite(self) -> None:
        p = self.particles
        bad = np.flatnonzero(~np.all(np.isfinite(p.position), axis=1) | ~np.all(np.isfinite(p.velocity), axis=1))
        i = int(p.ids[bad[0]]) if bad.size else -1
        cause = self._time_step_diagnosis()
        raise NonFiniteStateError(
            f"The state of particle {i} became non-finite during step {self.step_count + 1} "
            f"(t = {self.time:.6g} s to {self.time + self.dt:.6g} s). "
            f"Likely cause: the integration went unstable; {cause}. Lower dt (dt = 'auto' gives t_c/50) or "
            "check the stiffness and masses."
        )

    # ---------------------------------------------------------------- insertion
    def add_particles(self, new: Particles) -> None:
        """Add particles between steps (an inlet). They must not overlap anything (the caller places
        them); they start with their weight as force. Their kinetic, rotational and potential energy is
        booked in the ledger as ``inserted``, so that its total stays constant. Contact histories of the
        particles already present are kept, and so is what :meth:`contacts` says of the last step (this
        rebuild of the neighbour lists does not renumber the particles)."""
        if len(new) == 0:
            return
        if self.dimension == 2 and (np.any(new.position[:, 2] != 0.0) or np.any(new.velocity[:, 2] != 0.0)):
            raise InputError("particles added in 2D must lie in the plane z = 0", key="inlet")
        n_old = len(self.particles)
        self.particles = self.particles.concatenate(new)
        p = self.particles
        self.inv_mass = p.inverse_mass
        self.inv_inertia = p.inverse_inertia
        n = len(p)
        weight = np.where(p.fixed, 0.0, p.mass)[:, None] * self.gravity
        for name in ("_f_pool", "_t_pool"):
            old = getattr(self, name)
            grown = np.zeros((old.shape[0], n, 3))
            grown[:, :n_old] = old
            if name == "_f_pool":
                grown[:, n_old:] = weight[n_old:]
            setattr(self, name, grown)
        added = slice(n_old, n)
        free = ~p.fixed[added]
        self._inserted_energy += float(
            0.5 * np.sum(p.mass[added] * np.sum(p.velocity[added] ** 2, axis=1))
            + 0.5 * np.sum(p.inertia[added] * np.sum(p.omega[added] ** 2, axis=1))
            - np.sum(p.mass[added][free] * (p.position[added][free] @ self.gravity)))
        held = self.contacts() if self._recorded_at == self.step_count else None
        self._rebuild_neighbors(renumber=False)
        self._held_report = held

    # ---------------------------------------------------------------- views
    def contacts(self) -> dict[str, NDArray]:
        """The contacts acting in the last step: ``i``, ``j`` (indices into the particle arrays as they are now,
        :attr:`Particles.ids` names them; a wall is j = -1 - wall index), ``overlap``
        [m], ``fn_elastic`` = k_n h [N] and ``fn_damping`` = c_n hdot [N] (positive = repulsive, along the
        normal from j to i), ``normal`` (unit, from j to i) and ``force`` on i [N] as applied in this step.

        With the contact-timing correction, a contact that touches within the next half step or separated
        within the last one acts for that part of the step: its overlap is then slightly negative.

        The contact loops record this in the steps told to (:meth:`step`'s ``record``, by default every step;
        :meth:`run` records its last step and those after which an observer that reads contacts fires). Raises
        RuntimeError when the last step was not recorded."""
        if self._recorded_at != self.step_count:
            raise RuntimeError(
                f"the contacts of step {self.step_count} were not recorded: run() records its last step and the "
                "steps after which an observer whose reads_contacts is true says it fires (due_after_next_step); "
                "step() records unless told record=False")
        if self._held_report is not None:
            return {k: v.copy() for k, v in self._held_report.items()}
        rows = [(c.index[a], c.history[a], c.report[a]) for c in (self.pairs, self.wall_contacts)
                for a in [c.state != IDLE]]
        index = np.concatenate([r[0] for r in rows])
        hist = np.concatenate([r[1] for r in rows])
        report = np.concatenate([r[2] for r in rows])
        return {
            "i": index[:, 0],
            "j": index[:, 1],
            "overlap": report[:, OVERLAP],
            "fn_elastic": report[:, FN_ELASTIC],
            "fn_damping": report[:, FN_DAMPING],
            "normal": hist[:, NORMAL:NORMAL + 3],
            "force": report[:, FORCE:FORCE + 3],
        }

    # ---------------------------------------------------------------- checkpoints
    _PARTICLE_ARRAYS = ("position", "velocity", "omega", "radius", "mass", "inertia", "material", "flags", "ids")

    def state(self) -> dict[str, NDArray]:
        """Every array the next step reads, for a checkpoint (:mod:`graindem.io.checkpoint`)."""
        p = self.particles
        out = {f"particles.{k}": getattr(p, k) for k in self._PARTICLE_ARRAYS}
        for name, c in (("pairs", self.pairs), ("wall_contacts", self.wall_contacts)):
            out[f"{name}.index"] = c.index
            out[f"{name}.history"] = c.history
            out[f"{name}.state"] = c.state
        out.update({
            "force": self.force, "torque": self.torque,
            "force_previous": self._f_pool[self._previous_slot()],
            "torque_previous": self._t_pool[self._previous_slot()],
            "reference_position": self.neighbors.reference_position,
            "walls.point": self.walls.point, "walls.normal": self.walls.normal, "walls.centre": self.walls.centre,
            "walls.velocity": self.walls.velocity, "wall_travel": np.array(self._wall_travel),
            "wrap_energy": np.array(self._wrap_energy),
            "shear": self.shear, "shear_travel": np.array(self._shear_travel),
            "shear_energy": np.array(self._shear_energy),
            "clock": np.array([self.time, float(self.step_count), self.dt]),
            "dissipation": np.stack([self._dissipation_sum, self._dissipation_first, self._dissipation_last]),
            "elastic_energy": np.array(self._elastic_energy),
            "energy_ledger": np.array(self.ledger),
            "inserted_energy": np.array(self._inserted_energy),
            "reordered_at": np.array(self._reordered_at),
        })
        out.update({f"inlet.{k}": np.array(v) for k, v in self.inlet_state.items()})
        return out

    def load_state(self, state: dict[str, NDArray]) -> None:
        """Continue from a checkpoint's state: afterwards the simulation steps exactly as the one that
        wrote it would have (bit for bit with the same number of threads)."""
        if self.ledger and not bool(state.get("energy_ledger", True)):
            raise InputError("the checkpoint was written without the energy ledger, which cannot book what was "
                             "dissipated before it: continue it with energy_ledger = false", key="energy_ledger")
        held = len(state["particles.radius"])
        if held < len(self.particles):
            raise InputError(f"the checkpoint holds {held} particles, the scenario {len(self.particles)}",
                             key="--restart")
        if held > len(self.particles):  # an inlet added them
            self._f_pool = np.zeros((self.threads + 1, held, 3))
            self._t_pool = np.zeros((self.threads + 1, held, 3))
        # checkpoints written before particles had ids hold them in the order of ids
        self.particles = p = Particles(**{k: state[f"particles.{k}"].copy() for k in self._PARTICLE_ARRAYS
                                          if f"particles.{k}" in state})
        self._reordered_at = int(state.get("reordered_at", -1))
        self.inv_mass = p.inverse_mass
        self.inv_inertia = p.inverse_inertia
        width = self.flags.history_width
        self.pairs, self.wall_contacts = (
            _ContactArrays(state[f"{name}.index"].astype(INDEX), _history_columns(state[f"{name}.history"], width),
                           state[f"{name}.state"].astype(np.int8))
            for name in ("pairs", "wall_contacts"))
        # what the contacts did is recorded again in the next step
        self._recorded_at = -1
        self._held_report = None
        self.neighbors.pairs = self.pairs.index
        self.neighbors.wall_pairs = self.wall_contacts.index
        self.neighbors.reference_position = state["reference_position"].copy()
        for name in ("point", "normal", "centre", "velocity"):
            if f"walls.{name}" in state:
                getattr(self.walls, name)[...] = state[f"walls.{name}"]
        self._wall_travel = float(state["wall_travel"])
        self._wrap_energy = float(state.get("wrap_energy", 0.0))
        self.shear[...] = state.get("shear", self.shear)
        self._shear_travel = float(state.get("shear_travel", 0.0))
        self._shear_energy = float(state.get("shear_energy", 0.0))
        self._bounds[-1] = self.pairs.index.shape[0]
        self._slot = 0
        self._f_pool[0] = state["force"]
        self._t_pool[0] = state["torque"]
        self._f_pool[self._previous_slot()] = state["force_previous"]
        self._t_pool[self._previous_slot()] = state["torque_previous"]
        self.time, steps, dt = (float(x) for x in state["clock"])
        self.step_count = int(steps)
        if dt != self.dt:
            raise InputError(f"the checkpoint was made with dt = {dt!r} s, the scenario gives {self.dt!r} s",
                             key="--restart")
        self._dissipation_sum, self._dissipation_first, self._dissipation_last = (
            np.array(row) for row in state["dissipation"])
        self._elastic_energy = float(state["elastic_energy"])
        self._inserted_energy = float(state.get("inserted_energy", 0.0))
        self.inlet_state = {k.split(".", 1)[1]: float(v) for k, v in state.items() if k.startswith("inlet.")}

    def energy_ledger(self) -> dict[str, float]:
        """Where the energy is now [J]: kinetic, rotational, potential (-sum m g . x over free particles),
        elastic (in the contacts' springs, with the negative potential of adhesion), dissipated so far by
        the normal dashpots, the tangential dashpots, friction slip, rolling resistance and broken JKR
        contacts, brought in by added particles (``inserted``) and by moving walls through their contacts
        (``wall_work``), and the total (all but ``inserted`` and ``wall_work``, minus them), which is
        constant to the integrator's accuracy while nothing else feeds
        energy in. Raises RuntimeError for a simulation made without the ledger."""
        if not self.ledger:
            raise RuntimeError("This simulation keeps no energy ledger (energy_ledger = false): make it with "
                               "energy_ledger = true to read where the energy goes.")
        p = self.particles
        free = ~p.fixed
        dissipated = self._dissipation_sum - 0.5 * (self._dissipation_first + self._dissipation_last)
        ledger = {
            "kinetic": p.kinetic_energy(),
            "rotational": p.rotational_energy(),
            "potential": float(-np.sum(p.mass[free] * (p.position[free] @ self.gravity))) + self._wrap_energy,
            "elastic": self._elastic_energy,
            "dissipated_normal_damping": float(dissipated[0]),
            "dissipated_tangential_damping": float(dissipated[1]),
            "dissipated_friction": float(dissipated[2]),
            "dissipated_rolling": float(dissipated[DISSIPATED_ROLLING]),
            "dissipated_adhesion": float(dissipated[DISSIPATED_ADHESION]),
        }
        # energy brought in by added particles (an inlet) and by the work of moving walls: the total counts
        # them out, so that it stays constant
        wall_work = float(dissipated[WALL_WORK]) + self._shear_energy
        total = float(sum(ledger.values())) - self._inserted_energy - wall_work
        ledger["inserted"] = self._inserted_energy
        ledger["wall_work"] = wall_work
        ledger["total"] = total
        return ledger

    def summary(self) -> dict:
        """Resolved parameters and derived constants, for summary.json."""
        return {
            "dimension": self.dimension,
            "integrator": self.integrator,
            "correct_contact_timing": self.correct_contact_timing,
            "energy_ledger": self.ledger,
            "portable": self.portable,
            "dt": self.dt,
            "gravity": self.gravity.tolist(),
            "particles": len(self.particles),
            "walls": len(self.walls),
            "contact": self.contact.parameters(),
            "contact_types": [t.as_dict() for t in self.contact_types],
            "skin": self.neighbors.skin,
            "max_overlap_fraction": self.max_overlap_fraction,
            "allow_unphysical": self.allow_unphysical,
        }
