"""Linear least-squares steps of the Roger and minimum-state fits (seed 004, Eqs. 27-32).

For a term ``(i, j)`` at reduced frequency ``k_l`` the approximation of Eqs. 27-28 is, in real form
(rows ``Re`` and ``Im``)::

    Phi_l a_ij + sum_m L_im g_m(k_l) R_mj,   Phi_l = [[1, 0, -k^2], [0, k, 0]],  g_m = ik / (ik - r_m)

with ``a_ij = (A0_ij, A1_ij, A2_ij)``, ``L = D`` and ``R = E`` (or, transposed, ``L = E^T``,
``R = D^T``). Up to three exact constraints ``C a_ij + C_lag(i, j) = d_ij`` at chosen k (Karpel:
``Q~(0) = Q(0)``, ``Im Q~(ik_f) = Im Q(ik_f)``, ``Re Q~(ik_f) = Re Q(ik_f)``) eliminate ``a_ij``:
``a_ij = P (d_ij - C_lag) + N z_ij`` with ``N`` a null-space basis.

Eq. 32 observes that in each column's least-squares problem the ``a_ij`` unknowns couple only to
their own row, so they are eliminated first, row by row (here: each ``z_ij`` is projected out with
the constant projector ``Pi_ij = I - B_ij B_ij^+``, ``B_ij = W_ij Phi N``); the remaining problem has
only the ``n_a`` unknowns of ``E_j`` (or ``D_i``). The same routine solves the ``D`` step on the
transposed data.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["Problem", "solve_right", "solve_left", "recover_a", "real_lag_basis"]


def real_lag_basis(k, roots):
    """``g_m(k_l)`` in real form: array ``(2 n_k, n_a)`` with rows ``(l, Re), (l, Im)``."""
    k = np.asarray(k, float).ravel()[:, None]
    r = np.asarray(roots, float).ravel()[None, :]
    den = k ** 2 + r ** 2
    re, im = k ** 2 / den, -k * r / den
    return np.stack([re, im], axis=1).reshape(2 * k.shape[0], -1)


def _constraint_rows(g, rows):
    """Rows of the real lag basis at the constraint points, array ``(n_constraints, n_a)``."""
    return np.array([g[2 * l + part] for l, part in rows]).reshape(len(rows), g.shape[1])


class Problem:
    """Tabulated data, weights, constraints and free-term masks of one fit, preprocessed.

    Parameters
    ----------
    k : array (n_k,)
        Reduced frequencies.
    Q : complex array (n_k, n_r, n_c)
    weights : array (n_k, n_r, n_c) or None
        ``W_ijl`` of Eq. 31 (``None``: all ones).
    constraints : int or sequence of int
        Number of exact constraints (0-3): 1 -> ``Q~(0) = Q(0)`` (needs k = 0 tabulated),
        2 -> also ``Im Q~(ik_f) = Im Q(ik_f)``, 3 -> also the real part at ``k_f``. One number for
        all columns, or one per column (e.g. ``Q~(0) = Q(0)`` for the gust column only).
    constraint_k : float or None
        ``k_f``, a tabulated reduced frequency (default: the median nonzero tabulated k).
    free : bool array (n_r, n_c, 3) or None
        Which of ``A0, A1, A2`` are free per term (others are held at zero).
    """

    def __init__(self, k, Q, weights=None, constraints=0, constraint_k=None, free=None):
        self.k = np.asarray(k, float).ravel()
        self.Q = np.asarray(Q, complex)
        n_k, n_r, n_c = self.Q.shape
        W = np.ones(self.Q.shape) if weights is None else np.asarray(weights, float)
        if W.shape != self.Q.shape or np.any(W < 0) or not np.all(np.isfinite(W)):
            raise InputError("RFA weights", W.shape, f"non-negative finite array {self.Q.shape}")
        per_col = np.atleast_1d(np.asarray(constraints, dtype=object))
        if per_col.size == 1:
            per_col = np.repeat(per_col, n_c)
        if per_col.size != n_c or not all(isinstance(c, (int, np.integer)) and not isinstance(c, bool)
                                          and c in (0, 1, 2, 3) for c in per_col):
            raise InputError("RFA constraints", constraints, f"0, 1, 2 or 3 (or {n_c} such numbers, one "
                                                             "per column)")
        per_col = per_col.astype(int)
        self.constraints = per_col
        constraints = int(per_col.max()) if n_c else 0
        free = np.ones((n_r, n_c, 3), bool) if free is None else np.asarray(free, bool)
        self.free = free
        rows = []
        if constraints >= 1:
            if self.k[0] != 0.0:
                raise InputError("RFA constraints", constraints,
                                 "k = 0 among the tabulated reduced frequencies for Q~(0) = Q(0)")
            rows.append((0, 0))
        if constraints >= 2:
            nz = self.k[self.k > 0]
            kf = float(np.median(nz)) if constraint_k is None else float(constraint_k)
            hit = np.flatnonzero(np.isclose(self.k, kf, rtol=1e-9, atol=1e-12))
            if constraint_k is None:
                hit = [int(np.argmin(np.abs(self.k - kf)))]
            if len(hit) == 0 or self.k[hit[0]] == 0.0:
                raise InputError("RFA constraint_k", constraint_k, "a nonzero tabulated reduced frequency")
            rows.append((int(hit[0]), 1))
            if constraints == 3:
                rows.append((int(hit[0]), 0))
        self.rows = rows
        self.n_c = len(rows)
        kk = self.k
        phi = np.zeros((n_k, 2, 3))
        phi[:, 0, 0] = 1.0
        phi[:, 0, 2] = -kk ** 2
        phi[:, 1, 1] = kk
        phi = phi.reshape(2 * n_k, 3)
        Ca = np.array([phi[2 * l + part] for l, part in rows]).reshape(self.n_c, 3)
        Qr = np.stack([self.Q.real, self.Q.imag], axis=1).reshape(2 * n_k, n_r, n_c)
        self.Qr = np.moveaxis(Qr, 0, -1)                              # (n_r, n_c, 2n_k)
        self.Wr = np.moveaxis(np.repeat(W, 2, axis=0), 0, -1)         # (n_r, n_c, 2n_k)
        self.d = np.array([self.Qr[:, :, 2 * l + part] for l, part in rows]).reshape(
            self.n_c, n_r, n_c)
        P = np.zeros((n_r, n_c, 3, self.n_c))
        N = np.zeros((n_r, n_c, 3, 3))
        cache = {}
        for i in range(n_r):
            for j in range(n_c):
                nj = int(per_col[j])                                  # active: the first nj rows
                m = (tuple(free[i, j]), nj)
                if m not in cache:
                    idx = np.flatnonzero(m[0])
                    Cm = Ca[:nj, idx]
                    if nj and np.linalg.matrix_rank(Cm) < nj:
                        raise InputError("RFA constraints", nj,
                                         f"at most as many constraints as free A terms ({len(idx)})")
                    Pm = np.zeros((3, self.n_c))
                    Nm = np.zeros((3, 3))
                    if nj:
                        Pm[np.ix_(idx, range(nj))] = np.linalg.pinv(Cm)
                        _, s, vt = np.linalg.svd(Cm)
                        null = vt[nj:].T
                    else:
                        null = np.eye(len(idx))
                    Nm[idx, :null.shape[1]] = null
                    cache[m] = (Pm, Nm)
                P[i, j], N[i, j] = cache[m]
        self.P, self.N = P, N
        self.phiP = phi @ P                                           # (n_r, n_c, 2n_k, c)
        B = self.Wr[..., None] * (phi @ N)                            # (n_r, n_c, 2n_k, 3)
        self.Bpinv = np.linalg.pinv(B)                                # (n_r, n_c, 3, 2n_k)
        self.Pi = np.eye(2 * n_k) - B @ self.Bpinv                    # (n_r, n_c, 2n_k, 2n_k)
        self.y = self.Wr * (self.Qr - np.einsum("ijlc,cij->ijl", self.phiP, self.d))
        self.y_perp = np.einsum("ijab,ijb->ija", self.Pi, self.y)
        self.phi = phi

    @property
    def T(self):
        """The transposed problem (rows and columns swapped) for the ``D`` step."""
        t = object.__new__(Problem)
        t.k, t.rows, t.n_c, t.phi = self.k, self.rows, self.n_c, self.phi
        t.constraints = self.constraints
        t.Q = np.swapaxes(self.Q, 1, 2)
        for name in ("Qr", "Wr", "P", "N", "phiP", "Bpinv", "Pi", "y", "y_perp", "free"):
            setattr(t, name, np.swapaxes(getattr(self, name), 0, 1))
        t.d = np.swapaxes(self.d, 1, 2)
        return t

    def lag_design(self, L, roots):
        """Weighted, constrained lag regressors ``X_ij`` (n_r, n_c, 2n_k, n_a) for left factor L."""
        g = real_lag_basis(self.k, roots)                             # (2n_k, n_a)
        gc = _constraint_rows(g, self.rows)
        H = g[None, None] - self.phiP @ gc                            # (n_r, n_c, 2n_k, n_a)
        return self.Wr[..., None] * H * np.asarray(L, float)[:, None, None, :]


def solve_right(prob, L, roots):
    """Least-squares right factor ``R`` (n_a, n_c) for a fixed left factor ``L`` (n_r, n_a).

    Returns ``(R, err2)`` with ``err2`` the squared weighted residual (Eq. 31 squared).
    """
    X = prob.lag_design(L, roots)
    Xp = prob.Pi @ X                                                  # project out a_ij (Eq. 32)
    n_r, n_c, m, n_a = Xp.shape
    Rf = np.zeros((n_a, n_c))
    err2 = 0.0
    for j in range(n_c):
        A = Xp[:, j].reshape(n_r * m, n_a)
        b = prob.y_perp[:, j].reshape(n_r * m)
        sol = np.linalg.lstsq(A, b, rcond=1e-12)[0]
        Rf[:, j] = sol
        err2 += float(np.sum((A @ sol - b) ** 2))
    return Rf, err2


def recover_a(prob, L, Rf, roots):
    """The ``A0, A1, A2`` coefficients (array (3, n_r, n_c)) for given ``L``, ``R`` and roots."""
    X = prob.lag_design(L, roots)
    resid = prob.y - np.einsum("ijla,aj->ijl", X, Rf)
    z = np.einsum("ijal,ijl->ija", prob.Bpinv, resid)
    g = real_lag_basis(prob.k, roots)
    gc = _constraint_rows(g, prob.rows)
    lag_c = np.einsum("ia,ca,aj->cij", np.asarray(L, float), gc, Rf)
    a = np.einsum("ijtc,cij->ijt", prob.P, prob.d - lag_c) + np.einsum("ijtn,ijn->ijt", prob.N, z)
    return np.moveaxis(a, -1, 0)


def solve_left(prob, Rf, roots):
    """Least-squares left factor ``D`` for fixed ``E = Rf``; returns ``(D, A)``."""
    Dt, _ = solve_right(prob.T, np.asarray(Rf, float).T, roots)
    D = Dt.T
    return D, recover_a(prob, D, Rf, roots)
