"""Lag-root optimisation: nonlinear least squares over ``R``, ``D`` and ``E`` with exact CasADi Jacobians.

The weighted error of Eq. 31 is minimised over the lag roots (parametrised ``r_m = -exp(theta_m)`` so
they stay negative) together with ``D`` and ``E``; the ``A0, A1, A2`` coefficients are eliminated
exactly (variable projection with the constant projectors of :mod:`aerotrim.rfa.lsq`, so the
constraints stay satisfied). The solver is Levenberg-Marquardt (damped Gauss-Newton) on the CasADi
residual and its exact Jacobian, started from the alternating solution; a step is accepted only if
it lowers the error, so the result is never worse than the start.

This is ``root_optimiser="lm"`` of :func:`aerotrim.rfa.minimum_state`, kept for comparison; the
default is the variable projection of :mod:`aerotrim.rfa.varpro` (``E`` eliminated, several times
faster, the same or a lower error).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["optimise_roots"]


def _residual_function(prob, n_a):
    n_r, n_c = prob.Qr.shape[:2]
    m = 2 * prob.k.size
    theta = ca.SX.sym("theta", n_a)
    Dv = ca.SX.sym("D", n_r * n_a)
    Ev = ca.SX.sym("E", n_a * n_c)
    D = ca.reshape(Dv, n_r, n_a)
    E = ca.reshape(Ev, n_a, n_c)
    r = -ca.exp(theta)
    k = ca.DM(prob.k)
    cols = []
    for a in range(n_a):
        den = k ** 2 + r[a] ** 2
        re, im = k ** 2 / den, -k * r[a] / den
        cols.append(ca.reshape(ca.horzcat(re, im).T, m, 1))
    g = ca.horzcat(*cols)                                            # (2n_k, n_a)
    gc = ca.vertcat(*[g[2 * l + part, :] for l, part in prob.rows]) if prob.rows else None
    res = []
    for i in range(n_r):
        for j in range(n_c):
            H = g if gc is None else g - ca.DM(prob.phiP[i, j]) @ gc
            v = D[i, :].T * E[:, j]
            lag = prob.Wr[i, j] * (H @ v)
            res.append(ca.DM(prob.Pi[i, j]) @ lag - prob.y_perp[i, j])
    res = ca.vertcat(*res)
    x = ca.vertcat(theta, Dv, Ev)
    f = ca.Function("rfa_residual", [x], [res])
    fj = ca.Function("rfa_residual_jac", [x], [res, ca.jacobian(res, x)])
    return f, fj


def optimise_roots(prob, roots, D, E, max_iter=200, tol=1e-12, bounds=None):
    """Minimise the weighted error over roots, D and E; returns ``(roots, D, E, err2_start, err2)``.

    Parameters
    ----------
    prob : aerotrim.rfa.lsq.Problem
    roots : array (n_a,) of negative floats
    D, E : arrays (n_r, n_a), (n_a, n_c)
        Start (the alternating solution).
    bounds : (float, float) or None
        Range of ``|r|`` a step may not leave (default ``1e-3 k_max`` to ``20 k_max``): a root
        running to 0 or infinity only mimics an ``A0`` or ``A1`` term.
    """
    kmax = float(prob.k.max())
    lo, hi = (1e-3 * kmax, 20.0 * kmax) if bounds is None else bounds
    lo, hi = min(lo, np.abs(roots).min()), max(hi, np.abs(roots).max())
    roots = np.asarray(roots, float)
    n_a = roots.size
    n_r, n_c = prob.Qr.shape[:2]
    f, fj = _residual_function(prob, n_a)
    x = np.concatenate([np.log(-roots), np.asarray(D, float).ravel(order="F"),
                        np.asarray(E, float).ravel(order="F")])
    r, J = (np.asarray(v) for v in fj(x))
    r = r.ravel()
    cost0 = cost = float(r @ r)
    mu = 1e-3
    for _ in range(max_iter):
        A = J.T @ J
        grad = J.T @ r
        scale = np.diag(A) + 1e-12 * max(np.diag(A).max(), 1e-300)
        improved = False
        for _ in range(30):
            try:
                dx = -np.linalg.solve(A + mu * np.diag(scale), grad)
            except np.linalg.LinAlgError:
                mu *= 10
                continue
            mag = np.exp(x[:n_a] + dx[:n_a])
            if np.any(mag < lo) or np.any(mag > hi):
                mu *= 4.0
                continue
            r_new = np.asarray(f(x + dx)).ravel()
            c_new = float(r_new @ r_new)
            if np.isfinite(c_new) and c_new < cost:
                improved = True
                break
            mu *= 4.0
        if not improved:
            break
        x = x + dx
        rel = (cost - c_new) / max(cost, 1e-300)
        cost = c_new
        mu = max(mu / 3.0, 1e-12)
        r, J = (np.asarray(v) for v in fj(x))
        r = r.ravel()
        if rel < tol or cost < 1e-28:
            break
    theta = x[:n_a]
    Dn = x[n_a:n_a + n_r * n_a].reshape((n_r, n_a), order="F")
    En = x[n_a + n_r * n_a:].reshape((n_a, n_c), order="F")
    return -np.exp(theta), Dn, En, cost0, cost
