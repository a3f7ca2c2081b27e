"""Nonlinear static equilibrium of a strain-based beam.

Solves ``J_he(eps)^T F_h(eps) = K (eps - eps0)`` (residual of :mod:`aerotrim.beam.structure` with
zero rates) by Newton's method with the exact Jacobian (residual and tangent stiffness by the chain
recursion of :mod:`aerotrim.beam.tangent`, CasADi element derivatives; chord steps on the kept LU
factors once Newton converges quadratically), stepping the load factor from 0 to 1 when a full step
does not converge; Ipopt (feasibility problem, exact CasADi Jacobian of the SX residual) is the
alternative.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InputError, SolveError

__all__ = ["StaticSolution", "solve_static", "newton", "static_residual_function", "static_tangent",
           "strain_names"]


@dataclass
class StaticSolution:
    """A static equilibrium of a beam.

    Attributes
    ----------
    eps : ndarray (n_strains,)
        Element strains.
    h : ndarray (12 P,)
        Positions and frames of all points (body frame).
    iterations : int
        Newton iterations summed over the load steps.
    steps : int
        Number of load steps used.
    residual : float
        Final max-norm of the residual (N, N m).
    """

    structure: object
    eps: np.ndarray
    h: np.ndarray
    iterations: int
    steps: int
    residual: float

    def position(self, member, node=-1):
        """Position (3,) of a node (m, body frame)."""
        return self.structure.node_frame(self.h, member, node)[0]

    def frame(self, member, node=-1):
        """Local axes (3, 3; columns w_x, w_y, w_z) of a node in the body frame."""
        return self.structure.node_frame(self.h, member, node)[1]

    def positions(self, member):
        """All node positions of a member (n_el + 1, 3)."""
        return self.structure.node_positions(self.h, member)


def _factor(J):
    """LU factors of ``J`` or None if it is singular to working precision."""
    import scipy.linalg as sla
    try:
        lu = sla.lu_factor(J, check_finite=False)
    except (ValueError, sla.LinAlgError):
        return None
    d = np.abs(np.diag(lu[0]))
    return lu if np.all(np.isfinite(d)) and d.min() > 0.0 else None


def _step(lu, J, r):
    import scipy.linalg as sla
    if lu is None:
        return np.linalg.lstsq(J, -r, rcond=None)[0]
    return sla.lu_solve(lu, -r, check_finite=False)


def newton(fun, jac, x0, p, tol=1e-9, max_iter=40, x_scale=None, what="static equilibrium",
           names=None, reuse=1e-3):
    """Newton iterations on ``fun(x, p) = 0`` with exact Jacobian ``jac(x, p)``.

    A backtracking line search on ``|r|`` keeps the iterates safe. Once an exact Newton step has
    cut ``|r|_inf`` by ``1/reuse`` or more (the quadratic regime), the next steps reuse that
    Jacobian's LU factors (chord steps) as long as each cuts ``|r|`` tenfold, and the chord step
    that converges is followed by one more (a polish costing one residual); otherwise the exact
    Jacobian is recomputed (``reuse=0`` gives plain Newton). Returns ``(x, iterations,
    |r|_inf)``; raises :class:`SolveError` if the residual does not fall below ``tol`` (scaled by
    the residual at the start of the step, floor 1), naming the residual ``what`` and its largest
    equation (``names[k]`` when given; for a beam the strain whose virtual work it is, N or N m).
    """
    x = np.array(x0, float)
    r = np.asarray(fun(x, p), float).ravel()
    r0 = max(np.abs(r).max(), 1.0)
    lu = J = None
    it = 0
    for it in range(1, max_iter + 1):
        nr = np.abs(r).max()
        if nr <= tol * r0:
            return x, it - 1, float(nr)
        if lu is not None:                               # chord step with the kept factors
            xt = x + _step(lu, None, r)
            rt = np.asarray(fun(xt, p), float).ravel()
            if np.all(np.isfinite(rt)) and np.abs(rt).max() <= 0.1 * nr:
                if np.abs(rt).max() <= tol * r0:         # converged: one more chord step polishes
                    x2 = xt + _step(lu, None, rt)        # the error that a Newton step would have
                    r2 = np.asarray(fun(x2, p), float).ravel()
                    if np.all(np.isfinite(r2)) and np.abs(r2).max() < np.abs(rt).max():
                        xt, rt = x2, r2
                x, r = xt, rt
                continue
        J = np.asarray(jac(x, p), float)
        lu = _factor(J)
        dx = _step(lu, J, r)
        t = 1.0
        while t > 1e-4:
            xt = x + t * dx
            rt = np.asarray(fun(xt, p), float).ravel()
            if np.all(np.isfinite(rt)) and np.abs(rt).max() < (1 - 1e-4 * t) * nr:
                break
            t *= 0.5
        else:
            xt, rt = x + dx, np.asarray(fun(x + dx, p), float).ravel()
        x, r = xt, rt
        if not np.all(np.isfinite(r)):
            break
        if not (t == 1.0 and np.abs(r).max() <= reuse * nr):
            lu = None
    if np.all(np.isfinite(r)) and np.abs(r).max() <= tol * r0:
        return x, max_iter, float(np.abs(r).max())
    finite = bool(np.all(np.isfinite(r)))
    k = int(np.nanargmax(np.abs(r))) if finite else int(np.flatnonzero(~np.isfinite(r))[0])
    label = f"equation {k}" + (f" ({names[k]})" if names is not None and k < len(names) else "")
    raise SolveError(f"{what} (Newton)", "not converged" if finite else "residual not finite",
                     [f"largest residual {np.abs(r[k]):.3e} at {label}, tolerance "
                      f"{tol * r0:.3e}", f"after {it} of {max_iter} iterations"])


def continuation(fun, jac, x0, p_of, steps=1, max_steps=64, **kw):
    """Solve ``fun(x, p_of(t)) = 0`` at ``t = 1`` by stepping ``t`` from 0 (halving on failure).

    Returns ``(x, iterations, steps, |r|)``.
    """
    x, t, dt, iters, n = np.array(x0, float), 0.0, 1.0 / steps, 0, 0
    res = 0.0
    while t < 1.0 - 1e-12:
        tn = min(1.0, t + dt)
        try:
            xn, it, res = newton(fun, jac, x, p_of(tn), **kw)
        except SolveError:
            dt *= 0.5
            n += 1
            if n > max_steps or dt < 1e-6:
                raise
            continue
        x, t, iters, n = xn, tn, iters + it, n + 1
        dt = min(2 * dt, 1.0 - t) if dt < 1.0 else dt
    return x, iters, n, res


def static_residual_function(structure, loads=(), gravity=None):
    """CasADi Function ``r(eps, lambda)`` of the static residual at load factor ``lambda``.

    Parameters
    ----------
    structure : BeamStructure
    loads : sequence of PointLoad
    gravity : array (3,) or None
        Gravitational acceleration in the body frame (m/s^2), e.g. ``(0, 0, 9.80665)``.
    """
    eps = ca.SX.sym("eps", structure.n_strains)
    lam = ca.SX.sym("load_factor")
    H = structure.kinematics(eps)
    F = structure.point_load_hforce(H, loads, scale=lam)
    if gravity is not None:
        F = F + lam * structure.gravity_hforce(ca.DM(np.asarray(gravity, float)))
    zero = ca.SX.zeros(structure.n_strains)
    r = structure.generalised_force(H, eps, -F) + structure.elastic_force(eps, zero)
    fun = ca.Function("static_residual", [eps, lam], [r], ["eps", "load_factor"], ["r"])
    from .jacobian import jacobian_function
    jac = jacobian_function("static_jacobian", [eps, lam], r, 0)
    return fun, jac, ca.Function("h", [eps], [H])


def strain_names(structure):
    """Names ``<member>_e<k>_<ext|twist|flap|chord>`` of the strains (and residual equations)."""
    return [f"{m.name}_e{e}_{k}" for m in structure.members for e in range(m.elements)
            for k in ("ext", "twist", "flap", "chord")]


def static_tangent(structure, loads=(), gravity=None):
    """Residual and exact tangent stiffness of the static problem by chain recursion.

    Same equations as :func:`static_residual_function` (load factor ``lambda`` scaling the point
    loads and the weight), as a :class:`aerotrim.beam.tangent.StaticTangent` with argument
    ``(lambda,)``: ``residual(eps, lam)`` (N, N m per strain unit) and
    ``residual_and_jacobian(eps, lam)``; cached on the structure per load set.
    """
    from .tangent import LoadModel, StaticTangent
    key = (tuple(id(ld) for ld in loads), None if gravity is None else tuple(np.ravel(gravity)))
    cache = structure.__dict__.setdefault("_static_tangents", {})
    if key not in cache:
        H = ca.SX.sym("H", 12 * structure.n_points)
        lam = ca.SX.sym("load_factor")
        F = structure.point_load_hforce(H, loads, scale=lam)
        if gravity is not None:
            F = F + lam * structure.gravity_hforce(ca.DM(np.asarray(gravity, float)))
        cache[key] = (StaticTangent(structure, LoadModel(H, [lam], F), names=strain_names(structure)),
                      list(loads))                              # keeps the ids of the key alive
    return cache[key][0]


def _ipopt(fun, jac, x0, tol):
    x = ca.MX.sym("x", x0.size)
    nlp = {"x": x, "f": 0, "g": fun(x, 1.0)}
    solver = ca.nlpsol("static", "ipopt", nlp, {"print_time": False,
                                                "ipopt": {"print_level": 0, "tol": tol,
                                                          "hessian_approximation": "exact"}})
    sol = solver(x0=x0, lbg=0, ubg=0)
    st = solver.stats()
    if not st["success"]:
        r = np.asarray(fun(sol["x"], 1.0)).ravel()
        raise SolveError("static equilibrium (Ipopt)", st["return_status"],
                         [f"largest residual {np.abs(r).max():.3e} at equation {int(np.argmax(np.abs(r)))}"])
    return np.asarray(sol["x"]).ravel(), int(st["iter_count"])


def solve_static(structure, loads=(), gravity=None, steps=1, eps_guess=None, method="newton",
                 tol=1e-10):
    """Nonlinear static deflection of a beam under point loads and gravity.

    Parameters
    ----------
    structure : BeamStructure
    loads : sequence of PointLoad or DistributedLoad
        Dead (body frame) or follower (local frame) forces (N, N/m) and moments (N m, N m/m).
    gravity : array (3,) or None
        Gravitational acceleration in the body frame (m/s^2; z down: ``(0, 0, 9.80665)``).
    steps : int
        Initial number of load steps (halved adaptively when Newton fails).
    eps_guess : array or None
        Starting strains (default: the initial strains).
    method : "newton" or "ipopt"
    tol : float
        Relative residual tolerance.

    Returns
    -------
    StaticSolution
    """
    if method not in ("newton", "ipopt"):
        raise InputError("method", method, "'newton' or 'ipopt'")
    T = static_tangent(structure, loads, gravity)
    x0 = structure.initial_strain.copy() if eps_guess is None else np.asarray(eps_guess, float)
    if method == "ipopt":
        fun, jac, _ = static_residual_function(structure, loads, gravity)
        x, it = _ipopt(fun, jac, x0, tol)
        n = 1
    else:
        from .tangent import single_thread
        with single_thread():
            x, it, n, _ = continuation(lambda x, t: T.residual(x, t), lambda x, t: T.jacobian(x, t),
                                       x0, lambda t: t, steps=steps, tol=tol,
                                       what="static residual of the beam", names=T.names)
    r = float(np.abs(T.residual(x, 1.0)).max())
    return StaticSolution(structure, x, T.chain.h(x), it, n, r)
