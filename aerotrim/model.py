"""The symbolic dynamic model: named states, controls, parameters and outputs.

A :class:`Model` holds CasADi (SX) expressions for

* the state equations, explicit ``xdot = f(x, u, p)`` or implicit ``F(xdot, x, u, p) = 0``,
* named outputs ``y = h(x, u, p)`` (outputs may use state derivatives ``der(x)``),
* invariants ``g(x) = 0`` that the dynamics preserve (a quaternion's unit norm),
* disturbances ``w`` (gust velocities, external loads): exogenous inputs that trim holds at zero,
  that linearisation returns an input matrix for, and that simulation drives with ``w(t)``,

and turns them into CasADi Functions on demand. Everything downstream (trim, linearisation,
flutter sweeps, optimal control) works through these Functions, so every Jacobian and Hessian is
exact. Building a model reads like its equations::

    import aerotrim as at
    m = at.Model("mass_spring")
    x = m.state("x", unit="m")
    v = m.state("v", unit="m/s")
    F = m.control("F", unit="N")
    k = m.parameter("k", 4.0, unit="N/m")
    m.set_der(x, v)
    m.set_der(v, F - k * x)           # unit mass
    m.output("energy", 0.5 * v**2 + 0.5 * k * x**2, unit="J")
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from .errors import InputError

__all__ = ["Signal", "Model"]


@dataclass(frozen=True)
class Signal:
    """One named scalar of a model.

    Parameters
    ----------
    name : str
        Identifier, unique within its kind (state, control, parameter, output).
    unit : str
        SI unit as text (``"m/s"``, ``"rad"``, ``"-"`` for dimensionless).
    description : str
        One line for tables and plots.
    lower, upper : float
        Bounds (controls: deflection or setting limits; states: admissible range).
    scale : float
        Typical magnitude, used to scale optimisation variables and to judge defects.
    value : float
        Default value (parameters) or nominal value (states, controls).
    """

    name: str
    unit: str = "-"
    description: str = ""
    lower: float = -math.inf
    upper: float = math.inf
    scale: float = 1.0
    value: float = 0.0


def _check_name(kind, name, taken):
    if not isinstance(name, str) or not name.isidentifier():
        raise InputError(f"{kind} name", name, "a Python identifier such as 'elevator'")
    if name in taken:
        raise InputError(f"{kind} name", name, f"a name not already used by this model's {kind}s")


class Model:
    """A dynamic model written in CasADi SX expressions.

    Build it with :meth:`state`, :meth:`control`, :meth:`parameter`, :meth:`set_der` (or
    :meth:`set_implicit`), :meth:`output` and :meth:`invariant`; read it through the CasADi
    Functions :attr:`dynamics`, :attr:`residual` and :attr:`outputs`.

    Conventions: time in s, SI units throughout; ``der(x)`` is the time derivative of state x.
    """

    def __init__(self, name: str = "model", description: str = ""):
        self.name = name
        self.description = description
        self._signals = {"state": [], "control": [], "parameter": [], "output": [],
                         "disturbance": []}
        self._positions = {k: {} for k in self._signals}
        self._state_by_hash = {}    # element hash of a state symbol -> position (O(1) lookup)
        self._sym = {"state": [], "control": [], "parameter": [], "disturbance": []}
        self._der_sym = []
        self._equations = {}        # state index -> ("explicit", expr) or ("implicit", expr)
        self._implicit_blocks = []  # (state indices, residual vector)
        self._outputs = []          # SX expressions
        self._invariants = []       # (name, expr)
        self.subsets = {}           # name -> (state names, control names)
        self.mode_groups = {}       # group name -> state names, used to name modes (see modes.py)
        self.kind = "model"         # problem kind the model was built from
        self.flight = None          # FlightSignals of a rigid body part (flight conditions need it)
        self.unconnected = ()       # controls left open when the model was composed from parts
        self.wind_points = []       # aerotrim.wind.WindPoint: where gust fields are sampled
        self._cache = {}

    # ------------------------------------------------------------------ declaration
    def _add(self, kind, name, **meta):
        _check_name(kind, name, self._positions[kind])
        self._positions[kind][name] = len(self._signals[kind])
        self._signals[kind].append(Signal(name, **meta))
        self._cache.clear()

    def state(self, name, unit="-", description="", lower=-math.inf, upper=math.inf,
              scale=1.0, value=0.0):
        """Declare a state and return its SX symbol."""
        self._add("state", name, unit=unit, description=description, lower=lower, upper=upper,
                  scale=scale, value=value)
        s = ca.SX.sym(name)
        self._state_by_hash[s.element_hash()] = len(self._sym["state"])
        self._sym["state"].append(s)
        self._der_sym.append(ca.SX.sym("der_" + name))
        return s

    def control(self, name, unit="-", description="", lower=-math.inf, upper=math.inf,
                scale=1.0, value=0.0):
        """Declare a control input and return its SX symbol (bounds are its limits)."""
        self._add("control", name, unit=unit, description=description, lower=lower,
                  upper=upper, scale=scale, value=value)
        s = ca.SX.sym(name)
        self._sym["control"].append(s)
        return s

    def disturbance(self, name, unit="-", description="", scale=1.0):
        """Declare a disturbance input (zero at trim) and return its SX symbol.

        Disturbances are exogenous: gust velocities (m/s), external forces (N). Trim and the
        standard Functions (:attr:`residual`, :attr:`dynamics`, :attr:`outputs`) hold them at
        zero; :attr:`residual_w`, :attr:`dynamics_w` and :attr:`outputs_w` take them as an extra
        argument ``w``, linearisation returns their input matrix and :func:`aerotrim.simulate`
        drives them with ``w(t)`` or a gust field.
        """
        self._add("disturbance", name, unit=unit, description=description, scale=scale)
        s = ca.SX.sym(name)
        self._sym["disturbance"].append(s)
        return s

    def parameter(self, name, value, unit="-", description="", lower=-math.inf,
                  upper=math.inf):
        """Declare a parameter with its default ``value`` and return its SX symbol."""
        self._add("parameter", name, unit=unit, description=description, lower=lower,
                  upper=upper, value=float(value), scale=max(abs(float(value)), 1.0))
        s = ca.SX.sym(name)
        self._sym["parameter"].append(s)
        return s

    def _adopt(self, kind, signal, sym, der=None):
        """Take over an existing symbol (and its derivative symbol for a state) under ``signal``.

        Used by :func:`aerotrim.compose.connect` to build one model from parts without copying
        expressions; ``sym`` keeps its identity, so the parts' expressions stay valid.
        """
        _check_name(kind, signal.name, self._positions[kind])
        self._positions[kind][signal.name] = len(self._signals[kind])
        self._signals[kind].append(signal)
        if kind == "state":
            self._state_by_hash[sym.element_hash()] = len(self._sym["state"])
            self._der_sym.append(der)
        if kind != "output":
            self._sym[kind].append(sym)
        self._cache.clear()

    def limit(self, name, lower=-math.inf, upper=math.inf):
        """Set the operating limits of a signal (e.g. the stall angle of attack on ``alpha``).

        Finite limits on outputs are inequality constraints in trim and optimal control; on
        controls and states they are bounds.
        """
        kind = self.kind_of(name)
        i = self._index(kind, name)
        if not lower < upper:
            raise InputError(f"limits of {name}", (lower, upper), "lower < upper")
        self._signals[kind][i] = replace(self._signals[kind][i], lower=float(lower),
                                         upper=float(upper))
        self._cache.clear()

    def der(self, state):
        """The SX symbol of ``d state / dt`` (for implicit equations and outputs)."""
        return self._der_sym[self._state_position(state)]

    def set_der(self, state, expr):
        """Define ``der(state) = expr``; ``expr`` may contain :meth:`der` symbols (implicit)."""
        i = self._state_position(state)
        self._equations[i] = ("explicit", ca.SX(expr))
        self._cache.clear()

    def set_implicit(self, states, residual):
        """Define the states ``states`` by the implicit equations ``residual = 0``.

        ``residual`` is a vector with one entry per state and may contain :meth:`der` symbols of
        any state; its Jacobian with respect to those derivatives must be non-singular.
        """
        idx = [self._state_position(s) for s in states]
        residual = ca.vec(ca.vertcat(*residual)) if isinstance(residual, (list, tuple)) \
            else ca.vec(ca.SX(residual))
        if residual.numel() != len(idx):
            raise InputError("residual length", residual.numel(), f"{len(idx)} (one per state)")
        for j, i in enumerate(idx):
            self._equations[i] = ("implicit", residual[j])
        self._cache.clear()

    def output(self, name, expr, unit="-", description="", lower=-math.inf, upper=math.inf,
               scale=1.0):
        """Declare a named output ``y = expr(x, u, p[, der(x)])``.

        Finite ``lower``/``upper`` are operating limits (e.g. the stall angle of attack) that trim
        and optimal control impose as inequality constraints.
        """
        self._add("output", name, unit=unit, description=description, lower=lower, upper=upper,
                  scale=scale)
        self._outputs.append(ca.SX(expr))

    def invariant(self, name, expr):
        """Declare ``expr(x) = 0`` preserved by the dynamics (e.g. ``|q|^2 - 1`` for a quaternion).

        Trim enforces it as an equality; linearisation eliminates one state per invariant so the
        state-space model has no spurious zero eigenvalue.
        """
        self._invariants.append((name, ca.SX(expr)))
        self._cache.clear()

    def subset(self, name, states, controls):
        """Name a decoupled sub-model, e.g. ``"longitudinal"``, by its states and controls."""
        for s in states:
            self._state_position(s)
        for c in controls:
            self.control_index(c)
        self.subsets[name] = (tuple(states), tuple(controls))

    # ------------------------------------------------------------------ lookup
    def _state_position(self, state):
        if isinstance(state, str):
            return self.state_index(state)
        state = ca.SX(state)
        i = self._state_by_hash.get(state.element_hash()) \
            if state.is_scalar() and state.is_symbolic() else None
        if i is None:
            raise InputError("state", str(state), f"one of {self.state_names}")
        return i

    def _index(self, kind, name):
        i = self._positions[kind].get(name)
        if i is None:
            raise InputError(f"{kind} name", name,
                             f"one of {[s.name for s in self._signals[kind]]}")
        return i

    def state_index(self, name):
        """Position of state ``name`` in the state vector."""
        return self._index("state", name)

    def control_index(self, name):
        """Position of control ``name`` in the control vector."""
        return self._index("control", name)

    def disturbance_index(self, name):
        """Position of disturbance ``name`` in the disturbance vector."""
        return self._index("disturbance", name)

    def parameter_index(self, name):
        """Position of parameter ``name`` in the parameter vector."""
        return self._index("parameter", name)

    def output_index(self, name):
        """Position of output ``name`` in the output vector."""
        return self._index("output", name)

    def kind_of(self, name):
        """``"state"``, ``"control"``, ``"parameter"`` or ``"output"`` for a signal name."""
        for kind, positions in self._positions.items():
            if name in positions:
                return kind
        raise InputError("signal name", name, f"a state, control, parameter or output of "
                         f"model '{self.name}': {self.signal_names}")

    def signal(self, name):
        """The :class:`Signal` record of any state, control, parameter or output."""
        kind = self.kind_of(name)
        return self._signals[kind][self._index(kind, name)]

    @property
    def states(self):
        return list(self._signals["state"])

    @property
    def controls(self):
        return list(self._signals["control"])

    @property
    def parameters(self):
        return list(self._signals["parameter"])

    @property
    def output_signals(self):
        return list(self._signals["output"])

    @property
    def disturbances(self):
        return list(self._signals["disturbance"])

    @property
    def disturbance_names(self):
        return [s.name for s in self._signals["disturbance"]]

    @property
    def state_names(self):
        return [s.name for s in self._signals["state"]]

    @property
    def control_names(self):
        return [s.name for s in self._signals["control"]]

    @property
    def parameter_names(self):
        return [s.name for s in self._signals["parameter"]]

    @property
    def output_names(self):
        return [s.name for s in self._signals["output"]]

    @property
    def signal_names(self):
        return (self.state_names + self.control_names + self.parameter_names + self.output_names
                + self.disturbance_names)

    @property
    def invariant_names(self):
        return [n for n, _ in self._invariants]

    nx = property(lambda self: len(self._sym["state"]))
    nu = property(lambda self: len(self._sym["control"]))
    npar = property(lambda self: len(self._sym["parameter"]))
    ny = property(lambda self: len(self._outputs))
    nw = property(lambda self: len(self._sym["disturbance"]))

    # symbolic vectors
    x = property(lambda self: ca.vertcat(*self._sym["state"]) if self.nx else ca.SX(0, 1))
    u = property(lambda self: ca.vertcat(*self._sym["control"]) if self.nu else ca.SX(0, 1))
    p = property(lambda self: ca.vertcat(*self._sym["parameter"]) if self.npar else ca.SX(0, 1))
    xdot = property(lambda self: ca.vertcat(*self._der_sym) if self.nx else ca.SX(0, 1))
    w = property(lambda self: ca.vertcat(*self._sym["disturbance"]) if self.nw else ca.SX(0, 1))

    @property
    def parameter_values(self):
        """Default parameter vector (numpy)."""
        return np.array([s.value for s in self._signals["parameter"]], dtype=float)

    def parameter_vector(self, values=None):
        """Parameter vector from defaults overridden by ``values`` (dict name -> value)."""
        p = self.parameter_values
        for k, v in (values or {}).items():
            p[self.parameter_index(k)] = float(v)
        return p

    def expr(self, name):
        """SX expression of a named signal in this model's symbols (x, u, p, der(x))."""
        kind = self.kind_of(name)
        if kind == "output":
            return self._outputs[self.output_index(name)]
        return self._sym[kind][self._index(kind, name)]

    # ------------------------------------------------------------------ functions
    def _residual_expr(self):
        missing = [self.state_names[i] for i in range(self.nx) if i not in self._equations]
        if missing:
            raise InputError("state equations", missing, "set_der() or set_implicit() for every state")
        rows = []
        for i in range(self.nx):
            kind, e = self._equations[i]
            rows.append(self._der_sym[i] - e if kind == "explicit" else e)
        return ca.vertcat(*rows) if rows else ca.SX(0, 1)

    def _zero_w(self, expr):
        """``expr`` with every disturbance set to zero (the trim/standard form)."""
        return ca.substitute(expr, self.w, ca.DM.zeros(self.nw)) if self.nw else expr

    @property
    def is_explicit(self):
        """True when no equation contains a state derivative."""
        F = self._residual_expr()
        J = ca.jacobian(F, self.xdot)
        return bool(ca.is_equal(ca.densify(J), ca.densify(ca.SX.eye(self.nx)), 1))

    @property
    def residual(self):
        """CasADi Function ``F(xdot, x, u, p) -> res`` (disturbances zero); the equations are ``res = 0``."""
        if "residual" not in self._cache:
            self._cache["residual"] = ca.Function(
                "residual", [self.xdot, self.x, self.u, self.p],
                [self._zero_w(self._residual_expr())], ["xdot", "x", "u", "p"], ["res"])
        return self._cache["residual"]

    @property
    def residual_w(self):
        """CasADi Function ``F(xdot, x, u, w, p) -> res`` with the disturbances ``w``."""
        if "residual_w" not in self._cache:
            self._cache["residual_w"] = ca.Function(
                "residual_w", [self.xdot, self.x, self.u, self.w, self.p], [self._residual_expr()],
                ["xdot", "x", "u", "w", "p"], ["res"])
        return self._cache["residual_w"]

    def _explicit_xdot(self):
        """``xdot(x, u, w, p)`` as SX when the equations are linear in ``xdot``, else None."""
        if "explicit_xdot" not in self._cache:
            F = self._residual_expr()
            xd = self.xdot
            J = ca.jacobian(F, xd)
            if ca.depends_on(J, xd):
                out = None
            else:
                F0 = ca.substitute(F, xd, ca.DM.zeros(self.nx))
                if ca.is_equal(ca.densify(J), ca.densify(ca.SX.eye(self.nx)), 2):
                    out = -F0
                else:
                    out = ca.solve(J, -F0)   # exact symbolic solve of the linear implicit equations
            self._cache["explicit_xdot"] = out
        return self._cache["explicit_xdot"]

    def _dynamics_function(self, with_w):
        xd = self._explicit_xdot()
        args, names = [self.x, self.u, self.p], ["x", "u", "p"]
        if with_w:
            args.insert(2, self.w)
            names.insert(2, "w")
        name = "dynamics_w" if with_w else "dynamics"
        if xd is not None:
            return ca.Function(name, args, [xd if with_w else self._zero_w(xd)], names, ["xdot"])
        # nonlinear in xdot: Newton root finder, differentiable by implicit functions
        F = self._residual_expr() if with_w else self._zero_w(self._residual_expr())
        rest = ca.vertcat(*args)
        G = ca.Function("G", [self.xdot, rest], [F])
        rf = ca.rootfinder("solve_xdot", "newton", G, {"abstol": 1e-14})
        guess = ca.Function("guess", args, [ca.substitute(-F, self.xdot, ca.DM.zeros(self.nx))])
        syms = [ca.MX.sym(n, a.numel()) for n, a in zip(names, args)]
        xd_mx = rf(guess(*syms), ca.vertcat(*syms))
        return ca.Function(name, syms, [xd_mx], names, ["xdot"])

    @property
    def dynamics(self):
        """CasADi Function ``f(x, u, p) -> xdot`` (disturbances zero), exact (implicit equations
        solved exactly: symbolically when linear in ``xdot``, else by a Newton root finder with
        implicit-function derivatives)."""
        if "dynamics" not in self._cache:
            self._cache["dynamics"] = self._dynamics_function(False)
        return self._cache["dynamics"]

    @property
    def dynamics_w(self):
        """CasADi Function ``f(x, u, w, p) -> xdot`` with the disturbances ``w``."""
        if "dynamics_w" not in self._cache:
            self._cache["dynamics_w"] = self._dynamics_function(True)
        return self._cache["dynamics_w"]

    @property
    def outputs_implicit(self):
        """CasADi Function ``h(xdot, x, u, p) -> y`` (outputs as declared, disturbances zero)."""
        if "outputs_implicit" not in self._cache:
            y = ca.vertcat(*self._outputs) if self._outputs else ca.SX(0, 1)
            self._cache["outputs_implicit"] = ca.Function(
                "outputs_implicit", [self.xdot, self.x, self.u, self.p], [self._zero_w(y)],
                ["xdot", "x", "u", "p"], ["y"])
        return self._cache["outputs_implicit"]

    @property
    def outputs_implicit_w(self):
        """CasADi Function ``h(xdot, x, u, w, p) -> y`` with the disturbances ``w``."""
        if "outputs_implicit_w" not in self._cache:
            y = ca.vertcat(*self._outputs) if self._outputs else ca.SX(0, 1)
            self._cache["outputs_implicit_w"] = ca.Function(
                "outputs_implicit_w", [self.xdot, self.x, self.u, self.w, self.p], [y],
                ["xdot", "x", "u", "w", "p"], ["y"])
        return self._cache["outputs_implicit_w"]

    def _outputs_function(self, with_w):
        y = ca.vertcat(*self._outputs) if self._outputs else ca.SX(0, 1)
        if not with_w:
            y = self._zero_w(y)
        args, names = [self.x, self.u, self.p], ["x", "u", "p"]
        if with_w:
            args.insert(2, self.w)
            names.insert(2, "w")
        name = "outputs_w" if with_w else "outputs"
        xd = self._explicit_xdot() if ca.depends_on(y, self.xdot) else self.xdot
        if xd is not None:
            y = ca.substitute(y, self.xdot, xd if with_w else self._zero_w(xd))
            return ca.Function(name, args, [y], names, ["y"])
        syms = [ca.MX.sym(n, a.numel()) for n, a in zip(names, args)]
        if with_w:
            X, U, W, P = syms
            y = self.outputs_implicit_w(self.dynamics_w(X, U, W, P), X, U, W, P)
        else:
            X, U, P = syms
            y = self.outputs_implicit(self.dynamics(X, U, P), X, U, P)
        return ca.Function(name, syms, [y], names, ["y"])

    @property
    def outputs(self):
        """CasADi Function ``h(x, u, p) -> y`` with the state derivatives eliminated exactly
        (disturbances zero)."""
        if "outputs" not in self._cache:
            self._cache["outputs"] = self._outputs_function(False)
        return self._cache["outputs"]

    @property
    def outputs_w(self):
        """CasADi Function ``h(x, u, w, p) -> y`` with the disturbances ``w``."""
        if "outputs_w" not in self._cache:
            self._cache["outputs_w"] = self._outputs_function(True)
        return self._cache["outputs_w"]

    @property
    def invariants(self):
        """CasADi Function ``g(x) -> g`` of the invariants (empty when there are none)."""
        if "invariants" not in self._cache:
            g = ca.vertcat(*[e for _, e in self._invariants]) if self._invariants else ca.SX(0, 1)
            self._cache["invariants"] = ca.Function("invariants", [self.x], [g], ["x"], ["g"])
        return self._cache["invariants"]

    def output_function(self, names):
        """CasADi Function ``(x, u, p) -> [y_names]`` for a subset of outputs, by name."""
        idx = [self.output_index(n) for n in names]
        X, U, P = ca.SX.sym("x", self.nx), ca.SX.sym("u", self.nu), ca.SX.sym("p", self.npar)
        h = self.outputs
        if h.is_a("SXFunction"):
            y = h(X, U, P)
        else:
            X, U, P = ca.MX.sym("x", self.nx), ca.MX.sym("u", self.nu), ca.MX.sym("p", self.npar)
            y = h(X, U, P)
        return ca.Function("outputs_" + "_".join(names), [X, U, P], [y[idx]],
                           ["x", "u", "p"], ["y"])

    # ------------------------------------------------------------------ numeric helpers
    def state_vector(self, values=None, base=None):
        """State vector from ``base`` (default: nominal values) overridden by a dict."""
        x = np.array([s.value for s in self.states], float) if base is None else np.array(base, float)
        for k, v in (values or {}).items():
            x[self.state_index(k)] = float(v)
        return x

    def control_vector(self, values=None, base=None):
        """Control vector from ``base`` (default: nominal values) overridden by a dict."""
        u = np.array([s.value for s in self.controls], float) if base is None else np.array(base, float)
        for k, v in (values or {}).items():
            u[self.control_index(k)] = float(v)
        return u

    def evaluate(self, x, u, p=None):
        """Numeric ``(xdot, y)`` at a point, as dicts keyed by state and output name."""
        p = self.parameter_values if p is None else np.asarray(p, float)
        xd = np.array(self.dynamics(x, u, p)).ravel()
        y = np.array(self.outputs(x, u, p)).ravel()
        return dict(zip(self.state_names, xd)), dict(zip(self.output_names, y))

    def __repr__(self):
        return (f"Model({self.name!r}: {self.nx} states, {self.nu} controls, "
                f"{self.npar} parameters, {self.ny} outputs)")

    def __str__(self):
        lines = [repr(self)]
        for kind in ("state", "control", "parameter", "output"):
            sigs = self._signals[kind]
            if sigs:
                lines.append(f"  {kind}s:")
                for s in sigs:
                    extra = f" = {s.value:g}" if kind == "parameter" else ""
                    lines.append(f"    {s.name:<16s} [{s.unit}]{extra}  {s.description}")
        return "\n".join(lines)
