"""Readers and writers only; observers (:mod:`graindem.observers`) use them."""

from .atomic import atomic_write_json, atomic_write_text, save_figure
from .checkpoint import checkpoint_name, read_checkpoint, write_checkpoint
from .csv import CsvSeries
from .hdf5 import Hdf5Series
from .lammps_data import read_lammps_data, write_lammps_data
from .particles_csv import read_particles_csv
from .vtk import PvdCollection, write_vtu

__all__ = [
    "CsvSeries", "Hdf5Series", "PvdCollection", "atomic_write_json", "atomic_write_text", "checkpoint_name",
    "read_checkpoint", "read_lammps_data", "read_particles_csv", "save_figure", "write_checkpoint", "write_lammps_data",
    "write_vtu",
]
