"""A bulk verdict under another code generation: the collapse of small columns, run in one process compiled for
the host CPU and in one compiled for a generic x86-64 CPU (:func:`graindem.portable.generic_environment`: no FMA,
no AVX, numpy in its baseline loops), reaches the same verdict in both (issue 19: a chaotic flow turns the last
bits of the code generation into another realisation, so a verdict must rest on several seeds and their scatter).

The verdict is T23's trend on a column 8 d wide at a = 1: free discs run out further than discs with rolling
resistance (mu_r = 0.2), by more than CONFIDENCE standard errors of the difference over SEEDS seeds each.
Measured here (host): free discs and mu_r = 0.2 differ by some 1.5 column widths of runout, far more than the
seed-to-seed scatter of either."""

import json
import os
import subprocess
import sys

from graindem.portable import generic_environment

SEEDS = 3
VERDICT = f"""
import json, numba
from graindem.experiments import column
from graindem.experiments.seeds import CONFIDENCE, Spread
free, held = column.study(cases=((1.0, 0.0), (1.0, 0.2)), seeds={SEEDS}, workers=1, width=8 * column.DIAMETER)
a, b = Spread.of(free["runout"]["values"]), Spread.of(held["runout"]["values"])
print(json.dumps({{"cpu": numba.config.CPU_NAME or "host", "free": a.values, "held": b.values,
                  "verdict": a.mean - b.mean > CONFIDENCE * a.sem_of_difference(b)}}))
"""


def test_free_discs_run_out_further_under_the_host_and_the_generic_code_generation():
    host = dict(os.environ, NUMBA_NUM_THREADS="1")
    runs = [subprocess.Popen([sys.executable, "-c", VERDICT], env=env, stdout=subprocess.PIPE, text=True)
            for env in (host, generic_environment(host))]
    outputs = [run.communicate(timeout=600)[0] for run in runs]
    assert [run.returncode for run in runs] == [0, 0]
    host_result, generic_result = (json.loads(text.splitlines()[-1]) for text in outputs)
    assert (host_result["cpu"], generic_result["cpu"]) == ("host", "generic")
    assert host_result["verdict"] and generic_result["verdict"], (host_result, generic_result)
