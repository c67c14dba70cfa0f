"""Two compiled versions of every kernel that splits its work into chunks with ``prange``.

Numba compiles a parallel kernel through its parfor pipeline: the loop over chunks is outlined into a function
whose arrays are marked no-alias, which LLVM turns into faster code even on one thread, but the pipeline's passes
over a large loop body take about twice as long to compile. The serial twin is the same source compiled as a
plain function, in which ``prange`` is ``range``, with the same fast-math flags: the same arithmetic in the same
order, so both versions give the same bits (``tests/unit/test_first_run.py``). The measurements are in
``docs/first-run.md``; ``benchmarks/compile_profile.py`` times each kernel's compile.

A simulation picks one version for all its kernels (:func:`use_parallel`): the parallel ones on several
threads or for a system large enough that their speed counts for more than their compile time, else the serial
ones, whose shorter compile a first run on a small system waits for.
"""

from __future__ import annotations

import types
from collections.abc import Callable
from typing import Any, NamedTuple

from numba import njit

PARALLEL_FROM = 4000
"""The number of particles from which a one-thread run uses the parallel versions. Their extra compile time is
paid once per machine and kernel source (they are cached), their speed at every step: below this size a run
loses a second or two by the serial versions and its first start waits some 20 s less; from it, the steady speed
counts for more (``docs/first-run.md``). :class:`graindem.Simulation` takes ``parallel_kernels`` to choose
otherwise (``graindem bench`` always measures the parallel ones)."""


class Twins(NamedTuple):
    """The serial and the parallel compiled version of one kernel."""

    serial: Any
    parallel: Any

    def pick(self, parallel: bool) -> Any:
        """The parallel version if ``parallel``, else the serial one."""
        return self.parallel if parallel else self.serial


def twins(**options: Any) -> Callable[[Callable], Twins]:
    """A decorator: the function compiled twice, ``njit(**options)`` and ``njit(parallel=True, **options)``.

    The serial version is compiled from a copy of the function with ``_serial`` added to its qualified name:
    Numba's cache index keys an entry by signature and bytecode, not by compile options, so the two versions
    need cache files of their own."""

    def build(function: Callable) -> Twins:
        serial = types.FunctionType(function.__code__, function.__globals__, function.__name__,
                                    function.__defaults__, function.__closure__)
        serial.__qualname__ = function.__qualname__ + "_serial"
        serial.__doc__ = function.__doc__
        serial.__module__ = function.__module__
        return Twins(njit(**options)(serial), njit(parallel=True, **options)(function))

    return build


def use_parallel(threads: int, n_particles: int) -> bool:
    """Whether a run of ``n_particles`` on ``threads`` uses the parallel versions (:data:`PARALLEL_FROM`)."""
    return threads > 1 or n_particles >= PARALLEL_FROM
