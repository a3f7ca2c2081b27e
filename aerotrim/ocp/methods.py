"""Discretisation methods: direct collocation and direct multiple shooting.

A method object holds the settings of one transcription and knows how to turn the dynamics of
one control interval into CasADi Functions; :mod:`aerotrim.ocp.transcription` maps those over
all intervals with ``Function.map`` so the NLP graph stays the size of one interval.

Time inside an interval is normalised, ``t = t0 + tau h`` with ``tau`` in [0, 1] and ``h`` the
interval length (s). Controls are piecewise constant over each interval.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..errors import InputError

__all__ = ["Collocation", "MultipleShooting", "collocation_coefficients"]


def collocation_coefficients(degree, scheme):
    """Lagrange-polynomial coefficients of a collocation scheme on [0, 1].

    Parameters
    ----------
    degree : int
        Number of collocation points d.
    scheme : {"radau", "legendre"}
        Gauss-Radau IIA (last point at tau = 1) or Gauss-Legendre points.

    Returns
    -------
    tau : ndarray (d + 1,)
        0 followed by the collocation points.
    C : ndarray (d + 1, d)
        ``C[r, j]`` is the derivative at ``tau[j + 1]`` of the r-th Lagrange basis polynomial, so
        ``dz/dtau(tau_j) = sum_r C[r, j] z_r``.
    D : ndarray (d + 1,)
        Basis polynomials at tau = 1 (continuity: ``z(1) = sum_r D[r] z_r``).
    B : ndarray (d + 1,)
        Quadrature weights (``integral_0^1 g dtau ~ sum_r B[r] g(tau_r)``, B[0] = 0).
    """
    tau = np.array([0.0] + list(ca.collocation_points(degree, scheme)))
    d = degree
    C = np.zeros((d + 1, d))
    D = np.zeros(d + 1)
    B = np.zeros(d + 1)
    for r in range(d + 1):
        coeffs = np.array([1.0])
        for s in range(d + 1):
            if s != r:
                coeffs = np.convolve(coeffs, [1.0, -tau[s]]) / (tau[r] - tau[s])
        poly = np.poly1d(coeffs)
        D[r] = poly(1.0)
        dpoly = np.polyder(poly)
        for j in range(d):
            C[r, j] = dpoly(tau[j + 1])
        B[r] = np.polyint(poly)(1.0)
    return tau, C, D, B


def lagrange_basis(tau_nodes, tau):
    """Values of the Lagrange basis of ``tau_nodes`` at the points ``tau`` (len(tau) x n)."""
    tau = np.atleast_1d(np.asarray(tau, float))
    n = len(tau_nodes)
    L = np.ones((len(tau), n))
    for r in range(n):
        for s in range(n):
            if s != r:
                L[:, r] *= (tau - tau_nodes[s]) / (tau_nodes[r] - tau_nodes[s])
    return L


def _positive_int(value, field):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InputError(field, value, "a positive integer")
    return int(value)


class Collocation:
    """Direct collocation: states as polynomials of chosen degree on each interval.

    Parameters
    ----------
    intervals : int
        Number of control intervals N (controls piecewise constant).
    degree : int
        Polynomial degree d (number of collocation points per interval), 1..9.
    scheme : {"radau", "legendre"}
        Gauss-Radau IIA (stiffly accurate, order 2d - 1) or Gauss-Legendre (order 2d).
    implicit : bool or None
        Impose the model's residual ``F(xdot, x, u, p) = 0`` at the collocation points instead of
        ``xdot = f(x, u, p)``. ``None`` (default) uses the residual only when the explicit form
        needs a numerical root finder.
    path_at_collocation_points : bool
        Impose path constraints and state bounds at every collocation point as well as at the
        interval boundaries (default True).
    expand : bool
        Expand the NLP to SX before Ipopt (fast evaluations; default True, possible only for SX
        models). Its Jacobian and Hessian are then built from one interval's derivatives mapped
        over the intervals (build time about 1 s at N = 100 on the Navion, against about 4 s for
        differentiating the whole expanded NLP).
    """

    kind = "collocation"

    def __init__(self, intervals=50, degree=3, scheme="radau", implicit=None,
                 path_at_collocation_points=True, expand=True):
        self.expand = bool(expand)
        self.intervals = _positive_int(intervals, "Collocation.intervals")
        self.degree = _positive_int(degree, "Collocation.degree")
        if self.degree > 9:
            raise InputError("Collocation.degree", degree, "an integer 1..9")
        if scheme not in ("radau", "legendre"):
            raise InputError("Collocation.scheme", scheme, "'radau' or 'legendre'")
        self.scheme = scheme
        self.implicit = implicit
        self.path_at_collocation_points = bool(path_at_collocation_points)
        self.tau, self.C, self.D, self.B = collocation_coefficients(self.degree, scheme)

    def __repr__(self):
        return f"Collocation(intervals={self.intervals}, degree={self.degree}, scheme={self.scheme!r})"

    def interval_function(self, stage, implicit):
        """Function ``(z0, Zc, v, p, t0, h, T) -> (defect, z1, q, g)`` for one interval.

        ``defect`` are the scaled collocation equations (nz d), ``z1`` the polynomial at tau = 1,
        ``q`` the quadrature of the Lagrange integrand, ``g`` the path constraints at the
        collocation points (ng d, empty when not imposed there).
        """
        S = stage
        d = self.degree
        sym = S.sym if implicit else S.f_sym   # explicit: the symbols of the model's dynamics
        z0 = sym.sym("z0", S.nz)
        Zc = sym.sym("Zc", S.nz, d)
        v = sym.sym("v", S.nv)
        p = sym.sym("p", S.np)
        t0 = sym.sym("t0")
        h = sym.sym("h")
        T = sym.sym("T")
        Z = [z0] + [Zc[:, j] for j in range(d)]
        defects, q, g = [], 0, []
        for j in range(1, d + 1):
            zp = sum(self.C[r, j - 1] * Z[r] for r in range(d + 1))   # dz/dtau
            tj = t0 + self.tau[j] * h
            if implicit:
                defects.append(h * S.residual(zp / h, Z[j], v, p) / S.z_scale)
            else:
                defects.append((h * S.f(Z[j], v, p) - zp) / S.z_scale)
            q = q + self.B[j] * h * S.lagrange(tj, Z[j], v, p, T)
            on_next_node = j == d and self.scheme == "radau"   # Radau's last point is z1
            if self.path_at_collocation_points and not on_next_node:
                g.append(S.path(tj, Z[j], v, p, T))
        z1 = sum(self.D[r] * Z[r] for r in range(d + 1))
        g = ca.vertcat(*g) if g else sym(0, 1)
        return ca.Function("collocation_interval", [z0, ca.vec(Zc), v, p, t0, h, T],
                           [ca.vertcat(*defects), z1, q, g],
                           ["z0", "Zc", "v", "p", "t0", "h", "T"], ["defect", "z1", "q", "g"])


class MultipleShooting:
    """Direct multiple shooting: each interval integrated from its own initial state.

    Parameters
    ----------
    intervals : int
        Number of control intervals N (controls piecewise constant).
    integrator : {"rk4", "cvodes", "idas"}
        Fixed-step classical Runge-Kutta (SX, expanded), or a SUNDIALS integrator with exact
        forward/adjoint sensitivities (CVODES on the explicit dynamics; IDAS on the model's
        implicit residual written as a semi-explicit DAE with ``xdot`` as algebraic variable).
    substeps : int
        RK4 steps per interval (rk4 only; each costs four model evaluations in every derivative).
    tolerance : float
        Relative and absolute tolerance of CVODES/IDAS.
    expand : bool
        Expand the whole NLP to SX (rk4 only). Default False: expanding nested RK4 substeps makes
        a large SX Hessian that takes far longer to build than the MX graph with ``map`` costs
        in evaluations.
    """

    kind = "multiple_shooting"

    def __init__(self, intervals=50, integrator="rk4", substeps=1, tolerance=1e-8, expand=False):
        self.expand = bool(expand)
        self.intervals = _positive_int(intervals, "MultipleShooting.intervals")
        if integrator not in ("rk4", "cvodes", "idas"):
            raise InputError("MultipleShooting.integrator", integrator, "'rk4', 'cvodes' or 'idas'")
        self.integrator = integrator
        self.substeps = _positive_int(substeps, "MultipleShooting.substeps")
        self.tolerance = float(tolerance)

    def __repr__(self):
        return (f"MultipleShooting(intervals={self.intervals}, integrator={self.integrator!r}"
                + (f", substeps={self.substeps})" if self.integrator == "rk4" else ")"))

    def interval_function(self, stage, substeps=None):
        """Function ``(z0, v, p, t0, h, T) -> (z1, q)``: the state and quadrature after one interval."""
        if self.integrator == "rk4":
            return rk4_interval(stage, substeps or self.substeps)
        return sundials_interval(stage, self.integrator, self.tolerance)


def rk4_interval(stage, substeps):
    """Classical RK4 over one interval with ``substeps`` equal steps, including the quadrature."""
    S = stage
    sym = S.f_sym
    z0, v, p = sym.sym("z0", S.nz), sym.sym("v", S.nv), sym.sym("p", S.np)
    t0, h, T = sym.sym("t0"), sym.sym("h"), sym.sym("T")

    def rhs(t, z):
        return ca.vertcat(S.f(z, v, p), S.lagrange(t, z, v, p, T))

    y = ca.vertcat(z0, 0)
    dt = h / substeps
    for i in range(substeps):
        t = t0 + i * dt
        k1 = rhs(t, y[:S.nz])
        k2 = rhs(t + dt / 2, y[:S.nz] + dt / 2 * k1[:S.nz])
        k3 = rhs(t + dt / 2, y[:S.nz] + dt / 2 * k2[:S.nz])
        k4 = rhs(t + dt, y[:S.nz] + dt * k3[:S.nz])
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("rk4_interval", [z0, v, p, t0, h, T], [y[:S.nz], y[S.nz]],
                       ["z0", "v", "p", "t0", "h", "T"], ["z1", "q"])


def sundials_interval(stage, plugin, tolerance):
    """CVODES/IDAS over one interval in normalised time, with the quadrature as ``quad``."""
    S = stage
    z = ca.MX.sym("z", S.nz)
    v, p = ca.MX.sym("v", S.nv), ca.MX.sym("p", S.np)
    t0, h, T = ca.MX.sym("t0"), ca.MX.sym("h"), ca.MX.sym("T")
    tau = ca.MX.sym("tau")
    prm = ca.vertcat(v, p, t0, h, T)
    t = t0 + tau * h
    opts = {"abstol": tolerance, "reltol": tolerance, "max_num_steps": 20000}
    if plugin == "cvodes":
        dae = {"x": z, "p": prm, "t": tau, "ode": h * S.f(z, v, p),
               "quad": h * S.lagrange(t, z, v, p, T)}
        F = ca.integrator("cvodes_interval", "cvodes", dae, 0.0, 1.0, opts)
        z0 = ca.MX.sym("z0", S.nz)
        r = F(x0=z0, p=prm)
        return ca.Function("cvodes_interval", [z0, v, p, t0, h, T], [r["xf"], r["qf"]],
                           ["z0", "v", "p", "t0", "h", "T"], ["z1", "q"])
    # IDAS on the implicit residual: zdot = w (per unit tau: h w), 0 = F(w, z, v, p)
    w = ca.MX.sym("w", S.nz)
    dae = {"x": z, "z": w, "p": prm, "t": tau, "ode": h * w,
           "alg": S.residual(w, z, v, p) / S.z_scale,
           "quad": h * S.lagrange(t, z, v, p, T)}
    F = ca.integrator("idas_interval", "idas", dae, 0.0, 1.0, opts)
    z0 = ca.MX.sym("z0", S.nz)
    r = F(x0=z0, z0=S.f(z0, v, p), p=prm)
    return ca.Function("idas_interval", [z0, v, p, t0, h, T], [r["xf"], r["qf"]],
                       ["z0", "v", "p", "t0", "h", "T"], ["z1", "q"])
