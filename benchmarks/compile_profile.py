"""Which kernels a command compiles with a cold cache, and how long each takes.

Listens to Numba's ``numba:compile`` events (fired only when the cache cannot spare a compile) and prints the
slowest compiles after the command has run, e.g.

    XDG_CACHE_HOME=$(mktemp -d) GRAINDEM_NO_WARMUP=1 .venv/bin/python benchmarks/compile_profile.py \\
        run examples/two_spheres.toml --out /tmp/two

Nested compiles (a kernel's callees) are inside their caller's time. The arguments are those of ``graindem``.
"""

import sys
import time

from numba.core import event

from graindem.cli import main

compiles: list[tuple[float, str]] = []


class _Timer(event.Listener):
    def __init__(self) -> None:
        self.started: dict[int, float] = {}

    def on_start(self, ev: event.Event) -> None:
        self.started[id(ev.data["dispatcher"])] = time.perf_counter()

    def on_end(self, ev: event.Event) -> None:
        dispatcher = ev.data["dispatcher"]
        seconds = time.perf_counter() - self.started.pop(id(dispatcher))
        compiles.append((seconds, f"{dispatcher.py_func.__module__}.{dispatcher.py_func.__qualname__}"))


if __name__ == "__main__":
    event.register("numba:compile", _Timer())
    start = time.perf_counter()
    try:
        main(sys.argv[1:])
    except SystemExit:
        pass
    print(f"{time.perf_counter() - start:.1f} s in all, {len(compiles)} compiles; the slowest:")
    for seconds, name in sorted(compiles, reverse=True)[:15]:
        print(f"{seconds:7.2f} s  {name}")
