"""Reader for particle tables in CSV: ``id,x,y,z,vx,vy,vz,radius,density`` (the ``settle`` benchmark's
``init.csv.gz`` format; ``.gz`` is read transparently). SI units: m, m/s, m, kg/m^3.

Every problem is reported with its line number: a missing column, a row with the wrong number of fields
or a value that is not a finite number, a non-positive radius or density, a duplicated id.
"""

from __future__ import annotations

import csv
import gzip
import io
import math
from collections.abc import Callable
from pathlib import Path
from typing import IO

import numpy as np

from ..errors import InputError
from ..particles import Particles

COLUMNS = ("id", "x", "y", "z", "vx", "vy", "vz", "radius", "density")


def read_particles_csv(path: str | Path) -> tuple[np.ndarray, Particles]:
    """(ids (n,) int64, particles) from a CSV file with the columns of :data:`COLUMNS` (any order; more
    columns are ignored). Particles come in the file's order."""
    path = Path(path)
    opener: Callable[..., IO[str]] = open
    if path.suffix == ".gz":
        opener = gzip.open
    try:
        with opener(path, "rt", encoding="utf-8", newline="") as f:
            text = f.read()
    except (OSError, EOFError, gzip.BadGzipFile) as exc:
        raise InputError(f"cannot read particles file: {exc}", key=str(path)) from None
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None:
        raise InputError("is empty; expected a header line " + ",".join(COLUMNS), key=str(path))
    header = [h.strip() for h in header]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise InputError(f"line 1: missing column(s) {', '.join(missing)}; the header must name "
                         f"{','.join(COLUMNS)}", key=str(path))
    where = [header.index(c) for c in COLUMNS]
    rows = []
    for line, fields in enumerate(reader, start=2):
        if not fields:
            continue
        if len(fields) != len(header):
            raise InputError(f"line {line}: expected {len(header)} fields, got {len(fields)}", key=str(path))
        try:
            values = [float(fields[k]) for k in where]
        except ValueError:
            raise InputError(f"line {line}: a value is not a number: {','.join(fields)}", key=str(path)) from None
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"line {line}: values must be finite numbers", key=str(path))
        if values[7] <= 0.0 or values[8] <= 0.0:
            raise InputError(f"line {line}: radius and density must be > 0", key=str(path))
        if values[0] != int(values[0]):
            raise InputError(f"line {line}: id must be an integer", key=str(path))
        rows.append(values)
    if not rows:
        raise InputError("holds no particles", key=str(path))
    data = np.array(rows)
    ids = data[:, 0].astype(np.int64)
    unique, first, counts = np.unique(ids, return_index=True, return_counts=True)
    if np.any(counts > 1):
        dup = unique[counts > 1][0]
        lines = np.flatnonzero(ids == dup)[:2] + 2
        raise InputError(f"id {dup} appears twice (lines {lines[0]} and {lines[1]}); ids must be unique",
                         key=str(path))
    particles = Particles.create(data[:, 1:4], data[:, 7], velocity=data[:, 4:7], density=data[:, 8])
    return ids, particles
