"""Trim: aerotrim (cached problem, Newton on the exact Jacobian) against scipy.optimize.fsolve with a
finite-difference Jacobian on the same, prebuilt residual equations; Navion at several conditions and
a continuation sweep over speed.

Baselines (built before any timing starts, never inside it):

* ``fsolve``: MINPACK hybrd with a forward-difference Jacobian on the prebuilt CasADi residual
  Function of the free unknowns, called the ordinary way (numpy in, numpy out);
* ``fsolve-buf``: the same, with the residual evaluated through a preallocated CasADi buffer
  (aerotrim.numerics.Buffered), the fastest way to call it from Python. The strictest baseline.

Both start from aerotrim's initial guess and use ``xtol = 1e-13``, which brings their largest residual
to the 1e-12 level of aerotrim's (both residuals are printed). Times are medians of at least
``repeats`` runs; the contenders of one comparison are timed in interleaved rounds, so that the load
of a shared machine falls on all of them alike.

Columns: ``cold`` = first trim of a structure (builds and caches the problem), ``cached`` = a repeated
``at.trim`` call (default initial guess), ``warm`` = the same started from the previous trim
(``guess=op``), ``ipopt`` = ``method="ipopt"`` on the cached problem; ``it`` = Newton (or Ipopt)
iterations, ``nfev`` = fsolve residual evaluations. Ratios are baseline time / aerotrim cached time.

Run: python benchmarks/trim.py [repeats]
"""

import statistics
import sys
import time

import casadi as ca
import numpy as np
from scipy.optimize import fsolve

import aerotrim as at
from aerotrim.numerics import Buffered
from aerotrim.trim import trim_sweep

from _common import header, median_time


def residual_functions(ac, cond):
    """The trim equations of ``cond`` in its free unknowns as a prebuilt CasADi Function (numbers
    substituted), its buffered twin and aerotrim's initial guess."""
    tp = at.TrimProblem(ac, cond)
    z, g, _, _, n_eq, _, free = tp._build()
    lbx, ubx = tp._bounds(free)
    fi = np.flatnonzero(lbx < ubx)
    z0 = np.clip(tp._initial(free), lbx, ubx)
    zf = ca.SX.sym("zf", len(fi))
    zz = ca.SX(ca.DM(np.where(lbx == ubx, lbx, 0.0)))
    for k, i in enumerate(fi):
        zz[i] = zf[k]
    G = ca.Function("g", [zf], [ca.substitute(g[:n_eq], z, zz)])
    if len(fi) != n_eq:
        raise RuntimeError(f"not square: {len(fi)} unknowns, {n_eq} equations")
    return G, Buffered(G), z0[fi]


def interleaved(fns, repeats):
    """Median wall time (s) and last result of each of ``fns`` (dict name -> callable), timed in
    rounds (one call of each per round), so that the load of a shared machine falls on all of them
    alike. Each median is taken over ``repeats`` rounds (at least 3)."""
    rounds = {k: [] for k in fns}
    out = {}
    for _ in range(max(int(repeats), 3)):
        for k, fn in fns.items():
            t, out[k] = _once(fn)
            rounds[k].append(t)
    return {k: (statistics.median(v), out[k]) for k, v in rounds.items()}


def _once(fn):
    t0 = time.perf_counter()
    r = fn()
    return time.perf_counter() - t0, r


def run_fsolve(fun, z0):
    sol, info, ier, _ = fsolve(fun, z0, full_output=True, xtol=1e-13)
    return sol, info["nfev"], ier


def main(repeats=7):
    repeats = max(int(repeats), 3)
    header("Trim: aerotrim (cached problem, exact-Jacobian Newton) vs fsolve (FD Jacobian) on the "
           "prebuilt residual, Navion")
    ac = at.load("navion")
    cases = {
        "level 53.64 m/s": at.LevelFlight(speed=53.64, altitude=0.0),
        "climb 3 deg": at.Climb(speed=50.0, altitude=1000.0, climb_angle=0.05),
        "turn 30 deg bank": at.Turn(speed=53.64, altitude=1000.0, bank_angle=0.5236),
        "pull-up n = 2.5": at.PullUp(speed=53.64, altitude=0.0, load_factor=2.5),
    }
    drop = lambda: ac._cache.pop("trim_problems", None)          # noqa: E731  (forces a rebuild)
    us = 1e6
    print(f"{'condition':<17s} {'cold us':>8s} {'cached us':>9s} {'it':>3s} {'warm us':>8s} {'it':>3s} "
          f"{'ipopt us':>8s} {'it':>3s} {'residual':>8s} | {'fsolve us':>9s} {'buf us':>7s} {'nfev':>4s} "
          f"{'residual':>8s} | {'x fsolve':>8s} {'x buf':>6s}")
    for name, cond in cases.items():
        t_cold, _ = median_time(lambda: at.trim(ac, cond), repeats, setup=drop)
        op = at.trim(ac, cond)
        G, Gb, z0 = residual_functions(ac, cond)
        f_plain = lambda zf: np.asarray(G(zf)).ravel()          # noqa: E731
        f_buf = lambda zf: Gb(zf)[0]                            # noqa: E731
        m = interleaved({"cached": lambda: at.trim(ac, cond),
                         "warm": lambda: at.trim(ac, cond, guess=op),
                         "fsolve": lambda: run_fsolve(f_plain, z0),
                         "buf": lambda: run_fsolve(f_buf, z0)}, max(repeats, 51))
        (t_rep, op), (t_warm, opw) = m["cached"], m["warm"]
        (t_fs, (sol, nfev, _)), (t_fb, _) = m["fsolve"], m["buf"]
        t_ip, opi = median_time(lambda: at.trim(ac, cond, method="ipopt"), repeats)
        res_fs = float(np.max(np.abs(f_plain(sol))))
        print(f"{name:<17s} {t_cold * us:8.0f} {t_rep * us:9.0f} {op.iterations:3d} {t_warm * us:8.0f} "
              f"{opw.iterations:3d} {t_ip * us:8.0f} {opi.iterations:3d} {op.max_residual:8.1e} | "
              f"{t_fs * us:9.0f} {t_fb * us:7.0f} {nfev:4d} {res_fs:8.1e} | {t_fs / t_rep:8.1f} "
              f"{t_fb / t_rep:6.1f}")

    # continuation sweep: 20 speeds, each trim started from its neighbour
    speeds = np.linspace(40.0, 70.0, 20)
    conds = [at.LevelFlight(speed=float(v), altitude=0.0) for v in speeds]
    sweep = lambda: trim_sweep(ac, conds)                     # noqa: E731
    many = max(repeats, 21)                                     # cheap runs: more repeats
    t_cold, _ = median_time(sweep, repeats, setup=drop)
    fns = [residual_functions(ac, c) for c in conds]            # prebuilt, outside the timing

    def fsolve_sweep(buffered, warm):
        zprev, nfev, worst = fns[0][2], 0, 0.0
        for G, Gb, z0 in fns:
            f = (lambda zf, Gb=Gb: Gb(zf)[0]) if buffered else (lambda zf, G=G: np.asarray(G(zf)).ravel())
            zprev, n, _ = run_fsolve(f, zprev if warm else z0)
            nfev += n
            worst = max(worst, float(np.max(np.abs(f(zprev)))))
        return nfev, worst

    # fsolve from the neighbour needs more evaluations than from aerotrim's default guess (its first
    # FD Jacobian at a near-root is poor), so the baseline is the faster of the two starts
    m = interleaved({"sweep": sweep, "sweep0": lambda: trim_sweep(ac, conds, predictor=False),
                     "loop": lambda: [at.trim(ac, c) for c in conds],
                     "fw": lambda: fsolve_sweep(False, True), "fc": lambda: fsolve_sweep(False, False),
                     "fbw": lambda: fsolve_sweep(True, True), "fbc": lambda: fsolve_sweep(True, False)},
                    many)
    (t_sw, ops), (t_sw0, ops0), (t_loop, _) = m["sweep"], m["sweep0"], m["loop"]
    (t_fw, (nfev_w, res_fw)), (t_fc, (nfev_c, res_fc)) = m["fw"], m["fc"]
    t_fbw, t_fbc = m["fbw"][0], m["fbc"][0]
    its = sum(o.iterations for o in ops)
    its0 = sum(o.iterations for o in ops0)
    res_at = max(o.max_residual for o in ops)
    print(f"\nsweep: 20 level trims, 40-70 m/s, each warm-started from the previous one (per sweep)")
    print(f"  aerotrim trim_sweep, secant predictor   {t_sw * 1e3:7.2f} ms  {its:3d} Newton iterations  "
          f"max residual {res_at:.1e}  (cold, incl. build: {t_cold * 1e3:.2f} ms)")
    print(f"  aerotrim trim_sweep, previous trim      {t_sw0 * 1e3:7.2f} ms  {its0:3d} Newton iterations")
    print(f"  aerotrim at.trim loop, default guesses  {t_loop * 1e3:7.2f} ms")
    print(f"  fsolve, warm-started                     {t_fw * 1e3:7.2f} ms  {nfev_w:4d} evaluations      "
          f"max residual {res_fw:.1e}")
    print(f"  fsolve, default guesses                  {t_fc * 1e3:7.2f} ms  {nfev_c:4d} evaluations      "
          f"max residual {res_fc:.1e}")
    print(f"  fsolve-buf, warm-started / default       {t_fbw * 1e3:7.2f} ms / {t_fbc * 1e3:.2f} ms")
    t_fs, t_fb = min(t_fw, t_fc), min(t_fbw, t_fbc)
    print(f"  ratio best fsolve / aerotrim sweep: {t_fs / t_sw:.1f}x; best fsolve-buf / aerotrim sweep: "
          f"{t_fb / t_sw:.1f}x (target >= 5x for repeated trims)")


if __name__ == "__main__":
    main(*sys.argv[1:2])
