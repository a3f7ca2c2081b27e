"""The p-k flutter method on tabulated or analytic generalised aerodynamic forces.

For each airspeed V and each tracked branch the p-k method (Hassig 1971) solves
``[s^2 M + s (B - q_dyn (b/V) Q_I(k)/k) + (K - q_dyn Q_R(k))] xi = 0`` with
``Q(ik) = Q_R + i Q_I`` (convention of :mod:`aerotrim.aero.gaf`), iterating on the reduced
frequency until ``k = Im(s) b / V`` of the chosen root matches the k of the aerodynamics. Branches
are followed across speeds by the modal assurance criterion (MAC) of their eigenvectors, weighted
by the closeness of the eigenvalues. The flutter point is refined between sweep speeds by Brent's
method on the branch damping.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import eig, eigh
from scipy.optimize import brentq

from ..errors import InputError
from .divergence import divergence_speed
from .result import FlutterResult
from .tracking import ONSET, check_speeds, damping_g, first_crossing, pick_branch

__all__ = ["pk_flutter", "pk_sweep", "gaf_interpolator"]

_K_MIN = 1e-5


def gaf_interpolator(gaf):
    """Cubic-spline interpolation of the structural GAF ``Q(k)`` (per entry, complex).

    Outside the tabulated range k is clamped to the nearest tabulated value.
    """
    from scipy.interpolate import CubicSpline
    cols = gaf.columns("structural") or list(range(gaf.Q.shape[2]))
    Q = gaf.Q[:, :, cols]
    if gaf.k.size < 2:
        raise InputError("GAF k", gaf.k.tolist(), "at least two reduced frequencies")
    spline = CubicSpline(gaf.k, Q, axis=0) if gaf.k.size >= 4 else None
    lo, hi = gaf.k[0], gaf.k[-1]

    def qfun(k):
        kk = min(max(k, lo), hi)
        if spline is not None:
            return spline(kk)
        j = np.clip(np.searchsorted(gaf.k, kk) - 1, 0, gaf.k.size - 2)
        t = (kk - gaf.k[j]) / (gaf.k[j + 1] - gaf.k[j])
        return (1 - t) * Q[j] + t * Q[j + 1]

    return qfun


class _Branches:
    """p-k eigen-solutions of ``M, B, K`` with aerodynamics ``qfun(k)``."""

    def __init__(self, M, B, K, qfun, semichord, density, tol=1e-9, maxiter=80):
        self.M, self.B, self.K = (np.asarray(X, float) for X in (M, B, K))
        self.Minv = np.linalg.inv(self.M)
        self.qfun, self.b, self.rho = qfun, semichord, density
        self.tol, self.maxiter = tol, maxiter
        self.n = self.M.shape[0]

    def eigen(self, V, k):
        """All 2n roots s (1/s) and their displacement eigenvectors at speed V with Q(k)."""
        q = 0.5 * self.rho * V * V
        kk = max(k, _K_MIN)
        Q = self.qfun(kk)
        Bq = self.B - q * (self.b / V) * Q.imag / kk
        Kq = self.K - q * Q.real
        n = self.n
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-self.Minv @ Kq, -self.Minv @ Bq]])
        s, vec = eig(A)
        return s, vec[:n]

    def solve(self, V, s_ref, phi_ref):
        """Converged root continuing the branch (s_ref, phi_ref) at speed V -> (s, phi)."""
        k = abs(s_ref.imag) * self.b / V
        s = s_ref
        for _ in range(self.maxiter):
            eigs, vecs = self.eigen(V, k)
            i = pick_branch(eigs, vecs, s, phi_ref)
            s, phi = eigs[i], vecs[:, i]
            k_new = abs(s.imag) * self.b / V
            if abs(k_new - k) <= self.tol * max(k_new, 1e-3):
                k = k_new
                break
            k = k_new
        return s, phi / phi[np.argmax(abs(phi))]

    def start(self):
        """In-vacuo roots and shapes (the branch seeds), ascending frequency."""
        w2, phi = eigh(self.K, self.M)
        w = np.sqrt(np.clip(w2, 1e-12, None))
        return [(1j * wi, phi[:, i].astype(complex)) for i, wi in enumerate(w)]


def pk_sweep(M, B, K, qfun, semichord, density, speeds, mode_names=None, tol=1e-9,
             maxiter=80, refine=True):
    """p-k sweep of ``M xi'' + B xi' + K xi = q_dyn Q(ik) xi`` with ``Q = qfun(k)``.

    Parameters
    ----------
    M, B, K : ndarray (n, n)
        Generalised mass, damping and stiffness.
    qfun : callable
        ``qfun(k) -> complex (n, n)``, GAF per unit dynamic pressure at reduced frequency k.
    semichord : float
        Reference semichord b (m) of k.
    density : float
        Air density (kg/m^3).
    speeds : (start, stop, count) or array
        Airspeeds (m/s).
    mode_names : list of str, optional
    tol, maxiter : float, int
        Convergence of the k iteration (relative) and its iteration limit.
    refine : bool
        Locate the flutter speed between sweep points by Brent's method.

    Returns
    -------
    dict with ``speeds``, ``roots`` (n_V, n) complex, ``damping``, ``frequency``,
    ``flutter_speed``, ``flutter_frequency``, ``flutter_mode``, ``mode_names``.
    """
    V = check_speeds(speeds)
    if not density > 0:
        raise InputError("density", density, "a positive air density in kg/m^3")
    br = _Branches(M, B, K, qfun, semichord, density, tol, maxiter)
    n = br.n
    names = list(mode_names or [f"mode{i + 1}" for i in range(n)])
    roots = np.zeros((V.size, n), complex)
    states = br.start()
    history = []
    for iv, v in enumerate(V):
        new = [br.solve(v, s, phi) for s, phi in states]
        roots[iv] = [s for s, _ in new]
        history.append(states)
        states = new
    g = damping_g(roots)
    freq = abs(roots.imag)
    best = None
    for j in range(n):
        i = first_crossing(V, g[:, j], freq[:, j])
        if i is None:
            continue
        s_i, phi_i = history[i + 1][j]   # converged root and shape of branch j at V[i]
        if refine:
            def gv(v, s_i=s_i, phi_i=phi_i):
                return damping_g(br.solve(v, s_i, phi_i)[0]) - 2 * ONSET
            try:
                vf = brentq(gv, V[i], V[i + 1], xtol=1e-10 * V[i + 1], rtol=1e-12)
                wf = abs(br.solve(vf, s_i, phi_i)[0].imag)
            except ValueError:
                vf, wf = _interpolate(V, g[:, j], freq[:, j], i)
        else:
            vf, wf = _interpolate(V, g[:, j], freq[:, j], i)
        if best is None or vf < best[0]:
            best = (vf, wf, names[j])
    return {"speeds": V, "roots": roots, "damping": g, "frequency": freq, "mode_names": names,
            "flutter_speed": None if best is None else float(best[0]),
            "flutter_frequency": None if best is None else float(best[1]),
            "flutter_mode": None if best is None else best[2]}


def _interpolate(V, g, f, i):
    t = -g[i] / (g[i + 1] - g[i])
    return V[i] + t * (V[i + 1] - V[i]), f[i] + t * (f[i + 1] - f[i])


def pk_flutter(modal, gaf, density, speeds, aero="tabulated", reference=None, **kw):
    """p-k flutter analysis of a modal model with tabulated GAFs.

    Parameters
    ----------
    modal : ModalModel
        Generalised mass, damping, stiffness; its modes are the GAF's structural columns.
    gaf : GAF
        ``Q(ik)`` on a reduced-frequency list (``k = omega b / V`` with ``gaf.semichord``);
        interpolated per entry by cubic splines.
    density : float
        Air density (kg/m^3).
    speeds : (start, stop, count) or array
        Airspeeds (m/s).
    aero : str
        Label stored in the result.
    reference : dict, optional
        Extra scalars for the result (``semichord``, ``omega_theta`` for sections).
    **kw
        ``tol``, ``maxiter``, ``refine`` of :func:`pk_sweep`.

    Returns
    -------
    FlutterResult
        ``damping`` holds ``g = 2 Re(s)/|s|`` (negative stable), frequencies in rad/s; the
        divergence speed comes from ``Re Q(0)`` of the spline (None above the sweep range).
    """
    n = modal.n_modes
    if gaf.Q.shape[1] != n or len(gaf.columns("structural") or range(gaf.Q.shape[2])) != n:
        raise InputError("GAF shape", gaf.Q.shape, f"{n} structural rows and columns like the modal model")
    qfun = gaf_interpolator(gaf)
    out = pk_sweep(modal.mass, modal.damping, modal.stiffness, qfun, gaf.semichord, density,
                   speeds, modal.mode_names, **kw)
    vd = divergence_speed(modal.stiffness, qfun(0.0), density, max_speed=out["speeds"][-1])
    return FlutterResult(out["speeds"], out["damping"], out["frequency"], out["mode_names"],
                         out["flutter_speed"], out["flutter_frequency"], out["flutter_mode"], vd,
                         "pk", aero, "g", dict(reference or {}))
