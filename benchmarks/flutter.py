"""Time a 200-speed flutter sweep of the Goland wing by p-k and by state-space eigenvalues.

Prints both times (medians of repeats, interleaved so that both methods see the same machine load),
their ratio (p-k time / state-space time) and where the state-space time goes, in one run::

    python benchmarks/flutter.py

p-k is the unchanged baseline method (Theodorsen strip GAFs, per-speed k iteration, MAC tracking).
The state-space sweep is timed warm (its model and Jacobians are built once per wing and kept, the
"build once, solve many" use) and cold (first sweep of a freshly loaded wing, model build included).
"""

import statistics

import numpy as np
from _common import header, median_time

import aerotrim as at
from aerotrim.aeroelastic import statespace as ss_mod
from aerotrim.aeroelastic.tracking import check_speeds

SPEEDS = (50.0, 250.0, 200)
ROUNDS = 3


def main():
    header(f"Goland wing flutter sweep, {SPEEDS[2]} speeds: p-k (Theodorsen) vs state-space (Peters N=6)")
    wing = at.load("goland_wing")
    wing.aero_matrices   # build the strip matrices once (shared by both methods)
    pk = lambda: at.flutter(wing, method="pk", aero="theodorsen", speeds=SPEEDS)
    ss = lambda: at.flutter(wing, method="state-space", aero="peters", speeds=SPEEDS)
    fresh = {}

    def new_wing():
        fresh["w"] = at.load("goland_wing")
        fresh["w"].aero_matrices
    ss_cold = lambda: at.flutter(fresh["w"], method="state-space", aero="peters", speeds=SPEEDS)
    ss()                                     # warm the caches and CasADi's map

    def pk_one_thread():                     # p-k as is, but with BLAS limited to one thread
        with ss_mod._blas_threads(1):
            return pk()
    t_pk, t_pk1, t_ss, t_cold = [], [], [], []
    for _ in range(ROUNDS):                  # interleaved rounds: same load for every method
        t, r_pk = median_time(pk, repeats=3)
        t_pk.append(t)
        t, _ = median_time(pk_one_thread, repeats=3)
        t_pk1.append(t)
        t, r_ss = median_time(ss, repeats=5)
        t_ss.append(t)
        t, _ = median_time(ss_cold, repeats=3, setup=new_wing)
        t_cold.append(t)
    t_pk, t_pk1, t_ss, t_cold = (statistics.median(x) for x in (t_pk, t_pk1, t_ss, t_cold))
    print(f"  p-k (Theodorsen)              {t_pk:8.3f} s   V_F = {r_pk.flutter_speed:.6f} m/s "
          f"({r_pk.flutter_mode})")
    print(f"  p-k, BLAS limited to 1 thread {t_pk1:8.3f} s   (the ratio uses the faster p-k)")
    t_pk = min(t_pk, t_pk1)
    print(f"  state-space (Peters N=6) warm {t_ss:8.3f} s   V_F = {r_ss.flutter_speed:.6f} m/s "
          f"({r_ss.flutter_mode})")
    print(f"  state-space, cold (build)     {t_cold:8.3f} s")
    print(f"  ratio p-k / state-space       {t_pk / t_ss:8.2f} warm, {t_pk / t_cold:.2f} cold")

    # where the warm state-space time goes (BLAS limited to 1 thread inside the sweep)
    V = check_speeds(SPEEDS)
    sw = ss_mod.sweep_for(wing, "peters", 6)
    seeds = ss_mod._seeds(wing.modal)
    with ss_mod._blas_threads(1):
        from threadpoolctl import threadpool_info
        inside = ", ".join(f"{p['internal_api']}:{p['num_threads']}" for p in threadpool_info())
        t_mat, (E, A) = median_time(lambda: sw.matrices_many(V, wing.density))
        t_std, S = median_time(lambda: sw.standard_form(E, A))
        t_eig, _ = median_time(lambda: np.linalg.eigvals(S))
        stats = {}
        t_trk, roots = median_time(lambda: ss_mod._track_continuation(sw, V, wing.density, seeds, stats))
        t_mac, roots_mac = median_time(lambda: ss_mod._track_mac(sw, V, wing.density, seeds), repeats=3)
    print(f"  inside the sweep: threads [{inside}]")
    print(f"    matrices, one mapped CasADi call   {1e3 * t_mat:7.1f} ms")
    print(f"    standard form E^-1 A (stacked)     {1e3 * t_std:7.1f} ms")
    print(f"    stacked eigvals {S.shape}  {1e3 * t_eig:7.1f} ms")
    print(f"    continuation tracking, all above   {1e3 * t_trk:7.1f} ms "
          f"({stats['fallback_speeds']} speeds needed shapes)")
    print(f"    all-pairs MAC tracking (reference) {1e3 * t_mac:7.1f} ms, same roots: "
          f"{bool(np.allclose(roots, roots_mac, rtol=0, atol=1e-9 * abs(roots).max()))}")


if __name__ == "__main__":
    main()
