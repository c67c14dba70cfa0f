"""The command line of an experiment that measures one result: run it, write ``NAME.json`` and ``NAME.png``
into the directory given (default: the current one), print its scalars."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ..io import atomic_write_text


def main(name: str, run: Callable[[], Any], plot: Callable[[Any, Path], None], argv: list[str] | None = None) -> Any:
    """Run ``run()`` (a dataclass), write it as JSON and its figure by ``plot(result, path)``, print its scalars."""
    out = Path((argv if argv is not None else sys.argv[1:] or ["."])[0])
    out.mkdir(parents=True, exist_ok=True)
    result = run()
    atomic_write_text(out / f"{name}.json", json.dumps(asdict(result), indent=2) + "\n")
    plot(result, out / f"{name}.png")
    print(json.dumps({k: v for k, v in asdict(result).items() if not isinstance(v, list)}, indent=2))
    return result
