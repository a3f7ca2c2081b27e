"""Ipopt on the design problem with exact gradients (CasADi callbacks around the design responses).

The responses of :class:`aerotrim.design.constraints.ASEDesign` are numeric functions with exact
gradients (eigenvector and adjoint-Lyapunov sensitivities). Here each becomes a CasADi
:class:`casadi.Callback` whose Jacobian is another callback returning that exact gradient, so Ipopt
(``hessian_approximation = limited-memory``) sees exact first derivatives and no finite differences.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

__all__ = ["Response", "VectorCallback", "solve"]


class Response:
    """A named scalar design response ``value(z) -> (v, dv/dz)`` with a bound.

    ``kind`` is ``"upper"`` (``v <= bound``) or ``"lower"`` (``v >= bound``); ``scale`` divides
    the constraint ``(v - bound)`` passed to Ipopt; ``unit`` is for reports.
    """

    def __init__(self, name, fun, bound=None, kind="upper", scale=1.0, unit=""):
        self.name, self.fun, self.bound, self.kind = name, fun, bound, kind
        self.scale, self.unit = float(scale), unit


class _Jac(ca.Callback):
    def __init__(self, owner, n, m):
        ca.Callback.__init__(self)
        self.owner, self.n, self.m = owner, n, m
        self.construct(owner.name + "_jac", {"enable_fd": False})

    def get_n_in(self):
        return 2

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.n, 1) if i == 0 else ca.Sparsity.dense(self.m, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.m, self.n)

    def eval(self, arg):
        return [self.owner.jacobian_at(np.array(arg[0]).ravel())]


class VectorCallback(ca.Callback):
    """``g(z) = [(r_i(z) - b_i) s_i]`` for responses ``r_i`` (sign-flipped for lower bounds), with
    its exact Jacobian; evaluations are cached per design (value and gradient computed together)."""

    def __init__(self, name, n, responses):
        ca.Callback.__init__(self)
        self.name, self.n, self.responses = name, n, list(responses)
        self.m = len(self.responses)
        self._last = None
        self._keep = []
        self.evaluations = 0
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.n, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.m, 1)

    def _eval(self, z):
        if self._last is not None and np.array_equal(self._last[0], z):
            return self._last[1], self._last[2]
        self.evaluations += 1
        vals, jac = np.zeros(self.m), np.zeros((self.m, self.n))
        for i, r in enumerate(self.responses):
            v, g = r.fun(z)
            sgn = -1.0 if r.kind == "lower" else 1.0
            b = 0.0 if r.bound is None else r.bound
            vals[i] = sgn * (v - b) / r.scale
            jac[i] = sgn * np.asarray(g) / r.scale
        self._last = (z.copy(), vals, jac)
        return vals, jac

    def eval(self, arg):
        return [self._eval(np.array(arg[0]).ravel())[0]]

    def jacobian_at(self, z):
        return self._eval(z)[1]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        jac = _Jac(self, self.n, self.m)
        self._keep.append(jac)          # CasADi holds only a raw pointer: keep every one alive
        return jac

    def raw(self, z):
        """Unscaled response values ``{name: value}`` at ``z``."""
        return {r.name: float(r.fun(z)[0]) for r in self.responses}


class _IterationReport(ca.Callback):
    """Ipopt iteration callback: one report line per iteration (objective, constraints, design)."""

    def __init__(self, n, m, objective, constraints, sense, report):
        ca.Callback.__init__(self)
        self.n, self.m, self.obj, self.cons, self.sense, self.report = n, m, objective, constraints, sense, report
        self.count = 0
        self.construct("iteration_report", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        name = ca.nlpsol_out(i)
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.n, 1)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.m, 1)
        if name == "f":
            return ca.Sparsity.dense(1, 1)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        d = dict(zip(ca.nlpsol_out(), arg))
        f = float(d["f"]) * self.obj.scale * self.sense
        g = np.array(d["g"]).ravel()
        parts = "  ".join(f"{r.name} {gi:+.3e}" for r, gi in zip(self.cons, g))
        self.report(f"  iter {self.count:3d}  {self.obj.name} {f:.6g} {self.obj.unit}  "
                    f"[scaled g <= 0] {parts}")
        self.count += 1
        return [0]


def solve(objective, constraints, z0, lower, upper, names, max_iter=100, tol=1e-7, report=None,
          objective_sense="min"):
    """Minimise ``objective`` (a :class:`Response`, value scaled by its ``scale``) subject to the
    ``constraints`` (:class:`Response` list) and bounds, with Ipopt and exact gradients.

    Returns a dict: ``status``, ``success``, ``z``, ``objective``, ``iterations``, ``history``
    (per Ipopt iteration: objective, primal and dual infeasibility), ``lam_g``, ``lam_x``,
    ``solve_time`` (s), ``evaluations``.
    """
    n = len(z0)
    z = ca.MX.sym("z", n)
    sgn = -1.0 if objective_sense == "max" else 1.0
    fobj = VectorCallback("objective", n, [Response(objective.name, lambda x: tuple(
        np.asarray(v) * sgn for v in objective.fun(x)), None, "upper", objective.scale)])
    gcb = VectorCallback("constraints", n, constraints) if constraints else None
    nlp = {"x": z, "f": fobj(z)}
    if gcb is not None:
        nlp["g"] = gcb(z)
    opts = {"ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": int(max_iter),
            "ipopt.tol": tol, "ipopt.acceptable_tol": 10 * tol, "ipopt.print_level": 0,
            "print_time": 0, "ipopt.sb": "yes", "ipopt.mu_strategy": "adaptive"}
    live = None
    if report is not None:
        live = _IterationReport(n, len(constraints), objective, constraints, sgn, report)
        opts["iteration_callback"] = live
    S = ca.nlpsol("design", "ipopt", nlp, opts)
    t0 = time.perf_counter()
    kw = {"x0": z0, "lbx": lower, "ubx": upper}
    if gcb is not None:
        kw["ubg"] = 0.0
        kw["lbg"] = -np.inf
    sol = S(**kw)
    dt = time.perf_counter() - t0
    st = S.stats()
    its = st.get("iterations", {})
    hist = [{"iteration": i, "objective": float(o) * objective.scale * sgn, "inf_pr": float(p),
             "inf_du": float(d)} for i, (o, p, d) in enumerate(zip(its.get("obj", []),
                                                                 its.get("inf_pr", []),
                                                                 its.get("inf_du", [])))]
    if report is not None:
        h = hist[-1] if hist else None
        if h is not None:
            report(f"  Ipopt: {st.get('return_status')}, {int(st.get('iter_count', 0))} iterations, "
                   f"primal inf {h['inf_pr']:.2e}, dual inf {h['inf_du']:.2e}")
    zs = np.array(sol["x"]).ravel()
    return {"status": st.get("return_status", "unknown"), "success": bool(st.get("success")),
            "z": zs, "objective": float(objective.fun(zs)[0]), "iterations": int(st.get("iter_count", 0)),
            "history": hist, "lam_g": np.array(sol["lam_g"]).ravel() if gcb is not None else np.zeros(0),
            "lam_x": np.array(sol["lam_x"]).ravel(), "solve_time": dt,
            "evaluations": fobj.evaluations + (gcb.evaluations if gcb is not None else 0),
            "_fobj": fobj, "_gcb": gcb, "sense": sgn}


def kkt(result, lower, upper):
    """KKT residuals of an Ipopt result (scaled problem): stationarity ``||grad f + J^T lam_g +
    lam_x||_inf``, primal infeasibility, complementarity ``max |lam_g g|`` and the sign check of the
    multipliers (``lam_g >= 0`` for ``g <= 0``)."""
    z = result["z"]
    f_grad = result["_fobj"].jacobian_at(z)[0]
    lam_g, lam_x = result["lam_g"], result["lam_x"]
    if result["_gcb"] is not None:
        g = result["_gcb"]._eval(z)[0]
        J = result["_gcb"].jacobian_at(z)
    else:
        g, J = np.zeros(0), np.zeros((0, z.size))
    stat = f_grad + J.T @ lam_g + lam_x
    scale = max(1.0, np.abs(f_grad).max())
    at_lo = np.isclose(z, lower, rtol=0, atol=1e-6)
    at_up = np.isclose(z, upper, rtol=0, atol=1e-6)
    return {"stationarity": float(np.abs(stat).max() / scale),
            "primal_infeasibility": float(max(0.0, g.max())) if g.size else 0.0,
            "complementarity": float(np.abs(lam_g * g).max()) if g.size else 0.0,
            "multiplier_sign_ok": bool(np.all(lam_g >= -1e-8)),
            "active_constraints": [i for i in range(g.size) if g[i] > -1e-4],
            "at_lower_bound": np.flatnonzero(at_lo).tolist(),
            "at_upper_bound": np.flatnonzero(at_up).tolist()}
