"""Benchmark: time per design iteration of the Goland minimum-mass problem (issue 14, seed 004).

The problem of ``designs/goland_min_mass`` (KS flutter damping up to 1.15 V_D, divergence, Dryden RMS
root bending) with 10, 40 and 100 spanwise gauge zones (the wing meshed with as many beam elements as
zones, at least 20), one fixed-basis database (20 modes, 6 lags). Per design iteration:

* exact: Ipopt with the exact gradients of :mod:`aerotrim.design.constraints` (Ipopt time / iterations);
* SLSQP-FD: ``scipy.optimize.minimize(method="SLSQP")`` with forward finite-difference gradients of the
  same responses (SciPy's default ``jac=None``; time / iterations);
* rebuild: what one iteration costs when the modes are rebuilt at every design (new modes, new strip
  GAF, new minimum-state fit, new ASE model): the median time of one rebuild plus one evaluation,
  times ``n + 1`` for a finite-difference gradient (a rebuild per perturbed design).

Prints the ratios SLSQP-FD / exact (goal >= 10 at 40 variables) and rebuild-FD / exact.

    python benchmarks/optimise.py [--sizes 10,40,100] [--iterations 8] [--repeats 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _common import header, median_time

import aerotrim as at
from aerotrim.design import ASEDesign, DesignModel, Response, solve

VD, VREQ = 100.0, 115.0
SPEEDS = np.linspace(0.5 * VREQ, VREQ, 8)


def problem(n_zones):
    wing = at.load("goland_wing", n_elements=max(20, n_zones),
                   flap={"start": 4.0, "end": 6.0, "hinge": 0.75})
    dm = DesignModel(wing, n_zones=n_zones, n_modes=20)
    d = ASEDesign(dm)
    qd = 0.5 * d.density * VREQ ** 2
    cons = [Response("ks", lambda z: d.flutter_ks(z, SPEEDS, 500.0, 300.0), 0.0, "upper", 0.01),
            Response("div", lambda z: tuple(np.asarray(x) * qd for x in d.divergence(z)), 1.0),
            Response("rms", lambda z: d.gust_rms(z, VD), 15800.0, "upper", 15800.0)]
    obj = Response("mass", d.mass, None, scale=d.mass(d.z0)[0])
    return wing, dm, d, cons, obj


def exact_iteration(d, cons, obj, iterations):
    n = d.n

    def once():
        d._cache.clear()
        return solve(obj, cons, d.z0, 0.3 * np.ones(n), 3.0 * np.ones(n), d.names, max_iter=iterations)
    t, res = median_time(once, repeats=3)
    return t / max(res["iterations"], 1), res


def slsqp_iteration(d, cons, obj, iterations):
    from scipy.optimize import minimize
    n = d.n
    m0 = obj.scale

    def fun(z):
        return obj.fun(z)[0] / m0

    def gfun(z):
        return np.array([-(r.fun(z)[0] - r.bound) / r.scale for r in cons])

    def once():
        d._cache.clear()
        t0 = time.perf_counter()
        r = minimize(fun, d.z0, method="SLSQP", constraints=[{"type": "ineq", "fun": gfun}],
                     bounds=[(0.3, 3.0)] * n, options={"maxiter": iterations, "ftol": 1e-9})
        return time.perf_counter() - t0, r
    runs = [once() for _ in range(3)]
    t = float(np.median([x[0] / max(x[1].nit, 1) for x in runs]))
    return t, runs[-1][1]


def rebuild_iteration(wing, dm, n_zones):
    z = 1 + 0.05 * np.sin(np.arange(n_zones))

    def once():
        dmr = DesignModel(wing, n_zones=n_zones, n_modes=20, reference=z)
        dr = ASEDesign(dmr)
        dr.flutter_ks(z, SPEEDS, 500.0, 300.0, gradient=False)
        dr.divergence(z, gradient=False)
        dr.gust_rms(z, VD, gradient=False)
    t, _ = median_time(once, repeats=3)
    return t


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="10,40,100", help="numbers of gauge variables (comma separated)")
    ap.add_argument("--iterations", type=int, default=8, help="optimiser iterations timed per run")
    args = ap.parse_args()
    header("optimise: time per design iteration, Goland minimum mass (exact gradients vs SLSQP with "
           "finite differences vs rebuilding the modes)")
    print(f"{'n':>4s} {'exact s/it':>11s} {'SLSQP-FD s/it':>14s} {'ratio':>7s} {'rebuild s':>10s} "
          f"{'rebuild-FD s/it':>16s} {'ratio':>8s}")
    for n in [int(s) for s in args.sizes.split(",")]:
        wing, dm, d, cons, obj = problem(n)
        te, re = exact_iteration(d, cons, obj, args.iterations)
        ts, rs = slsqp_iteration(d, cons, obj, args.iterations)
        tr = rebuild_iteration(wing, dm, n)
        print(f"{n:4d} {te:11.4f} {ts:14.4f} {ts / te:7.1f} {tr:10.3f} {tr * (n + 1):16.2f} "
              f"{tr * (n + 1) / te:8.0f}   (Ipopt {re['iterations']} it, mass {re['objective']:.2f} kg; "
              f"SLSQP {rs.nit} it, mass {rs.fun * obj.scale:.2f} kg)", flush=True)


if __name__ == "__main__":
    main()
