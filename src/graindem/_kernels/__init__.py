"""Private Numba kernels. They take scalars and arrays only, allocate nothing in their loops and are
compiled with ``cache=True`` so that runs and tests do not recompile (DESIGN.md, principle 3).

Numba's file cache checks only the source file of each function itself, not the functions it calls in
other modules, so an edit to ``law.py`` would leave the cached pair loops of ``contacts.py`` stale. The
cache therefore lives in a directory named after a hash of every kernel source: any edit starts a fresh
cache. ``NUMBA_CACHE_DIR``, when set, is the root of these directories. Where it cannot be written, the kernels
are compiled into a temporary directory for the one process, with a warning.

:data:`PORTABLE` (``GRAINDEM_PORTABLE=1`` when this package is imported) compiles the contact loops without
fast-math flags (:mod:`graindem.portable`); those kernels have a cache of their own. The target CPU is in
Numba's own cache key, so kernels for the host and for the generic CPU share a directory.
"""

import atexit
import hashlib
import os
import shutil
import tempfile
from pathlib import Path

import numba

# OpenMP before TBB: Numba takes TBB first when a libtbb is installed (Debian's LIGGGHTS and YADE bring one),
# and its thread pool made 2-thread runs 10 to 50 times slower than OpenMP's on this project's 2-core machines
# (docs/performance.md). A choice made in the environment is left alone.
if not {"NUMBA_THREADING_LAYER", "NUMBA_THREADING_LAYER_PRIORITY"} & set(os.environ):
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]

PORTABLE_FLAG = "GRAINDEM_PORTABLE"
"""Environment variable that turns off the contact loops' fast-math flags (``"1"``); read once, here. The
kernels import nothing from the packages above them, so :mod:`graindem.portable` takes the name from here."""

PORTABLE = os.environ.get(PORTABLE_FLAG) == "1"
"""Whether the kernels are compiled for the portable mode: no fast-math flags in the contact loops."""

# Fast-math flags for the contact loops and the vector helpers they call, only those that keep IEEE semantics
# for every finite value: fused multiply-adds ("contract"), x / y as x * (1 / y) ("arcp") and no signed zeros
# ("nsz"). They change the last bits of a force, not the order of any sum, so runs stay bit-for-bit repeatable;
# NaN and infinity keep their meaning (the guards test for them). Measured on the dense 8000-particle bed: 1.57
# against 1.72 ms per pair loop on one thread; over the whole 6000-step settle run 2.5 % (medians of three
# alternating runs). The portable mode (graindem.portable) compiles without them: no fused multiply-adds,
# whatever the CPU.
CONTACT_MATH = set() if PORTABLE else {"contract", "arcp", "nsz"}


def _cache_dir() -> str:
    sources = sorted(Path(__file__).parent.glob("*.py"))
    digest = hashlib.sha256(b"".join(p.name.encode() + p.read_bytes() for p in sources))
    digest.update(numba.__version__.encode())
    digest.update(b"portable" if PORTABLE else b"fast")
    root = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "graindem"
    )
    return os.path.join(root, "numba-" + digest.hexdigest()[:16])


def _writable(directory: str) -> bool:
    """Whether files can be created in ``directory`` (made if missing)."""
    try:
        os.makedirs(directory, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=directory):
            return True
    except OSError:
        return False


UNWRITABLE_CACHE: str | None = None
"""The cache directory that could not be written, where the kernels are compiled for each run instead (None:
the cache works). :mod:`graindem.compiling` says so when it announces a compile."""


def _choose_cache_dir() -> str:
    """The cache directory, or, where it cannot be written (a read-only home or cache folder), a temporary one
    that lasts as long as the process: the kernels are then compiled at every run instead of failing when Numba
    cannot save them."""
    global UNWRITABLE_CACHE
    directory = _cache_dir()
    if _writable(directory):
        return directory
    UNWRITABLE_CACHE = directory
    fallback = tempfile.mkdtemp(prefix="graindem-numba-")
    atexit.register(shutil.rmtree, fallback, ignore_errors=True)
    return fallback


numba.config.CACHE_DIR = _choose_cache_dir()
