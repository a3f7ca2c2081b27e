"""Benchmark: the MUMPS fill-reducing ordering of a collocation NLP, small against large state blocks.

The manoeuvre default is approximate minimum degree (AMD, ``mumps_pivot_order = 0``); METIS nested
dissection (5) is one option away (``ocp.solve(..., ipopt={"mumps_pivot_order": 5})``). This
script measures both on

* the Navion pull-up (13 states, degree 3: an interval's dense block nz (d + 1) = 52), N = 200,
  solved to convergence;
* the flexible Helios climb (63 states with the rate-limited flap and throttle, degree 5: block
  378), N = 10, the first 6 Ipopt iterations
  (the time per iteration is the figure; a full solve takes minutes),

and prints Ipopt's wall time in the linear solver (``PDSystemSolverTotal``) and the whole solve,
medians of ``repeats`` runs, with the ratio AMD / METIS. Same NLP, same start, same options
except the ordering.

Measured (2-core machine, OPENBLAS_NUM_THREADS=1): Navion AMD 10-20 % faster (N = 100-400,
linear solver x0.74 at N = 200); Helios' linear algebra 7.9x faster with METIS (degree 5,
N = 10; the whole 6 iterations 2.8x) and 11x (degree 3, N = 20). The default stays AMD because
the Helios climb, whose KKT systems are ill-conditioned, takes a different Ipopt path with METIS:
at N = 10 the same optimum (T = 39.23 s) in 199 iterations instead of 38, at N = 20 a
non-physical optimum at the lower time bound (30 s, below the 37.3 s excess power allows)
instead of 38.19 s.

Run: python benchmarks/ocp_ordering.py [repeats]
"""

from __future__ import annotations

import os
import re
import statistics
import sys
import tempfile

import aerotrim as at
from aerotrim.ocp.stage import Stage

from _common import header

ORDERS = {"AMD": 0, "METIS": 5}


def _linear_solver_wall(log):
    m = re.search(r"PDSystemSolverTotal\.*:\s*[\d.]+ \(sys:\s*[\d.]+ wall:\s*([\d.]+)\)", log)
    return float(m.group(1)) if m else float("nan")


def measure(spec, method, order, max_iter=None):
    """(linear-solver wall time, solve wall time, iterations) of one solve with ``order``."""
    ocp = at.load(spec)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "ipopt.out")
        opts = {"mumps_pivot_order": order, "print_timing_statistics": "yes",
                "output_file": path, "file_print_level": 3, "mu_strategy": "monotone"}
        if max_iter:
            opts["max_iter"] = max_iter
        sol = ocp.solve(method, ipopt=opts, verify=False, raise_on_failure=False)
        with open(path) as f:
            log = f.read()
    return _linear_solver_wall(log), sol.stats["solve_time"], sol.stats["iterations"]


def main(repeats=3):
    header("MUMPS ordering of collocation NLPs (AMD against METIS)")
    cases = [("navion_pullup, N = 200, degree 3", "manoeuvres/navion_pullup",
              at.Collocation(intervals=200, degree=3), None),
             ("helios_climb, N = 10, degree 5, 6 iterations", "manoeuvres/helios_climb",
              at.Collocation(intervals=10, degree=5, scheme="radau"), 6)]
    for label, spec, method, max_iter in cases:
        block = Stage(at.load(spec)).nz * (method.degree + 1)
        res = {}
        for name, order in ORDERS.items():
            runs = [measure(spec, method, order, max_iter) for _ in range(repeats)]
            res[name] = (statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs),
                         runs[-1][2])
        print(f"{label} (block {block}; the default is AMD):")
        for name, (lin, solve, it) in res.items():
            print(f"  {name:6s} linear solver {lin:7.2f} s   solve {solve:7.2f} s   {it} iterations")
        print(f"  AMD / METIS: linear solver x{res['AMD'][0] / res['METIS'][0]:.2f}, "
              f"solve x{res['AMD'][1] / res['METIS'][1]:.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
