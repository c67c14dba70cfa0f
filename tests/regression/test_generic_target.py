"""A bulk verdict under another code generation: small heaps, poured in one process compiled for the host CPU
and in one compiled for a generic x86-64 CPU (:func:`graindem.portable.generic_environment`: no FMA, no AVX,
numpy in its baseline loops), reach the same verdict in both (issue 19: a chaotic pouring turns the last bits
of the code generation into another heap, so a verdict must rest on several seeds and their scatter).

The verdict is T20's trend on heaps of about 180 discs (0.4 s of pouring instead of 1 s), SEEDS seeds each: the
mean angle of repose at mu_r = 0.3 exceeds that of free discs (mu_r = 0) by at least 10 deg and CONFIDENCE
standard errors of the difference, and every heap at mu_r = 0.3 comes to rest."""

import json
import os
import subprocess
import sys

from graindem.portable import generic_environment

SEEDS = 2
VERDICT = f"""
import json, numba
from graindem.experiments import heap
from graindem.experiments.seeds import CONFIDENCE, Spread
free, held = heap.study(coefficients=(0.0, 0.3), seeds={SEEDS}, workers=1, pour_time=0.4)
a, b = Spread.of(free["angle"]["values"]), Spread.of(held["angle"]["values"])
rise = b.mean - a.mean
print(json.dumps({{"cpu": numba.config.CPU_NAME or "host", "free": a.values, "held": b.values,
                  "at_rest": all(run["at_rest_from_s"] is not None for run in held["runs"]),
                  "verdict": rise >= max(10.0, CONFIDENCE * b.sem_of_difference(a))}}))
"""


def test_a_heap_needs_rolling_resistance_under_the_host_and_the_generic_code_generation(tmp_path):
    host = dict(os.environ, NUMBA_NUM_THREADS="1")
    # the generic kernels go to a cache of their own: two processes compiling the same functions into one cache
    # directory at once can break it (numba/numba#4807); a first run here, both cold in one directory, had one
    # of the two processes fail (its error was not kept)
    generic = dict(generic_environment(host), NUMBA_CACHE_DIR=str(tmp_path))
    runs = [subprocess.Popen([sys.executable, "-c", VERDICT], env=env, stdout=subprocess.PIPE, text=True)
            for env in (host, generic)]
    outputs = [run.communicate(timeout=600)[0] for run in runs]
    assert [run.returncode for run in runs] == [0, 0]
    host_result, generic_result = (json.loads(text.splitlines()[-1]) for text in outputs)
    assert (host_result["cpu"], generic_result["cpu"]) == ("host", "generic")
    for result in (host_result, generic_result):
        assert result["at_rest"] and result["verdict"], (host_result, generic_result)
