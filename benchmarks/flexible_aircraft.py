"""Free-flying flexible aircraft (issue 11, seed 001 Helios): trim, linearisation, cost per element.

For each element count per member (``--elements``, the issue's list is 4 8 16): the build of the
model, the cold trim (payload 0, from the nominal state: first call includes the CasADi build of the
cached trim problem), the warm trim from the neighbouring payload (150 kg from the 140 kg trim;
Newton iterations, median time), scipy ``fsolve`` (MINPACK hybrd, forward-difference Jacobian) on
the *same* square residual from the same start, the exact linearisation (``at.linearize``) against
central differences of ``model.dynamics`` (time and the largest relative difference), and
``at.load("helios")``. Ratios: fsolve / Newton (goal >= 5 at 8 elements), iterations from the
neighbour (goal <= 10), load time (goal < 5 s).

Run:  python benchmarks/flexible_aircraft.py [--elements 2 4] [--repeat 3]
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import header, median_time  # noqa: E402

import aerotrim as at  # noqa: E402
from aerotrim.aircraft.flexible import trim, trim_payload  # noqa: E402
from aerotrim.trim import TrimProblem  # noqa: E402

LEVEL = at.LevelFlight(speed=12.192, altitude=0.0)


def case(E, repeat):
    from scipy.optimize import fsolve
    t0 = time.perf_counter()
    ac = at.load("helios", elements=E)
    row = {"elements": E, "states": ac.nx, "load": time.perf_counter() - t0}
    t0 = time.perf_counter()
    cold = trim(ac, LEVEL)
    row["cold trim (build+solve)"] = time.perf_counter() - t0
    row["cold it"] = cold.iterations
    row["cold solve"] = cold.solve_time
    prev = trim_payload(ac, LEVEL, [0.0, 50.0, 100.0, 140.0], guess=cold)[-1]
    t_warm, warm = median_time(lambda: trim(ac, LEVEL, guess=prev, parameters={"payload": 150.0}),
                               repeat)
    row["warm it"], row["warm trim"] = warm.iterations, t_warm
    # the same square residual for fsolve, from the same start
    tp = TrimProblem(ac, LEVEL, {"payload": 150.0})
    tp.subject_to("elastic_steady", expr=ac.steady_equations)
    tp.warm_start(prev)
    comp = tp._structure()
    theta = tp._theta(comp)
    zf0 = tp._initial([])[comp.free_idx]
    post = comp.post
    fun = lambda z: np.asarray(post(z, theta)[0], float).ravel()
    t_fs, (zs, info, ier, _) = median_time(
        lambda: fsolve(fun, zf0, full_output=True, xtol=1e-12), repeat)
    row["fsolve+FD"], row["fsolve nfev"] = t_fs, info["nfev"]
    row["|r| fsolve"] = float(np.abs(fun(zs)).max())
    row["fsolve/newton"] = t_fs / t_warm
    # exact linearisation against central differences of the dynamics
    at.linearize(ac, warm)                                   # build outside the timing
    t_lin, lin = median_time(lambda: at.linearize(ac, warm), repeat)
    f = ac.dynamics
    x0, u0, p0 = warm.x, warm.u, warm.p

    def fd():
        A = np.zeros((ac.nx, ac.nx))
        for j in range(ac.nx):
            h = 1e-6 * max(1.0, abs(x0[j]))
            xp, xm = x0.copy(), x0.copy()
            xp[j] += h
            xm[j] -= h
            A[:, j] = (np.asarray(f(xp, u0, p0)).ravel() - np.asarray(f(xm, u0, p0)).ravel()) / (2 * h)
        return A
    t_fd, A_fd = median_time(fd, 3)
    A_ex = np.asarray(ca_jac(ac, x0, u0, p0))
    row["linearize"], row["central FD"] = t_lin, t_fd
    row["FD/exact"] = t_fd / t_lin
    row["max rel diff"] = float(np.abs(A_fd - A_ex).max() / np.abs(A_ex).max())
    return row


def ca_jac(ac, x, u, p):
    """Exact full-state Jacobian of the explicit dynamics, ``-F_xdot^-1 F_x`` from the exact
    Jacobians of the implicit residual at ``xdot = f(x)`` (to compare with central differences)."""
    import casadi as ca
    xd_s, x_s = ca.SX.sym("xd", ac.nx), ca.SX.sym("x", ac.nx)
    r = ac.residual(xd_s, x_s, ca.DM(u), ca.DM(p))
    J = ca.Function("J", [xd_s, x_s], [ca.jacobian(r, xd_s), ca.jacobian(r, x_s)])
    xd = np.asarray(ac.dynamics(x, u, p)).ravel()
    Fxd, Fx = (np.asarray(M, float) for M in J(xd, x))
    return -np.linalg.solve(Fxd, Fx)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, nargs="+", default=[2, 4])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    header("Helios (seed 001) free-flying flexible aircraft: trim, linearisation, cost per element")
    t_load, _ = median_time(lambda: at.load("helios"), 3)
    print(f"at.load('helios') median {t_load:.3f} s (goal < 5 s)")
    rows = [case(E, args.repeat) for E in args.elements]
    keys = list(rows[0])
    for k in keys:
        vals = "  ".join(f"{r[k]:>12.4g}" if isinstance(r[k], float) else f"{r[k]:>12}" for r in rows)
        print(f"{k:>24s}  {vals}")
    base = rows[0]
    for r in rows[1:]:
        print(f"cost x{r['elements'] / base['elements']:.0f} elements: warm trim "
              f"{r['warm trim'] / base['warm trim']:.2f}x, linearize {r['linearize'] / base['linearize']:.2f}x")


if __name__ == "__main__":
    main()
