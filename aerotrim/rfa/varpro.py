"""Lag-root optimisation of the minimum-state fit by variable projection (Golub-Pereyra).

For fixed lag roots ``R`` and left factor ``D`` the weighted error of Eq. 31 is *linear* in the right
factor ``E`` and in ``A0, A1, A2``: the ``A`` terms are eliminated with the constant projectors of
:mod:`aerotrim.rfa.lsq` (Eq. 32, constraints kept exact) and each column ``E_j`` is the solution of
a small least-squares problem. What is left is the projected residual (Golub & Pereyra 1973)

    r_j(R, D) = (I - X_j X_j^+) Y_j,    X_j = [T_1j g(R) diag(D_1); ...; T_nj g(R) diag(D_n)],

with ``g(R)`` the real lag basis (``2 n_k x n_a``), ``T_ij = Pi_ij W_ij (I - phiP_ij S)`` constant
(projector, weights and constraint elimination in one matrix), and ``Y_j`` the projected weighted data.
It is minimised over ``theta`` (``r_m = -exp(theta_m)``, so roots stay negative) and ``D`` only: the
``n_a n_c`` coefficients of ``E`` are gone, and so is the bilinear valley ``D -> D S``, ``E -> S^-1 E``
that makes the joint problem ill-conditioned (the diagonal scaling left in ``D`` is removed by
normalising the columns of ``D`` after each step; it does not change ``r``).

Exact derivatives: the residual, with ``E_j`` eliminated by the column-scaled normal equations, is one
CasADi MX expression; its Jacobian with respect to ``(theta, D)`` is CasADi's, i.e. the full
Golub-Pereyra derivative (not Kaufman's approximation). The CasADi Functions take the data as inputs,
so they are built once per problem shape and cached (mapped over GAF columns), never per iteration.
The solver is Levenberg-Marquardt on ``J'J``, then, once Gauss-Newton stalls (this is a large-residual
problem), damped Newton on the exact Hessian (CasADi's AD of the projected gradient); a step is taken
only if it lowers the error.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

__all__ = ["optimise_roots_vp", "projected_data", "vp_functions", "vp_functions_ad"]


def _projected_residual(theta, D, T, Y, k, n_k, n_r, n_a):
    """MX pieces of the projected residual of one column: ``(res, X_s, Ainv, s, e, G, Rep, Rep D, g)``."""
    m = 2 * n_k
    g = _lag_basis_mx(theta, k, n_k, n_a)
    G = ca.mtimes(T, g)                                               # (n_r*m, n_a)
    # row block i of X is G_i diag(D_i): X = G .* (Rep D), Rep = kron(I_n_r, 1_m) (sparse)
    Rep = ca.DM(ca.Sparsity.triplet(n_r * m, n_r, list(range(n_r * m)),
                                    [q // m for q in range(n_r * m)]), 1.0)
    RD = ca.mtimes(Rep, D)
    X = G * RD
    s = 1.0 / ca.sqrt(ca.sum1(X ** 2) + 1e-300)                       # column scaling (1 x n_a)
    Xs = X * ca.repmat(s, n_r * m, 1)
    Ainv = ca.solve(ca.mtimes(Xs.T, Xs) + 1e-14 * ca.DM.eye(n_a), ca.DM.eye(n_a))
    es = ca.mtimes(Ainv, ca.mtimes(Xs.T, Y))                          # scaled E_j
    res = Y - ca.mtimes(Xs, es)
    return res, Xs, Ainv, s, (es * s.T).T, G, Rep, RD, g        # e: E_j as a row (1 x n_a)


@lru_cache(maxsize=32)
def vp_functions(n_k, n_r, n_a):
    """CasADi Functions ``(cost, gauss_newton, newton)`` of one GAF column (cached by shape).

    Inputs ``theta (n_a)``, ``D (n_r x n_a)``, ``T_j (n_r*2n_k x 2n_k)``, ``Y_j (n_r*2n_k)``,
    ``k (n_k)``. ``cost`` gives ``||r_j||^2`` of the projected residual; ``gauss_newton`` gives
    ``||r_j||^2``, ``J_j' r_j`` and ``J_j' J_j`` with ``J_j`` the exact Jacobian of ``r_j`` with
    respect to ``[theta; vec(D)]`` (column-major ``vec``); ``newton`` also the exact Hessian of
    ``||r_j||^2 / 2`` (CasADi's AD of the gradient ``-e' (dX/dp)' r``, which is what ``J_j' r_j``
    reduces to because ``r`` is orthogonal to the range of ``X``). Call ``.map(n_c)``.

    ``J_j`` is the Golub-Pereyra derivative of ``r = (I - X X^+) Y``: for a parameter ``p``,
    ``dr/dp = -P (dX/dp) e - (X^+)' (dX/dp)' r`` (``P = I - X X^+``, ``e = X^+ Y`` the eliminated
    ``E_j``), assembled as matrix expressions: ``dX/dtheta_m`` is the column ``(T dg_m/dtheta_m) .*
    (Rep D_m)`` (``dg/dtheta`` by CasADi's AD), ``dX/dD_im`` the block ``i`` of column ``m`` of
    ``T g``. :func:`vp_functions_ad` is the same residual differentiated by CasADi throughout.
    """
    m = 2 * n_k
    nrm = n_r * m
    theta = ca.MX.sym("theta", n_a)
    D = ca.MX.sym("D", n_r, n_a)
    T = ca.MX.sym("T", nrm, m)
    Y = ca.MX.sym("Y", nrm)
    k = ca.MX.sym("k", n_k)
    res, Xs, Ainv, s, e, G, Rep, RD, g = _projected_residual(theta, D, T, Y, k, n_k, n_r, n_a)
    # dg/dtheta: column m of g depends on theta_m only
    dg = ca.reshape(ca.mtimes(ca.jacobian(ca.vec(g), theta), ca.DM.ones(n_a)), m, n_a)
    XA = ca.mtimes(Xs, Ainv)                                          # (X^+)' = XA diag(s)

    def perp(Z):
        return Z - ca.mtimes(XA, ca.mtimes(Xs.T, Z))

    ones = ca.DM.ones(nrm, 1)
    # theta columns: u_m = (T dg_m) .* (Rep D)_m
    U = ca.mtimes(T, dg) * RD
    J_th = -perp(U * ca.mtimes(ones, e)) - XA * ca.mtimes(ones, s * ca.mtimes(res.T, U))
    # D columns, index m n_r + i: w_im = G_m .* Rep_i
    W = ca.horzcat(*[ca.repmat(G[:, q], 1, n_r) * Rep for q in range(n_a)])
    e_rep = ca.vec(ca.repmat(e, n_r, 1)).T                            # e_m repeated n_r times
    wr = ca.vec(ca.mtimes(Rep.T, G * ca.repmat(res, 1, n_a))).T      # w_im . r
    XAs = ca.horzcat(*[ca.repmat(XA[:, q] * s[q], 1, n_r) for q in range(n_a)])
    J_d = -perp(W * ca.mtimes(ones, e_rep)) - XAs * ca.mtimes(ones, wr)
    jac = ca.horzcat(J_th, J_d)
    cost = ca.sumsqr(res)
    JtJ = ca.mtimes(jac.T, jac)
    # the gradient of ||r||^2 / 2 in the simplified form -e' dX' r (P r = r, X^+ r = 0), and
    # its exact Jacobian by CasADi's AD: the Hessian of ||r||^2 / 2
    wr = ca.mtimes(Rep.T, G * ca.repmat(res, 1, n_a))                # w_im . r  (n_r x n_a)
    grad = ca.vertcat(-(e * ca.mtimes(res.T, U)).T, -ca.vec(wr * ca.repmat(e, n_r, 1)))
    hess = ca.jacobian(grad, ca.vertcat(theta, ca.vec(D)))
    f = ca.Function("rfa_vp_cost", [theta, D, T, Y, k], [cost])
    fj = ca.Function("rfa_vp_gauss_newton", [theta, D, T, Y, k],
                     [cost, ca.mtimes(jac.T, res), JtJ])
    fjh = ca.Function("rfa_vp_newton", [theta, D, T, Y, k],
                      [cost, ca.mtimes(jac.T, res), JtJ, hess])
    return f, fj, fjh


def vp_functions_ad(n_k, n_r, n_a):
    """As :func:`vp_functions` but with ``J_j`` from CasADi's AD of the whole residual (slower;
    a cross-check of the Golub-Pereyra assembly)."""
    m = 2 * n_k
    theta = ca.MX.sym("theta", n_a)
    D = ca.MX.sym("D", n_r, n_a)
    T = ca.MX.sym("T", n_r * m, m)
    Y = ca.MX.sym("Y", n_r * m)
    k = ca.MX.sym("k", n_k)
    res = _projected_residual(theta, D, T, Y, k, n_k, n_r, n_a)[0]
    jac = ca.jacobian(res, ca.vertcat(theta, ca.vec(D)))
    return ca.Function("rfa_vp_gauss_newton_ad", [theta, D, T, Y, k],
                       [ca.sumsqr(res), ca.mtimes(jac.T, res), ca.mtimes(jac.T, jac)])


def _lag_basis_mx(theta, k, n_k, n_a):
    r = -ca.exp(theta)
    K = ca.repmat(k, 1, n_a)
    Rr = ca.repmat(r.T, n_k, 1)
    den = K ** 2 + Rr ** 2
    return ca.vertcat(K ** 2 / den, -K * Rr / den)                    # blocked rows: Re, then Im


@lru_cache(maxsize=32)
def _mapped(n_k, n_r, n_a, n_c):
    return tuple(fn.map(n_c) for fn in vp_functions(n_k, n_r, n_a))


def projected_data(prob):
    """``T`` (n_r*2n_k x 2n_k*n_c) and ``Y`` (n_r*2n_k x n_c) for the mapped Functions.

    ``T_ij = Pi_ij diag(W_ij) (I - phiP_ij S)`` with its columns in the blocked order (all real
    parts, then all imaginary parts) of the lag basis built in :func:`vp_functions`.
    """
    n_r, n_c, m = prob.Qr.shape
    n_k = m // 2
    S = np.zeros((len(prob.rows), m))
    for c, (l, part) in enumerate(prob.rows):
        S[c, 2 * l + part] = 1.0
    H = np.eye(m)[None, None] - prob.phiP @ S                        # (n_r, n_c, m, m)
    T = prob.Pi @ (prob.Wr[..., :, None] * H)
    idx = np.concatenate([2 * np.arange(n_k), 2 * np.arange(n_k) + 1])
    T = T[..., idx]                                                   # blocked lag-basis order
    T = np.moveaxis(T, 1, 0).reshape(n_c, n_r * m, m)                 # per column, rows stacked
    Y = np.moveaxis(prob.y_perp, 1, 0).reshape(n_c, n_r * m)
    return np.ascontiguousarray(np.hstack(list(T))), np.ascontiguousarray(Y.T)


def _normalise(D):
    s = np.linalg.norm(D, axis=0)
    s[s == 0] = 1.0
    return D / s


def optimise_roots_vp(prob, roots, D, max_iter=100, tol=1e-10, bounds=None, newton_below=1e-4):
    """Minimise the weighted error of Eq. 31 over the roots and ``D`` with ``E`` projected out.

    Levenberg-Marquardt on the projected residual and its exact CasADi Jacobian (Gauss-Newton
    matrix ``J'J``); once a step gains less than ``newton_below`` (relative), the exact Hessian of
    the projected error (:func:`vp_functions`) replaces ``J'J`` (damped Newton): for this
    large-residual problem Gauss-Newton alone converges only linearly near the minimum. A step is
    taken only if it lowers the error (evaluated in the residual form), so the result is never worse
    than the start.

    Parameters
    ----------
    prob : aerotrim.rfa.lsq.Problem
    roots : array (n_a,) of negative floats
        Start roots (reduced-frequency units).
    D : array (n_r, n_a)
        Start left factor (e.g. the alternating solution).
    max_iter, tol : int, float
        Iterations and relative error-decrease tolerance.
    bounds : (float, float) or None
        Range of ``|r|`` a step may not leave (default ``1e-3 k_max`` to ``20 k_max``): a root
        running to 0 or infinity only mimics an ``A0`` or ``A1`` term.

    Returns
    -------
    (roots, D, err2_start, err2, iterations)
        ``err2`` is the squared weighted error (Eq. 31 squared) of the projected problem; the
        optimal ``E`` for the returned ``(roots, D)`` is :func:`aerotrim.rfa.lsq.solve_right`'s.
    """
    kmax = float(prob.k.max())
    lo, hi = (1e-3 * kmax, 20.0 * kmax) if bounds is None else bounds
    roots = np.asarray(roots, float)
    lo, hi = min(lo, np.abs(roots).min()), max(hi, np.abs(roots).max())
    n_a = roots.size
    n_r, n_c, m = prob.Qr.shape
    n_k = m // 2
    f, fj, fjh = _mapped(n_k, n_r, n_a, n_c)
    T, Y = projected_data(prob)
    T, Y, k = ca.DM(T), ca.DM(Y), ca.DM(prob.k)
    n_p = n_a + n_r * n_a

    def unpack(x):
        return x[:n_a], x[n_a:].reshape((n_r, n_a), order="F")

    def cost_of(x):
        th, Dm = unpack(x)
        return float(f(th, Dm, T, Y, k).full().sum())

    def derivatives(x, hessian):
        """Error ``||r||^2``, ``J'r``, ``J'J`` (and the Hessian of ``||r||^2 / 2``) over all columns."""
        th, Dm = unpack(x)
        out = (fjh if hessian else fj)(th, Dm, T, Y, k)
        c, g = float(out[0].full().sum()), out[1].full().sum(axis=1)
        mats = [o.full().reshape(n_p, n_c, n_p).sum(axis=1) for o in out[2:]]
        return (c, g, *mats) if hessian else (c, g, mats[0], None)

    def step(Amat, grad, scale, mu, cost):
        """Damped step on ``Amat``; returns (improved, dx, cost, mu)."""
        for _ in range(30):
            M = Amat + mu * np.diag(scale)
            try:
                np.linalg.cholesky(M)
                dx = -np.linalg.solve(M, grad)
            except np.linalg.LinAlgError:
                mu *= 10.0
                continue
            mag = np.exp(x[:n_a] + dx[:n_a])
            if np.any(mag < lo) or np.any(mag > hi):
                mu *= 4.0
                continue
            c_new = cost_of(x + dx)
            if np.isfinite(c_new) and c_new < cost:
                return True, dx, c_new, mu
            mu *= 4.0
        return False, None, cost, mu

    x = np.concatenate([np.log(-roots), _normalise(np.asarray(D, float)).ravel(order="F")])
    cost, grad, A, H = derivatives(x, False)
    cost0 = cost
    mu, mu_n, newton = 1e-3, 1e-9, False
    it = 0
    for it in range(1, max_iter + 1):
        scale = np.diag(A) + 1e-12 * max(np.diag(A).max(), 1e-300)
        ok = False
        if newton:
            ok, dx, c_new, mu_n = step(H, grad, scale, mu_n, cost)
            mu_n = max(mu_n / 3.0, 1e-14) if ok else 1e-9
        if not ok:
            ok, dx, c_new, mu = step(A, grad, scale, mu, cost)
            if ok:
                mu = max(mu / 3.0, 1e-12)
        if not ok:
            break
        x = x + dx
        th, Dm = unpack(x)
        x = np.concatenate([th, _normalise(Dm).ravel(order="F")])    # r is invariant
        rel = (cost - c_new) / max(cost, 1e-300)
        cost = c_new
        if rel < tol or cost < 1e-28:
            break
        # Gauss-Newton undamped yet gaining little: the large-residual regime, where J'J lacks the
        # second-order term; switch to the exact Hessian
        newton = newton or rel < newton_below or (mu < 1e-5 and rel < 1e-2)
        _, grad, A, H = derivatives(x, newton)
    th, Dm = unpack(x)
    return -np.exp(th), Dm, cost0, cost, it
