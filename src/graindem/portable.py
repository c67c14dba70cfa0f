"""Runs whose bits do not depend on the CPU: the portable mode, and the generic-CPU environment.

Where the last bits of a run come from the CPU
----------------------------------------------
1. Numba compiles the kernels for the host CPU (``NUMBA_CPU_NAME``, host by default): the vector width
   (SSE2, AVX2, AVX-512) and, with the contact loops' fast-math flag ``contract``, fused multiply-adds
   where the CPU has them. A fused ``a * b + c`` rounds once instead of twice.
2. numpy runs its loops (``power``, ``exp``, ``sin``, ...) in the widest SIMD version this CPU supports.
   Those versions round differently from each other in the last bit (``NPY_DISABLE_CPU_FEATURES``).
3. glibc's libm chooses an FMA/AVX2 version of ``pow``, ``exp``, ``log``, ``sin``, ``cos`` and ``atan2``
   on CPUs that have them (``GLIBC_TUNABLES``, ``glibc.cpu.hwcaps``). Numba's kernels call the same libm:
   the Hertz law's ``h**1.5`` is a ``pow``.

A difference in one bit of one force is amplified in a dense flow until two machines give two different
realisations of a heap (issue 19). All three are fixed when a process starts, so both modes are
*environments* that a process starts in: :func:`generic_environment` is that of an x86-64 CPU without AVX
and FMA (Numba's generic target, numpy's baseline loops, libm's SSE2 versions); :func:`portable_environment`
also drops the contact loops' fast-math flags (``GRAINDEM_PORTABLE=1``, read when :mod:`graindem._kernels`
is imported). ``graindem run`` starts itself again in the portable environment when the scenario says
``simulation.portable = true`` (or ``--portable``), and ``graindem portable -- COMMAND`` runs any command
in it.

What the portable mode guarantees: the same bits on every x86-64 CPU for the same scenario, the same
versions of graindem, numpy, numba/llvmlite and glibc, and the same number of threads. Not guaranteed:
other architectures (aarch64 has its own libm and fuses multiply-adds), other package versions (a new
LLVM may schedule the same arithmetic differently), other thread counts (the force sums are split into
one chunk per thread).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from ._kernels import PORTABLE_FLAG
from .errors import InputError

GENERIC_CPU = "generic"
"""LLVM's name for the baseline CPU of the target (x86-64: SSE2, no AVX, no FMA)."""

NUMPY_DISPATCH = ("X86_V3", "X86_V4", "AVX512_ICL", "AVX512_SPR",  # numpy >= 2.4
                  "AVX", "F16C", "FMA3", "AVX2", "AVX512F", "AVX512CD", "AVX512_KNL", "AVX512_KNM",  # older
                  "AVX512_SKX", "AVX512_CLX", "AVX512_CNL")
"""numpy's dispatch targets above the x86-64 baseline, across numpy 1.26 to 2.x. A numpy ignores the names
it does not know, and refuses only to disable its own baseline (SSE4.2 for 2.4, SSE3 before)."""

LIBM_HWCAPS = "glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-FMA4"
"""The glibc tunable that makes libm take its SSE2 versions (measured: ``pow``, ``exp``, ``log``,
``sin``, ``cos`` and ``atan2`` give other last bits with FMA and AVX2)."""


def generic_environment(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """``base`` (default: this process's environment) as on a CPU without AVX and FMA: Numba compiling for
    the generic CPU, numpy in its baseline loops, libm in its SSE2 versions. The contact loops keep their
    fast-math flags: this is for cross-checks that a verdict does not hang on the host's code generation."""
    env = dict(os.environ if base is None else base)
    env["NUMBA_CPU_NAME"] = GENERIC_CPU
    env.pop("NUMBA_CPU_FEATURES", None)  # with the generic name, Numba's default features are none
    env["NPY_DISABLE_CPU_FEATURES"] = " ".join(NUMPY_DISPATCH)
    tunables = [t for t in env.get("GLIBC_TUNABLES", "").split(":") if t and not t.startswith("glibc.cpu.hwcaps=")]
    env["GLIBC_TUNABLES"] = ":".join([*tunables, LIBM_HWCAPS])
    return env


def portable_environment(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """:func:`generic_environment` with no Intel SVML and the contact loops compiled without fast-math
    (``GRAINDEM_PORTABLE=1``)."""
    env = generic_environment(base)
    env["NUMBA_DISABLE_INTEL_SVML"] = "1"
    env[PORTABLE_FLAG] = "1"
    return env


def missing() -> list[str]:
    """The settings of the portable environment that this process lacks (empty: the process is portable).

    Numba and numpy read theirs once, at import, so a variable set later does not count: what Numba took
    is read from its configuration."""
    import numba

    from ._kernels import PORTABLE

    config: Any = numba.config  # Numba sets its settings at run time (from the environment): unseen by mypy
    wanted = portable_environment()
    gaps = [f"{name}={wanted[name]}" for name in ("NPY_DISABLE_CPU_FEATURES", "GLIBC_TUNABLES",
                                                   "NUMBA_DISABLE_INTEL_SVML")
            if os.environ.get(name) != wanted[name]]
    if not PORTABLE:
        gaps.insert(0, f"{PORTABLE_FLAG}=1 (graindem's kernels were imported without it)")
    if config.CPU_NAME != GENERIC_CPU or config.CPU_FEATURES:
        gaps.insert(0, f"NUMBA_CPU_NAME={GENERIC_CPU} (Numba compiles for {config.CPU_NAME or 'the host'})")
    return gaps


def require(key: str) -> None:
    """Raise :class:`InputError` (for the input ``key``) naming what this process lacks, unless it is in the
    portable mode: a process cannot enter it once started, so the fix is to start it again in it."""
    if gaps := missing():
        raise InputError(f"the portable mode is set when a process starts, and this one lacks {', '.join(gaps)}: "
                         "run the 'graindem' command (it restarts itself in the portable mode), or start Python "
                         "with 'graindem portable -- python ...'", key=key)


__all__ = ["PORTABLE_FLAG", "generic_environment", "missing", "portable_environment", "require"]
