"""Benchmark: MUMPS settings of a collocation NLP, small against large interval blocks.

The transcription chooses Ipopt's MUMPS options by the size of one interval's dense KKT block,
nz (d + 1) (:func:`aerotrim.ocp.transcription.mumps_options`): approximate minimum degree (AMD)
ordering with Ipopt's pivot tolerance 1e-6 for small blocks, METIS nested dissection with the
pivot tolerance 1e-4 for blocks above 100. This script compares three settings,

* ``AMD``: ``mumps_pivot_order = 0``, ``mumps_pivtol = 1e-6``;
* ``METIS``: ``mumps_pivot_order = 5``, ``mumps_pivtol = 1e-6``;
* ``METIS 1e-4``: ``mumps_pivot_order = 5``, ``mumps_pivtol = 1e-4``,

on the Navion pull-up (13 states, degree 3: block 52; N = 200, full solves) and on the flexible
Helios climb (63 states with the rate-limited flap and throttle, degree 5: block 378; N = 10; the
spec's smooth commands and its own Ipopt options are cleared, see :func:`load`).
For Helios the time per iteration is taken from the first 6 iterations (medians of ``repeats``
runs) and the whole solve is run once per setting, because the setting changes Ipopt's path on
these ill-conditioned KKT systems: its iterations and optimum are printed. Same NLP, same start,
same options otherwise. The figures are Ipopt's wall time in the linear solver
(``PDSystemSolverTotal``) and the solve time.

Measured (2-core machine, OPENBLAS_NUM_THREADS=1):

* Navion N = 200: AMD 3.97 s, METIS 4.71 s (31-32 iterations, the same optimum); over the three
  Navion manoeuvres at N = 100-200 a pivot tolerance of 1e-4 with AMD sends the roll to other
  local optima (T = 2.61 and 7.04 s instead of 2.48 s), hence 1e-6 for small blocks;
* Helios, 6 iterations: linear solver 15.9 s with AMD, 2.0 s with METIS (7.9x);
* Helios N = 10 solved: AMD 38 iterations, 155 s; METIS 199 iterations, 224 s; METIS 1e-4
  22 iterations, 23 s; all at T = 39.23 s. At N = 20: AMD 33 iterations, 361 s, T = 38.19 s;
  METIS 187 iterations to a spurious optimum at the 30 s time bound; METIS 1e-4 21 iterations,
  45 s, T = 38.19 s.

Run: python benchmarks/ocp_ordering.py [repeats] [--no-full]
"""

from __future__ import annotations

import os
import re
import statistics
import sys
import tempfile

import aerotrim as at
from aerotrim.ocp.stage import Stage
from aerotrim.ocp.transcription import mumps_options

from _common import header

SETTINGS = {"AMD": {"mumps_pivot_order": 0, "mumps_pivtol": 1e-6},
            "METIS": {"mumps_pivot_order": 5, "mumps_pivtol": 1e-6},
            "METIS 1e-4": {"mumps_pivot_order": 5, "mumps_pivtol": 1e-4}}


def _linear_solver_wall(log):
    m = re.search(r"PDSystemSolverTotal\.*:\s*[\d.]+ \(sys:\s*[\d.]+ wall:\s*([\d.]+)\)", log)
    return float(m.group(1)) if m else float("nan")


def load(spec):
    """The spec as these figures were measured: the Helios climb with rate-limited flap and
    throttle (its smooth commands, [derivative_bounds], and its own [method].ipopt cleared)."""
    ocp = at.load(spec)
    ocp.derivative_bounds.clear()
    ocp.ipopt_options = {}
    return ocp


def measure(spec, method, setting, max_iter=None):
    """(linear-solver wall time, solve wall time, iterations, final time) of one solve."""
    ocp = load(spec)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "ipopt.out")
        opts = dict(setting, print_timing_statistics="yes", output_file=path, file_print_level=3)
        if max_iter:
            opts["max_iter"] = max_iter
            opts["mu_strategy"] = "monotone"    # no fallback solve after the iteration limit
        sol = ocp.solve(method, ipopt=opts, verify=False, raise_on_failure=False)
        with open(path) as f:
            log = f.read()
    return _linear_solver_wall(log), sol.stats["solve_time"], sol.stats["iterations"], sol.final_time


def default_name(spec, method):
    block = Stage(load(spec)).nz * (method.degree + 1)
    chosen = mumps_options(block)
    name = next(k for k, v in SETTINGS.items()
                if all(chosen.get(o, 1e-6 if o == "mumps_pivtol" else None) == x for o, x in v.items()))
    return block, name


def table(label, spec, method, repeats, max_iter=None):
    block, name = default_name(spec, method)
    print(f"{label} (block {block}; default {name}):")
    res = {}
    for key, setting in SETTINGS.items():
        runs = [measure(spec, method, setting, max_iter) for _ in range(repeats)]
        res[key] = tuple(statistics.median(r[i] for r in runs) for i in range(2)) + runs[-1][2:]
        lin, solve, it, T = res[key]
        print(f"  {key:10s} linear solver {lin:7.2f} s   solve {solve:7.2f} s   {it:4d} iterations"
              f"   T = {T:.4f} s")
    print(f"  AMD / METIS: linear solver x{res['AMD'][0] / res['METIS'][0]:.2f}")


def main(repeats=3, full=True):
    header("MUMPS settings of collocation NLPs (AMD, METIS, METIS with pivot tolerance 1e-4)")
    table("navion_pullup, N = 200, degree 3", "manoeuvres/navion_pullup",
          at.Collocation(intervals=200, degree=3), repeats)
    helios = at.Collocation(intervals=10, degree=5, scheme="radau")
    table("helios_climb, N = 10, degree 5, first 6 iterations", "manoeuvres/helios_climb", helios,
          repeats, max_iter=6)
    if full:
        table("helios_climb, N = 10, degree 5, solved (once)", "manoeuvres/helios_climb", helios, 1)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(args[0]) if args else 3, full="--no-full" not in sys.argv)
