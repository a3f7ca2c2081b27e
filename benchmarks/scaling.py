"""Scaling of the strain-based-beam wing with the element count (issue 9).

For the Patil HALE wing (``at.load("patil_hale_wing_nonlinear", elements=n)``, 16 m, Peters strips)
at 8, 16, 32, 64 and 128 elements (n_strains = 4 n), median of ``--repeats`` runs each:

* model build: ``at.load`` (the symbolic model; must grow O(n));
* build of the static pieces Newton uses (``StaticTangent``: load Function + its block Jacobian,
  chain topology), and of the SX residual Function ``static_r`` the baseline uses;
* one residual: the prebuilt SX ``static_r`` (zero-copy buffer call, the baseline's residual) and
  the chain-recursion residual;
* one exact Jacobian (residual and tangent by chain recursion, CasADi element derivatives) against
  one forward-difference Jacobian (n + 1 calls of the prebuilt ``static_r``), as a ratio;
* the static aeroelastic equilibrium at 25 m/s, 0.02 rad root angle (about 1.7 m of tip deflection):
  ``FlexibleWing.equilibrium`` (Newton, exact Jacobian every iteration, tolerance 1e-10 of the
  initial residual) with its pieces prebuilt ("solve") and from a cold wing ("+build"), against
  ``scipy.optimize.fsolve`` (MINPACK hybrd: forward-difference Jacobian + Broyden updates) on the
  prebuilt ``static_r`` from the same start, with the loosest ``xtol`` (1e-10, 1e-12, 1e-13) that
  meets Newton's tolerance, neither rebuilt inside the timing. Both run with one BLAS thread. The
  solve ratios are also given in process CPU time (robust on a shared, loaded machine).

Growth factors are printed against the previous element count (O(n) growth gives 2x per doubling,
O(n^2) 4x). ``--legacy`` adds the previous exact Jacobian (``jacobian_function`` on the SX residual:
symbolic up to 96 strains, mapped forward mode beyond) for the before/after figure.

Run:  python benchmarks/scaling.py [--elements 8 16 32 64 128] [--repeats 5] [--legacy]
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import fsolve
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import header, median_time  # noqa: E402

import aerotrim as at  # noqa: E402
from aerotrim.beam.tangent import Buffered  # noqa: E402

SPEED, ROOT_ANGLE = 25.0, 0.02


def cpu_median(fn, repeats):
    """Median process CPU time (s) of ``repeats`` calls: insensitive to other jobs on a loaded
    machine (all work here is single-threaded)."""
    times = []
    for _ in range(max(int(repeats), 3)):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return statistics.median(times)


def fd_jacobian(fun, x, rel=1e-7):
    """Forward-difference Jacobian (n + 1 residual calls), step ``rel * max(1, |x_j|)``."""
    r0 = fun(x)
    J = np.empty((r0.size, x.size))
    for j in range(x.size):
        xp = x.copy()
        h = rel * max(1.0, abs(x[j]))
        xp[j] += h
        J[:, j] = (fun(xp) - r0) / h
    return J


def case(n, repeats, legacy):
    row = {"elements": n, "strains": 4 * n}
    row["load"], wing = median_time(lambda: at.load("patil_hale_wing_nonlinear", elements=n),
                                    repeats)
    row["build tangent"], T = median_time(wing._build_tangent, repeats)
    row["build static_r"], r_sx = median_time(wing._build_residual, repeats)
    wing._static()["tangent"], wing._static()["r"] = T, r_sx
    rbuf = Buffered(r_sx)
    p = wing.parameters_for(speed=SPEED, root_angle=ROOT_ANGLE)
    u = wing.control_vector(None)
    eq = wing.equilibrium(speed=SPEED, root_angle=ROOT_ANGLE)
    x = eq.eps * 0.7                                  # a generic deformed state
    fun = lambda e: rbuf(e, u, p)[0]
    with threadpool_limits(1):
        row["residual (SX)"], r_ref = median_time(lambda: fun(x), max(repeats, 11))
        row["residual (chain)"], r_ch = median_time(lambda: T.residual(x, u, p), max(repeats, 11))
        row["exact Jacobian"], (_, J) = median_time(lambda: T.residual_and_jacobian(x, u, p), repeats)
        row["FD Jacobian"], J_fd = median_time(lambda: fd_jacobian(fun, x), repeats)
        if legacy:
            from aerotrim.beam.jacobian import jacobian_function
            e, uu, pp = wing._static_symbols()
            old = jacobian_function("static_J", [e, uu, pp], r_sx(e, uu, pp), 0)
            row["legacy Jacobian"], _ = median_time(lambda: old(x, u, p), repeats)
        assert np.abs(r_ch - r_ref).max() <= 1e-9 * np.abs(r_ref).max()
        row["J vs FD"] = float(np.abs(J - J_fd).max() / np.abs(J).max())
        solve = lambda: wing.equilibrium(speed=SPEED, root_angle=ROOT_ANGLE)
        row["solve"], eq = median_time(solve, repeats)

        def cold():
            wing._cache_static = None
            wing.structure._chain = None
            return wing.equilibrium(speed=SPEED, root_angle=ROOT_ANGLE)
        row["solve+build"], _ = median_time(cold, repeats)
        wing._static()["r"] = r_sx
        tol = 1e-10 * max(1.0, float(np.abs(fun(wing.structure.initial_strain)).max()))
        r_newton = float(np.abs(fun(eq.eps)).max())
        x0 = wing.structure.initial_strain.copy()
        for xtol in (1e-10, 1e-12, 1e-13):        # the loosest fsolve setting meeting Newton's tolerance
            baseline = lambda: fsolve(fun, x0, full_output=True, xtol=xtol)
            xs, info, ier, _ = baseline()
            if np.abs(fun(xs)).max() <= tol:
                break
        row["fsolve+FD"], (xs, info, ier, _) = median_time(baseline, repeats)
        row["xtol"] = xtol
        row["cpu solve"] = cpu_median(solve, repeats)
        row["cpu solve+build"] = cpu_median(cold, repeats)
        row["cpu fsolve+FD"] = cpu_median(baseline, repeats)
        wing._static()["r"] = r_sx
    row["it"], row["fsolve nfev"] = eq.iterations, info["nfev"]
    row["|r| newton"], row["|r| fsolve"] = r_newton, float(np.abs(fun(xs)).max())
    row["tip"] = eq.tip_vertical_displacement
    row["same eq"] = float(np.abs(xs - eq.eps).max() / np.abs(eq.eps).max())
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, nargs="+", default=[8, 16, 32, 64, 128])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--legacy", action="store_true", help="also time the previous exact Jacobian")
    args = ap.parse_args()
    header("aerotrim benchmark: strain-based beam wing against the element count (issue 9)")
    rows = []
    for n in args.elements:
        rows.append(case(n, args.repeats, args.legacy))
        r = rows[-1]
        print(f"  {n} elements done: J {r['exact Jacobian'] * 1e3:.1f} ms, FD {r['FD Jacobian'] * 1e3:.1f} ms",
              flush=True)
    times = ["load", "build tangent", "build static_r", "residual (SX)", "residual (chain)",
             "exact Jacobian", "FD Jacobian"] + (["legacy Jacobian"] if args.legacy else []) \
        + ["solve", "solve+build", "fsolve+FD"]
    print("\ntimes (ms); in brackets the growth against the previous element count")
    print(f"{'elements':>8s} " + " ".join(f"{k:>21s}" for k in times))
    prev = None
    for r in rows:
        cells = []
        for k in times:
            g = f"({r[k] / prev[k]:5.1f}x)" if prev else " " * 8
            cells.append(f"{r[k] * 1e3:12.2f} {g}")
        print(f"{r['elements']:8d} " + " ".join(cells))
        prev = r
    print("\nratios")
    print(f"{'elements':>8s} {'J/FD':>7s} {'J in residuals':>15s} {'fsolve/solve':>13s} "
          f"{'fsolve/(solve+build)':>21s} {'same, CPU time':>15s} {'Newton it':>9s} "
          f"{'fsolve nfev':>11s} {'xtol':>6s} {'|r| Newton':>11s} {'|r| fsolve':>11s} {'J-FD rel':>9s} "
          f"{'eq diff':>8s} {'tip (m)':>8s}")
    for r in rows:
        cpu = f"{r['cpu fsolve+FD'] / r['cpu solve']:.1f} / {r['cpu fsolve+FD'] / r['cpu solve+build']:.1f}"
        print(f"{r['elements']:8d} {r['exact Jacobian'] / r['FD Jacobian']:7.3f} "
              f"{r['exact Jacobian'] / r['residual (SX)']:15.1f} "
              f"{r['fsolve+FD'] / r['solve']:13.1f} {r['fsolve+FD'] / r['solve+build']:21.1f} "
              f"{cpu:>15s} {r['it']:9d} {r['fsolve nfev']:11d} {r['xtol']:6.0e} "
              f"{r['|r| newton']:11.2e} {r['|r| fsolve']:11.2e} "
              f"{r['J vs FD']:9.1e} {r['same eq']:8.1e} {r['tip']:8.4f}")
    print("targets (issue 9): J/FD <= 0.5 at 32, 64, 128 elements; at 64 elements fsolve/solve >= 5 "
          "and fsolve/(solve+build) >= 2; load O(n)")


if __name__ == "__main__":
    main()
