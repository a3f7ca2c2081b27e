"""The augmented system a transcription works on.

Rate-limited controls become states: the transcription sees states ``z = [x; u_rated]`` and one
piecewise-constant decision ``v`` per model control, ``v_i = u_i`` for a free control and
``v_i = du_i/dt`` for a rate-limited one. Every user expression (paths, objectives, boundary
conditions) is written in the manoeuvre's symbols ``(t, x, u, udot, p, T)`` and composed here
into functions of ``(t, z, v, p, T)``.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

__all__ = ["Stage"]


class Stage:
    """Augmented dynamics, scales, bounds and user functions of one :class:`Manoeuvre`."""

    def __init__(self, ocp):
        m = ocp.model
        self.ocp = ocp
        self.model = m
        # SX wherever the equations allow it: a model whose xdot needs a numerical solve (a
        # state-dependent mass matrix, an equation nonlinear in xdot) has MX dynamics and so MX
        # manoeuvre symbols, but its residual and outputs may be SX; then the user functions are
        # expanded to SX and implicit collocation expands the NLP (exact SX derivatives, as
        # for an explicit SX model), and only the explicit dynamics keep their MX form
        self.sym = ocp.sym
        if ocp.sym is ca.MX and m.residual.is_a("SXFunction") and m.outputs.is_a("SXFunction"):
            self.sym = ca.SX
        self.nx, self.nu, self.np = m.nx, m.nu, m.npar
        self.rated = [i for i, n in enumerate(m.control_names) if n in ocp.rate_bounds]
        self.nz = self.nx + len(self.rated)
        self.nv = self.nu
        self.z_names = m.state_names + [m.control_names[i] for i in self.rated]
        self.v_names = [("rate of " + n if i in self.rated else n)
                        for i, n in enumerate(m.control_names)]

        self.z_scale = np.array([ocp.scale_of(n) for n in m.state_names]
                                + [ocp.scale_of(m.control_names[i]) for i in self.rated], float)
        self.v_scale = np.array([ocp.scale_of(n) for n in m.control_names], float)
        try:
            self._build_functions()
        except RuntimeError:          # a user expression that SX cannot evaluate: stay MX
            if self.sym is ocp.sym:
                raise
            self.sym = ocp.sym
            self._build_functions()
        self._build_bounds()

    # ------------------------------------------------------------------ functions
    def _split(self, z, v):
        """Model (x, u, udot) from transcription (z, v)."""
        x = z[:self.nx]
        u, udot = [], []
        for i in range(self.nu):
            if i in self.rated:
                u.append(z[self.nx + self.rated.index(i)])
                udot.append(v[i])
            else:
                u.append(v[i])
                udot.append(0)
        return x, ca.vertcat(*u), ca.vertcat(*udot)

    def _build_functions(self):
        S, m, ocp = self.sym, self.model, self.ocp
        z, v, p, zd = S.sym("z", self.nz), S.sym("v", self.nv), S.sym("p", self.np), S.sym("zdot", self.nz)
        t, T = S.sym("t"), S.sym("T")
        x, u, udot = self._split(z, v)
        rates = ca.vertcat(*[v[i] for i in self.rated]) if self.rated else S(0, 1)
        # the explicit dynamics in the symbols of the model's dynamics (MX when xdot comes from a
        # numerical solve, even when the residual and the user functions are SX)
        F = ca.SX if m.dynamics.is_a("SXFunction") else ca.MX
        self.f_sym = F
        fz, fv, fp = F.sym("z", self.nz), F.sym("v", self.nv), F.sym("p", self.np)
        fx, fu, _ = self._split(fz, fv)
        frates = ca.vertcat(*[fv[i] for i in self.rated]) if self.rated else F(0, 1)
        self.f = ca.Function("f", [fz, fv, fp], [ca.vertcat(m.dynamics(fx, fu, fp), frates)],
                             ["z", "v", "p"], ["zdot"])
        self.residual = ca.Function(
            "residual", [zd, z, v, p],
            [ca.vertcat(m.residual(zd[:self.nx], x, u, p),
                        *([zd[self.nx:] - rates] if self.rated else []))],
            ["zdot", "z", "v", "p"], ["res"])
        self.model_xu = ca.Function("model_xu", [z, v], [x, u, udot], ["z", "v"], ["x", "u", "udot"])
        user_in = [ocp._t, ocp._x, ocp._u, ocp._udot, ocp._p, ocp._T]

        def compose(name, exprs):
            e = ca.vertcat(*exprs) if exprs else ocp.sym(0, 1)
            F = ca.Function(name + "_user", user_in, [e])
            if S is ca.SX and not F.is_a("SXFunction"):
                F = F.expand()
            return ca.Function(name, [t, z, v, p, T], [F(t, x, u, udot, p, T)],
                               ["t", "z", "v", "p", "T"], [name])

        L = ocp.lagrange
        self.lagrange = compose("lagrange", [sum(L[1:], L[0])] if L else [ocp.sym(0)])
        self.path = compose("path", [b.expr for b in ocp.paths])
        self.path_lower = np.array([b.lower for b in ocp.paths])
        self.path_upper = np.array([b.upper for b in ocp.paths])
        self.path_labels = [b.label for b in ocp.paths]
        self.ng = len(ocp.paths)
        M = ocp.mayer
        self.mayer = compose("mayer", [sum(M[1:], M[0])] if M else [ocp.sym(0)])
        self.initial = compose("initial", [b.expr for b in ocp.initial_constraints])
        self.final = compose("final", [b.expr for b in ocp.final_constraints])
        self.waypoints = [(f, compose(f"waypoint_{i}", [b.expr]), b)
                          for i, (f, b) in enumerate(ocp.waypoints)]
        self.outputs = ca.Function("outputs_zv", [z, v, p], [m.outputs(x, u, p)], ["z", "v", "p"], ["y"])
        # trim equations at the end: functions of (xdot, z, v, p) with xdot a decision variable
        eqs, labels = [], []
        X, U, P, XD = S.sym("x", self.nx), S.sym("u", self.nu), S.sym("p", self.np), S.sym("xd", self.nx)
        for cond, _ in ocp.final_conditions:
            for label, e in cond.equations(m, XD, X, U, P):
                eqs.append(e)
                labels.append(f"end trim {type(cond).__name__}: {label}")
        E = ca.Function("end_trim_xu", [XD, X, U, P], [ca.vertcat(*eqs) if eqs else S(0, 1)])
        self.end_trim = ca.Function("end_trim", [zd[:self.nx], z, v, p], [E(zd[:self.nx], x, u, p)])
        self.end_trim_labels = labels
        self.n_end_trim = len(labels)

    # ------------------------------------------------------------------ bounds
    def _build_bounds(self):
        m, ocp = self.model, self.ocp
        zl = np.full(self.nz, -math.inf)
        zu = np.full(self.nz, math.inf)
        for i, s in enumerate(m.states):
            lo, hi = ocp.state_bounds.get(s.name, (s.lower, s.upper))
            zl[i], zu[i] = lo, hi
        vl = np.full(self.nv, -math.inf)
        vu = np.full(self.nv, math.inf)
        for i, c in enumerate(m.controls):
            lo, hi = ocp.control_bounds.get(c.name, (c.lower, c.upper))
            if i in self.rated:
                j = self.nx + self.rated.index(i)
                zl[j], zu[j] = lo, hi
                vl[i], vu[i] = ocp.rate_bounds[c.name]
            else:
                vl[i], vu[i] = lo, hi
        self.z_lower, self.z_upper, self.v_lower, self.v_upper = zl, zu, vl, vu
        # boundary values
        z0l, z0u, zNl, zNu = zl.copy(), zu.copy(), zl.copy(), zu.copy()
        names = self.z_names

        def index(key):
            if key.startswith("control:"):
                c = m.control_index(key[8:])
                return self.nx + self.rated.index(c) if c in self.rated else None
            return names.index(key)

        for key, val in ocp.initial_values.items():
            j = index(key)
            if j is not None:
                z0l[j] = z0u[j] = val
        for key, val in ocp.final_values.items():
            j = index(key)
            if j is not None:
                zNl[j] = zNu[j] = val
        for cond, excluded in ocp.final_conditions:
            for name, val in cond.fixed_states(m).items():
                if name not in excluded:
                    j = names.index(name)
                    zNl[j] = zNu[j] = float(val)
        self.z0_lower, self.z0_upper, self.zN_lower, self.zN_upper = z0l, z0u, zNl, zNu
        ic, fc = ocp.initial_constraints, ocp.final_constraints
        self.initial_lower = np.array([b.lower for b in ic])
        self.initial_upper = np.array([b.upper for b in ic])
        self.final_lower = np.array([b.lower for b in fc])
        self.final_upper = np.array([b.upper for b in fc])
        self.initial_labels = [b.label for b in ic]
        self.final_labels = [b.label for b in fc]
        # control values at the end fixed by end({"control": value}) for free controls
        self.vN_fixed = {}
        for key, val in ocp.final_values.items():
            if key.startswith("control:"):
                c = m.control_index(key[8:])
                if c not in self.rated:
                    self.vN_fixed[c] = val
