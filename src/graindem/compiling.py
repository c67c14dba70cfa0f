"""What a user sees while graindem's kernels compile: a line before, progress on a terminal, a line after.

Numba compiles a kernel at its first call and keeps the machine code in graindem's cache
(:mod:`graindem._kernels`), so only a first run on a machine (or after an upgrade or an edit of a kernel) waits.
Numba reports each compile that the cache could not spare (its ``numba:compile`` event); this module listens
and, at the first one in a process, logs on ``graindem.compile``:

    compiling graindem's kernels for this CPU (znver4), once: about 14 s; cached in ~/.cache/graindem/...

On a terminal (stderr) a line below it counts the seconds and names the kernel being compiled; when the
compiles end, one more line says how many took how long. The command line shows the ``graindem.compile``
messages (``--quiet`` too: they are not a progress bar); from Python they go where logging sends them.

The estimate is the sum of :data:`COMPILE_SECONDS` over the kernels that the run will call and this process has
not loaded (:func:`expect`), as measured on a 2-core AMD EPYC (Zen 4) of the project's CI.
"""

from __future__ import annotations

import logging
import sys
import threading
import time
from collections.abc import Iterable
from typing import Any

import numba
from numba.core import event

from ._kernels import UNWRITABLE_CACHE

log = logging.getLogger("graindem.compile")

_numba_config: Any = numba.config  # Numba sets its settings at run time (from the environment): unseen by mypy

COMPILE_SECONDS = {
    "pair_forces_serial": 6.8, "wall_forces_serial": 6.4, "find_pairs_serial": 5.2, "pair_forces": 13.7,
    "wall_forces": 13.0, "find_pairs": 10.8, "active_rows": 2.4, "total_forces": 1.9, "carry_rows": 1.8,
    "wall_candidates": 1.8, "rolling_work": 2.0, "active_rows_serial": 0.9, "carry_rows_serial": 0.7,
    "total_forces_serial": 0.4, "_kick_serial": 0.5, "_drift_serial": 0.3,
}
"""Seconds to compile each kernel (by its Python name) with a cold cache; 1 s for any other
(``benchmarks/compile_profile.py`` measures them)."""

TICK = 0.5
"""Seconds between updates of the terminal's progress line."""

QUIET = 2.0
"""Seconds without a compile after which a burst of compiles is over."""


def _is_ours(dispatcher: Any) -> bool:
    return getattr(dispatcher.py_func, "__module__", "").startswith("graindem.")


def _name(dispatcher: Any) -> str:
    """The kernel's name: the last part of its qualified name (``pair_forces_serial`` for a serial twin)."""
    return dispatcher.py_func.__qualname__.rsplit(".", 1)[-1]


class _Reporter(event.Listener):
    """Listens to Numba's compile events; the outermost compile of a graindem kernel is what it counts."""

    def __init__(self) -> None:
        self.expected: list[Any] = []
        self.depth = 0
        self.started: float | None = None  # when the current burst of compiles began
        self.current = ""
        self.done = 0
        self.ticker: threading.Thread | None = None
        self.terminal = False  # whether the progress line is drawn (stderr is a terminal)
        self.last_end = 0.0  # when the last compile ended
        self.lock = threading.RLock()

    def estimate(self) -> float:
        """Seconds the expected kernels not yet loaded in this process take to compile."""
        return sum(COMPILE_SECONDS.get(_name(d), 1.0) for d in self.expected if not d.overloads)

    def begin(self, about: float, how: str = "") -> None:
        """Open a burst of compiles: the line that says so (``about`` seconds, ``how`` appended), and the ticker
        (:meth:`_tick`)."""
        self.started = self.last_end = time.perf_counter()
        self.done = 0
        self.terminal = sys.stderr.isatty()
        cpu = _numba_config.CPU_NAME or _host_cpu()
        if UNWRITABLE_CACHE is None:
            log.info("compiling graindem's kernels for this CPU (%s), once: about %.0f s%s; cached in %s",
                     cpu, about, how, _numba_config.CACHE_DIR)
        else:
            log.warning("compiling graindem's kernels for this CPU (%s), about %.0f s, for this run only: the cache "
                        "%s cannot be written (set NUMBA_CACHE_DIR or XDG_CACHE_HOME to a writable folder to keep "
                        "them)", cpu, about, UNWRITABLE_CACHE)
        self.ticker = threading.Thread(target=self._tick, daemon=True)
        self.ticker.start()

    def on_start(self, ev: event.Event) -> None:
        dispatcher = ev.data["dispatcher"]
        self.depth += 1
        if self.depth > 1 or not _is_ours(dispatcher):
            return
        with self.lock:
            self.current = _name(dispatcher)
            if self.started is None:
                self.begin(max(self.estimate(), COMPILE_SECONDS.get(self.current, 1.0)))

    def on_end(self, ev: event.Event) -> None:
        self.depth -= 1
        if self.depth > 0 or not _is_ours(ev.data["dispatcher"]):
            return
        with self.lock:
            self.done += 1
            self.current = ""
            self.last_end = time.perf_counter()
        if not any(not d.overloads for d in self.expected):
            self.finish()

    def finish(self, what: str = "") -> None:
        """Close the current burst of compiles: its last line (``what`` was compiled; by default the count of
        kernels), and the ticker stopped."""
        with self.lock:
            if self.started is None:
                return
            seconds = time.perf_counter() - self.started
            self.started = None
            ticker, self.ticker = self.ticker, None
        if ticker is not None and ticker is not threading.current_thread():
            ticker.join()
        if self.terminal:
            sys.stderr.write("\r\033[K")
        what = what or f"{self.done} kernel{'' if self.done == 1 else 's'}"
        log.info("compiled %s in %.1f s", what, seconds)

    def note(self, line: str) -> None:
        """A line of progress inside a burst (a warm-up job that ended), above the ticker's."""
        with self.lock:
            self.current = line
        if self.terminal:
            sys.stderr.write("\r\033[K")
        log.info("  %s", line)

    def _tick(self) -> None:
        """Every TICK: the progress line on a terminal; the burst closed once no compile has run for QUIET s
        (the kernels a run expected may not all be called: a wall loop without candidates)."""
        while True:
            with self.lock:
                if self.started is None:
                    return
                now = time.perf_counter()
                idle = self.depth == 0 and now - self.last_end > QUIET
                line = f"  compiling {self.current or '...'}: {now - self.started:.0f} s"
                line = line if len(line) < 100 else line[:97] + "..."
            if idle:
                self.finish()
                return
            if self.terminal:
                sys.stderr.write("\r\033[K" + line)
                sys.stderr.flush()
            time.sleep(TICK)


def _host_cpu() -> str:
    import llvmlite.binding as llvm

    return llvm.get_host_cpu_name()


_reporter = _Reporter()
event.register("numba:compile", _reporter)


def expect(dispatchers: Iterable[Any]) -> None:
    """The kernels (Numba dispatchers) the coming run will call: what the estimate counts, and the end of the
    burst of compiles (its last line) once each is loaded or compiled. A burst still open from an earlier run (one
    whose expected kernels were not all called) is closed first, so that each run's compiles have lines of their
    own."""
    if _reporter.depth == 0:
        _reporter.finish()
    _reporter.expected = list(dispatchers)


def warm_ahead(kind: Any, jobs: int) -> None:
    """Compile the kernels of a kind of run (:class:`graindem.warmup.Kind`) in ``jobs`` other processes at once,
    with the same messages as a compile in this one; nothing when they are marked compiled already."""
    from . import warmup

    todo = warmup.missing([kind])
    if not todo or UNWRITABLE_CACHE is not None:
        return
    about = max(warmup.job_seconds(k, job) for k, job in todo)
    with _reporter.lock:
        _reporter.current = "in other processes"
        _reporter.depth += 1  # busy, as in a compile of this process's
        _reporter.begin(about, f", in {min(jobs, len(todo))} processes")
    try:
        warmup.warm([kind], jobs, report=_reporter.note)
    finally:
        with _reporter.lock:
            _reporter.depth -= 1
        _reporter.finish(f"{len(todo)} job{'s' if len(todo) > 1 else ''}")
