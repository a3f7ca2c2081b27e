"""Roger's rational function approximation (seed 004, Eqs. 29-30).

``Q~(ik) = A0 + ik A1 - k^2 A2 + sum_l ik / (ik + gamma_l) A_(l+2)``: a separate linear least-squares
problem per term with ``n_L`` common lag roots ``-gamma_l``. Cast in the form of Eq. 18 with one lag
state per lag and GAF column: ``E = [I; I; ...]`` (column realisation), ``D = [A3, A4, ...]`` and
``R = -diag(gamma_1 I, gamma_2 I, ...)``, so ``n_a = n_L x n_cols``.
"""

from __future__ import annotations

import time

import numpy as np

from .fit import RationalFit
from .lsq import Problem, solve_left
from .minimum_state import _check_roots, _data, default_roots, free_terms, resolve_constraints
from .weighting import weights as make_weights

__all__ = ["roger"]


def roger(gaf, lags=4, roots=None, constraints=None, constraint_k=None, weighting="none",
          gust_a2=False, **weight_kw):
    """Roger fit of a tabulated GAF.

    Parameters
    ----------
    gaf : GAF
    lags : int
        Number of lag roots ``n_L`` (ignored if ``roots`` is given).
    roots : sequence of float, optional
        Lag roots (reduced-frequency units, made negative); default
        :func:`aerotrim.rfa.minimum_state.default_roots`.
    constraints, constraint_k, weighting, gust_a2, **weight_kw
        As for :func:`aerotrim.rfa.minimum_state` (default ``constraints=None``: ``Q~(0) = Q(0)``
        on every column when control or gust columns are fitted).

    Returns
    -------
    RationalFit
        With ``n_states = n_L x n_cols``.
    """
    t0 = time.perf_counter()
    gaf = _data(gaf)
    r = _check_roots(roots, lags)
    gam = default_roots(gaf.k, lags, gust=bool(hasattr(gaf, "columns") and gaf.columns("gust"))) if r is None else r
    n_c = gaf.Q.shape[2]
    W = make_weights(gaf, weighting, **weight_kw)
    prob = Problem(gaf.k, gaf.Q, W, resolve_constraints(gaf, constraints), constraint_k,
                   free_terms(gaf, gust_a2))
    R = np.repeat(gam, n_c)
    E = np.tile(np.eye(n_c), (gam.size, 1))
    D, A = solve_left(prob, E, R)
    fit = RationalFit(A[0], A[1], A[2], D, E, R, method="roger", semichord=gaf.semichord,
                      mach=getattr(gaf, "mach", 0.0),
                      partitions=dict(getattr(gaf, "partitions", {}) or {}), k=gaf.k, Q=gaf.Q,
                      weights=W, row_names=list(getattr(gaf, "row_names", [])),
                      col_names=list(getattr(gaf, "col_names", [])))
    fit.history["fit_time"] = time.perf_counter() - t0
    fit.history["lags"] = gam.tolist()
    fit.history["constraints"] = prob.constraints.tolist()
    return fit
