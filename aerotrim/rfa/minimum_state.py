"""Minimum-state rational function approximation (Karpel; seed 004, Eqs. 18, 27-28, 31-32).

``Q~(p) = A0 + A1 p + A2 p^2 + D (pI - R)^-1 E p``: the ``n_a`` lag states are shared by all
terms, ``D`` and ``E`` are both free, so the least-squares problem is bilinear. It is solved by
alternating linear least squares ``D -> E -> D`` (each exploiting the structure of Eq. 32, see
:mod:`aerotrim.rfa.lsq`), which lowers the total error of Eq. 31 monotonically, and optionally by
a lag-root optimisation started from the alternating solution: variable projection over the roots
and ``D`` with ``E`` eliminated (:mod:`aerotrim.rfa.varpro`, default) or the earlier joint
Levenberg-Marquardt over roots, ``D`` and ``E`` (:mod:`aerotrim.rfa.optimise`).
"""

from __future__ import annotations

import time

import numpy as np
from threadpoolctl import threadpool_limits

from ..errors import InputError
from .fit import RationalFit
from .lsq import Problem, recover_a, solve_right
from .weighting import weights as make_weights

__all__ = ["minimum_state", "default_roots", "free_terms"]


def default_roots(k, n, gust=False):
    """Lag roots spread over the tabulated range: ``r_m = -1.7 k_max (m / (n + 1))^2``.

    The rule of Tiffany & Adams (NASA TP-2776) for Roger-type lags, used as the starting roots.
    With ``gust=True`` (a gust column is fitted): geometric from R.T. Jones' smallest lag root of
    C(k), 0.0455 (REFERENCES.md section 1), to ``k_max / 2`` (n = 1: Jones' Sears root 0.13). Gust
    responses to Dryden or von Karman turbulence are mostly quasi-static (on the Goland wing at 65 %
    of the flutter speed, 90 % of the variance lies below k = 0.01), and Sears' and Theodorsen's
    functions vary most at k ~ 0.05-0.3, which the quadratic rule leaves without a root when
    ``k_max`` is large (measured there: RMS tip deflection +1.1 % with it, -0.05 % with these).
    """
    kmax = float(np.max(k))
    if not kmax > 0:
        raise InputError("GAF k", list(np.ravel(k)), "at least one nonzero reduced frequency")
    if gust:
        if n == 1:
            return np.array([-0.13])
        return -np.geomspace(0.0455, max(0.5 * kmax, 0.3), n)
    return -1.7 * kmax * (np.arange(1, n + 1) / (n + 1.0)) ** 2


def candidate_roots(k, n, n_low=6, ratios=(2.5, 5.0, 10.0)):
    """Geometric root sets ``r_lo * ratio^m`` scanned to start the root optimisation.

    ``r_lo`` runs over ``n_low`` values from ``0.02 k_max`` to ``0.5 k_max`` (log-spaced); sets
    reaching beyond ``3 k_max`` are skipped. The error of Eq. 31 is multimodal in the roots, so the
    best of a coarse scan is refined.
    """
    kmax = float(np.max(k))
    out = []
    for lo in np.geomspace(0.02 * kmax, 0.5 * kmax, n_low):
        for q in ratios:
            r = lo * q ** np.arange(n)
            if r[-1] <= 3.0 * kmax:
                out.append(-r)
            if n == 1:
                break
    return out


def free_terms(gaf, gust_a2=False):
    """Free-term mask (n_r, n_c, 3) of ``A0, A1, A2``: gust columns have ``A2 = 0`` unless asked."""
    n_k, n_r, n_c = gaf.Q.shape
    free = np.ones((n_r, n_c, 3), bool)
    if not gust_a2:
        for j in gaf.columns("gust"):
            free[:, j, 2] = False
    return free


def default_constraints(gaf):
    """Per-column constraint counts of the default fit.

    Structural columns only (flutter fits): none. When control or gust columns are fitted:
    ``Q~(0) = Q(0)`` on every column. The static force of a control deflection or a gust angle and
    the static aeroelastic stiffness ``K - q Q_hh(0)`` together set static aeroelastic responses
    and the quasi-static part of gust loads, which dominates them (most Dryden energy lies at low
    k). Measured on the Goland wing at 65 % of the flutter speed, 4 lags, default k: unconstrained,
    the RMS tip deflection and root bending come out 26 % low; with the gust column alone
    constrained 2-3 % low (the structural columns' static misfit); all constrained within 1 %.
    Needs ``k = 0`` tabulated first; without it the columns stay unconstrained (with a warning).
    """
    n_c = gaf.Q.shape[2]
    cols = (list(gaf.columns("control")) + list(gaf.columns("gust"))) if hasattr(gaf, "columns") else []
    if not cols:
        return [0] * n_c
    if float(gaf.k[0]) != 0.0:
        from ..errors import warn_input
        warn_input("RFA: k = 0 is not tabulated first, so the static forces of the control/gust "
                   "columns cannot be kept exact (tabulate k = 0)")
        return [0] * n_c
    return [1] * n_c


def resolve_constraints(gaf, constraints):
    """``constraints`` as given, or :func:`default_constraints` when ``None``."""
    return default_constraints(gaf) if constraints is None else constraints


def _check_roots(roots, lags):
    if roots is not None:
        r = np.atleast_1d(np.asarray(roots, float))
        if r.size == 0 or np.any(~np.isfinite(r)) or np.any(r == 0):
            raise InputError("roots", list(r), "nonzero lag roots")
        return -np.abs(r)
    if not isinstance(lags, (int, np.integer)) or isinstance(lags, bool) or lags < 1:
        raise InputError("lags", lags, "a positive integer")
    return None


def _data(gaf):
    if not (hasattr(gaf, "k") and hasattr(gaf, "Q")):
        raise InputError("gaf", type(gaf).__name__, "a GAF (aerotrim.aero.gaf.GAF)")
    return gaf


def alternate(prob, roots, D, max_iter=200, tol=1e-10):
    """``D -> E -> D`` iterations; returns ``(D, E, err2, iterations)``."""
    err_prev = np.inf
    it = 0
    E = None
    for it in range(1, max_iter + 1):
        E, _ = solve_right(prob, D, roots)
        Dt, err2 = solve_right(prob.T, E.T, roots)
        D = Dt.T
        s = np.linalg.norm(D, axis=0)
        s[s == 0] = 1.0
        D, E = D / s, E * s[:, None]
        if err_prev - err2 <= tol * max(err_prev, 1e-300) and it > 2:
            break
        err_prev = err2
    E, err2 = solve_right(prob, D, roots)
    return D, E, err2, it


def minimum_state(gaf, lags=4, roots=None, constraints=None, constraint_k=None, weighting="none",
                  optimise_roots=False, max_iter=200, tol=1e-10, gust_a2=False, root_optimiser="vp",
                  **weight_kw):
    """Minimum-state fit of a tabulated GAF.

    Parameters
    ----------
    gaf : GAF
        Tabulated ``Q(ik)`` (rows: modes; columns: structural, control, gust partitions).
    lags : int
        Number of lag roots = number of aerodynamic states ``n_a`` (ignored if ``roots`` is given).
    roots : sequence of float, optional
        Starting lag roots (reduced-frequency units; signs are made negative). Default
        :func:`default_roots` (its low-starting geometric set when a gust column is fitted).
    constraints : int, sequence of int, or None
        0-3 exact constraints: 1 -> ``Q~(0) = Q(0)`` (static aeroelastic results kept exact),
        2 -> also ``Im Q~(ik_f) = Im Q(ik_f)``, 3 -> also ``Re Q~(ik_f) = Re Q(ik_f)``; one number
        for all columns or one per column. Default ``None``: ``Q~(0) = Q(0)`` on every column
        when control or gust columns are fitted, none for structural columns alone
        (:func:`default_constraints`), so static aeroelastic responses, static control forces
        and the quasi-static gust loads are exact. ``fit.static_errors`` reports the k = 0 error
        of every column.
    constraint_k : float, optional
        ``k_f`` for constraints 2 and 3 (a tabulated k; default the median nonzero one).
    weighting : {"none", "normalised", "physical"} or array
        Data weights ``W_ijl`` of Eq. 31. ``"physical"`` needs ``structure=``, ``speed=`` (m/s)
        and ``density=`` (kg/m^3); see :func:`aerotrim.rfa.weighting.physical`.
    optimise_roots : bool
        Then minimise the weighted error over the roots, ``D`` and ``E``; it never raises the error.
    root_optimiser : {"vp", "lm"}
        ``"vp"`` (default): variable projection, ``E`` and ``A`` eliminated, Levenberg-Marquardt
        then damped Newton over roots and ``D`` with exact CasADi derivatives
        (:mod:`aerotrim.rfa.varpro`); ``"lm"``: the earlier Levenberg-Marquardt over roots, ``D`` and
        ``E`` jointly (:mod:`aerotrim.rfa.optimise`), slower, kept for comparison.
    max_iter, tol : int, float
        Alternating iterations and relative error-decrease tolerance.
    gust_a2 : bool
        Allow a nonzero gust column of ``A2`` (default zero, seed 004 after Eq. 19).
    **weight_kw
        Passed to the weighting (``structure``, ``speed``, ``density``, ``damping``, ``floor``,
        ``control_sensors``, ``gust_sensor``).

    Returns
    -------
    RationalFit
    """
    t0 = time.perf_counter()
    with threadpool_limits(1, user_api="blas"):     # small dense LAPACK calls in hot loops
        gaf = _data(gaf)
        if root_optimiser not in ("vp", "lm"):
            raise InputError("root_optimiser", root_optimiser, "'vp' or 'lm'")
        r = _check_roots(roots, lags)
        has_gust = bool(gaf.columns("gust")) if hasattr(gaf, "columns") else False
        starts = [r] if r is not None else [default_roots(gaf.k, lags, gust=has_gust)]
        if r is None and optimise_roots:
            starts += candidate_roots(gaf.k, lags)
        W = make_weights(gaf, weighting, **weight_kw)
        constraints = resolve_constraints(gaf, constraints)
        prob = Problem(gaf.k, gaf.Q, W, constraints, constraint_k, free_terms(gaf, gust_a2))
        n_r = gaf.Q.shape[1]
        best = None
        for r0 in starts:
            D0 = np.ones((n_r, r0.size))
            for m in range(r0.size):
                D0[m % n_r, m] += 1.0
            cand = alternate(prob, r0, D0, max_iter if len(starts) == 1 else 15, tol)
            if best is None or cand[2] < best[1][2]:
                best = (r0, cand)
        r = best[0]
        D, E, err2, it = alternate(prob, r, best[1][0], max_iter, tol) if len(starts) > 1 else best[1]
        history = {"iterations": it, "weighted_error_start": float(np.sqrt(err2)),
                   "roots_start": r.tolist(), "constraints": prob.constraints.tolist()}
        if isinstance(weighting, str) and weighting == "physical" and weight_kw.get("gust_sensor") is not None:
            history["gust_weights"] = weight_kw.get("gust_output", "acceleration")
        if optimise_roots:
            t1 = time.perf_counter()
            if root_optimiser == "vp":
                from .varpro import optimise_roots_vp
                r2, D2, c0, c1, n_it = optimise_roots_vp(prob, r, D)
                E2, c1 = solve_right(prob, D2, r2)
            else:
                from .optimise import optimise_roots as _opt
                r2, D2, E2, c0, c1 = _opt(prob, r, D, E)
                n_it = None
            history["optimise_iterations"] = n_it
            if c1 < err2:
                # polish the linear part with the new roots (alternation cannot raise the error)
                D3, E3, err3, _ = alternate(prob, r2, D2, max_iter=20, tol=tol)
                if err3 <= c1:
                    D2, E2, c1 = D3, E3, err3
                r, D, E, err2 = r2, D2, E2, c1
            history["weighted_error_optimised"] = float(np.sqrt(err2))
            history["optimise_time"] = time.perf_counter() - t1
        A = recover_a(prob, D, E, r)
        history["fit_time"] = time.perf_counter() - t0
    return RationalFit(A[0], A[1], A[2], D, E, r, method="minimum-state",
                       semichord=gaf.semichord, mach=getattr(gaf, "mach", 0.0),
                       partitions=dict(getattr(gaf, "partitions", {}) or {}), k=gaf.k, Q=gaf.Q,
                       weights=W, row_names=list(getattr(gaf, "row_names", [])),
                       col_names=list(getattr(gaf, "col_names", [])), history=history)
