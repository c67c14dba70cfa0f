"""Whole-file writes that never leave a half-written file: write a temporary sibling, then rename."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np


@contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """Write a whole file by name: the block writes the temporary sibling ``path.tmp`` that this yields, which
    then replaces ``path`` by an atomic rename; if the block raises, the temporary is removed and ``path`` is
    left as it was."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        yield tmp
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    os.replace(tmp, path)


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through ``path.tmp`` and an atomic rename (fsync'd first)."""
    with replacing(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())


def save_figure(figure, path: str | Path, dpi: int = 120) -> None:
    """Save a matplotlib figure to ``path`` (its format from the suffix, PNG by default) through a temporary
    sibling and an atomic rename, so that a viewer or a browser never reads half an image."""
    with replacing(path) as tmp:
        figure.savefig(tmp, format=Path(path).suffix.lstrip(".") or "png", dpi=dpi)


def _json_safe(value: Any) -> Any:
    """Numpy scalars as Python ones; infinite and NaN floats as the strings "inf", "-inf", "nan" (strict
    JSON has no such numbers)."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


def atomic_write_json(path: str | Path, data: Any) -> None:
    """Write ``data`` as indented, strict JSON, atomically."""
    atomic_write_text(path, json.dumps(_json_safe(data), indent=2, allow_nan=False) + "\n")
