"""Time the doublet-lattice GAFs of the Goland wing: 16 x 26 panels, the 20 reduced frequencies of
``aerotrim.ase.flutter.DEFAULT_K``, and where the time goes (panelaero's kernel and VLM vs our assembly).

    python benchmarks/dlm.py            # add --no-baseline to skip panelaero's own calc_Qjjs route

Prints the time per k and in total (medians of repeats), the fraction spent inside panelaero, and,
for one k, panelaero's own ``DLM.calc_Qjjs`` (the route aerotrim used before: geometry rebuilt per
k, kernel on every panel pair of the mirrored 2n x 2n system, 2n x 2n inverse) with the largest
difference of the two ``Q_jj``.
"""

import sys
import time

import numpy as np
from _common import header, median_time

import aerotrim as at
from aerotrim.aero import dlm
from aerotrim.ase.flutter import DEFAULT_K

N_CHORD, N_SPAN = 16, 26


class _Timer:
    """Wrap a panelaero function and add up the wall time spent inside it."""

    def __init__(self, module, name):
        self.module, self.name, self.f = module, name, getattr(module, name)
        self.total = 0.0

    def __call__(self, *a, **kw):
        t = time.perf_counter()
        try:
            return self.f(*a, **kw)
        finally:
            self.total += time.perf_counter() - t

    def __enter__(self):
        setattr(self.module, self.name, self)
        return self

    def __exit__(self, *exc):
        setattr(self.module, self.name, self.f)


def main(baseline=True):
    header(f"Doublet-lattice GAFs, Goland wing, {N_CHORD} x {N_SPAN} panels (root mirrored), "
           f"{DEFAULT_K.size} reduced frequencies")
    from panelaero import DLM, VLM
    wing = at.load("goland_wing")
    wing.modal
    b = wing.semichord
    grid = dlm.rectangular_grid(wing.semi_span, wing.chord, N_CHORD, N_SPAN)

    t_total, g = median_time(lambda: dlm.gaf(wing, DEFAULT_K, n_chord=N_CHORD, n_span=N_SPAN,
                                             progress=False), repeats=3)

    # the same work in its parts, with the time inside panelaero added up
    with _Timer(VLM, "calc_Ajj") as vlm_t, _Timer(DLM, "kernelfunction") as ker_t:
        t_lat, lat = median_time(lambda: dlm.Lattice(grid, 0.0, True), repeats=3)
        vlm_per_build = vlm_t.total / 3
        print(f"  geometry + steady VLM, once      {t_lat:7.3f} s  (panelaero VLM {vlm_per_build:.3f} s; "
              f"{lat.n_distinct} distinct of {lat.n_pairs} receiver-sender pairs)")
        ker_t.total = 0.0
        per_k, inside = [], []
        print("   k        AIC (s)    in panelaero kernel (s)")
        for kr in DEFAULT_K:
            k0 = ker_t.total
            t, _ = median_time(lambda: lat.aic(kr / b), repeats=3)
            kern = (ker_t.total - k0) / 3
            per_k.append(t)
            inside.append(kern)
            print(f"   {kr:5.2f}    {t:8.4f}   {kern:8.4f}")
    ours = sum(per_k) - sum(inside) + (t_lat - vlm_per_build)
    pan = sum(inside) + vlm_per_build
    print(f"  total dlm.gaf (20 k, median)     {t_total:7.3f} s")
    print(f"  sum of the parts                 {t_lat + sum(per_k):7.3f} s: inside panelaero "
          f"{pan:.3f} s ({100 * pan / (pan + ours):.0f} %), our assembly/solves {ours:.3f} s")

    if baseline:
        kr = 0.5
        ag = {key: (grid[key].copy() if isinstance(grid[key], np.ndarray) else grid[key])
              for key in dlm._GRID_KEYS}
        with dlm._quiet(), np.errstate(all="ignore"):
            t_old, q_old = median_time(lambda: DLM.calc_Qjjs(ag, [0.0], [kr / b], xz_symmetry=True)[0, 0],
                                       repeats=3)
        q_new = lat.qjj(kr / b)
        diff = np.abs(q_new - q_old).max() / np.abs(q_old).max()
        ours_k = per_k[list(DEFAULT_K).index(kr)]
        print(f"  panelaero calc_Qjjs, one k={kr}   {t_old:7.3f} s per k (the route before: "
              f"about {t_old * DEFAULT_K.size:.0f} s for 20 k); ours {ours_k:.3f} s + inverse; "
              f"max |dQ_jj|/|Q_jj| = {diff:.1e}")
        print(f"  speed-up for the 20 k            {t_old * DEFAULT_K.size / t_total:7.1f} x")


if __name__ == "__main__":
    main(baseline="--no-baseline" not in sys.argv[1:])
