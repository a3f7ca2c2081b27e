"""Benchmark: balanced truncation vs rational Krylov on large aeroservoelastic models (issue 12).

The large variant of seed 000's case: the Goland wing with its flap, MANY structural modes and a
Roger fit (one lag state per lag root and GAF column, so ``n_x = 2 n + L (n + 1) + 3``), ASE model at
V = 180 m/s (above flutter), flap command -> tip deflection. For each size (default about 500, 2000
and 5000 states) the script reports, for both methods, the smallest order that reaches a relative
H-infinity error of 1 % (``||G - G_r||_inf / ||G||_inf`` measured on the imaginary axis; for
balanced truncation the unstable pair is kept exactly, so this is the stable part's error), the
median time of the reduction to that order, and the ratio. Balanced truncation is dense
(O(n^3): ordered Schur form, two Lyapunov equations); Krylov needs one sparse LU per expansion
point (two-sided, shifts 0, 65 and 200 rad/s).

The Roger coefficients are fitted here by one vectorised linear least-squares solve per GAF
(the basis ``1, p, p^2, p / (p - r_l)`` is the same for every term); ``aerotrim.rfa.roger`` solves
the general minimum-state left problem instead, which takes minutes at 40 modes.

    python benchmarks/reduce.py [--sizes 500 2000 5000] [--balanced-max 2000] [--repeats 3]

Measured (2 cores, load ~5, 2 BLAS threads; the model's flutter pair is 9.88 +- 65.38i 1/s at every
size, balanced truncation keeps it exactly; the Krylov ROMs' poles were not checked here): 511 states: balanced 6 states 0.61 % in 2.64 s (median of 3), Krylov
8 states 0.58 % in 0.021 s (126x); 1023: 42.2 s vs 0.27 s (157x); 2021: 644 s (one run) vs 1.0 s
(647x); 5153: Krylov 8 states 0.52 % in 1.34 s, balanced not run (dense O(n^3), estimated > 2 h
here); building the model and the reference response took 23 min at 5153 states.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.sparse
from _common import header, median_time

import aerotrim as at
from aerotrim.aero.strip import gaf as strip_gaf
from aerotrim.lti.reduce import BalancedTruncation, _Resolvent, _sigma_max, krylov
from aerotrim.rfa import RationalFit

FLAP = {"start": 4.0, "end": 6.0, "hinge": 0.75}
SPEED = 180.0
SHIFTS = [0.0, 65j, 200j]
#: size -> (modes, lags): n_x = 2 n + L (n + 1) + 3
LAYOUT = {500: (50, 8), 1000: (72, 12), 2000: (100, 18), 5000: (160, 30)}


def roger_fit(gaf, roots):
    """Roger fit ``Q~ = A0 + A1 p + A2 p^2 + sum_l A_{l+3} p / (p - r_l)`` by linear least squares."""
    p = 1j * gaf.k
    basis = np.column_stack([np.ones_like(p), p, p ** 2] + [p / (p - r) for r in roots])
    M = np.vstack([basis.real, basis.imag])                     # (2 n_k, 3 + L), real unknowns
    n_r, n_c = gaf.Q.shape[1:]
    rhs = np.vstack([gaf.Q.real.reshape(len(p), -1), gaf.Q.imag.reshape(len(p), -1)])
    X, *_ = np.linalg.lstsq(M, rhs, rcond=None)
    X = X.reshape(-1, n_r, n_c)
    L = len(roots)
    D = np.concatenate([X[3 + l] for l in range(L)], axis=1)   # column l*n_c + j
    E = np.tile(np.eye(n_c), (L, 1))
    R = np.repeat(np.asarray(roots, float), n_c)
    return RationalFit(X[0], X[1], X[2], D, E, R, method="roger", semichord=gaf.semichord,
                       partitions=dict(gaf.partitions))


def large_ase(size):
    """The flap -> tip ASE model of about ``size`` states at 180 m/s, A as a sparse matrix."""
    n, L = LAYOUT[size]
    wing = at.load("goland_wing", flap=FLAP, n_modes=n, n_elements=max(20, n // 2 + 2))
    kmax = 1.2 * float(np.max(wing.modal.frequencies)) * wing.semichord / 100.0
    k = np.unique(np.concatenate([np.linspace(0.0, 2.0, 21), np.geomspace(2.0, max(kmax, 3.0), 16)]))
    gaf = strip_gaf(wing, k, control=True)
    fit = roger_fit(gaf, -np.geomspace(0.05, 0.5 * k.max(), L))
    tip = at.ase.Sensor.at("tip", wing, wing.semi_span)
    model = at.ase.ASEModel(wing, fit, actuators=[at.ase.Actuator.from_poles("flap", 100.0)],
                            sensors=[tip])
    A, B, C, D = model.matrices(SPEED, wing.density)
    return scipy.sparse.csc_matrix(A), B, C[:1], D[:1]


def _once(fn):
    """``(time, result)`` of one call (sizes where repeating the dense O(n^3) set-up is too slow)."""
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


class Reference:
    """The full model's response on a fixed grid, computed once (sparse LU per frequency)."""

    def __init__(self, A, B, C, D, omega):
        self.omega = omega
        self.G = _Resolvent(A, B, C, D)(1j * omega)
        self.peak = float(np.max(_sigma_max(self.G)))

    def relative_error(self, rom):
        Gr = _Resolvent(rom.A, rom.B, rom.C, rom.D)(1j * self.omega)
        return float(np.max(_sigma_max(self.G - Gr))) / self.peak


def smallest_order(make, ref, target=0.01, start=4, stop=80, step=2):
    """Smallest order (and the ROM) whose grid error is at most ``target``."""
    last = None
    for r in range(start, stop + 1, step):
        try:
            rom = make(r)
        except Exception:            # an order the method cannot build (e.g. an exhausted space)
            continue
        err = ref.relative_error(rom)
        last = (r, rom, err)
        if err <= target:
            return last
    return last


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[500, 2000, 5000], choices=sorted(LAYOUT))
    ap.add_argument("--balanced-max", type=int, default=2000,
                    help="largest size for balanced truncation (dense O(n^3); 5000 takes many minutes; "
                         "above 1000 states it is timed once)")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    header("Model reduction: balanced truncation vs two-sided rational Krylov (Goland + flap, "
           f"Roger ASE at {SPEED:.0f} m/s, flap -> tip, target 1 % H-inf error)")
    omega = np.unique(np.concatenate([[0.0], np.geomspace(0.1, 3000.0, 500), np.linspace(40, 120, 161)]))
    print(f"{'states':>7s} {'method':>9s} {'order':>6s} {'rel. error':>11s} {'time (s)':>10s} "
          f"{'Krylov speed-up':>16s}")
    for size in args.sizes:
        t0 = time.perf_counter()
        A, B, C, D = large_ase(size)
        n = A.shape[0]
        ref = Reference(A, B, C, D, omega)
        build = time.perf_counter() - t0
        r_k, _, e_k = smallest_order(lambda r: krylov((A, B, C, D), r, SHIFTS, two_sided=True,
                                                      measure=False), ref)
        t_k, _ = median_time(lambda: krylov((A, B, C, D), r_k, SHIFTS, two_sided=True, measure=False),
                             args.repeats)
        print(f"{n:>7d} {'krylov':>9s} {r_k:>6d} {e_k:>11.4f} {t_k:>10.3f} {'':>16s}   "
              f"(model build + reference response {build:.1f} s)", flush=True)
        if size <= args.balanced_max:
            Ad = A.toarray()
            reps = args.repeats if n <= 1000 else 1
            t_b, bt = median_time(lambda: BalancedTruncation((Ad, B, C, D)), max(reps, 3)) if reps > 1 \
                else _once(lambda: BalancedTruncation((Ad, B, C, D)))
            r_b, _, e_b = smallest_order(lambda r: bt(r, measure=False), ref, start=bt.n_unstable + 2)
            runs = f"median of {max(reps, 3)}" if reps > 1 else "1 run"
            print(f"{n:>7d} {'balanced':>9s} {r_b:>6d} {e_b:>11.4f} {t_b:>10.3f} {t_b / t_k:>15.1f}x   "
                  f"({bt.n_unstable} unstable kept, sigma_1 = {bt.hsv[0]:.3g}, {runs})", flush=True)
        else:
            print(f"{n:>7d} {'balanced':>9s} {'-':>6s} {'-':>11s} {'skipped':>10s} {'':>16s}   "
                  f"(--balanced-max {args.balanced_max}; dense O(n^3))", flush=True)


if __name__ == "__main__":
    main()
