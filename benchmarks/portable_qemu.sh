#!/usr/bin/env bash
# The portable mode on another CPU: 1,500 steps of the 8,000-particle settle case, natively and on an
# emulated Intel Nehalem (SSE4.2: no AVX, no FMA; QEMU's user mode, `apt-get install qemu-user`), both in
# the portable mode. The two `state SHA-1` lines must be the same. Run from the repository root after
# `make install`; the native run compiles the portable kernels (cached), the emulated one reuses them.
set -euo pipefail
bench=(-m graindem bench --case settle-8000 --steps 1500 --repeats 1 --portable)
eval "$(.venv/bin/graindem portable)"   # in the environment already: the emulated process need not restart
echo "native ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)):"
.venv/bin/python "${bench[@]}" | grep SHA-1
echo "emulated Nehalem:"
qemu-x86_64 -cpu Nehalem .venv/bin/python "${bench[@]}" | grep SHA-1
