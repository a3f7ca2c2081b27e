"""Benchmark: build time and memory of a large collocation NLP, expanded to SX against mapped MX.

The flexible Helios climb (``manoeuvres/helios_climb``, 3e5 SX operations per degree-5 interval)
is transcribed and its Ipopt solver created at N intervals, in a fresh process each time (peak RSS
is per process), once with f and g kept as the mapped MX graph (the default above 2e6 operations,
``aerotrim.ocp.transcription._EXPAND_LIMIT``) and once with nlpsol forced to expand every interval
to one SX graph. Both use the current assembled derivatives, which expand only the rows outside the
intervals (before this change they expanded all of g as well, which this script does not
reproduce). Medians of ``repeats`` processes; ratios expanded / mapped.

Measured (2-core machine, one run each): N = 10, mapped 39.2 s and 1.81 GB, expanded 52.4 s and
2.78 GB; N = 20, mapped 39.5 s and 1.81 GB, expanded 67.9 s and 4.10 GB (x1.72 time, x2.27
memory). The mapped build does not grow with N; the expanded one grows by about 1.3 GB per 10
intervals.

Run: python benchmarks/ocp_build.py [repeats] [N ...]
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys

from _common import header

CHILD = r"""
import json, resource, sys, time
import aerotrim as at
from aerotrim.ocp import transcription
N, expand = int(sys.argv[1]), sys.argv[2] == "1"
if expand:
    transcription._EXPAND_LIMIT = float("inf")
ocp = at.load("manoeuvres/helios_climb")
ocp.derivative_bounds.clear()       # as measured: rate-limited flap and throttle
t0 = time.perf_counter()
tr = transcription.Transcription(ocp, at.Collocation(intervals=N, degree=5, scheme="radau"))
tr.solver({"print_level": 0, "sb": "yes"})
print(json.dumps({"time": time.perf_counter() - t0,
                  "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6}))
"""


def build(N, expand):
    """(build + solver creation wall time in s, peak RSS in GB) in a fresh process."""
    out = subprocess.run([sys.executable, "-c", CHILD, str(N), "1" if expand else "0"],
                         capture_output=True, text=True, check=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    return r["time"], r["rss"]


def main(repeats=1, sizes=(10, 20)):
    header("Helios climb collocation NLP (degree 5): build time and peak memory, expanded vs mapped")
    for N in sizes:
        res = {}
        for expand in (False, True):
            runs = [build(N, expand) for _ in range(repeats)]
            res[expand] = (statistics.median(t for t, _ in runs), statistics.median(m for _, m in runs))
        (tm, mm), (te, me) = res[False], res[True]
        print(f"N = {N:3d}: mapped {tm:6.1f} s {mm:5.2f} GB   expanded {te:6.1f} s {me:5.2f} GB   "
              f"expanded / mapped: time x{te / tm:.2f}, memory x{me / mm:.2f}")


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:]]
    main(args[0] if args else 1, tuple(args[1:]) or (10, 20))
