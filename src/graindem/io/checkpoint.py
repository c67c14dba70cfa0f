"""Checkpoints: the complete state of a simulation in one ``.npz`` file (numpy arrays only, read with
``allow_pickle=False``: data, never code), written to a temporary name and renamed.

A checkpoint holds the scenario text it was made from, so that ``graindem run --restart`` rebuilds exactly
the same simulation even if the scenario file has changed since, and every array that the next step reads:
particles, walls, the current and previous force and torque, the contact lists with their histories and
states, the neighbour list's reference positions, time, step and the energy ledger's sums.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import InputError
from .atomic import replacing

FORMAT = "graindem-checkpoint-1"


def write_checkpoint(path: str | Path, state: dict[str, np.ndarray], scenario_text: str) -> None:
    """Write ``state`` (from :meth:`Simulation.state`) and the scenario text atomically to ``path``."""
    with replacing(path) as tmp, open(tmp, "wb") as f:
        np.savez(f, format=np.array(FORMAT), scenario=np.array(scenario_text), **state)
        f.flush()
        os.fsync(f.fileno())


def read_checkpoint(path: str | Path) -> tuple[str, dict[str, np.ndarray]]:
    """(scenario text, state arrays) of a checkpoint file."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError, EOFError) as exc:
        raise InputError(f"is not a readable graindem checkpoint: {exc}", key=str(path)) from None
    if str(arrays.pop("format", "")) != FORMAT:
        raise InputError(f"is not a {FORMAT} file", key=str(path))
    return str(arrays.pop("scenario")), arrays
