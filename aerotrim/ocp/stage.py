"""The augmented system a transcription works on.

Rate-limited and smooth controls become states: the transcription sees states
``z = [x; u_rated; derivatives]`` and one piecewise-constant decision ``v`` per model control,
``v_i = u_i`` for a free control, ``v_i = du_i/dt`` for a rate-limited one and
``v_i = d^k u_i / dt^k`` for one of order k (:meth:`Manoeuvre.derivative_bound`), whose
derivatives 1 .. k - 1 are the states ``rate of u_i``, ``acceleration of u_i``, ``jerk of u_i``
(a chain of integrators after the model's states and the rated controls). Every user expression
(paths, objectives, boundary conditions) is written in the manoeuvre's symbols
``(t, x, u, udot, p, T)`` and composed here into functions of ``(t, z, v, p, T)``.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ..errors import InputError

__all__ = ["Stage", "DERIVATIVE_NAMES", "derivative_name", "split_derivative"]

#: name of the k-th time derivative of a control
DERIVATIVE_NAMES = {1: "rate", 2: "acceleration", 3: "jerk", 4: "snap"}


def derivative_name(order, control):
    """``"rate of flap"`` for order 1, ``"jerk of flap"`` for 3; the control itself for 0."""
    return control if order == 0 else f"{DERIVATIVE_NAMES[order]} of {control}"


def split_derivative(name):
    """``(order, control)`` of a derivative name (``(0, name)`` for anything else)."""
    for k, word in DERIVATIVE_NAMES.items():
        if name.startswith(word + " of "):
            return k, name[len(word) + 4:]
    return 0, name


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
        # order of each control: 0 piecewise constant, 1 rate-limited, k: d^k u/dt^k decided
        self.order = [ocp.control_order(n) for n in m.control_names]
        self.rated = [i for i in range(self.nu) if self.order[i] >= 1]
        # derivative states (control i, order j), 1 <= j < order: after x and the rated controls
        self.derivatives = [(i, j) for i in self.rated for j in range(1, self.order[i])]
        self.nz = self.nx + len(self.rated) + len(self.derivatives)
        self.nv = self.nu
        names = m.control_names
        self.z_names = (m.state_names + [names[i] for i in self.rated]
                        + [derivative_name(j, names[i]) for i, j in self.derivatives])
        self.v_names = [derivative_name(self.order[i], n) for i, n in enumerate(names)]

        self.z_scale = np.array([ocp.scale_of(n) for n in m.state_names]
                                + [ocp.scale_of(names[i]) for i in self.rated]
                                + [self._derivative_scale(ocp, i, j) for i, j in self.derivatives],
                                float)
        self.v_scale = np.array([self._derivative_scale(ocp, i, self.order[i])
                                 if self.order[i] >= 2 else ocp.scale_of(n)
                                 for i, n in enumerate(m.control_names)], float)
        try:
            self._build_functions()
        except RuntimeError:          # a user expression that SX cannot evaluate: stay MX
            if self.sym is ocp.sym:
                raise
            self.sym = ocp.sym
            self._build_functions()
        self._build_bounds()

    def _derivative_scale(self, ocp, i, j):
        """Scale of d^j u_i / dt^j for a smooth control of order k >= 2: geometric between the
        control's scale s and the bound B of its decision, s (B / s)^(j / k), i.e. s / tau^j
        with the time tau = (s / B)^(1/k) in which the bounded decision moves the control by
        its scale (an unbounded decision: tau = 1 s)."""
        name = self.model.control_names[i]
        s, k = ocp.scale_of(name), self.order[i]
        lo, hi = ocp.derivative_bounds[name][k]
        B = max(abs(b) for b in (lo, hi) if math.isfinite(b)) if any(
            math.isfinite(b) for b in (lo, hi)) else s
        return s * (B / s) ** (j / k)

    # ------------------------------------------------------------------ functions
    def derivative_index(self, i, j):
        """Position in z of the j-th derivative of control i (j = 0: the control itself)."""
        if j == 0:
            return self.nx + self.rated.index(i)
        return self.nx + len(self.rated) + self.derivatives.index((i, j))

    def _derivative(self, z, v, i, j):
        """d^j u_i / dt^j in (z, v): a state below the control's order, the decision at it."""
        return v[i] if j == self.order[i] else z[self.derivative_index(i, j)]

    def _split(self, z, v):
        """Model (x, u, udot) from transcription (z, v)."""
        x = z[:self.nx]
        u, udot = [], []
        for i in range(self.nu):
            if i in self.rated:
                u.append(z[self.derivative_index(i, 0)])
                udot.append(self._derivative(z, v, i, 1))
            else:
                u.append(v[i])
                udot.append(0)
        return x, ca.vertcat(*u), ca.vertcat(*udot)

    def _chain(self, z, v, sym):
        """Time derivatives of the augmented states (rated controls, then their derivatives)."""
        out = [self._derivative(z, v, i, 1) for i in self.rated]
        out += [self._derivative(z, v, i, j + 1) for i, j in self.derivatives]
        return ca.vertcat(*out) if out else sym(0, 1)

    def _build_functions(self):
        S, m, ocp = self.sym, self.model, self.ocp
        z, v, p, zd = S.sym("z", self.nz), S.sym("v", self.nv), S.sym("p", self.np), S.sym("zdot", self.nz)
        t, T = S.sym("t"), S.sym("T")
        x, u, udot = self._split(z, v)
        rates = self._chain(z, v, S)
        # the explicit dynamics in the symbols of the model's dynamics (MX when xdot comes from a
        # numerical solve, even when the residual and the user functions are SX)
        F = ca.SX if m.dynamics.is_a("SXFunction") else ca.MX
        self.f_sym = F
        fz, fv, fp = F.sym("z", self.nz), F.sym("v", self.nv), F.sym("p", self.np)
        fx, fu, _ = self._split(fz, fv)
        frates = self._chain(fz, fv, F)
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
        unbounded = (-math.inf, math.inf)
        for i, c in enumerate(m.controls):
            lo, hi = ocp.control_bounds.get(c.name, (c.lower, c.upper))
            if i in self.rated:
                j = self.derivative_index(i, 0)
                zl[j], zu[j] = lo, hi
                limits = dict(ocp.derivative_bounds.get(c.name, {}))
                if c.name in ocp.rate_bounds:
                    limits[1] = ocp.rate_bounds[c.name]
                for k in range(1, self.order[i]):
                    j = self.derivative_index(i, k)
                    zl[j], zu[j] = limits.get(k, unbounded)
                vl[i], vu[i] = limits[self.order[i]]
            else:
                vl[i], vu[i] = lo, hi
        self.z_lower, self.z_upper, self.v_lower, self.v_upper = zl, zu, vl, vu
        # boundary values
        z0l, z0u, zNl, zNu = zl.copy(), zu.copy(), zl.copy(), zu.copy()
        names = self.z_names

        def index(key):
            if key.startswith("control:"):
                c = m.control_index(key[8:])
                return self.derivative_index(c, 0) if c in self.rated else None
            order, base = split_derivative(key)
            if order:
                c = m.control_index(base)
                if not order < self.order[c]:
                    raise InputError(f"boundary value of {key!r}", ocp.initial_values.get(
                        key, ocp.final_values.get(key)),
                        f"a derivative below the control's order ({self.order[c]}: "
                        "give it a derivative_bound() of a higher order)")
                return self.derivative_index(c, order)
            return names.index(key)

        if ocp.start_trim is not None:      # a trim is steady: a smooth control starts at rest
            for i, j in self.derivatives:
                z0l[self.derivative_index(i, j)] = z0u[self.derivative_index(i, j)] = 0.0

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
