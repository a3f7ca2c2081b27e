"""Benchmark: Roger vs minimum-state rational fits of the Goland wing's GAFs (issues 4 and 9).

First (issue 9), the time of the minimum-state fit with optimised lag roots, 4 lags, on the Goland
strip-theory GAFs: median of repeats of the variable-projection optimiser (default) against Roger's
fit and against the earlier joint Levenberg-Marquardt over roots, D and E (``root_optimiser="lm"``),
with the weighted error each reaches. Then, against the p-k flutter analysis of the same tabulated
GAFs (the baseline): the flutter-speed and frequency errors of state-space sweeps built from Roger
and minimum-state fits with increasing numbers of lags, the states each needs to reach a given
accuracy (ratio Roger / MS), the fit times (ratio to the Roger fit), and the weighted error before
and after lag-root optimisation. Optional: the doublet-lattice Goland case (``--dlm``).

    python benchmarks/rfa.py [--fit-time-only] [--repeats N] [--dlm]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _common import header, median_time

import aerotrim as at
from aerotrim.aero.strip import gaf as strip_gaf
from aerotrim.aeroelastic.pk import pk_flutter
from aerotrim.ase.flutter import default_k, rfa_flutter
from aerotrim.rfa import default_roots, minimum_state, roger

SPEEDS = (100.0, 200.0, 101)


def _row(label, n_states, res, pk, fit_time):
    dv = 100 * (res.flutter_speed / pk.flutter_speed - 1) if res.flutter_speed else float("nan")
    dw = 100 * (res.flutter_frequency / pk.flutter_frequency - 1) if res.flutter_frequency else float("nan")
    print(f"{label:<28s} {n_states:>6d} {dv:>+9.3f} {dw:>+9.3f} {res.fit.relative_error:>9.4f} "
          f"{fit_time:>8.3f}")
    return abs(dv), abs(dw)


def fit_times(wing, gaf, repeats):
    """Optimised-roots minimum-state fit, 4 lags: VP vs Roger vs the old joint LM (medians)."""
    print(f"minimum-state fit with optimised roots, 4 lags, Goland strip GAFs ({gaf.k.size} k up to "
          f"{gaf.k.max():.2f}, {gaf.Q.shape[1]} x {gaf.Q.shape[2]} terms); median of {repeats} "
          "repeats (Roger: 4 lags at the same weights)")
    phys = dict(weighting="physical", structure=wing.modal, speed=SPEEDS[0], density=wing.density)
    head = (f"  {'weights':<10s} {'Roger s':>8s} {'VP s':>7s} {'VP 1st s':>8s} {'old LM s':>8s} "
            f"{'VP/Roger':>8s} {'LM/VP':>6s}  weighted error: start -> VP | old LM")
    print(head)
    for label, kw in (("physical", phys), ("none", {})):
        t_rog, _ = median_time(lambda: roger(gaf, lags=4, **kw), repeats=max(repeats, 5))
        t0 = time.perf_counter()
        minimum_state(gaf, lags=4, optimise_roots=True, **kw)       # first call: CasADi build (cached)
        t_first = time.perf_counter() - t0
        t_vp, vp = median_time(lambda: minimum_state(gaf, lags=4, optimise_roots=True, **kw), repeats)
        t_lm, lm = median_time(lambda: minimum_state(gaf, lags=4, optimise_roots=True,
                                                     root_optimiser="lm", **kw), repeats)
        hv, hl = vp.history, lm.history
        print(f"  {label:<10s} {t_rog:>8.4f} {t_vp:>7.3f} {t_first:>8.3f} {t_lm:>8.3f} "
              f"{t_vp / t_rog:>7.0f}x {t_lm / t_vp:>5.1f}x  {hv['weighted_error_start']:.6e} -> "
              f"{hv['weighted_error_optimised']:.10e} | {hl['weighted_error_optimised']:.10e} "
              f"({hv['optimise_iterations']} VP iterations; rel. error {vp.relative_error:.4e} | "
              f"{lm.relative_error:.4e})")
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dlm", action="store_true", help="also the doublet-lattice Goland case")
    ap.add_argument("--fit-time-only", action="store_true", help="only the issue-9 fit-time table")
    ap.add_argument("--repeats", type=int, default=3, help="repeats per timing (median, >= 3)")
    args = ap.parse_args()
    header("benchmarks/rfa.py: rational function approximation of the Goland wing's GAFs")
    wing = at.load("goland_wing")
    gaf = strip_gaf(wing, default_k(wing.modal, wing.semichord, SPEEDS[0]))
    fit_times(wing, gaf, max(args.repeats, 3))
    if args.fit_time_only:
        return
    pk = pk_flutter(wing.modal, gaf, wing.density, SPEEDS)
    print(f"Goland wing, strip theory, {gaf.k.size} k values up to {gaf.k.max():.2f}, "
          f"{wing.modal.n_modes} modes")
    print(f"baseline p-k on the same GAFs: V_F = {pk.flutter_speed:.3f} m/s, "
          f"omega_F = {pk.flutter_frequency:.3f} rad/s (Goland 1945: 137.2, 70.7)\n")
    head = f"{'fit':<28s} {'states':>6s} {'dV_F %':>9s} {'dw_F %':>9s} {'rel.err':>9s} {'fit s':>8s}"
    print(head)
    print("-" * len(head))
    results = {"roger": [], "ms": [], "ms-plain": [], "ms-phys": []}
    phys = dict(weighting="physical", structure=wing.modal, speed=SPEEDS[0], density=wing.density)
    t_roger = None
    for lags in range(1, 6):
        # Roger with the same physical weights and lags spread over the flutter range k <= 2
        t0 = time.perf_counter()
        fit = roger(gaf, roots=default_roots([2.0], lags), **phys)
        t = time.perf_counter() - t0
        t_roger = t if t_roger is None else t_roger
        res = rfa_flutter(wing, fit, speeds=SPEEDS)
        results["roger"].append((fit.n_states, *_row(f"Roger, {lags} lags, physical", fit.n_states,
                                                      res, pk, t), t))
    for lags in range(1, 6):
        t0 = time.perf_counter()
        fit = minimum_state(gaf, lags=lags)
        t = time.perf_counter() - t0
        res = rfa_flutter(wing, fit, speeds=SPEEDS)
        results["ms-plain"].append((fit.n_states, *_row(f"MS, {lags} lags, unweighted", fit.n_states,
                                                         res, pk, t), t))
    for lags in range(1, 6):
        t0 = time.perf_counter()
        fit = minimum_state(gaf, roots=default_roots([2.0], lags), **phys)
        t = time.perf_counter() - t0
        res = rfa_flutter(wing, fit, speeds=SPEEDS)
        results["ms-phys"].append((fit.n_states, *_row(f"MS, {lags} lags, physical", fit.n_states,
                                                        res, pk, t), t))
    for lags in range(1, 6):
        t0 = time.perf_counter()
        fit = minimum_state(gaf, lags=lags, optimise_roots=True, **phys)
        t = time.perf_counter() - t0
        res = rfa_flutter(wing, fit, speeds=SPEEDS)
        results["ms"].append((fit.n_states, *_row(f"MS, {lags} lags, phys.+opt.", fit.n_states, res,
                                                   pk, t), t))

    print("\nstates needed for a flutter accuracy (Roger / MS ratio of states)")
    for tol_v, tol_w in ((0.5, 1.0), (0.2, 0.5), (0.1, 0.2)):
        need = {}
        for key in ("roger", "ms-plain", "ms-phys", "ms"):
            ok = [n for n, dv, dw, _ in results[key] if dv < tol_v and dw < tol_w]
            need[key] = min(ok) if ok else None
        fmt = lambda key: f">{results[key][-1][0]}" if need[key] is None else str(need[key])
        ratio = lambda key: (f"{need['roger'] / need[key]:.0f}" if need["roger"] and need[key]
                             else ("n/a" if need[key] is None else f">{results['roger'][-1][0] / need[key]:.0f}"))
        print(f"  dV < {tol_v:>4} %, dw < {tol_w:>4} %:  Roger {fmt('roger'):>4} | MS unweighted "
              f"{fmt('ms-plain'):>3} | MS physical {fmt('ms-phys'):>3} (Roger/MS {ratio('ms-phys')}) | "
              f"MS physical+optimised {fmt('ms'):>3} (Roger/MS {ratio('ms')})")

    print("\nfit time relative to the 1-lag Roger fit "
          f"({1e3 * t_roger:.1f} ms): MS unweighted "
          + ", ".join(f"{r[3] / t_roger:.1f}x" for r in results["ms-plain"])
          + "; MS physical+optimised " + ", ".join(f"{r[3] / t_roger:.0f}x" for r in results["ms"]))

    print("\nweighted total error (Eq. 31) before -> after lag-root optimisation (unweighted data)")
    for lags in (2, 3, 4):
        fit = minimum_state(gaf, lags=lags, optimise_roots=True)
        h = fit.history
        print(f"  {lags} lags: {h['weighted_error_start']:.4e} -> {h['weighted_error_optimised']:.4e}"
              f"  (ratio {h['weighted_error_optimised'] / h['weighted_error_start']:.3f}), "
              f"{h['optimise_time']:.2f} s")

    if args.dlm:
        from aerotrim.aero import dlm
        t0 = time.perf_counter()
        g3 = dlm.gaf(wing, default_k(wing.modal, wing.semichord, SPEEDS[0]), n_chord=8, n_span=16)
        t_dlm = time.perf_counter() - t0
        speeds = (100.0, 250.0, 151)
        pk3 = pk_flutter(wing.modal, g3, wing.density, speeds)
        ss3 = rfa_flutter(wing, "ms", lags=4, gaf=g3, speeds=speeds, weight_speed=100.0)
        print(f"\ndoublet lattice (8 x 16 panels, root wall, {t_dlm:.1f} s): p-k V_F = "
              f"{pk3.flutter_speed:.2f} m/s at {pk3.flutter_frequency:.2f} rad/s; MS 4 states "
              f"{ss3.flutter_speed:.2f} m/s at {ss3.flutter_frequency:.2f} rad/s "
              f"({100 * (ss3.flutter_speed / pk3.flutter_speed - 1):+.3f} %)")


if __name__ == "__main__":
    main()
