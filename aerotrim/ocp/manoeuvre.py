"""The manoeuvre builder: an optimal-control problem on any aerotrim :class:`~aerotrim.Model`.

The problem reads like its mathematics::

    import aerotrim as at
    ac = at.load("navion")
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=200.0))
    ocp = at.Manoeuvre(ac, final_time="free")
    ocp.start(op)                                   # x(0) = trim state
    ocp.end(at.LevelFlight(speed=53.64, altitude=230.0))   # x(T) is a trim at these conditions
    ocp.bound("elevator", -0.3, 0.3)
    ocp.rate_bound("aileron", -1.0, 1.0)            # rad/s, through an augmented state
    ocp.path(ocp.output("load_factor") <= 3.5)
    ocp.minimise_time()
    sol = ocp.solve(at.Collocation(intervals=100, degree=3, scheme="radau"))

Signals are addressed by name; :meth:`Manoeuvre.state`, :meth:`~Manoeuvre.control`,
:meth:`~Manoeuvre.output`, :meth:`~Manoeuvre.rate`, :attr:`~Manoeuvre.time` and
:attr:`~Manoeuvre.final_time` return CasADi expressions that combine into constraints and
objectives. Time in s, SI units, angles in rad.
"""

from __future__ import annotations

import math
import numbers

import casadi as ca
import numpy as np

from ..errors import InputError, UnknownNameError
from .constraints import Bounded, split_constraint
from .stage import split_derivative

__all__ = ["Manoeuvre"]


#: states a trim pins only by convention (left free by "end in a trim")


def _is_trim(obj):
    return all(hasattr(obj, a) for a in ("x", "u", "states", "controls"))


def _is_condition(obj):
    return hasattr(obj, "equations") and hasattr(obj, "fixed_states")


def _finite_or_inf(value, field):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or math.isnan(value):
        raise InputError(field, value, "a number (or None for unbounded)")
    return float(value)


class Manoeuvre:
    """An optimal-control problem on a model: dynamics, boundary conditions, bounds, objective.

    Parameters
    ----------
    model : aerotrim.Model
        Any model; its states, controls, parameters and outputs are used by name.
    final_time : float or "free"
        Horizon T in s, or ``"free"`` to make it a decision variable.
    time_bounds : (float, float)
        Bounds on a free final time (s).
    parameters : dict, optional
        Parameter values (name -> value) overriding the model defaults (and a start trim's).
    """

    def __init__(self, model, final_time="free", time_bounds=(1e-3, 1e4), parameters=None):
        self.model = model
        self.name = f"{model.name}_manoeuvre"
        self.description = ""
        self.method = None            # default discretisation (set by problem files)
        self.ipopt_options = {}       # default Ipopt options of solve() (problem files' [method].ipopt)
        if final_time == "free":
            self.free_time = True
            self.fixed_final_time = None
        else:
            T = _finite_or_inf(final_time, "final_time")
            if T is None or not T > 0:
                raise InputError("final_time", final_time, "a positive time in s or 'free'")
            self.free_time = False
            self.fixed_final_time = T
        lo, hi = (float(b) for b in time_bounds)
        if not 0 <= lo < hi:
            raise InputError("time_bounds", time_bounds, "0 <= lower < upper (s)")
        self.time_bounds = (lo, hi)
        use_sx = model.dynamics.is_a("SXFunction") and model.outputs.is_a("SXFunction")
        self.sym = ca.SX if use_sx else ca.MX
        S = self.sym
        self._x = S.sym("x", model.nx)
        self._u = S.sym("u", model.nu)
        self._udot = S.sym("udot", model.nu)
        self._p = S.sym("p", model.npar)
        self._t = S.sym("t")
        self._T = S.sym("T")
        self._y = None
        self._pvals = {}
        self._pvals_trim = None
        self._set_parameters(parameters or {})
        # problem content
        self.state_bounds = {}        # name -> (lower, upper)
        self.control_bounds = {}
        self.rate_bounds = {}         # control name -> (lower, upper) in unit/s
        self.derivative_bounds = {}   # control name -> {order >= 2: (lower, upper) in unit/s^order}
        self.paths = []               # Bounded in user symbols
        self.initial_values = {}      # name -> value (states, rate-limited controls)
        self.initial_constraints = []
        self.final_values = {}
        self.final_constraints = []
        self.final_conditions = []    # (condition, excluded state names)
        self.waypoints = []           # (fraction of T, Bounded)
        self.time_weight = 0.0
        self.mayer = []
        self.lagrange = []
        self.start_trim = None
        self.guesses = {}             # name -> callable(s in [0, 1]) -> value
        self.guess_trim = None
        self.guess_time = None
        self.scales = {}
        self.version = 0              # bumped by every change (invalidates cached NLPs)
        self._cache = {}

    # ------------------------------------------------------------------ symbols
    def _changed(self):
        self.version += 1

    @property
    def time(self):
        """Expression of the time t (s) along the manoeuvre."""
        return self._t

    @property
    def final_time(self):
        """Expression of the final time T (s); a decision variable when free."""
        return self._T

    def state(self, name):
        """Expression of state ``name``."""
        return self._x[self.model.state_index(name)]

    def control(self, name):
        """Expression of control ``name`` (piecewise constant, or a state when rate-limited)."""
        return self._u[self.model.control_index(name)]

    def rate(self, name):
        """Expression of ``d control / dt`` (only for controls with a :meth:`rate_bound` or a
        :meth:`derivative_bound`)."""
        self.model.control_index(name)
        if self.control_order(name) == 0:
            raise InputError("rate of control", name,
                             "a control given a rate_bound() or derivative_bound() first")
        return self._udot[self.model.control_index(name)]

    def control_order(self, name):
        """How many times control ``name`` is integrated: 0 for a piecewise-constant control, 1
        for a rate-limited one (its rate is the decision), k for one with a
        :meth:`derivative_bound` of order k (its k-th derivative is the decision, so the
        control is k - 1 times continuously differentiable)."""
        orders = self.derivative_bounds.get(name, {})
        return max(orders) if orders else int(name in self.rate_bounds)

    def parameter(self, name):
        """Expression of parameter ``name`` (fixed at its value during the solve)."""
        return self._p[self.model.parameter_index(name)]

    def output(self, name):
        """Expression of any model signal by name; model outputs take precedence.

        ``ocp.output("load_factor")``, ``ocp.output("alpha")``; a state, control or parameter
        name returns that signal.
        """
        if name in self.model.output_names:
            if self._y is None:
                self._y = self.model.outputs(self._x, self._u, self._p)
            return self._y[self.model.output_index(name)]
        return self.signal(name)

    def signal(self, name):
        """Expression of a state, control, parameter or output by name."""
        kind = self.model.kind_of(name)
        return {"state": self.state, "control": self.control, "parameter": self.parameter,
                "output": self.output}[kind](name)

    # ------------------------------------------------------------------ parameters, scales
    def _set_parameters(self, values):
        for k, v in values.items():
            self.model.parameter_index(k)
            self._pvals[k] = float(v)

    def set_parameter(self, name, value):
        """Fix parameter ``name`` to ``value`` for this problem.

        Parameters enter the NLP as its parameter vector, so a built transcription is reused
        (re-solving with a new mass or inertia costs no rebuild; warm starts still apply).
        """
        self._set_parameters({name: value})

    @property
    def parameter_values(self):
        """The parameter vector used in the solve (model defaults < start trim < set_parameter)."""
        p = self.model.parameter_values if self._pvals_trim is None else np.array(self._pvals_trim, float)
        for k, v in self._pvals.items():
            p[self.model.parameter_index(k)] = v
        return p

    def scale(self, name, value):
        """Typical magnitude of a state or control (its unit), used to scale the NLP variables
        and to judge the re-simulation defect; it replaces the model's own scale of the signal.

        ``name`` may be a shell-style pattern over the state and control names (``"*_ext"``:
        every extension strain of a flexible aircraft); a pattern that matches nothing is an
        error. Signals far smaller than their scale are solved only to the constraint
        tolerance relative to the scale: give strains their typical magnitude.
        """
        try:
            value = float(value)
        except (TypeError, ValueError):
            value = float("nan")
        if not value > 0 or not math.isfinite(value):
            raise InputError(f"scale of {name}", value, "a positive number")
        pool = self.model.state_names + self.model.control_names   # what the NLP scales
        if any(c in name for c in "*?["):
            import fnmatch
            names = fnmatch.filter(pool, name)
            if not names:
                raise InputError("scale", name, "a state or control name, or a pattern matching "
                                 f"some (e.g. {pool[0]!r}, '*_ext')")
        elif name in pool:
            names = [name]
        else:             # an output or parameter has no NLP variable: its scale would do nothing
            raise UnknownNameError("scale", name, pool, "state or control")
        for n in names:
            self.scales[n] = value
        self._changed()

    # ------------------------------------------------------------------ bounds and paths
    def scale_of(self, name):
        """Typical magnitude of signal ``name`` (its unit): the one given to :meth:`scale`, else
        the model's. The NLP variables, the effort and tracking weights and the re-simulation
        defect are measured in it."""
        return self.scales.get(name, self.model.signal(name).scale)

    def bound(self, name, lower=None, upper=None):
        """Bound a state, control or output by name over the whole manoeuvre.

        States and controls become variable bounds (a control's default bounds are its model
        limits); outputs become path constraints. ``None`` leaves a side unbounded.
        """
        lo = _finite_or_inf(lower, f"bound({name!r}) lower")
        hi = _finite_or_inf(upper, f"bound({name!r}) upper")
        lo = -math.inf if lo is None else lo
        hi = math.inf if hi is None else hi
        if lo > hi:
            raise InputError(f"bound({name!r})", (lo, hi), "lower <= upper")
        kind = self.model.kind_of(name)   # a state or control shadows an output of the same name
        if kind == "state":
            self.state_bounds[name] = (lo, hi)
        elif kind == "control":
            self.control_bounds[name] = (lo, hi)
        elif kind == "output":
            self.paths.append(Bounded(self.output(name), lo, hi, f"bound on {name}"))
        else:
            raise InputError("bound", name, "a state, control or output (parameters are fixed)")
        self._changed()

    def rate_bound(self, name, lower, upper):
        """Limit the rate of control ``name`` to ``lower <= du/dt <= upper`` (unit/s).

        The control becomes an augmented state ``u`` with ``der(u) = w`` and ``w`` the new
        piecewise-constant decision variable, bounded by the limits.
        """
        self.model.control_index(name)
        lo = _finite_or_inf(lower, f"rate_bound({name!r}) lower")
        hi = _finite_or_inf(upper, f"rate_bound({name!r}) upper")
        if lo is None or hi is None or not lo < hi:
            raise InputError(f"rate_bound({name!r})", (lower, upper), "finite lower < upper")
        self.rate_bounds[name] = (lo, hi)
        self._changed()

    def derivative_bound(self, name, order, lower, upper):
        """Bound the ``order``-th time derivative of control ``name`` (unit/s^order), order 2-4
        (acceleration, jerk, snap; order 1 is :meth:`rate_bound`).

        The highest order bounded is the control's decision, piecewise constant over each
        interval: with order k the control and its first k - 1 derivatives are augmented states
        (``rate of``, ``acceleration of``, ``jerk of`` the control), the control is k - 1 times
        continuously differentiable and starts at rest (every derivative zero) when the
        manoeuvre starts from a trim. A smooth control does not excite the structural modes
        that the kinks of a rate-limited (piecewise-linear) one do: what lets a coarse
        collocation mesh of a flexible aircraft agree with the re-simulation of its controls.
        A lower order without its own bound is unbounded (the rate keeps its
        :meth:`rate_bound`).
        """
        self.model.control_index(name)
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 2 <= order <= 4:
            raise InputError(f"derivative_bound({name!r}) order", order,
                             "2 (acceleration), 3 (jerk) or 4 (snap); the rate is rate_bound()")
        lo = _finite_or_inf(lower, f"derivative_bound({name!r}, {order}) lower")
        hi = _finite_or_inf(upper, f"derivative_bound({name!r}, {order}) upper")
        if lo is None or hi is None or not lo < hi:
            raise InputError(f"derivative_bound({name!r}, {order})", (lower, upper),
                             "finite lower < upper")
        self.derivative_bounds.setdefault(name, {})[int(order)] = (lo, hi)
        self._changed()

    def path(self, constraint, lower=None, upper=None, label=None):
        """Impose a path constraint over the whole manoeuvre.

        ``ocp.path(ocp.output("load_factor") <= 3.5)``, ``ocp.path(ocp.output("alpha"), -0.1,
        0.25)``. Expressions may combine states, controls, outputs, rates and time.
        """
        label = label or f"path {len(self.paths)}"
        self.paths += split_constraint(constraint, label, lower, upper)
        self._changed()

    # ------------------------------------------------------------------ boundary conditions
    def start(self, what, exclude=()):
        """Initial condition: a trim, a dict of state values, or a constraint expression.

        Parameters
        ----------
        what : TrimResult, dict or casadi comparison
            A :class:`~aerotrim.TrimResult` fixes every state (and the controls that have rate
            limits) to the trim, uses its parameters and makes it the default initial guess. A
            dict ``{"theta": 0.05, ...}`` fixes those states (and rate-limited controls, and
            the derivatives of smooth ones: ``{"rate of a": 0.0}``). A comparison is imposed at
            t = 0.
        exclude : iterable of str
            State names left free when starting from a trim.
        """
        if _is_trim(what):
            for name, val in zip(self.model.state_names, np.asarray(what.x, float)):
                if name not in exclude:
                    self.initial_values[name] = float(val)
            for name, val in zip(self.model.control_names, np.asarray(what.u, float)):
                self.initial_values.setdefault("control:" + name, float(val))
            if getattr(what, "p", None) is not None and len(np.atleast_1d(what.p)) == self.model.npar:
                self._pvals_trim = np.asarray(what.p, float).copy()
            self.start_trim = what
        elif isinstance(what, dict):
            for k, v in what.items():
                self.initial_values[self._boundary_key(k)] = float(v)
        else:
            self.initial_constraints += split_constraint(
                what, f"initial condition {len(self.initial_constraints)}")
        self._changed()

    def _boundary_key(self, name):
        """Key of a boundary value: a state, ``control:NAME``, or a control derivative
        (``"rate of flap"``: a state of a smooth control, checked when the stage is built)."""
        if name in self.model.control_names:
            return "control:" + name
        order, base = split_derivative(name)
        if order and base in self.model.control_names:
            return name
        self.model.state_index(name)
        return name

    def end(self, what, exclude=None):
        """Terminal condition: a flight condition to end in trim, a trim, a dict or a comparison.

        Parameters
        ----------
        what : condition, TrimResult, dict or casadi comparison
            A condition object (``at.LevelFlight(...)``, ``at.Turn(...)``) imposes its trim
            equations at t = T (the aircraft is in that trim at the end, with the control values
            it holds there) and its fixed states (altitude, heading) unless excluded. A
            TrimResult or dict fixes the final state values (a dict as in :meth:`start`). A
            comparison is imposed at t = T.
        exclude : iterable of str, optional
            State names whose fixed values are not imposed (e.g. ``("psi", "altitude")``). By
            default the horizontal position (``north``, ``east``) is free at the end: where the
            aircraft ends up is not part of a trim.
        """
        if exclude is None:   # the horizontal position states the rigid body publishes
            flight = self.model.flight
            exclude = tuple(n for n in (flight.position if flight is not None else ())
                            if n in self.model.state_names)
        exclude = tuple(exclude)
        for name in exclude:
            self.model.state_index(name)
        if _is_condition(what):
            self.final_conditions.append((what, exclude))
        elif _is_trim(what):
            for name, val in zip(self.model.state_names, np.asarray(what.x, float)):
                if name not in exclude:
                    self.final_values[name] = float(val)
        elif isinstance(what, dict):
            for k, v in what.items():
                self.final_values[self._boundary_key(k)] = float(v)
        else:
            self.final_constraints += split_constraint(
                what, f"terminal condition {len(self.final_constraints)}")
        self._changed()

    def waypoint(self, fraction, constraint, lower=None, upper=None):
        """Impose a constraint at one instant ``t = fraction * T`` (the nearest grid node).

        ``ocp.waypoint(0.5, ocp.state("phi") >= 1.0)`` makes a roll reach 1 rad of bank at
        mid-manoeuvre; with a free final time the instant scales with T.
        """
        f = _finite_or_inf(fraction, "waypoint fraction")
        if f is None or not 0.0 <= f <= 1.0:
            raise InputError("waypoint fraction", fraction, "a number in [0, 1] (fraction of T)")
        for b in split_constraint(constraint, f"waypoint at {f:g} T", lower, upper):
            self.waypoints.append((f, b))
        self._changed()

    # ------------------------------------------------------------------ objectives
    def minimise_time(self, weight=1.0):
        """Add ``weight * T`` to the objective (needs ``final_time="free"``)."""
        if not self.free_time:
            raise InputError("minimise_time", "fixed final time", "Manoeuvre(..., final_time='free')")
        self.time_weight += float(weight)
        self._changed()

    def minimise_effort(self, weights=None, rates=None):
        """Add ``integral sum_i w_i (u_i / scale_i)^2 dt`` over controls (and control rates).

        Parameters
        ----------
        weights : dict or None
            Control name -> weight; ``None`` weighs every control 1. Controls are measured from
            the start trim's values when the manoeuvre starts from a trim, else from zero.
        rates : dict or None
            Rate-limited control name -> weight on ``(du/dt / scale)^2``.
        """
        names = self.model.control_names if weights is None else list(weights)
        w = {n: 1.0 for n in names} if weights is None else {k: float(v) for k, v in weights.items()}
        u0 = dict(zip(self.model.control_names, np.asarray(self.start_trim.u, float))) \
            if self.start_trim is not None else {}
        expr = 0
        for n, wi in w.items():
            s = self.scale_of(n)
            expr = expr + wi * ((self.control(n) - u0.get(n, 0.0)) / s) ** 2
        for n, wi in (rates or {}).items():
            s = self.scale_of(n)
            expr = expr + float(wi) * (self.rate(n) / s) ** 2
        self.add_lagrange(expr)

    def track(self, reference, weights=None):
        """Add ``integral sum_i w_i (y_i(t) - r_i(t))^2 dt`` for named signals.

        Parameters
        ----------
        reference : dict
            Signal name -> reference: a number, a callable ``r(t)`` written with CasADi-compatible
            operations, or a pair ``(times, values)`` interpolated linearly.
        weights : dict, optional
            Signal name -> weight (default 1 divided by the signal's scale squared).
        """
        expr = 0
        for name, ref in reference.items():
            y = self.output(name)
            if isinstance(ref, numbers.Real):
                r = float(ref)
            elif callable(ref):
                r = ref(self._t)
            else:
                times, values = (np.asarray(a, float).ravel() for a in ref)
                if times.size != values.size or times.size < 2 or np.any(np.diff(times) <= 0):
                    raise InputError(f"track reference {name}", "(times, values)",
                                     "two equal-length arrays with increasing times")
                r = ca.interpolant(f"ref_{name}", "linear", [times], values)(self._t)
            w = (weights or {}).get(name, 1.0 / self.scale_of(name) ** 2)
            expr = expr + float(w) * (y - r) ** 2
        self.add_lagrange(expr)

    def add_mayer(self, expr):
        """Add a terminal cost evaluated at t = T (states, controls, outputs, ``final_time``)."""
        self.mayer.append(self._check_expr(expr, "Mayer term"))
        self._changed()

    def add_lagrange(self, expr):
        """Add a running cost ``integral_0^T expr dt``."""
        self.lagrange.append(self._check_expr(expr, "Lagrange term"))
        self._changed()

    def _check_expr(self, expr, what):
        if isinstance(expr, numbers.Real):
            return self.sym(float(expr))
        if not isinstance(expr, (ca.SX, ca.MX)) or expr.numel() != 1:
            raise InputError(what, expr, "a scalar expression of the manoeuvre's signals")
        return expr

    # ------------------------------------------------------------------ initial guesses
    def guess_from_trim(self, trim):
        """Initial guess: every state and control held at a trim's values."""
        if not _is_trim(trim):
            raise InputError("guess_from_trim", trim, "a TrimResult")
        self.guess_trim = trim
        self._changed()

    def guess_linear(self, values):
        """Initial guess: signals varying linearly from a start to an end value.

        ``values`` maps a state or control name to ``(start, end)``.
        """
        for k, (a, b) in values.items():
            self.model.signal(k)
            a, b = float(a), float(b)
            self.guesses[k] = (lambda s, a=a, b=b: a + (b - a) * s)
        self._changed()

    def guess_from_simulation(self, controls, final_time=None, samples=201):
        """Initial guess: simulate the model from the start state under a control history.

        Parameters
        ----------
        controls : dict
            Control name -> constant or callable ``u(t)`` (t in s); unnamed controls hold the
            start trim's value.
        final_time : float, optional
            Horizon of the simulation (default: the fixed or guessed final time).
        """
        from .simulate import simulate_controls
        T = final_time or self.fixed_final_time or self.guess_time
        if T is None:
            raise InputError("guess_from_simulation final_time", None,
                             "a horizon in s (or a fixed/guessed final time)")
        times, X, U = simulate_controls(self, controls, float(T), samples)
        s = times / T
        for row, name in zip(X, self.model.state_names):
            self.guesses[name] = (lambda q, row=row: np.interp(q, s, row))
        for row, name in zip(U, self.model.control_names):   # held over each sample
            self.guesses[name] = (lambda q, row=row: row[np.clip(
                np.searchsorted(s, q, side="right") - 1, 0, len(row) - 1)])
        if self.free_time:
            self.guess_time = float(T)
        self._changed()

    def guess_final_time(self, T):
        """Initial guess of a free final time (s)."""
        T = _finite_or_inf(T, "guess_final_time")
        if T is None or not T > 0:
            raise InputError("guess_final_time", T, "a positive time in s")
        self.guess_time = T
        self._changed()

    # ------------------------------------------------------------------ solve
    def solve(self, method=None, warm_start=None, ipopt=None, verify=True, raise_on_failure=True):
        """Transcribe with ``method`` and solve with Ipopt (exact derivatives).

        Parameters
        ----------
        method : Collocation or MultipleShooting, optional
            Default: the problem file's method, else ``Collocation(intervals=50)``.
        warm_start : ManoeuvreSolution, optional
            A previous solution: with the same discretisation its primal and dual values start
            Ipopt (``warm_start_init_point``); otherwise its trajectories are the initial guess.
        ipopt : dict, optional
            Extra Ipopt options (``{"max_iter": 200}``), over the manoeuvre's ``ipopt_options``
            (a problem file's ``[method].ipopt`` table).
        verify : bool
            Re-simulate the optimal controls with CVODES and report the largest state defect.
        raise_on_failure : bool
            Raise :class:`~aerotrim.errors.SolveError` (with the most violated constraint and its
            interval) when Ipopt does not converge; otherwise return the last iterate.

        Returns
        -------
        ManoeuvreSolution
        """
        from .methods import Collocation
        from .transcription import solve
        method = method or self.method or Collocation(intervals=50)
        ipopt = {**self.ipopt_options, **(ipopt or {})}
        return solve(self, method, warm_start=warm_start, ipopt=ipopt or None, verify=verify,
                     raise_on_failure=raise_on_failure)

    def __repr__(self):
        T = "free" if self.free_time else f"{self.fixed_final_time:g} s"
        return (f"Manoeuvre({self.model.name!r}, final_time={T}, {len(self.paths)} path constraints, "
                f"{len(set(self.rate_bounds) | set(self.derivative_bounds))} rate limits)")
