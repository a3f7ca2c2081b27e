"""Free-flying flexible aircraft (issue 11, seed 001 Helios): build and solve costs against elements.

For each element count per member (``--elements``; the issue's list is 4 8 16):

* the size of the problem (states, trim unknowns, operations of the residual) and ``at.load``;
* the *build* of the first trim (the exact Jacobians of the residual, ``residual_jacobian``, then
  the Newton solver) in CPU and wall seconds, and of the first linearisation after it;
* the trim *solve* from cold (the undeformed aircraft, payload 0) and from the neighbouring payload
  (150 kg from the secant predictor of the 100 and 140 kg trims), median of repeats, with iterations
  and Jacobian evaluations, against scipy ``fsolve`` (MINPACK hybrd, forward-difference Jacobian)
  given the same prebuilt residual (a compiled CasADi Function called through preallocated
  buffers), the same start and the same tolerance on the same norm: fsolve is stopped, and timed,
  at the first residual with ``max |g| <= 1e-10``; aerotrim's Newton goes on to 1e-12. A start from
  which fsolve does not get there is reported with its status and best residual, and the
  comparison is repeated from a 1 kg step (141 kg from the 140 kg trim);
* the exact linearisation (``at.linearize``, cached) against central differences of the same
  ``model.dynamics`` Function (time, largest difference relative to the largest entry of ``A``).

Elements above ``--build-limit`` get only what needs no exact Jacobian (load, residual size and
cost, the cost of one finite-difference Jacobian) and the measured growth of the build.
Timings are medians of ``--repeat`` runs (at least 3); the load average is printed with every table.

Run:  python benchmarks/flexible_aircraft.py [--elements 2 4 8] [--repeat 3] [--build-limit 8]

Measured (one run of ``--elements 2 4 8 16 --build-limit 8``, 2 cores shared, load 3-5.6):
``at.load("helios")`` 0.75 s. At 4 / 8 elements per member (205 / 397 states, 411 / 795 trim
unknowns): first trim 19.7 / 74.3 s CPU (the residual Jacobians, 8.2e6 / 2.85e7 operations), first
linearisation after it 5.2 / 14.6 s CPU; one exact Jacobian 65 / 223 ms against 427 / 2082 ms for
one forward-difference Jacobian; 150 kg from the 140 kg trim (predictor) 5 chord steps with one
Jacobian, 0.084 / 0.23 s, fsolve with MINPACK's differences fails (ier=5, no progress from the
start), with a max(|z|, 1) step it takes 1.26 / 4.26 s (x15 / x19); with the 140 kg Jacobian kept,
8 steps and no Jacobian, 0.020 / 0.029 s (fsolve given that Jacobian x62 / x147); cold trim 10
steps, 2 Jacobians, 0.20 / 0.47 s, fsolve (MINPACK, converges) x3.3 / x6.3; at.linearize
0.09 / 0.30 s against central differences 5.8 / 36 s, max relative difference 1.7e-10 / 1.9e-9.
The build grows about 3.7x per doubling of the elements from 4 to 8.

16 per member (one run of ``--elements 16 --build-limit 16``, 2 cores shared, load 1.8-3.3): 781
states, 1563 trim unknowns, residual 1.08e6 operations (2.6 ms), at.load 2.4 s; build 261 s CPU
(1.05e8 operations: x3.5 over 8 elements), first linearisation after it 16.6 s CPU; one exact
Jacobian 540 ms against 4134 ms for one forward-difference Jacobian; cold trim 10 steps, 2
Jacobians, 1.20 s, fsolve x6.1 (MINPACK) / x11 (max(|z|, 1) step); 150 kg from 140 kg (predictor) 5
steps, 1 Jacobian, 0.67 s, fsolve with MINPACK's differences fails (ier=5), with a max(|z|, 1) step
x22; with the 140 kg Jacobian kept 8 steps, 0.063 s (x236); at.linearize 0.91 s against central
differences 193 s (x213), max relative difference 1.9e-8.
"""

import argparse
import os
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import header, median_time  # noqa: E402

import aerotrim as at  # noqa: E402
from aerotrim.aircraft.flexible import _extrapolate, trim, trim_payload  # noqa: E402
from aerotrim.linearize import jacobians  # noqa: E402
from aerotrim.numerics import CHORD_RATE, Buffered  # noqa: E402
from aerotrim.trim import TrimProblem  # noqa: E402

LEVEL = at.LevelFlight(speed=12.192, altitude=0.0)
TOL = 1e-10


class _Reached(Exception):
    pass


def load():
    return f"load {os.getloadavg()[0]:.2f}"


def timed(fn):
    """``(result, cpu s, wall s)`` of one call."""
    c0, w0 = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.process_time() - c0, time.perf_counter() - w0


def problem(ac, payload, start):
    """``(newton, theta, zf0, comp)`` of the trim at ``payload`` from ``start`` (a TrimResult-like
    guess or None for the cold start)."""
    tp = TrimProblem(ac, LEVEL, {"payload": payload})
    if start is not None:
        tp.warm_start(start)
    comp = tp._structure()
    theta = tp._theta(comp)
    zf0 = np.minimum(np.maximum(tp._initial([])[comp.free_idx], comp.lbf), comp.ubf)
    return comp.newton, theta, zf0, comp


def fsolve_run(g, zf0, theta, fprime=None):
    """scipy fsolve on the buffered residual, stopped at max |g| <= TOL:
    ``(reached, nfev, best max |g|, message)``; ``nfev`` counts every residual evaluation
    (those of the difference Jacobians included)."""
    from scipy.optimize import fsolve
    state = {"nfev": 0, "best": np.inf}

    def fun(z):
        r = g(z, theta)[0]
        state["nfev"] += 1
        m = float(np.max(np.abs(r)))
        state["best"] = min(state["best"], m)
        if m <= TOL:
            raise _Reached
        return r
    jac = None if fprime is None else (lambda z: fprime(fun, z))
    try:
        _, info, ier, msg = fsolve(fun, zf0, fprime=jac, full_output=True, xtol=1e-14)
    except _Reached:
        return True, state["nfev"], state["best"], "reached max |g| <= 1e-10"
    return False, state["nfev"], state["best"], f"ier={ier}: {' '.join(msg.split())}"


def forward_differences(fun, z):
    """Forward-difference Jacobian with the step ``sqrt(eps) max(|z_j|, 1)`` (MINPACK's own step
    ``sqrt(eps) |z_j|`` is round-off for the 1e-17 entries that exact zeros become in a warm start)."""
    f0 = fun(z)
    J = np.empty((f0.size, z.size))
    for j in range(z.size):
        h = 1.4901161193847656e-08 * max(abs(z[j]), 1.0)
        zj = z.copy()
        zj[j] += h
        J[:, j] = (fun(zj) - f0) / h
    return J


def first_then_fd(J0):
    """fprime for fsolve: ``J0`` at the first call (the Jacobian aerotrim reuses), then forward
    differences."""
    calls = []

    def fprime(fun, z):
        calls.append(1)
        return J0 if len(calls) == 1 else forward_differences(fun, z)
    return fprime


def compare(label, ac, payload, start, repeat, rows, lu=None, J0=None):
    """aerotrim's trim against fsolve from one start; appends a row. ``lu`` (with ``J0``, the
    matrix it factorises): the chord Newton starts from that Jacobian, and fsolve is given it."""
    import scipy.linalg as sl
    newton, theta, zf0, _ = problem(ac, payload, start)

    def setup():
        newton._lu = lu
    t_at, op = median_time(lambda: trim(ac, LEVEL, guess=start, parameters={"payload": payload}),
                           repeat, setup=setup)
    setup()
    r = newton.solve_damped(zf0, theta, newton.tol, accept=TOL, reuse=True, chord_rate=CHORD_RATE)
    assert r.iterations == op.iterations and sl.norm(r.z - zf0) > 0
    fs = []
    variants = [("MINPACK differences", None), ("differences, step max(|z|,1)", forward_differences)]
    if J0 is not None:
        variants.append(("given the reused Jacobian", first_then_fd(J0)))
    for name, fprime in variants:
        t_fs, res = median_time(lambda: fsolve_run(newton._g, zf0, theta, fprime), repeat)
        fs.append((name, t_fs) + res)
    rows.append((label, op.solver, op.iterations, r.jacobians, t_at, fs))


def case(E, repeat, build_limit):
    out = {"elements": E}
    t_load, ac = median_time(lambda: at.load("helios", elements=E), repeat)
    n_str = ac.structure.n_strains
    res = ac.residual
    out.update(states=ac.nx, strains=n_str, load=t_load, residual_ops=res.n_instructions())
    tp = TrimProblem(ac, LEVEL)
    comp = tp._structure()                  # the trim residual (no Jacobian yet)
    theta, zf0 = tp._theta(comp), tp._initial([])[comp.free_idx]
    g = Buffered(ca.Function("trim_g", [comp._zf, comp.theta], [comp._g_eq]))
    out["residual eval"] = median_time(lambda: g(zf0, theta), max(repeat, 5))[0]
    nz = len(comp.free_idx)
    print(f"\n--- {E} elements per member: {ac.nx} states, {n_str} strains, residual "
          f"{out['residual_ops']:.3g} operations, {out['residual eval'] * 1e3:.2f} ms per "
          f"evaluation, at.load {t_load:.2f} s ({load()})")
    if E > build_limit:
        print(f"    exact Jacobian not built (--build-limit {build_limit}); one forward-difference "
              f"Jacobian of the {nz} trim unknowns costs {nz} residuals = "
              f"{nz * out['residual eval']:.2f} s")
        out["fd jacobian"] = nz * out["residual eval"]
        return out
    # ---- build: the first trim (residual Jacobians + Newton), then the first linearisation
    (_, c_rj, w_rj) = timed(ac.residual_jacobian)
    out["jacobian_ops"] = ac.residual_jacobian().n_instructions()
    cold, c_tr, w_tr = timed(lambda: trim(ac, LEVEL))
    lin, c_li, w_li = timed(lambda: at.linearize(ac, cold))
    out.update(build_jac_cpu=c_rj, build_jac_wall=w_rj, build_trim_cpu=c_rj + c_tr,
               build_trim_wall=w_rj + w_tr, build_lin_cpu=c_li, build_lin_wall=w_li)
    newton = comp.newton
    J_eval = median_time(lambda: newton._gj(zf0, theta), repeat)[0]
    out["jacobian eval"] = J_eval
    out["fd jacobian"] = nz * out["residual eval"]
    print(f"    build ({load()}): residual Jacobians {c_rj:.1f} s CPU / {w_rj:.1f} s wall "
          f"({out['jacobian_ops']:.3g} operations), first trim in all {c_rj + c_tr:.1f} s CPU / "
          f"{w_rj + w_tr:.1f} s wall, first linearisation after it {c_li:.1f} s CPU / {w_li:.1f} s wall")
    print(f"    one exact Jacobian of the {nz} trim unknowns {J_eval * 1e3:.0f} ms, "
          f"one forward-difference Jacobian {out['fd jacobian'] * 1e3:.0f} ms "
          f"(x{out['fd jacobian'] / J_eval:.1f})")
    # ---- trims against fsolve
    prev = trim_payload(ac, LEVEL, [0.0, 50.0, 100.0, 140.0], guess=cold)
    pred = _extrapolate(prev[-2], prev[-1], 100.0, 140.0, 150.0)
    pred1 = _extrapolate(prev[-2], prev[-1], 100.0, 140.0, 141.0)
    import scipy.linalg as sl
    g140, J140 = newton._gj(np.concatenate([prev[-1].xdot, prev[-1].x, prev[-1].u])[comp.free_idx],
                            problem(ac, 140.0, None)[1])
    lu140 = sl.lu_factor(J140)
    rows = []
    compare("cold, payload 0", ac, 0.0, None, repeat, rows)
    compare("150 kg from 140 (predictor)", ac, 150.0, pred, repeat, rows)
    compare("150 kg, Jacobian of the 140 trim", ac, 150.0, pred, repeat, rows, lu140, J140)
    compare("150 kg from 140 (no predictor)", ac, 150.0, prev[-1], repeat, rows)
    compare("141 kg from 140 (predictor)", ac, 141.0, pred1, repeat, rows)
    print(f"    trim solve, median of {max(repeat, 3)} ({load()}); aerotrim: chord Newton steps "
          f"(it) and exact Jacobians (jac); fsolve stopped at max |g| <= {TOL:g}:")
    for label, solver, it, nj, t_at, fs in rows:
        print(f"    {label:<34s} aerotrim {solver} {it:2d} it {nj} jac {t_at:8.4f} s")
        for name, t_fs, ok, nfev, best, msg in fs:
            verdict = f"x{t_fs / t_at:6.1f}" if ok else f"failed ({msg}), best max |g| {best:.2e}"
            print(f"    {'':<34s}   fsolve, {name:<29s} {t_fs:8.4f} s {nfev:5d} residuals  {verdict}")
        ok = [t for _, t, good, *_ in fs if good]
        out[f"trim {label}"] = t_at
        out[f"ratio {label}"] = min(ok) / t_at if ok else float("nan")
        out[f"it {label}"] = it
    # ---- exact linearisation against central differences of the same dynamics Function
    op = trim(ac, LEVEL, guess=pred, parameters={"payload": 150.0})
    t_lin = median_time(lambda: at.linearize(ac, op), repeat)[0]
    f = Buffered(ac.dynamics)                     # built outside the timing (same for both)
    x0, u0, p0 = op.x, op.u, op.p

    def central():
        A = np.empty((ac.nx, ac.nx))
        for j in range(ac.nx):
            h = 1e-6 * max(1.0, abs(x0[j]))
            xp, xm = x0.copy(), x0.copy()
            xp[j] += h
            xm[j] -= h
            A[:, j] = (f(xp, u0, p0)[0] - f(xm, u0, p0)[0]) / (2 * h)
        return A
    t_fd, A_fd = median_time(central, repeat)
    Jf = [np.asarray(v) for v in jacobians(ac)(op.xdot, op.x, op.u, op.p)[:2]]
    A_ex = -np.linalg.solve(Jf[0], Jf[1])
    err = float(np.abs(A_fd - A_ex).max() / np.abs(A_ex).max())
    out.update(linearize=t_lin, central=t_fd, lin_err=err)
    print(f"    linearisation ({load()}): at.linearize {t_lin:.3f} s, central differences of "
          f"model.dynamics ({2 * ac.nx} evaluations) {t_fd:.3f} s (x{t_fd / t_lin:.1f}), "
          f"max |A_fd - A| / max |A| = {err:.1e}")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, nargs="+", default=[2, 4, 8, 16])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--build-limit", type=int, default=4,
                    help="largest elements per member whose exact Jacobians are built")
    args = ap.parse_args()
    header("Helios (seed 001) free-flying flexible aircraft: build and solve costs against elements")
    t_load, _ = median_time(lambda: at.load("helios"), args.repeat)
    print(f"at.load('helios') median {t_load:.3f} s (goal < 5 s; {load()})")
    rows = [case(E, args.repeat, args.build_limit) for E in args.elements]
    print(f"\ngrowth against {rows[0]['elements']} elements per member ({load()}):")
    keys = ["states", "residual_ops", "residual eval", "fd jacobian", "jacobian_ops",
            "build_trim_cpu", "build_lin_cpu", "jacobian eval", "trim 150 kg from 140 (predictor)",
            "linearize"]
    base = rows[0]
    print(f"    {'':<34s}" + "".join(f"{r['elements']:>10d}" for r in rows))
    for k in keys:
        vals = [f"{r[k] / base[k]:10.2f}" if k in r and k in base else f"{'-':>10s}" for r in rows]
        print(f"    {k:<34s}" + "".join(vals))


if __name__ == "__main__":
    main()
