"""Checkpoints: the complete state of a simulation in one ``.npz`` file (numpy arrays only, read with
``allow_pickle=False``: data, never code), written to a temporary name and renamed.

A checkpoint holds the scenario text it was made from, so that ``graindem run --restart`` rebuilds exactly
the same simulation even if the scenario file has changed since, and every array that the next step reads:
particles, walls, the current and previous force and torque, the contact lists with their histories and
states, the neighbour list's reference positions, time, step and the energy ledger's sums.

A file that is not a complete checkpoint (missing, empty, not a zip archive, truncated, without a member the
next step reads, of another format version) is refused before anything is built: the message says what is
wrong with it and names the newest complete checkpoint of an earlier step beside it, to restart from instead.
"""

from __future__ import annotations

import json
import math
import os
import re
import zipfile
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .atomic import replacing

FORMAT = "graindem-checkpoint-1"

MEMBERS = (
    "format", "scenario",
    *(f"particles.{k}" for k in ("position", "velocity", "omega", "radius", "mass", "inertia")),
    *(f"{c}.{k}" for c in ("pairs", "wall_contacts") for k in ("index", "history", "state")),
    "force", "torque", "force_previous", "torque_previous", "reference_position", "wall_travel", "clock",
    "dissipation", "elastic_energy",
)
"""The members every checkpoint of this format holds: those that :meth:`Simulation.load_state` reads without
a default. The others (particle ids, walls, shear, inlets, ...) are absent from checkpoints written before
graindem had them, and loading fills them in."""

_NAME = re.compile(r"checkpoint-(\d+)\.npz")
_ZIP_MAGIC = (b"PK\x03\x04", b"PK\x05\x06")  # the first local file header, or the directory of an empty archive


def checkpoint_name(step: int) -> str:
    """The file name of the checkpoint after ``step`` steps: ``checkpoint-STEP.npz``, with nine digits so that
    names sort by step."""
    return f"checkpoint-{step:09d}.npz"


def write_checkpoint(path: str | Path, state: dict[str, np.ndarray], scenario_text: str) -> None:
    """Write ``state`` (from :meth:`Simulation.state`) and the scenario text atomically to ``path``."""
    with replacing(path) as tmp, open(tmp, "wb") as f:
        # Any: to numpy's stubs a **dict of arrays might fill savez's keyword allow_pickle (bool); the members
        # are named like "particles.position", none of them so
        members: dict[str, Any] = state
        np.savez(f, format=np.array(FORMAT), scenario=np.array(scenario_text), **members)
        f.flush()
        os.fsync(f.fileno())


def read_checkpoint(path: str | Path) -> tuple[str, dict[str, np.ndarray]]:
    """The scenario text and the state arrays of a checkpoint file.

    Parameters
    ----------
    path : a checkpoint written by :func:`write_checkpoint`

    Returns
    -------
    (scenario text (JSON), {member name: array}) without the ``format`` and ``scenario`` members

    Raises
    ------
    InputError
        if ``path`` is not a complete checkpoint of this format; the message names the file, says what is
        wrong with it and names the newest complete checkpoint of an earlier step in the same directory (in
        it, for a directory), if there is one.
    """
    path = Path(path)
    try:
        return _read(path)
    except _Incomplete as exc:
        raise InputError(f"is not a complete graindem checkpoint: {exc}. {_earlier(path)}", key=str(path)) from None


class _Incomplete(Exception):
    """Why a file is not a complete checkpoint, as a clause of the message."""


def _read(path: Path) -> tuple[str, dict[str, np.ndarray]]:
    if path.is_dir():
        raise _Incomplete("it is a directory")
    try:
        with open(path, "rb") as f:
            head = f.read(16)
    except FileNotFoundError:
        raise _Incomplete("there is no such file") from None
    except OSError as exc:
        raise _Incomplete(f"it cannot be opened ({exc.strerror})") from None
    if not head:
        raise _Incomplete("the file is empty (0 bytes)")
    if head[:4] not in _ZIP_MAGIC:
        raise _Incomplete(f"it is not a zip archive, which an .npz checkpoint is; it begins with {head!r}")
    try:
        data = np.load(path, allow_pickle=False)
    except zipfile.BadZipFile:
        # the archive's directory is its last part: a copy or a write cut short loses it first
        raise _Incomplete(f"it is truncated: it begins as a zip archive, but its {path.stat().st_size} bytes lack "
                          "the directory that ends a complete one") from None
    with data:
        # the format first: another version may hold members that this one cannot read
        names = sorted(data.files, key=lambda name: name != "format")
        arrays = {}
        for name in names:
            try:
                arrays[name] = data[name]
            except (zipfile.BadZipFile, zlib.error, ValueError, OSError, EOFError) as exc:
                raise _Incomplete(f"its member {name} cannot be read ({exc})") from None
            if name == "format" and str(arrays[name]) != FORMAT:
                raise _Incomplete(f"it was written in another format version, {str(arrays[name])!r}, and this "
                                  f"graindem reads {FORMAT!r}")
    missing = [name for name in MEMBERS if name not in arrays]
    if missing:
        listed = ", ".join(missing[:6]) + (f" and {len(missing) - 6} more" if len(missing) > 6 else "")
        raise _Incomplete(f"it lacks the member{'s' if len(missing) > 1 else ''} {listed}")
    del arrays["format"]
    text = str(arrays.pop("scenario"))
    try:
        scenario = json.loads(text)
    except ValueError:
        scenario = None
    if not isinstance(scenario, dict):
        raise _Incomplete("its member scenario is not the JSON text of a scenario")
    return text, arrays


def _earlier(path: Path) -> str:
    """The sentence naming the newest complete checkpoint of an earlier step than ``path`` beside it (of any
    step when its name has none; in it, for a directory)."""
    inside = path.is_dir()
    named = None if inside else _NAME.match(path.name)  # also checkpoint-STEP.npz.tmp
    before = int(named[1]) if named else math.inf
    candidates = sorted(((int(m[1]), p) for p in (path if inside else path.parent).glob("checkpoint-*.npz")
                         if (m := _NAME.fullmatch(p.name)) and int(m[1]) < before), reverse=True)
    which = f"complete checkpoint {'of an earlier step ' if named else ''}{'in it' if inside else 'beside it'}"
    for step, candidate in candidates:
        try:
            _read(candidate)
        except _Incomplete:
            continue
        return (f"The newest {which} is {candidate} (step {step}): restart from it with graindem run --restart "
                f"{candidate} --out DIR")
    return f"There is no {which} to restart from instead"
