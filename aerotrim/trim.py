"""Nonlinear trim: Newton on the exact Jacobian for square trims, Ipopt where bounds need it.

Unknowns are the state derivatives ``xdot``, the states ``x``, the controls ``u`` and any freed
parameters. Constraints are the model's own equations ``F(xdot, x, u, p) = 0``, its invariants
(quaternion norm), the condition's equations (e.g. ``airspeed = V``, ``der_q = 0``) and any user
equations. Bounds come from the controls' limits and the outputs' operating limits (e.g. stall
``alpha_max``). CasADi provides every derivative exactly.

Build once, solve many: the symbolic problem is built once per model and *structure* (which
equations, which variables are fixed, which parameters are freed, which user equations) with every
number that a flight condition or the user sets -- the parameter vector, the fixed values (altitude,
heading, a held throttle) and the condition's targets (speed, climb rate, bank angle, load factor) --
as numeric parameters ``theta``. The built problem is cached on the model (``model._cache``, dropped
whenever the model changes), so repeated trims, sweeps and continuation skip the build.

Solution strategy, per call:

1. square system (as many equations as unknowns): Newton on the exact sparse Jacobian (CasADi
   ``rootfinder``, compiled loop; a line-search chord Newton of :mod:`aerotrim.numerics` when the full
   steps fail). Above :data:`aerotrim.numerics.CHORD_SIZE` unknowns (a flexible aircraft) the chord
   Newton goes first, since one Jacobian costs as much as ~100 residuals there: it keeps a Jacobian
   while ``|g|`` contracts tenfold per step, starting from the last one of the previous trim of the
   same structure (continuation). A model may supply its residual Jacobians
   (``model.residual_jacobian()``), shared with its linearisation. The root is accepted when every
   residual is below ``tol`` and it lies within every variable bound and output limit;
2. otherwise (not square, no convergence, or a bound or limit violated at the root): Ipopt with the
   exact Jacobian and Hessian, on the same cached problem, from the same initial guess.

A trim that cannot be met raises :class:`aerotrim.TrimError` naming Ipopt's status, the active
bounds and the largest residuals; a returned :class:`TrimResult` always satisfies every equation to
``tol`` (default 1e-10). Warm start: ``trim(..., guess=previous_result)``; :func:`trim_sweep` trims a
sequence of conditions by continuation.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .conditions import Condition, Equilibrium
from .errors import InputError, TrimError
from .results import Record
from .numerics import CHORD_RATE, SquareNewton

__all__ = ["TrimProblem", "TrimResult", "trim", "trim_sweep"]

_CACHE_KEY = "trim_problems"     # model._cache entry: {structure key: _Compiled}
_MAX_CACHED = 64                 # structures kept per model (oldest dropped first)

_ROUND_OFF = 1e-20   # |value| below which a Newton trim entry is round-off of an exact zero (SI)

_IPOPT = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
          "ipopt.tol": 1e-12, "ipopt.constr_viol_tol": 1e-11, "ipopt.max_iter": 200}

# Ipopt return_status strings that mean "converged"; everything else is a failure. The last two
# occur at a solution whose residual is at round-off level (Ipopt cannot improve it further); they
# are accepted only because every equation's residual is checked independently against ``tol``.
_SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level", "Search_Direction_Becomes_Too_Small")
_EXPLAIN = {
    "Infeasible_Problem_Detected": "the condition cannot be met within the bounds",
    "Restoration_Failed": "no feasible point found near the initial guess",
    "Maximum_Iterations_Exceeded": "no convergence within the iteration limit",
    "Solved_To_Acceptable_Level": "converged only to the acceptable tolerance",
    "Search_Direction_Becomes_Too_Small": "stalled (search direction too small)",
    "Error_In_Step_Computation": "singular equations (is the condition under-determined?)",
    "Not_Enough_Degrees_Of_Freedom": "more equations than unknowns: free a variable or drop an equation",
    "Invalid_Number_Detected": "NaN or inf in the model at the iterate",
}


@dataclass
class TrimResult(Record):
    """A converged trim point.

    Attributes
    ----------
    x, u, p, xdot : ndarray
        States, controls, parameters and state derivatives (model order, SI units).
    states, controls, parameters, outputs : dict
        The same by name (outputs evaluated at the trim).
    residuals : dict
        Every equation's residual by name (model equations ``eq_<state>``, invariants,
        condition and user equations).
    status : str
        Ipopt's ``return_status``; ``"Solve_Succeeded"`` for a Newton solve.
    iterations : int
        Iterations of the solver that produced the trim (Newton steps or Ipopt iterations).
    solve_time : float
        Wall time of the numerical solve (s), without the problem set-up.
    free_parameters : list of str
        Names of the parameters trimmed as unknowns.
    solver : str
        ``"newton"`` (compiled full Newton), ``"newton-ls"`` (line-search chord Newton) or
        ``"ipopt"``.
    """

    record_kind = "trim"

    model: object
    condition: Condition
    x: np.ndarray
    u: np.ndarray
    p: np.ndarray
    xdot: np.ndarray
    residuals: dict
    status: str
    iterations: int
    solve_time: float
    free_parameters: list = field(default_factory=list)
    solver: str = "ipopt"

    @property
    def states(self):
        return dict(zip(self.model.state_names, self.x))

    @property
    def controls(self):
        return dict(zip(self.model.control_names, self.u))

    @property
    def parameters(self):
        return dict(zip(self.model.parameter_names, self.p))

    @property
    def outputs(self):
        y = np.array(self.model.outputs_implicit(self.xdot, self.x, self.u, self.p)).ravel()
        return dict(zip(self.model.output_names, y))

    @property
    def max_residual(self):
        return max((abs(v) for v in self.residuals.values()), default=0.0)

    def __getitem__(self, name):
        """Value of any state, control, parameter or output by name."""
        kind = self.model.kind_of(name)
        return {"state": self.states, "control": self.controls, "parameter": self.parameters,
                "output": self.outputs}[kind][name]

    def to_dict(self):
        """JSON-ready summary (keys of ``aerotrim trim --json``), SI units and radians."""
        y = self.outputs
        d = {"status": self.status, "iterations": self.iterations,
             "residual": self.max_residual, "solve_time": self.solve_time,
             "controls": self.controls, "states": self.states}
        f = self.model.flight
        names = () if f is None else (f.alpha, f.beta, f.theta, f.phi, f.airspeed, f.load_factor,
                                      f.psi_dot)
        for k in names:
            if k in y:
                d[k] = y[k]
        if self.free_parameters:
            d["parameters"] = {k: self.parameters[k] for k in self.free_parameters}
        return d

    def __str__(self):
        lines = [f"Trim of '{self.model.name}' ({type(self.condition).__name__}): {self.status}, "
                 f"{self.iterations} iterations, max residual {self.max_residual:.2e}"]
        rows = [("state", s, self.x[i]) for i, s in enumerate(self.model.states)]
        rows += [("control", s, self.u[i]) for i, s in enumerate(self.model.controls)]
        rows += [("parameter", self.model.signal(n), self.parameters[n]) for n in self.free_parameters]
        for kind, sig, val in rows:
            extra = f"  ({math.degrees(val):.3f} deg)" if sig.unit == "rad" else ""
            lines.append(f"  {kind:<9s} {sig.name:<12s} {val:13.6g} {sig.unit:<7s}{extra}")
        y = self.outputs
        f = self.model.flight
        for k in (() if f is None else f.summary_outputs):
            if k in y:
                sig = self.model.signal(k)
                extra = f"  ({math.degrees(y[k]):.3f} deg)" if sig.unit == "rad" else ""
                lines.append(f"  output    {k:<12s} {y[k]:13.6g} {sig.unit:<7s}{extra}")
        return "\n".join(lines)


class TrimProblem:
    """A trim problem on a model, to adjust before :meth:`solve`.

    Examples
    --------
    >>> tp = TrimProblem(ac, LevelFlight(speed=53.64, altitude=0.0))
    >>> tp.fix("throttle", 0.45)      # hold the throttle ...
    >>> tp.free("airspeed")           # ... and let the speed follow (drops the airspeed equation)
    >>> op = tp.solve()
    """

    def __init__(self, model, condition=None, parameters=None):
        self.model = model
        self.condition = Equilibrium() if condition is None else condition
        meta = _meta(model)
        self._meta = meta
        self.p = meta.p0.copy()
        for k, v in (parameters or {}).items():
            self.p[model.parameter_index(k)] = float(v)
        self._fixed = dict(self.condition.fixed_states(model))
        self._equations = dict(self.condition.targets(model))  # name -> (kind, name, value)
        self._user = []                                         # (name, fn(xdot, x, u, p))
        self._free_params = {}                                  # name -> (lower, upper)
        self._guess = dict(self.condition.guess(model))         # the condition's guesses
        self._user_guess = {}                                   # guesses given by the user
        self._warm = None                                       # (xdot, x, u, p) to start from

    def fix(self, name, value):
        """Hold a state, control or parameter at ``value`` (SI units)."""
        kind = self.model.kind_of(name)
        if kind == "output":
            raise InputError("fix", name, "a state, control or parameter (constrain outputs with subject_to)")
        if kind == "parameter":
            self._free_params.pop(name, None)
            self.p[self.model.parameter_index(name)] = float(value)
        else:
            self._fixed[name] = float(value)
        return self

    def free(self, name, lower=-math.inf, upper=math.inf):
        """Release a parameter (it becomes an unknown within bounds), a state fixed by the
        condition, or drop a condition equation by its name (e.g. ``"airspeed"``)."""
        if name in self._equations:
            del self._equations[name]
        elif name in self._fixed:
            del self._fixed[name]
        elif name in self.model.parameter_names:
            self._free_params[name] = (float(lower), float(upper))
        else:
            raise InputError("free", name, f"a parameter, a fixed state {sorted(self._fixed)} or a "
                                           f"condition equation {sorted(self._equations)}")
        return self

    def subject_to(self, name, value=None, expr=None):
        """Add an equation: output/state ``name`` equals ``value``, or ``expr(xdot, x, u, p) = 0``."""
        if expr is not None:
            self._user.append((name, expr))
        else:
            kind = self.model.kind_of(name)
            if kind == "state":
                self._fixed[name] = float(value)
            elif kind == "output":
                self._equations[name] = ("output", name, float(value))
            else:
                raise InputError("subject_to", name, "a state or output name (fix controls with fix)")
        return self

    def guess(self, **values):
        """Initial guesses for states, controls and freed parameters by name."""
        for k in values:
            self.model.kind_of(k)                 # raises InputError for an unknown name
        self._user_guess.update({k: float(v) for k, v in values.items()})
        return self

    def warm_start(self, result):
        """Start the solve from a previous :class:`TrimResult` of the same model (continuation).

        The condition's own guesses are replaced; guesses given by name with :meth:`guess` and the
        fixed values still take precedence.
        """
        m = self.model
        if not isinstance(result, TrimResult):
            raise InputError("guess", type(result).__name__, "a dict of guesses or a TrimResult")
        if (len(result.x), len(result.u), len(result.p)) != (m.nx, m.nu, m.npar):
            raise InputError("guess", f"trim of '{result.model.name}'",
                             f"a trim of a model with the states, controls and parameters of '{m.name}'")
        self._warm = (np.asarray(result.xdot, float), np.asarray(result.x, float),
                      np.asarray(result.u, float), np.asarray(result.p, float))
        return self

    # -------------------------------------------------------------- assembly and solve
    def _structure(self):
        """The cached compiled problem of this structure (built on first use).

        The structure is what the symbolic problem depends on: the equations (names and what they
        constrain), which states/controls are fixed, which parameters are freed (with their bounds)
        and the user equations. Every number (parameters, fixed values, targets) is a parameter.
        """
        m = self.model
        free = tuple(self._free_params.items())
        eqs = tuple((k, kind, name) for k, (kind, name, _) in self._equations.items())
        key = (eqs, tuple(self._fixed), free, tuple((n, _hashable(fn)) for n, fn in self._user))
        cache = m._cache.get(_CACHE_KEY)
        if cache is None:
            cache = m._cache[_CACHE_KEY] = {}
        comp = cache.get(key)
        if comp is None:
            if len(cache) >= _MAX_CACHED:
                del cache[next(iter(cache))]
            comp = cache[key] = _Compiled(m, self._meta, eqs, tuple(self._fixed), free,
                                          tuple(self._user))
        return comp

    def _build(self):
        """Symbolic problem in the full unknown vector (for benchmarks and inspection).

        Returns ``(z, g, f, labels, n_eq, ineq, free)``: the SX unknowns ``(xdot, x, u, p_free)``,
        the constraint vector (``n_eq`` equations, then the limited outputs ``ineq``), the
        objective, the constraint labels and the freed parameter names, with this problem's numbers
        (parameters, fixed values, targets) substituted; the fixed entries of ``z`` do not appear.
        """
        m = self.model
        comp = self._structure()
        z = ca.SX.sym("z", comp.nz)
        theta = self._theta(comp)
        g = ca.vertcat(*comp.post.call([z[comp.free_idx.tolist()], ca.DM(theta)]))
        f = comp.objective(z[2 * m.nx:2 * m.nx + m.nu])
        return z, g, f, list(comp.labels), comp.n_eq, list(comp.ineq), list(self._free_params)

    def _theta(self, comp):
        """Numeric parameters of the compiled problem: ``(p, fixed values, condition targets)``;
        checks every fixed value against its bounds."""
        fixed, eq = self._fixed, self._equations
        vals = [fixed[n] for n in comp.fixed_names]
        for n, v, lo, hi in zip(comp.fixed_names, vals, comp.fix_lb_list, comp.fix_ub_list):
            if not lo <= v <= hi:
                raise InputError(n, v, f"a value within its bounds [{lo:g}, {hi:g}]")
        theta = np.empty(comp.n_theta)
        n_p, n_f = len(self.p), len(vals)
        theta[:n_p] = self.p
        theta[n_p:n_p + n_f] = vals
        theta[n_p + n_f:n_p + n_f + len(comp.const_vals)] = comp.const_vals
        theta[n_p + len(comp.fixed_idx):] = [eq[k][2] for k, _, _ in comp.eqs]
        return theta

    def _bounds(self, free):
        """Bounds ``(lbx, ubx)`` of the full unknown vector ``(xdot, x, u, p_free)``, fixed entries
        with lower = upper = value (for inspection and benchmarks; :meth:`solve` uses the cached
        structure's)."""
        m, meta = self.model, self._meta
        nx, nu = m.nx, m.nu
        lb = np.full(2 * nx + nu + len(free), -np.inf)
        ub = np.full_like(lb, np.inf)
        lb[nx:2 * nx + nu], ub[nx:2 * nx + nu] = meta.lb, meta.ub
        for j, n in enumerate(free):
            lb[2 * nx + nu + j], ub[2 * nx + nu + j] = self._free_params[n]
        for name, val in self._fixed.items():
            i = meta.z_index.get(name)
            if i is None:
                raise InputError("fixed value", name, f"a state or control of model '{m.name}'")
            if not lb[i] <= val <= ub[i]:
                raise InputError(name, val, f"a value within its bounds [{lb[i]:g}, {ub[i]:g}]")
            lb[i] = ub[i] = val
        return lb, ub

    def _initial(self, free):
        m, meta = self.model, self._meta
        nx = m.nx
        if self._warm is None:
            z0 = meta.z0.copy()
            pw, guesses = self.p, ({**self._guess, **self._user_guess} if self._user_guess
                                   else self._guess)
        else:
            z0 = np.concatenate(self._warm[:3])
            pw, guesses = self._warm[3], self._user_guess
        for k, v in guesses.items():
            i = meta.z_index.get(k)
            if i is not None and i >= nx:
                z0[i] = v
        for k, v in self._fixed.items():
            z0[meta.z_index[k]] = v
        if not free:
            return z0
        pf0 = [self._user_guess.get(n, self._guess.get(n, pw[m.parameter_index(n)])) for n in free]
        return np.concatenate([z0, pf0])

    def solve(self, tol=1e-10, options=None, method="auto"):
        """Solve; return a :class:`TrimResult` or raise :class:`TrimError`.

        Parameters
        ----------
        tol : float
            Largest admissible equation residual of the result (in each equation's units).
        options : dict, optional
            Ipopt options (``"ipopt.max_iter"`` etc.) overriding aerotrim's defaults.
        method : {"auto", "newton", "ipopt"}
            ``"auto"``: Newton on the exact Jacobian when the trim is square and its root lies within
            the bounds, else Ipopt. ``"newton"``: Newton only (raises :class:`TrimError` when it
            fails or violates a bound). ``"ipopt"``: Ipopt only (the pre-cache behaviour).
        """
        if method not in ("auto", "newton", "ipopt"):
            raise InputError("method", method, '"auto", "newton" or "ipopt"')
        m = self.model
        hook = getattr(m, "solve_trim", None)      # a model's own square solver (FlexibleWing)
        if hook is not None:
            res = hook(self, tol, method)
            if res is not None:
                return res
        free = list(self._free_params)
        comp = self._structure()
        theta = self._theta(comp)
        fi, lbf, ubf = comp.free_idx, comp.lbf, comp.ubf
        zf0 = np.minimum(np.maximum(self._initial(free)[fi], lbf), ubf)
        note = None
        if method != "ipopt":
            if not comp.square:
                note = (f"Newton not applicable: {comp.n_eq} equations for {len(fi)} unknowns")
            else:
                newton = comp.newton            # built on first use, outside the timing
                t0 = time.perf_counter()
                if newton.chord_first:          # large: reuse each Jacobian while it contracts
                    r = newton.solve_damped(zf0, theta, newton.tol, accept=tol, reuse=True,
                                            chord_rate=CHORD_RATE)
                    solver = "newton-ls"
                    if not r.converged:
                        first = r.message
                        r = newton.solve(zf0, theta, tol)
                        solver = "newton"
                else:
                    r = newton.solve(zf0, theta, tol)
                    solver = "newton"
                    if not r.converged:
                        first = r.message
                        r = newton.solve_damped(zf0, theta, tol)
                        solver = "newton-ls"
                if not r.converged:
                    note = f"Newton (exact Jacobian) failed: {first}; {r.message}"
                if r.converged:
                    elapsed = time.perf_counter() - t0
                    g_eq, (g_in, excess) = r.residual, r.extra
                    viol = None if excess[0] <= 0.0 else comp.violations(r.z, g_in, lbf, ubf)
                    if not viol:                    # r.converged: every residual <= tol
                        return self._result(comp, r.z, g_eq, theta, "Solve_Succeeded", r.iterations,
                                            elapsed, free, solver)
                    note = "Newton root (exact Jacobian) outside the bounds: " + ", ".join(viol)
            if method == "newton":
                raise TrimError(self._what(), "Newton_Failed", [note])
        solver = comp.ipopt(options)           # built on first use, outside the timing
        lbg = np.concatenate([np.zeros(comp.n_eq), comp.ineq_lo])
        ubg = np.concatenate([np.zeros(comp.n_eq), comp.ineq_hi])
        t0 = time.perf_counter()
        sol = solver(x0=zf0, p=theta, lbx=lbf, ubx=ubf, lbg=lbg, ubg=ubg)
        elapsed = time.perf_counter() - t0
        stats = solver.stats()
        status = stats.get("return_status", "unknown")
        zs = np.asarray(sol["x"]).ravel()
        gs = np.asarray(sol["g"]).ravel()
        n_eq, ineq = comp.n_eq, comp.ineq
        max_res = float(np.max(np.abs(gs[:n_eq]))) if n_eq else 0.0
        ineq_viol = [j for j, (_, _, lo, hi) in enumerate(ineq)
                     if gs[n_eq + j] < lo - tol or gs[n_eq + j] > hi + tol]
        if status not in _SUCCESS or max_res > tol or ineq_viol:
            zfull, lbx, ubx = comp.full(zs, theta)
            diag = self._diagnose(status, zfull, gs, comp.labels, n_eq, ineq, lbx, ubx, free,
                                  n_eq, len(fi), tol)
            if note:
                diag.append(note)
            raise TrimError(self._what(), status, diag)
        return self._result(comp, zs, gs[:n_eq], theta, status, int(stats.get("iter_count", -1)),
                            elapsed, free, "ipopt")

    def _newton_step(self, comp, theta, zf0, tol):
        """Newton (compiled full steps, or chord steps for a large system) from ``zf0`` on the
        cached structure ``comp``; the :class:`TrimResult` when it converges within every bound and
        limit, else None (the caller falls back to :meth:`solve`). The continuation step of
        :func:`trim_sweep`."""
        t0 = time.perf_counter()
        newton = comp.newton
        if newton.chord_first:
            r = newton.solve_damped(zf0, theta, newton.tol, accept=tol, reuse=True,
                                    chord_rate=CHORD_RATE)
        else:
            r = newton.solve(zf0, theta, tol)
        if not r.converged or not r.extra[1][0] <= 0.0:
            return None
        return self._result(comp, r.z, r.residual, theta, "Solve_Succeeded", r.iterations,
                            time.perf_counter() - t0, list(self._free_params),
                            "newton-ls" if newton.chord_first else "newton")

    def _what(self):
        return f"trim of '{self.model.name}' ({self.condition.describe()})"

    def _result(self, comp, zf, g_eq, theta, status, iterations, elapsed, free, solver):
        m = self.model
        nx, nu = m.nx, m.nu
        if solver.startswith("newton"):
            # Newton leaves round-off (~1e-30) where the exact root is zero (the lateral states of a
            # symmetric trim); snap it, so a symmetric trim is exactly symmetric as Ipopt's is.
            # Optimal-control problems started from the trim are sensitive to such noise (the
            # Navion roll took 274 Ipopt iterations from the noisy start, 26 from the snapped one).
            # 1e-20 in SI units is far below any physical value and changes no residual above tol.
            zf = np.where(np.abs(zf) < _ROUND_OFF, 0.0, zf)
        z = comp.full(zf, theta, bounds=False)
        p = self.p.copy()
        for j, n in enumerate(free):
            p[m.parameter_index(n)] = z[2 * nx + nu + j]
        res = dict(zip(comp.labels[:comp.n_eq], g_eq.tolist()))
        return TrimResult(m, self.condition, z[nx:2 * nx], z[2 * nx:2 * nx + nu], p, z[:nx], res,
                          status, iterations, elapsed, free, solver)

    def _diagnose(self, status, z, g, labels, n_eq, ineq, lbx, ubx, free, _n, n_unknown, tol):
        m = self.model
        names = ([f"der_{s}" for s in m.state_names] + m.state_names + m.control_names + free)
        units = ([s.unit + "/s" for s in m.states] + [s.unit for s in m.states]
                 + [c.unit for c in m.controls] + [m.signal(n).unit for n in free])
        out = [_EXPLAIN.get(status, "solver did not converge")]
        if n_eq > n_unknown:
            out.append(f"{n_eq} equations for {n_unknown} unknowns: free a variable or drop an equation")
        for i in range(len(z)):
            if lbx[i] == ubx[i]:
                continue
            span = max(1.0, abs(lbx[i]) if np.isfinite(lbx[i]) else 1.0)
            if np.isfinite(lbx[i]) and z[i] - lbx[i] <= 1e-6 * span:
                out.append(f"{names[i]} at its lower bound {lbx[i]:.6g} {units[i]}")
            elif np.isfinite(ubx[i]) and ubx[i] - z[i] <= 1e-6 * max(1.0, abs(ubx[i])):
                out.append(f"{names[i]} at its upper bound {ubx[i]:.6g} {units[i]}")
        for j, (name, _, lo, hi) in enumerate(ineq):
            v = g[n_eq + j]
            if np.isfinite(lo) and v <= lo + 1e-6 * max(1.0, abs(lo)):
                out.append(f"{name} at its lower limit {lo:.6g} {m.signal(name).unit}")
            elif np.isfinite(hi) and v >= hi - 1e-6 * max(1.0, abs(hi)):
                out.append(f"{name} at its upper limit {hi:.6g} {m.signal(name).unit}")
        order = np.argsort(-np.abs(g[:n_eq]))[:3]
        worst = [f"{labels[i]} = {g[i]:.3e}" for i in order if abs(g[i]) > tol]
        if worst:
            out.append("largest residuals: " + ", ".join(worst))
        return out


def trim(model, condition=None, *, fix=None, free=None, constraints=None, guess=None,
         parameters=None, tol=1e-10, options=None, method="auto"):
    """Trim ``model`` at ``condition`` (default: static equilibrium) with exact derivatives.

    Square trims are solved by Newton on the exact Jacobian of a problem built once per model and
    structure and cached on the model (repeated calls only solve); Ipopt takes over where bounds or
    extra conditions need it (see the module docstring).

    Parameters
    ----------
    model : aerotrim.Model
    condition : Condition
        ``LevelFlight(speed, altitude)``, ``Climb(...)``, ``Turn(...)``, ``PullUp(...)`` or
        ``Equilibrium()``.
    fix : dict, optional
        States, controls or parameters held at given values (SI units).
    free : list of str, optional
        Parameters to release, condition states to unfix, or condition equations to drop.
    constraints : dict, optional
        Extra equations ``output_or_state = value``.
    guess : dict or TrimResult, optional
        Initial guesses by name, or a previous trim of the same model to start from (warm start).
    parameters : dict, optional
        Parameter values overriding the model defaults.
    tol : float
        Largest admissible equation residual of the result.
    options : dict, optional
        Ipopt options overriding aerotrim's defaults.
    method : {"auto", "newton", "ipopt"}
        Solver choice; see :meth:`TrimProblem.solve`.

    Returns
    -------
    TrimResult

    Raises
    ------
    TrimError
        With Ipopt's status, the active bounds, the largest residuals and, when Newton was tried,
        why its root was not taken (status ``"Newton_Failed"`` with ``method="newton"``).
    InputError
        For unknown names, fixed values outside their bounds or a bad ``guess`` / ``method``.
    """
    tp = _problem(model, condition, parameters, fix, free, constraints)
    if isinstance(guess, TrimResult):
        tp.warm_start(guess)
    elif guess:
        tp.guess(**guess)
    return tp.solve(tol=tol, options=options, method=method)


def _problem(model, condition, parameters, fix, free, constraints):
    """A :class:`TrimProblem` with the ``fix`` / ``free`` / ``constraints`` of :func:`trim`."""
    tp = TrimProblem(model, condition, parameters)
    for k, v in (fix or {}).items():
        tp.fix(k, v)
    for k in free or ():
        tp.free(k)
    for k, v in (constraints or {}).items():
        tp.subject_to(k, v)
    return tp


def trim_sweep(model, conditions, *, fix=None, free=None, constraints=None, guess=None,
               parameters=None, tol=1e-10, options=None, method="auto", predictor=True):
    """Trim ``model`` at each of ``conditions`` in turn by continuation.

    Each trim starts from the previous one (the first from ``guess`` or the condition's own guess);
    with ``predictor`` and two previous trims of the same structure, from their secant
    extrapolation to the new condition's targets. All trims share one cached problem, so only
    the first of a structure pays for the build.

    Parameters
    ----------
    conditions : iterable of Condition
        E.g. ``[LevelFlight(speed=v) for v in speeds]`` (speeds in m/s).
    predictor : bool
        Extrapolate the start point linearly in the condition targets (secant predictor).
    fix, free, constraints, guess, parameters, tol, options, method
        As in :func:`trim`, applied to every condition.

    Returns
    -------
    list of TrimResult

    Raises
    ------
    TrimError
        At the first condition that cannot be trimmed (the message names it).
    """
    out, hist = [], []              # (structure, theta, free unknowns) of the last two trims
    hooked = getattr(model, "solve_trim", None) is not None    # the model solves its own trims
    for cond in conditions:
        tp = _problem(model, cond, parameters, fix, free, constraints)
        op = None
        comp = None if hooked else tp._structure()
        theta = None if hooked else tp._theta(comp)
        if hist and method != "ipopt" and hist[-1][0] is comp and comp.square:
            zf0 = hist[-1][2]
            if predictor and len(hist) == 2 and hist[0][0] is comp:
                d = hist[1][1] - hist[0][1]
                dd = float(d @ d)
                if dd > 0.0:
                    zf0 = zf0 + (float((theta - hist[1][1]) @ d) / dd) * (zf0 - hist[0][2])
            op = tp._newton_step(comp, theta, np.minimum(np.maximum(zf0, comp.lbf), comp.ubf), tol)
        if op is None:                      # first trim, new structure, or the step failed
            if out:
                tp.warm_start(out[-1])
            elif isinstance(guess, TrimResult):
                tp.warm_start(guess)
            elif guess:
                tp.guess(**guess)
            op = tp.solve(tol=tol, options=options, method=method)
        if not hooked:
            zf = np.concatenate([op.xdot, op.x, op.u,
                                 op.p[[model.parameter_index(n) for n in op.free_parameters]]])
            hist = (hist + [(comp, theta, zf[comp.free_idx])])[-2:]
        out.append(op)
    return out


def _hashable(fn):
    """``fn`` itself as a cache-key part, or its id when it is unhashable (the cached structure keeps
    ``fn`` alive, so the id cannot be reused while the entry exists)."""
    try:
        hash(fn)
        return fn
    except TypeError:
        return ("id", id(fn))


class _Meta:
    """Per-model numbers trim needs on every call, computed once (cached in ``model._cache``)."""

    def __init__(self, m):
        sig = m.states + m.controls
        self.lb = np.array([s.lower for s in sig], float)
        self.ub = np.array([s.upper for s in sig], float)
        self.p0 = m.parameter_values
        self.z0 = np.concatenate([np.zeros(m.nx), m.state_vector(), m.control_vector()])
        # position in z = (xdot, x, u) of every state and control name
        self.z_index = {s.name: m.nx + i for i, s in enumerate(sig)}


def _meta(model):
    meta = model._cache.get("trim_meta")
    if meta is None:
        meta = model._cache["trim_meta"] = _Meta(model)
    return meta


class _Compiled:
    """A trim structure built once: equations in the free unknowns with numeric parameters
    ``theta = (p, fixed values, condition targets)``, the Newton solver of the square system and
    (on first need) the Ipopt solver of the bounded problem."""

    def __init__(self, model, meta, eqs, fixed_names, free_bounds, user):
        m = model
        nx, nu = m.nx, m.nu
        free = [n for n, _ in free_bounds]
        nz = self.nz = 2 * nx + nu + len(free)
        self.eqs = eqs
        lb = np.full(nz, -np.inf)
        ub = np.full(nz, np.inf)
        lb[nx:2 * nx + nu], ub[nx:2 * nx + nu] = meta.lb, meta.ub
        for j, (_, (lo, hi)) in enumerate(free_bounds):
            lb[2 * nx + nu + j], ub[2 * nx + nu + j] = lo, hi
        # fixed: by name (values in theta), or by coinciding bounds (constants)
        self.fixed_names = fixed_names
        named = [meta.z_index[n] for n in fixed_names]
        const = [i for i in np.flatnonzero(lb == ub) if i not in set(named)]
        fixed_idx = np.array(named + const, int)
        self.fix_lb_list, self.fix_ub_list = lb[named].tolist(), ub[named].tolist()
        self.const_vals = lb[const]
        self.fixed_idx = fixed_idx
        self.lb, self.ub = lb, ub
        mask = np.ones(nz, bool)
        mask[fixed_idx] = False
        self.free_idx = np.flatnonzero(mask)
        self.lbf, self.ubf = lb[self.free_idx], ub[self.free_idx]
        self._fix_slice = slice(m.npar, m.npar + len(fixed_idx))
        ZF = ca.SX.sym("z", len(self.free_idx))
        P = ca.SX.sym("p", m.npar)
        ZC = ca.SX.sym("z_fixed", len(fixed_idx))
        T = ca.SX.sym("target", len(eqs))
        self.theta = ca.vertcat(P, ZC, T)
        self.n_theta = self.theta.numel()
        entries = [None] * nz
        for k, i in enumerate(self.free_idx):
            entries[i] = ZF[k]
        for k, i in enumerate(fixed_idx):
            entries[i] = ZC[k]
        z = ca.vertcat(*entries) if nz else ca.SX(0, 1)
        XD, X, U, PF = z[:nx], z[nx:2 * nx], z[2 * nx:2 * nx + nu], z[2 * nx + nu:]
        Pe = ca.SX(P)
        for j, n in enumerate(free):
            Pe[m.parameter_index(n)] = PF[j]
        y = m.outputs_implicit(XD, X, U, Pe)
        labels = [f"eq_{s}" for s in m.state_names] + m.invariant_names
        g = [m.residual(XD, X, U, Pe), m.invariants(X)]
        for k, (key, kind, name) in enumerate(eqs):
            labels.append(key)
            g.append((XD[m.state_index(name)] if kind == "der" else y[m.output_index(name)]) - T[k])
        for name, fn in user:
            e = ca.vec(ca.SX(fn(XD, X, U, Pe)))
            labels += [name] if e.numel() == 1 else [f"{name}[{i}]" for i in range(e.numel())]
            g.append(e)
        g_eq = ca.vertcat(*g)
        self.n_eq = g_eq.numel()
        self.ineq = [(o.name, i, o.lower, o.upper) for i, o in enumerate(m.output_signals)
                     if math.isfinite(o.lower) or math.isfinite(o.upper)]
        g_in = ca.vertcat(*[y[i] for _, i, _, _ in self.ineq]) if self.ineq else ca.SX(0, 1)
        self.labels = labels + [f"limit_{n}" for n, *_ in self.ineq]
        self.ineq_lo = np.array([lo for *_, lo, _ in self.ineq], float)
        self.ineq_hi = np.array([hi for *_, hi in self.ineq], float)
        self.post = ca.Function("trim_residuals", [ZF, self.theta], [g_eq, g_in])
        # objective: tiny regularisation so an under-determined problem still has a unique answer;
        # a square trim is unaffected (its solution set is isolated)
        scale_u = np.array([max(abs(c.upper - c.lower), 1.0) if math.isfinite(c.upper - c.lower)
                            else 1.0 for c in m.controls])
        u_nom = ca.DM(m.control_vector())
        self.objective = lambda u: 1e-8 * ca.sumsqr((u - u_nom) / ca.DM(scale_u))
        self._zf, self._g_eq, self._g_in, self._g = ZF, g_eq, g_in, ca.vertcat(g_eq, g_in)
        self._f = self.objective(U)
        self.square = self.n_eq == len(self.free_idx)
        znames = [f"der_{s}" for s in m.state_names] + m.state_names + m.control_names + list(free)
        self.free_names = [znames[i] for i in self.free_idx]
        self._newton = None
        self._ipopt = {}
        # the model's residual Jacobians (a bound method: the model owns this cache entry anyway)
        self._jac_hook = getattr(m, "residual_jacobian", None)
        self._dims = (nx, nu, m.npar, [m.parameter_index(n) for n in free])
        self.user = user                    # keeps the user functions (part of the key) alive

    @property
    def newton(self):
        """The :class:`aerotrim.numerics.SquareNewton` of the square system (built on first use)."""
        if self._newton is None:
            self._newton = SquareNewton(self._zf, self.theta, self._g_eq, tol=1e-12, max_iter=30,
                                        extra=[self._g_in, self._excess()],
                                        jacobian=self._assembled_jacobian())
        return self._newton

    def _assembled_jacobian(self):
        """``(zf, theta) -> (dg/dzf, g)`` from the model's residual Jacobians when it provides them
        (``model.residual_jacobian()``, a Function ``(xdot, x, u, p) -> (F_xdot, F_x, F_u, F_p)``
        built once per model and shared with :func:`aerotrim.linearize`), else None (CasADi
        differentiates the whole residual). The other rows (invariants, condition and user
        equations) are differentiated here; they are small."""
        hook = self._jac_hook
        if hook is None:
            return None
        nx, nu, npar, free_p = self._dims
        nz = self.nz
        nf, nfix = len(self.free_idx), len(self.fixed_idx)
        ZF, TH = ca.MX.sym("z", nf), ca.MX.sym("theta", self.n_theta)

        def select(rows, cols, n_rows, n_cols):     # sparse 0/1 matrix with ones at (rows, cols)
            return ca.DM(ca.Sparsity.triplet(n_rows, n_cols, list(map(int, rows)),
                                             list(map(int, cols))), 1.0)

        z = ca.mtimes(select(self.free_idx, range(nf), nz, nf), ZF)
        if nfix:
            z = z + ca.mtimes(select(self.fixed_idx, range(nfix), nz, nfix), TH[self._fix_slice])
        keep = [i for i in range(npar) if i not in free_p]
        Pe = ca.mtimes(select(keep, keep, npar, npar), TH[:npar])
        if free_p:
            Pe = Pe + ca.mtimes(select(free_p, range(len(free_p)), npar, len(free_p)),
                                z[2 * nx + nu:])
        F_xd, F_x, F_u, F_p = hook()(z[:nx], z[nx:2 * nx], z[2 * nx:2 * nx + nu], Pe)
        J_z = ca.horzcat(F_xd, F_x, F_u, F_p[:, free_p] if free_p else ca.MX(nx, 0))
        J_model = ca.mtimes(J_z, select(self.free_idx, range(nf), nz, nf))
        rest = self._g_eq[nx:]
        J_rest = ca.Function("trim_jac_rest", [self._zf, self.theta],
                             [ca.jacobian(rest, self._zf)])(ZF, TH)
        g = ca.Function("trim_g", [self._zf, self.theta], [self._g_eq])(ZF, TH)
        return ca.Function("trim_jac", [ZF, TH], [ca.vertcat(J_model, J_rest), g])

    def ipopt(self, options=None):
        """The Ipopt solver (``x`` = free unknowns, ``p`` = theta), built once per option set."""
        key = repr(sorted((options or {}).items()))
        s = self._ipopt.get(key)
        if s is None:
            opts = dict(_IPOPT)
            opts.update(options or {})
            s = self._ipopt[key] = ca.nlpsol("trim", "ipopt", {"x": self._zf, "p": self.theta,
                                                               "f": self._f, "g": self._g}, opts)
        return s

    def full(self, zf, theta, bounds=True):
        """``(z, lbx, ubx)``: the full unknown vector ``(xdot, x, u, p_free)`` from the free unknowns
        and the fixed values in ``theta``, and its bounds (fixed entries: lower = upper = value);
        ``z`` alone when not ``bounds``."""
        z = np.empty(self.nz)
        z[self.free_idx] = zf
        vals = theta[self._fix_slice]
        z[self.fixed_idx] = vals
        if not bounds:
            return z
        lbx, ubx = self.lb.copy(), self.ub.copy()
        lbx[self.fixed_idx] = vals
        ubx[self.fixed_idx] = vals
        return z, lbx, ubx

    def _excess(self):
        """Largest bound or limit excess at ``z`` (<= 0 when within every bound and output limit),
        evaluated with the Newton residual so that the usual check costs no Python work."""
        parts = [ca.DM(self.lbf) - self._zf, self._zf - ca.DM(self.ubf)]
        if self.ineq:
            parts += [ca.DM(self.ineq_lo) - self._g_in, self._g_in - ca.DM(self.ineq_hi)]
        e = ca.vertcat(*parts)
        return ca.mmax(e) if e.numel() else ca.SX(-1.0)

    def violations(self, zf, g_in, lbf, ubf):
        """Bounds and output limits violated at ``zf`` (empty list when within all of them)."""
        if not (np.any(zf < lbf) or np.any(zf > ubf)
                or (g_in.size and (np.any(g_in < self.ineq_lo) or np.any(g_in > self.ineq_hi)))):
            return []
        out = []
        bad = np.flatnonzero((zf < lbf) | (zf > ubf))
        for k in bad:
            out.append(f"{self.free_names[k]} = {zf[k]:.6g} not in [{lbf[k]:.6g}, {ubf[k]:.6g}]")
        for j, (name, _, lo, hi) in enumerate(self.ineq):
            if not lo <= g_in[j] <= hi:
                out.append(f"{name} = {g_in[j]:.6g} not in [{lo:.6g}, {hi:.6g}]")
        return out
