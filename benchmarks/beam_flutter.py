"""Nonlinear flutter of the Patil HALE wing (``aerotrim flutter patil_hale_wing_nonlinear
--nonlinear``, 16 elements, 6 Peters states per strip: 224 states), issue 9.

Times, median of ``--repeats``:

* one eigen-decomposition of the linearised system ``A v = s E v`` at a deformed equilibrium
  (20 N tip load, 28 m/s): scipy's generalised QZ (``eig(A, E)``) with the BLAS threads as they
  are, QZ with one BLAS thread, and what :meth:`FlexibleWing.eigenvalues` does now (one LU of
  ``E``, Hessenberg QR of ``E^-1 A``, one thread), with the largest difference of the flutter-range
  roots between the last two;
* the whole ``nonlinear_flutter(wing)`` of the CLI command (default sweep 14-40 m/s, Brent
  refinement of flutter and divergence), wall and process CPU time, and its result.

Run:  python benchmarks/beam_flutter.py [--repeats 3]
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg as sla
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import header, median_time  # noqa: E402

import aerotrim as at  # noqa: E402
from aerotrim.beam.aeroelastic import nonlinear_flutter  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    header("aerotrim benchmark: nonlinear flutter of the Patil wing, 16 elements (issue 9)")
    wing = at.load("patil_hale_wing_nonlinear")
    eq = wing.equilibrium(speed=28.0, tip_force=20.0)
    E, A = wing.linearize_equilibrium(eq)
    print(f"pencil {A.shape[0]} x {A.shape[0]}, cond(E) = {np.linalg.cond(E):.2e}")
    t_qz, _ = median_time(lambda: sla.eig(A, E), args.repeats)
    with threadpool_limits(1):
        t_qz1, (w_qz, _) = median_time(lambda: sla.eig(A, E), args.repeats)
    t_std, (w_std, _) = median_time(lambda: wing.eigenvalues(eq), args.repeats)
    osc = w_qz[(w_qz.imag > 1e-2) & (np.abs(w_qz) < 200.0)]
    diff = max(np.min(np.abs(w_std - x)) / abs(x) for x in osc)
    print(f"one eigen-decomposition: QZ {t_qz * 1e3:.1f} ms (BLAS threads as set), QZ 1 thread "
          f"{t_qz1 * 1e3:.1f} ms, E^-1 A 1 thread {t_std * 1e3:.1f} ms "
          f"(ratios {t_qz / t_std:.1f}x, {t_qz1 / t_std:.1f}x); flutter-range roots agree to {diff:.1e}")

    cpu = []

    def run():
        t0 = time.process_time()
        res = nonlinear_flutter(wing)
        cpu.append(time.process_time() - t0)
        return res
    t_fl, res = median_time(run, args.repeats)
    print(f"nonlinear_flutter (CLI default sweep): {t_fl:.2f} s wall, {np.median(cpu):.2f} s CPU "
          f"(median of {max(args.repeats, 3)}); flutter {res.flutter_speed:.3f} m/s at "
          f"{res.flutter_frequency:.3f} rad/s ({res.flutter_mode}), divergence "
          f"{res.divergence_speed:.3f} m/s; before issue 9: 26-29 s (issue text)")


if __name__ == "__main__":
    main()
