"""Cost of the strain-based beam against the element count (issues 6 and 9).

For 8, 16, 32, 64 elements of a cantilever (Patil wing section), median of ``--repeat`` runs: time
to build the CasADi Functions of the bare structure (kinematics h(eps), generalised mass
M(eps) = J^T Q J) and of the static problem, both the SX residual with its previous exact Jacobian
(``static_residual_function``: symbolic up to 96 strains, mapped forward mode beyond) and the chain
recursion Newton now uses (``static_tangent``); one evaluation of M(eps), of each residual and of
each Jacobian; a nonlinear static solve (tip dead load P L^2/EI = 5, Newton with the exact
Jacobian) with its iteration count. Every cost is also printed as a ratio to the 8-element
baseline (O(N) growth gives 2x/4x/8x, O(N^2) 4x/16x/64x).

Run:  python benchmarks/beam.py [--max-elements 64] [--repeat 5]
"""

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import header, median_time  # noqa: E402

from aerotrim.beam import BeamStructure, Member, PointLoad, Section, solve_static  # noqa: E402
from aerotrim.beam.linear import mass_matrix  # noqa: E402
from aerotrim.beam.statics import static_residual_function, static_tangent  # noqa: E402


def case(n, repeat):
    L, EI = 16.0, 2e4
    sec = Section.isotropic(EA=1e9, GJ=1e4, EI_flap=EI, EI_chord=4e6, mass=0.75, inertia=0.1)
    load = [PointLoad("wing", -1, force=[0.0, 0.0, 5.0 * EI / L ** 2])]

    def fresh():
        return BeamStructure([Member("wing", L, n, sec)])
    beam = fresh()
    t_build_h, fns = median_time(lambda: fresh().functions(), repeat)
    t_build_r, (fun, jac, _) = median_time(lambda: static_residual_function(beam, load), repeat)
    t_build_t, _ = median_time(lambda: static_tangent(fresh(), load), repeat)
    T = static_tangent(beam, load)
    eps = np.random.default_rng(0).normal(scale=1e-2, size=beam.n_strains)
    t_mass, _ = median_time(lambda: mass_matrix(beam, eps), repeat)
    t_res, _ = median_time(lambda: fun(eps, 1.0), repeat)
    t_jac, J_old = median_time(lambda: jac(eps, 1.0), repeat)
    t_res_t, _ = median_time(lambda: T.residual(eps, 1.0), repeat)
    t_jac_t, (_, J) = median_time(lambda: T.residual_and_jacobian(eps, 1.0), repeat)
    assert np.abs(J - np.asarray(J_old)).max() <= 1e-11 * np.abs(J).max()
    t_solve, sol = median_time(lambda: solve_static(beam, load), repeat)
    tip = sol.position("wing")
    return {"elements": n, "strains": beam.n_strains, "build h/J/M": t_build_h,
            "build SX r+J": t_build_r, "build chain": t_build_t, "eval M(eps)": t_mass,
            "SX residual": t_res, "SX Jacobian": t_jac, "chain residual": t_res_t,
            "chain r+J": t_jac_t, "static solve": t_solve, "iterations": sol.iterations,
            "w/L": tip[2] / L}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-elements", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    header("aerotrim benchmark: strain-based cantilever against the element count")
    rows = [case(n, args.repeat) for n in (8, 16, 32, 64) if n <= args.max_elements]
    keys = ["build h/J/M", "build SX r+J", "build chain", "eval M(eps)", "SX residual",
            "SX Jacobian", "chain residual", "chain r+J", "static solve"]
    print(f"{'elements':>8s} {'strains':>7s} " + " ".join(f"{k:>21s}" for k in keys)
          + f" {'Newton it':>9s} {'w/L':>8s}")
    base = rows[0]
    for r in rows:
        print(f"{r['elements']:8d} {r['strains']:7d} "
              + " ".join(f"{r[k] * 1e3:10.2f} ms ({r[k] / base[k]:5.1f}x)" for k in keys)
              + f" {r['iterations']:9d} {r['w/L']:8.5f}")
    print("ratios are against 8 elements; O(N) growth gives 2x/4x/8x, O(N^2) 4x/16x/64x "
          "(the elastica answer for P L^2/EI = 5 is w/L = 0.71379)")


if __name__ == "__main__":
    main()
