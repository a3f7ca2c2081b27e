"""From a :class:`Manoeuvre` and a method to an Ipopt NLP, and back to a solution.

The decision variables are scaled by the signals' typical magnitudes: the final time, the node
states ``Z`` (nz x N+1), the piecewise-constant decisions ``V`` (nv x N), the collocation states
(collocation only) and, when the manoeuvre ends in a trim, the state derivative at the end.
The interval dynamics are one CasADi Function mapped over the N intervals, so the expression
graph is the size of one interval; for SX models a small NLP is expanded to SX for fast evaluation
(not with SUNDIALS integrators, which are called as functions with exact sensitivities), and a
collocation NLP gets its Jacobian and Hessian assembled from one interval's derivatives
(:mod:`aerotrim.ocp.derivatives`) instead of differentiating the whole expanded graph; a large
one keeps the mapped MX graph for f and g (see ``Transcription._expand_nlp``).
Constraints are kept in named blocks so a failed solve can say which constraint is violated
and in which interval.
"""

from __future__ import annotations

import math
import time as _time

import casadi as ca
import numpy as np

from ..errors import SolveError, interrupt_guard
from .derivatives import interval_derivatives
from .guess import initial_guess
from .stage import Stage

__all__ = ["Transcription", "solve"]

# The barrier parameter is first updated adaptively (fewer iterations on the Navion manoeuvres and
# robust from poor trim guesses, e.g. the roll whose waypoint is far from the start trim); a solve
# that fails that way is repeated with the monotone (Fiacco-McCormick) strategy, see run().
_IPOPT_DEFAULTS = {"print_level": 0, "sb": "yes", "tol": 1e-8, "max_iter": 1000,
                   "mu_strategy": "adaptive",
                   "bound_mult_init_method": "mu-based"}

# MUMPS settings by the size of one interval's dense block of the KKT matrix, nz (d + 1) (its
# states at the node and the collocation points), measured in benchmarks/ocp_ordering.py:
# - small blocks (the Navion manoeuvres: 13 states, 52 at degree 3): approximate minimum degree
#   ordering, about half the MUMPS time of the automatic choice at N = 100-200 and 10-20 % less
#   than METIS, with Ipopt's pivot tolerance (1e-6; a stricter one leads the Navion roll at
#   N = 100-200 to other local optima, 2.61 and 7.04 s instead of 2.48 s);
# - large blocks (the flexible Helios climb: 63 states, 378 at degree 5): METIS nested dissection
#   factorises 7.9x faster, and the pivot tolerance 1e-4 keeps these ill-conditioned systems
#   accurate: N = 20 converges to T = 38.19 s in 21 iterations and 45 s instead of 33 and 361 s
#   (AMD, 1e-6); METIS with 1e-6 wandered for 187 iterations to a spurious optimum at the time
#   bound.
_LARGE_BLOCK = 100
_EXPAND_LIMIT = 2e6      # SX operations of the N intervals together, see Transcription._expand_nlp
_MUMPS_SMALL = {"mumps_pivot_order": 0}
_MUMPS_LARGE = {"mumps_pivot_order": 5, "mumps_pivtol": 1e-4}


def mumps_options(block):
    """Ipopt's MUMPS options for a KKT matrix whose intervals are dense blocks of ``block``."""
    return dict(_MUMPS_LARGE if block > _LARGE_BLOCK else _MUMPS_SMALL)


class _Block:
    def __init__(self, name, rows, cols, labels, column_kind, offset, times=None):
        self.name, self.rows, self.cols = name, rows, cols
        self.labels, self.column_kind, self.offset, self.times = labels, column_kind, offset, times

    @property
    def size(self):
        return self.rows * self.cols


class Transcription:
    """The NLP of one manoeuvre with one discretisation (built once, solved many times)."""

    def __init__(self, ocp, method):
        t_start = _time.perf_counter()
        self.ocp, self.method = ocp, method
        self.stage = S = Stage(ocp)
        N = self.N = method.intervals
        self.collocation = method.kind == "collocation"
        d = self.d = method.degree if self.collocation else 0
        sundials = not self.collocation and method.integrator in ("cvodes", "idas")
        if self.collocation:
            implicit = method.implicit
            self.implicit = (not ocp.model.dynamics.is_a("SXFunction")) if implicit is None else bool(implicit)
        else:
            self.implicit = method.integrator == "idas"
        nz, nv, nx = S.nz, S.nv, S.nx
        self.T_scale = ocp.fixed_final_time or ocp.guess_time or 1.0
        self.n_end_xdot = nx if S.n_end_trim else 0
        self.block = nz * (d + 1)      # one interval's dense block of the KKT matrix (MUMPS options)

        # one copy of the final time per interval, chained by equalities: every constraint then
        # involves only its own interval's variables, so the Jacobian and Hessian stay banded
        # (a single shared T gives a dense row and column, and superlinear derivative setup)
        Ts = ca.MX.sym("T_scaled", 1, N)
        Zs = ca.MX.sym("Z_scaled", nz, N + 1)
        Vs = ca.MX.sym("V_scaled", nv, N)
        Cs = ca.MX.sym("Zc_scaled", nz * d, N)
        XDs = ca.MX.sym("xdot_end_scaled", self.n_end_xdot)
        P = ca.MX.sym("p", S.np)
        self.layout = [("T", 1, N), ("Z", nz, N + 1), ("V", nv, N), ("Zc", nz * d, N),
                       ("xdot_end", self.n_end_xdot, 1)]
        w = ca.vertcat(ca.vec(Ts), ca.vec(Zs), ca.vec(Vs), ca.vec(Cs), XDs)
        zsc, vsc = ca.DM(S.z_scale), ca.DM(S.v_scale)
        Tk = Ts * self.T_scale         # (1, N)
        T0, T = Tk[0], Tk[N - 1]
        Z = Zs * ca.repmat(zsc, 1, N + 1)
        V = Vs * ca.repmat(vsc, 1, N)
        Zc = Cs * ca.repmat(ca.repmat(zsc, d, 1), 1, N)
        hk = Tk / N
        t0 = hk * ca.DM(np.arange(N)).T
        Pm = ca.repmat(P, 1, N)
        hm, Tm = hk, Tk
        node_times = np.arange(N + 1) / N   # in units of T

        g, lbg, ubg = [], [], []
        self.blocks = []

        def add(name, expr, lower, upper, labels, column_kind="interval", times=None):
            rows, cols = expr.shape
            if rows * cols == 0:
                return
            self.blocks.append(_Block(name, rows, cols, labels, column_kind,
                                      sum(b.size for b in self.blocks), times))
            g.append(ca.vec(expr))
            lo = np.broadcast_to(np.asarray(lower, float).reshape(-1, 1) if np.ndim(lower) else lower,
                                 (rows, cols))
            hi = np.broadcast_to(np.asarray(upper, float).reshape(-1, 1) if np.ndim(upper) else upper,
                                 (rows, cols))
            lbg.append(lo.ravel(order="F"))
            ubg.append(hi.ravel(order="F"))

        interval_times = node_times[:-1]
        if self.collocation:
            F = method.interval_function(S, self.implicit)
            defect, z1, q, gc = F.map(N)(Z[:, :N], Zc, V, Pm, t0, hm, Tm)
            add("collocation equations", defect, 0.0, 0.0,
                [f"{n} at collocation point {j + 1}" for j in range(d) for n in S.z_names],
                times=interval_times)
        else:
            F = method.interval_function(S)
            z1, q = F.map(N)(Z[:, :N], V, Pm, t0, hm, Tm)
            gc = ca.MX(0, N)
        self.interval_function = F
        add("continuity", (Z[:, 1:] - z1) / ca.repmat(zsc, 1, N), 0.0, 0.0,
            [f"{n} at the interval end" for n in S.z_names], times=interval_times)
        if N > 1:
            add("equal final-time copies", Ts[1:] - Ts[:-1], 0.0, 0.0, ["T"], times=interval_times[1:])
        if S.ng:
            Vn = ca.horzcat(V, V[:, N - 1])
            tn = ca.horzcat(t0, T)
            gn = S.path.map(N + 1)(tn, Z, Vn, ca.repmat(P, 1, N + 1), ca.horzcat(Tk, T))
            add("path constraint", gn, S.path_lower, S.path_upper, S.path_labels,
                column_kind="node", times=node_times)
            if gc.numel():
                k = gc.shape[0] // S.ng
                add("path constraint between nodes", gc, np.tile(S.path_lower, k),
                    np.tile(S.path_upper, k),
                    [f"{lab} at collocation point {j + 1}" for j in range(k) for lab in S.path_labels],
                    times=interval_times)
        for fraction, Fw, b in S.waypoints:
            k = int(round(fraction * N))
            j = min(k, N - 1)
            add("waypoint", Fw(k * hk[j], Z[:, k], V[:, j], P, Tk[j]), b.lower, b.upper,
                [b.label], column_kind="start" if k == 0 else "end" if k == N else "node")
        if S.initial_labels:
            add("initial condition", S.initial(0, Z[:, 0], V[:, 0], P, T0), S.initial_lower,
                S.initial_upper, S.initial_labels, column_kind="start")
        if S.final_labels:
            add("terminal condition", S.final(T, Z[:, N], V[:, N - 1], P, T), S.final_lower,
                S.final_upper, S.final_labels, column_kind="end")
        if S.n_end_trim:
            XD = XDs * zsc[:nx]
            eqs = S.end_trim(XD, Z[:, N], V[:, N - 1], P)
            labels = list(S.end_trim_labels)
            if not self._trim_defines_xdot():
                zdot_end = ca.vertcat(XD, ca.MX.zeros(nz - nx))
                res = S.residual(zdot_end, Z[:, N], V[:, N - 1], P)[:nx] / zsc[:nx]
                eqs = ca.vertcat(res, eqs)
                labels = [f"end trim: model equation of {n}" for n in S.z_names[:nx]] + labels
            add("end in trim", eqs, 0.0, 0.0, labels, column_kind="end")

        f_rest = ocp.time_weight * T + S.mayer(T, Z[:, N], V[:, N - 1], P, T)
        J = f_rest + ca.sum2(q)
        g_all = ca.vertcat(*g)
        self.g_function = ca.Function("g", [w, P], [g_all])
        self.g_blocks = g                # one expression per block of self.blocks, in order
        self.lbg = np.concatenate(lbg) if lbg else np.zeros(0)
        self.ubg = np.concatenate(ubg) if ubg else np.zeros(0)
        self.nlp = {"x": w, "p": P, "f": J, "g": g_all}
        self.expand = (S.sym is ca.SX and not sundials and method.expand
                       and F.is_a("SXFunction"))    # not when the interval holds an MX solve
        self.n_w = w.numel()
        self._derivatives = None
        if self.expand and self.collocation:
            self._derivatives = interval_derivatives(self, F, f_rest)
        self._bounds()
        self._solvers = {}
        self.build_time = _time.perf_counter() - t_start

    def _trim_defines_xdot(self):
        """True when the end condition's equations already contain the model's equations."""
        S = self.stage
        m = self.ocp.model
        ref = self.ocp.start_trim
        x = np.asarray(ref.x, float) if ref is not None else m.state_vector()
        u = np.asarray(ref.u, float) if ref is not None else m.control_vector()
        p = self.ocp.parameter_values
        sym = S.sym
        X, U, XD, P = (sym.sym(n, k) for n, k in (("x", m.nx), ("u", m.nu), ("xd", m.nx), ("p", m.npar)))
        args = ca.vertcat(XD, X, U)
        E = ca.vertcat(*[e for cond, _ in self.ocp.final_conditions
                         for _, e in cond.equations(m, XD, X, U, P)])
        R = m.residual(XD, X, U, P)
        jac = ca.Function("trim_jacobians", [XD, X, U, P], [ca.jacobian(E, args), ca.jacobian(R, args)])
        xd0 = np.array(m.dynamics(x, u, p)).ravel()
        JE, JR = (np.array(a) for a in jac(xd0, x, u, p))
        rE = np.linalg.matrix_rank(JE, tol=1e-9)
        return np.linalg.matrix_rank(np.vstack([JE, JR]), tol=1e-9) == rE

    # ------------------------------------------------------------------ bounds
    def _bounds(self):
        S, N, ocp = self.stage, self.N, self.ocp
        if ocp.free_time:
            T_lo, T_hi = ocp.time_bounds
        else:
            T_lo = T_hi = ocp.fixed_final_time
        zl = np.tile(S.z_lower[:, None], (1, N + 1))
        zu = np.tile(S.z_upper[:, None], (1, N + 1))
        zl[:, 0], zu[:, 0] = S.z0_lower, S.z0_upper
        zl[:, N], zu[:, N] = S.zN_lower, S.zN_upper
        vl = np.tile(S.v_lower[:, None], (1, N))
        vu = np.tile(S.v_upper[:, None], (1, N))
        for i, val in S.vN_fixed.items():
            vl[i, N - 1] = vu[i, N - 1] = val
        cl = np.tile(np.tile(S.z_lower, self.d)[:, None], (1, N))
        cu = np.tile(np.tile(S.z_upper, self.d)[:, None], (1, N))
        zs, vs = S.z_scale[:, None], S.v_scale[:, None]
        cs = np.tile(S.z_scale, self.d)[:, None]
        inf = np.full(self.n_end_xdot, math.inf)
        self.lbx = np.concatenate([np.full(N, T_lo / self.T_scale), (zl / zs).ravel("F"), (vl / vs).ravel("F"),
                                   (cl / cs).ravel("F"), -inf])
        self.ubx = np.concatenate([np.full(N, T_hi / self.T_scale), (zu / zs).ravel("F"), (vu / vs).ravel("F"),
                                   (cu / cs).ravel("F"), inf])

    # ------------------------------------------------------------------ packing
    def pack(self, T, Z, V, Zc, XD):
        """Scaled decision vector from physical values."""
        S = self.stage
        zs, vs = S.z_scale[:, None], S.v_scale[:, None]
        cs = np.tile(S.z_scale, self.d)[:, None]
        return np.concatenate([np.full(self.N, T / self.T_scale), (Z / zs).ravel("F"), (V / vs).ravel("F"),
                               (Zc / cs).ravel("F") if self.d else [],
                               np.asarray(XD, float).ravel() / S.z_scale[:self.n_end_xdot]])

    def unpack(self, w):
        """Physical ``(T, Z, V, Zc, xdot_end)`` from a scaled decision vector."""
        S = self.stage
        w = np.asarray(w, float).ravel()
        parts, i = {}, 0
        for name, r, c in self.layout:
            parts[name] = w[i:i + r * c].reshape((r, c), order="F")
            i += r * c
        T = float(parts["T"][0, -1]) * self.T_scale
        Z = parts["Z"] * S.z_scale[:, None]
        V = parts["V"] * S.v_scale[:, None]
        Zc = parts["Zc"] * np.tile(S.z_scale, self.d)[:, None]
        XD = parts["xdot_end"].ravel() * S.z_scale[:self.n_end_xdot]
        return T, Z, V, Zc, XD

    def same_layout(self, other):
        return (other is not None and other.n_w == self.n_w and other.layout == self.layout
                and len(other.lbg) == len(self.lbg))

    # ------------------------------------------------------------------ solving
    def solver(self, options):
        key = tuple(sorted(options.items()))
        if key not in self._solvers:
            opts = {"ipopt." + k: v for k, v in options.items()}
            opts.update({"print_time": False, "expand": self._expand_nlp()})
            if self._derivatives is not None:
                opts.update(self._derivatives)
            self._solvers[key] = ca.nlpsol("manoeuvre", "ipopt", self.nlp, opts)
        return self._solvers[key]

    def _expand_nlp(self):
        """Whether nlpsol expands f and g to one SX graph (N copies of the interval).

        Small NLPs evaluate fastest that way. With the assembled derivatives only f and g are
        left to evaluate, and their MX graph maps the interval Function (SX); so a large NLP
        stays MX: its expansion grows with N (4.5 GB and 49 s of the build at N = 20 for the
        flexible Helios, 3e5 operations per interval, against 1.8 GB and 0.5 s unexpanded; the
        Navion's 3e3 per interval expand at every N up to 600).
        """
        if not self.expand:
            return False
        if self._derivatives is None:
            return True
        return self.N * self.interval_function.n_instructions() <= _EXPAND_LIMIT

    def run(self, w0, ipopt=None, lam_x=None, lam_g=None):
        options = dict(_IPOPT_DEFAULTS)
        options.update(mumps_options(self.block))
        if lam_x is not None:
            options.update({"warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
                            "warm_start_bound_frac": 1e-9, "warm_start_slack_bound_push": 1e-9,
                            "warm_start_slack_bound_frac": 1e-9, "warm_start_mult_bound_push": 1e-9,
                            "mu_init": 1e-6, "mu_strategy": "monotone"})
        options.update(ipopt or {})
        t0 = _time.perf_counter()
        solver = self.solver(options)
        setup = _time.perf_counter() - t0
        args = {"x0": w0, "p": self.ocp.parameter_values, "lbx": self.lbx, "ubx": self.ubx,
                "lbg": self.lbg, "ubg": self.ubg}
        if lam_x is not None:
            args.update({"lam_x0": lam_x, "lam_g0": lam_g})
        t1 = _time.perf_counter()
        # CasADi's Ipopt interface swallows Ctrl-C (status NonIpopt_Exception_Thrown): the guard
        # remembers it and raises KeyboardInterrupt, so the fallback below never restarts an
        # interrupted solve
        with interrupt_guard():
            r = solver(**args)
        wall = _time.perf_counter() - t1
        stats = dict(solver.stats())
        iterations = int(stats.get("iter_count", -1))
        if not stats.get("success") and options["mu_strategy"] == "adaptive" \
                and "mu_strategy" not in (ipopt or {}):
            options["mu_strategy"] = "monotone"          # the fallback: same start, monotone barrier
            t0 = _time.perf_counter()
            solver = self.solver(options)
            setup += _time.perf_counter() - t0
            t1 = _time.perf_counter()
            with interrupt_guard():
                r = solver(**args)
            wall += _time.perf_counter() - t1
            stats = dict(solver.stats())
            iterations += int(stats.get("iter_count", -1))
        out = {k: np.array(v).ravel() for k, v in r.items()}
        info = {"status": stats.get("return_status", "unknown"), "success": bool(stats.get("success")),
                "iterations": iterations, "solve_time": wall, "mu_strategy": options["mu_strategy"],
                "build_time": self.build_time + setup, "n_variables": self.n_w,
                "n_constraints": len(self.lbg), "objective": float(out["f"][0])}
        return out, info

    def diagnostics(self, w):
        """Lines naming the most violated constraints and bounds at ``w`` and their intervals."""
        lines = []
        gv = np.array(self.g_function(w, self.ocp.parameter_values)).ravel()
        viol = np.maximum(self.lbg - gv, gv - self.ubg)
        viol = np.where(np.isfinite(viol), viol, 0.0)
        if viol.size and viol.max() > 0:
            i = int(np.argmax(viol))
            lines.append("most violated constraint: " + self._describe(i) + f", violation {viol[i]:.3g}")
        T, Z, V, Zc, _ = self.unpack(w)
        S = self.stage
        wv = np.maximum(self.lbx - np.asarray(w).ravel(), np.asarray(w).ravel() - self.ubx)
        if np.nanmax(wv) > 1e-9:
            lines.append(f"largest bound violation (scaled): {np.nanmax(wv):.3g}")
        active = []
        for i, n in enumerate(S.v_names):
            at = np.sum(np.isclose(V[i], S.v_lower[i]) | np.isclose(V[i], S.v_upper[i]))
            if at:
                active.append(f"{n} ({at}/{self.N} intervals)")
        if active:
            lines.append("controls at a bound: " + ", ".join(active))
        lines.append(f"final time {T:.4g} s")
        return lines

    def _describe(self, i):
        for b in self.blocks:
            if b.offset <= i < b.offset + b.size:
                j = i - b.offset
                row, col = j % b.rows, j // b.rows
                label = b.labels[row] if row < len(b.labels) else f"row {row}"
                if b.column_kind in ("start", "end"):
                    return f"{b.name} '{label}' at the {b.column_kind}"
                return f"{b.name} '{label}' in {b.column_kind} {col} of {self.N}"
        return f"constraint {i}"


def solve(ocp, method, warm_start=None, ipopt=None, verify=True, raise_on_failure=True):
    """Build (or reuse) the transcription of ``ocp`` with ``method`` and solve it."""
    from .solution import ManoeuvreSolution
    key = (type(method).__name__, tuple(sorted((k, repr(v)) for k, v in vars(method).items())), ocp.version)
    tr = ocp._cache.get(key)
    if tr is None:
        tr = Transcription(ocp, method)
        ocp._cache.clear()
        ocp._cache[key] = tr
    lam_x = lam_g = None
    if warm_start is not None and tr.same_layout(warm_start.transcription):
        w0, lam_x, lam_g = warm_start.w, warm_start.lam_x, warm_start.lam_g
    else:
        w0 = tr.pack(*initial_guess(ocp, tr, warm_start))
    out, info = tr.run(w0, ipopt, lam_x, lam_g)
    sol = ManoeuvreSolution(tr, out, info)
    if verify:
        sol.verify()
    if not info["success"] and raise_on_failure:
        err = SolveError(f"manoeuvre optimisation ({method!r})", info["status"],
                         tr.diagnostics(out["x"]))
        err.solution = sol
        raise err
    return sol
