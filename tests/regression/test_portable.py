"""The portable mode (graindem.portable): its environment, the refusal of a process that is not in it, and
a portable run whose bits do not depend on the environment the command was started from."""

import os
import subprocess
import sys

import pytest

from graindem import InputError, portable
from graindem.cli import main
from graindem.experiments import settle

# a bed of Hertz-Mindlin spheres with friction settling on a floor: the law calls pow (h^1.5, h^1.25),
# whose libm version differs between CPUs, and the sums of many contacts amplify any last bit
SCENARIO = """
[simulation]
steps = 400
gravity = [0.0, 0.0, -9.81]
portable = true

[contact]
model = "hertz_mindlin"
restitution = 0.5
mu = 0.5

[[material]]
name = "glass"
density = 2500.0
youngs_modulus = 1e7
poisson_ratio = 0.25

[[material]]
name = "floor"
rigid = true

[[fill]]
kind = "random"
box_min = [0.0, 0.0, 0.0]
box_max = [0.006, 0.006, 0.006]
diameter = 0.001
diameter_std = 0.0001
solid_fraction = 0.3
seed = 4
material = "glass"

[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "floor"

[output]
every = 400
contacts = false
"""


def test_the_environments():
    base = {"GLIBC_TUNABLES": "glibc.malloc.check=3:glibc.cpu.hwcaps=-AVX512F", "NUMBA_CPU_FEATURES": "+avx2"}
    generic = portable.generic_environment(base)
    assert generic["NUMBA_CPU_NAME"] == "generic" and "NUMBA_CPU_FEATURES" not in generic
    assert "X86_V3" in generic["NPY_DISABLE_CPU_FEATURES"].split()
    assert portable.PORTABLE_FLAG not in generic
    # the user's other tunables stay; the CPU capabilities are ours
    assert generic["GLIBC_TUNABLES"] == "glibc.malloc.check=3:" + portable.LIBM_HWCAPS
    env = portable.portable_environment(base)
    assert env[portable.PORTABLE_FLAG] == "1" and env["NUMBA_DISABLE_INTEL_SVML"] == "1"


def test_a_process_started_in_it_lacks_nothing():
    pytest.importorskip("numpy.lib.introspect")  # numpy >= 2.1 tells which loop it runs
    out = subprocess.run([sys.executable, "-m", "graindem", "portable", "--", sys.executable, "-c",
                          "import numpy.lib.introspect as i, graindem.portable as p; print(p.missing()); "
                          "print(i.opt_func_info(func_name='power', signature='ddd').get('power', {}).get('ddd', {}))"],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    assert out[0] == "[]"
    # numpy lists the SIMD versions it dispatches among for this CPU: none (or only the baseline)
    assert out[1] == "{}" or "'current': 'baseline" in out[1]


@pytest.mark.skipif(not portable.missing(), reason="this test process is itself portable")
def test_a_process_not_in_it_refuses_a_portable_run(tmp_path):
    with pytest.raises(InputError) as info:
        settle.generate(2000).simulation(portable=True)
    assert info.value.key == "simulation.portable" and "graindem portable -- python" in str(info.value)
    path = tmp_path / "bed.toml"
    path.write_text(SCENARIO)
    # from Python, main() cannot restart the process it runs in: it refuses, before any work
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert not (tmp_path / "out" / "summary.json").exists()


def test_a_portable_run_does_not_depend_on_the_environment_it_starts_from(tmp_path):
    """The console command restarts itself in the portable environment, whatever it was started with: here
    once from this environment and once told to compile for this CPU and use every SIMD version, which
    without the portable mode gives other bits. The final states are the same bit for bit."""
    path = tmp_path / "bed.toml"
    path.write_text(SCENARIO)
    starts = {"plain": dict(os.environ),
              "host": {**{k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"},
                       "NUMBA_CPU_NAME": "host"}}
    finals = {}
    for name, env in starts.items():
        subprocess.run([sys.executable, "-m", "graindem", "run", str(path), "--out", str(tmp_path / name),
                        "--quiet"], env=env, check=True, capture_output=True)
        summary = (tmp_path / name / "summary.json").read_text()
        assert '"portable": true' in summary
        finals[name] = (tmp_path / name / "particles.csv").read_bytes()
    assert len(finals["plain"].splitlines()) > 2 * 50  # two frames of the bed
    assert finals["plain"] == finals["host"]
