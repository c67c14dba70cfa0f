"""How a simulation runs: the options of :class:`graindem.simulation.Simulation`, each declared once.

:data:`OPTION_KEYS` declares every option with its type, unit, default and bounds (:class:`graindem.keys.Key`);
the ``[simulation]`` table of a scenario is these keys and the run's own (how long, where the particles come
from), and the key reference of ``docs/scenario.md`` is generated from them. :class:`Options` holds one value
of each, checked against its declaration when it is made, and is passed whole to the simulation.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from .errors import InputError
from .keys import Key, check_value, suggest

__all__ = ["INTEGRATORS", "OPTION_KEYS", "Options"]

INTEGRATORS = ("velocity_verlet", "euler", "symplectic_euler")
"""The time integration schemes: velocity Verlet (the default), and forward and symplectic Euler, first-order
schemes kept for the time-step study."""

AXES = ("periodic_x", "periodic_y", "periodic_z")

OPTION_KEYS: dict[str, Key] = {
    "dimension": Key("int", "2 (centres in the plane z = 0, spin about z) or 3", 3, choices=("2", "3")),
    "dt": Key("time_step", "time step [s]; 'auto' for t_c/50 of the shortest contact; or { accuracy = 1e-3 }: the "
                           "largest step whose collisions err by at most that in restitution and contact time",
              "auto", exclusive_minimum=0.0),
    "gravity": Key("vec3", "gravitational acceleration [m/s^2]", (0.0, 0.0, 0.0)),
    "integrator": Key("str", "time integration scheme", "velocity_verlet", choices=INTEGRATORS),
    "correct_contact_timing": Key(
        "bool", "treat first touch and separation inside a step (second order); false = the LAMMPS scheme", True),
    "energy_ledger": Key("bool", "book where the energy goes (energy.csv, the ledger of thermo.csv, the energy "
                                 "guard); false: the same trajectory (to the last bits) with about a tenth less "
                                 "work in the contact loops of a dense bed, and no energy.csv", True),
    "allow_unphysical": Key("bool", "log unphysical contacts instead of stopping", False),
    "allow_large_dt": Key("bool", "accept dt > t_c/3", False),
    "max_overlap_fraction": Key("float", "stop when an overlap exceeds this fraction of the smaller radius",
                                0.5, exclusive_minimum=0.0),
    "skin": Key("float", "neighbour-list skin [m]; default 0.2 of the smallest radius", exclusive_minimum=0.0),
    "max_initial_overlap": Key("float", "refuse particles that overlap at the start by more than this "
                                        "fraction of the smaller radius", 0.1, minimum=0.0),
    "threads": Key("int", "threads for the contact loops (results are bit-identical between runs with the "
                          "same number)", 1, minimum=1),
    "periodic_x": Key("range", "[lo, hi]: periodic along x with period hi - lo [m] (contacts across the "
                               "boundary; centres wrapped into [lo, hi) at neighbour rebuilds)"),
    "periodic_y": Key("range", "[lo, hi]: periodic along y [m]"),
    "periodic_z": Key("range", "[lo, hi]: periodic along z [m] (3D only)"),
    "shear_rate": Key("float", "Lees-Edwards simple shear [1/s]: the periodic images along y slide along x, so "
                               "that the steady flow is u_x = shear_rate y (needs periodic_x and periodic_y)", 0.0),
    "portable": Key("bool", "the same bits on every x86-64 CPU (same package versions and threads): kernels for a "
                            "generic CPU without fast-math, numpy's and libm's baseline versions; graindem run "
                            "restarts itself so (docs/robustness.md)", False),
    "reorder_every": Key("int", "renumber the particles along a Morton curve at the first neighbour rebuild "
                                "and then at least this many steps apart, for memory locality in flows that "
                                "mix (outputs stay in the order of particle ids); 0 = never", 0, minimum=0),
}
"""The options as ``[simulation]`` keys (periodic_x, periodic_y, periodic_z are :attr:`Options.periodic`)."""


@dataclass(frozen=True)
class Options:
    """The options of a simulation, each checked against its declaration in :data:`OPTION_KEYS` when made
    (``parallel_kernels`` is of the Python API alone; ``periodic`` holds the keys periodic_x, periodic_y and
    periodic_z).

    Parameters
    ----------
    dt : time step [s]; "auto" (t_c / 50 of the shortest contact); or ``{"accuracy": target}``, the largest step
        whose collisions err by at most ``target`` in restitution and contact time (:mod:`graindem.timestep`)
    gravity : body acceleration [m/s^2], shape (3,)
    dimension : 2 (centres in the plane z = 0, spin about z only) or 3
    integrator : one of :data:`INTEGRATORS`
    correct_contact_timing : treat first touch and separation inside a step and give the dashpots the
        full-step velocity (second order; velocity Verlet only). False reproduces the scheme of LAMMPS,
        LIGGGHTS and YADE (first order in restitution and contact time).
    skin : Verlet skin [m]; default 0.2 of the smallest radius
    max_overlap_fraction : stop when an overlap exceeds this fraction of the smaller radius
    max_initial_overlap : refuse a start where particles overlap by more than this fraction of the smaller
        radius, or a particle's centre lies behind a wall
    allow_unphysical : log unphysical contacts (overlap too large, centres crossing) instead of stopping
    allow_large_dt : accept dt > t_c / 3
    threads : threads for the contact loops (default 1). Results are bit-identical between runs with the same
        number of threads; a different number sums the contact forces in another order, which changes the
        last bits (and, in a chaotic granular flow, eventually the trajectories).
    periodic : per axis x, y, z either None or (lo, hi) [m]: the box is periodic along that axis with
        period hi - lo; contacts act across it between nearest images, and centres are wrapped back into
        [lo, hi) at each neighbour rebuild (in between they may stray out by less than half the skin)
    shear_rate : Lees-Edwards simple shear [1/s]: the images one period up along y slide along x at
        shear_rate L_y, so that the steady flow is u_x = shear_rate y (needs periodic x and y); the
        boundary's work is booked in the ledger as ``wall_work``
    reorder_every : renumber the particles along a Morton curve of the neighbour cells
        (:func:`graindem.neighbor.order.morton_order`) at the first neighbour rebuild, and then at the first
        rebuild at least this many steps after the last renumbering; 0 = never. For flows that mix, in which
        the particles' order decays towards random and the contact loops slow down. The particles keep
        their ``ids``; ``particles`` and the arrays of this class are in the current order, outputs in the
        order of ids. Only the order of sums changes (the last bits of the forces).
    energy_ledger : book where the energy goes (:meth:`graindem.simulation.Simulation.energy_ledger`) and stop a
        run whose total grows (the energy guard); False leaves the ledger's arithmetic out of the contact loops,
        for runs that read no energies (:class:`graindem.ledger.EnergyLedger`)
    portable : insist on the portable mode (:mod:`graindem.portable`: the same bits on every x86-64 CPU with the
        same package versions and threads), which is set when the process starts: refuse to start without it
    parallel_kernels : use the kernels compiled as parallel regions (True) or their serial twins (False), which
        give the same bits; by default the parallel ones on several threads or from 4,000 particles
        (:mod:`graindem._kernels.twins`)
    """

    dimension: int = 3
    dt: float | str | dict = "auto"
    gravity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    integrator: str = "velocity_verlet"
    correct_contact_timing: bool = True
    energy_ledger: bool = True
    allow_unphysical: bool = False
    allow_large_dt: bool = False
    max_overlap_fraction: float = 0.5
    skin: float | None = None
    max_initial_overlap: float = 0.1
    threads: int = 1
    periodic: tuple[Any, Any, Any] = (None, None, None)
    shear_rate: float = 0.0
    portable: bool = False
    reorder_every: int = 0
    parallel_kernels: bool | None = None

    def __post_init__(self) -> None:
        for name, key in OPTION_KEYS.items():
            if name in AXES:
                continue
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, check_value(key, value, f"simulation.{name}"))
        periodic = tuple(self.periodic) if self.periodic is not None else (None, None, None)
        if len(periodic) != 3:
            raise InputError(f"give (lo, hi) or None for each of x, y, z; got {len(periodic)} entries",
                             key="simulation.periodic_x")
        object.__setattr__(self, "periodic", tuple(
            None if bounds is None else check_value(OPTION_KEYS[axis], bounds, f"simulation.{axis}")
            for axis, bounds in zip(AXES, periodic, strict=True)))

    @classmethod
    def from_table(cls, table: dict[str, Any]) -> Options:
        """The options of a validated ``[simulation]`` table (its other keys are the run's)."""
        values = {name: table[name] for name in OPTION_KEYS if name not in AXES}
        return cls(**values, periodic=tuple(table[axis] for axis in AXES))

    def replaced(self, **settings: Any) -> Options:
        """These options with ``settings`` changed; an unknown name is refused with the nearest one."""
        fields = {f.name for f in dataclasses.fields(self)}
        for name in settings:
            if name not in fields:
                raise InputError(f"unknown option '{name}'.{suggest(name, fields)}", key=f"simulation.{name}")
        return dataclasses.replace(self, **settings) if settings else self
