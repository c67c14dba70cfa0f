"""Does ``dt = { accuracy = target }`` keep its promise? For linear and Hertz-Mindlin collisions at several
restitutions, impact speeds and targets, head-on and oblique with friction, pair and wall: the steps per
contact N that :mod:`graindem.accuracy` picks, the worst relative errors in restitution and contact time
measured over 24 first-touch offsets that are not the error table's (at most the target: the promise), and
the same at a step 1.5 times larger (above the target: the pick is within a factor 1.5 of the largest step
that meets it). Writes ``benchmarks/results/accuracy-promise.json``; about 5 minutes on one core::

    GRAINDEM_NO_WARMUP=1 python benchmarks/accuracy_promise.py
"""

import json
import logging
import os
import time
from pathlib import Path

from graindem.experiments.collision_errors import promise

CONFIGURATIONS = (
    {"name": "pair, head-on, 1 m/s"},
    {"name": "wall, head-on, 1 m/s", "wall": True},
    {"name": "pair, head-on, 0.1 m/s", "speed": 0.1},
    {"name": "pair, head-on, 10 m/s", "speed": 10.0},
    {"name": "wall, oblique 45 deg, mu 0.3", "wall": True, "angle": 45.0, "mu": 0.3},
    {"name": "pair, oblique 30 deg, mu 0.5", "angle": 30.0, "mu": 0.5},
)

if __name__ == "__main__":
    logging.disable(logging.WARNING)  # every large-dt run warns that it is one
    start = time.perf_counter()
    rows = []
    for law in ("linear", "hertz_mindlin"):
        for e in (0.3, 0.5, 0.7, 0.9):
            for target in (1e-2, 1e-3, 1e-4):
                for config in CONFIGURATIONS:
                    kwargs = {k: v for k, v in config.items() if k != "name"}
                    row = {"case": config["name"], **promise(law, e, target, **kwargs)}
                    rows.append(row)
                    larger = max(row["restitution_error_at_1.5dt"], row["contact_time_error_at_1.5dt"])
                    print(f"{law:14s} e={e:<4} target={target:<7g} {config['name']:30s} N={row['N']:7.1f} "
                          f"err e {row['restitution_error']:.2e} t {row['contact_time_error']:.2e} "
                          f"kept={row['kept']}  at 1.5 dt: {larger:.2e} tight={row['tight']}", flush=True)
    summary = {"cases": len(rows), "kept": sum(r["kept"] for r in rows), "tight": sum(r["tight"] for r in rows),
               "worst_ratio_to_target": max(max(r["restitution_error"], r["contact_time_error"]) / r["target"]
                                            for r in rows),
               "seconds": round(time.perf_counter() - start, 1)}
    path = Path(__file__).resolve().parent / "results" / "accuracy-promise.json"
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1) + "\n")
    os.replace(tmp, path)
    print(summary)
