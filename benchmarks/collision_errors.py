"""Rewrite ``src/graindem/data/collision_errors.json``, the measured errors of one collision against the steps
per contact that ``dt = { accuracy = ... }`` reads (:mod:`graindem.experiments.collision_errors`; about 10
minutes on one core)::

    GRAINDEM_NO_WARMUP=1 python benchmarks/collision_errors.py
"""

import json
import logging
import os
import time
from pathlib import Path

from graindem.experiments.collision_errors import error_table

if __name__ == "__main__":
    logging.disable(logging.WARNING)  # every large-dt run warns that it is one
    start = time.perf_counter()
    table = error_table()
    table["generated_by"] = "python benchmarks/collision_errors.py"
    table["seconds"] = round(time.perf_counter() - start, 1)
    path = Path(__file__).resolve().parents[1] / "src" / "graindem" / "data" / "collision_errors.json"
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(table, indent=1) + "\n")
    os.replace(tmp, path)
    print(f"wrote {path} in {table['seconds']} s")
