"""Time simulation of any :class:`aerotrim.Model`: ``at.simulate(model, start, t_final, ...)``.

The model's equations ``F(x', x, u, w, p) = 0`` are integrated from a start point with

* ``method="cvodes"`` (default): the exact explicit dynamics ``x' = f(x, u, w, p)`` (the implicit
  equations solved exactly by a sparse LU), CVODES BDF with tolerance ``tolerance`` and the exact
  Jacobian ``-F_x'^-1 F_x`` (see :func:`_ode_function`); order at most 2 when the model has fast,
  lightly damped modes (``max_order``);
* ``method="idas"``: the implicit equations as a DAE ``x' = z, 0 = F(z, x, u, w, p)`` (IDAS);
* ``method="midpoint"``: the implicit mid-point rule on ``F`` with fixed step ``dt`` (second order,
  A-stable, energy-conserving for a linear undamped structure; for stiff beam models and the
  fastest choice for free-flying flexible aircraft), Newton with a kept exact Jacobian, a step
  split in two where Newton fails.

Speed on Helios at 227 kg (2 cores shared, 10 s simulated from a 0.1 m/s speed perturbation, the
functions built once per model, first call in brackets): 2 elements per member (109 states)
mid-point 1.9 s (20 s), CVODES 47 s (105 s; before: 256 s for 1 s simulated, its Jacobian
differentiated through the linear solve and BDF5 creeping at the ~5000 rad/s undamped extension
modes); 4 elements (205 states) mid-point 6.2 s (63 s), CVODES 256 s (410 s). The mid-point's
50 ms steps follow CVODES at 1e-8 to 0.1 % of the airspeed deviation there; CVODES at order 2
needs ~640 steps per simulated second for 1e-8 (~70 for 1e-6, 1 % error).

Controls and disturbances are given as numbers, functions of time, or laws of time and state:

* ``controls={"elevator": doublet}`` (others hold the start values), or a law
  ``controls=lambda t, x: u`` returning the whole control vector (closes a loop; e.g.
  :func:`state_feedback`);
* ``disturbances=field`` (an :class:`aerotrim.wind.GustField`, sampled at the model's
  :attr:`~aerotrim.Model.wind_points` as they move), ``{"wind_down": f}`` or a law of ``(t, x)``.

A function written with CasADi-compatible operations (``casadi.if_else``, arithmetic, the fields of
:mod:`aerotrim.wind`) is integrated exactly; a function that only accepts numbers is held constant
over each output interval (zero-order hold, noted in the result).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .errors import InputError, SolveError
from .results import Record

__all__ = ["simulate", "SimulationResult", "state_feedback", "PiecewiseSimulator"]


@dataclass
class SimulationResult(Record):
    """A simulated time history with named signals.

    Attributes
    ----------
    t : ndarray (n_t,)
        Time (s).
    x, u, w, y : ndarray (n_t, n)
        States, controls, disturbances and outputs, columns in the model's order.
    method : str
        Integration method used.
    notes : list of str
        E.g. which inputs were held piecewise constant.
    """

    model: object
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    w: np.ndarray
    y: np.ndarray
    p: np.ndarray
    method: str = "cvodes"
    notes: list = field(default_factory=list)
    record_kind = "simulation"

    def __getitem__(self, name):
        """Time history (n_t,) of any state, control, disturbance or output by name."""
        m = self.model
        kind = m.kind_of(name)
        if kind == "state":
            return self.x[:, m.state_index(name)]
        if kind == "control":
            return self.u[:, m.control_index(name)]
        if kind == "disturbance":
            return self.w[:, m.disturbance_index(name)]
        if kind == "output":
            return self.y[:, m.output_index(name)]
        return np.full(len(self.t), self.p[m.parameter_index(name)])

    state = output = control = disturbance = __getitem__

    @property
    def names(self):
        m = self.model
        return m.state_names + m.control_names + m.disturbance_names + m.output_names

    def to_dict(self):
        """``{"t": [...], signal: [...], ...}`` of plain lists (JSON-serialisable)."""
        out = {"model": self.model.name, "method": self.method,
               "notes": list(self.notes), "t": self.t.tolist()}
        out.update({n: self[n].tolist() for n in self.names})
        return out

    def to_table(self):
        """A pandas DataFrame indexed by time when pandas is installed, else a dict of arrays."""
        cols = {"t": self.t, **{n: self[n] for n in self.names}}
        try:
            import pandas as pd
        except ImportError:
            return cols
        return pd.DataFrame(cols).set_index("t")

    def plot(self, names, file=None):
        """Plot the named signals against time, one panel each; save to ``file`` if given."""
        import matplotlib.pyplot as plt
        names = [names] if isinstance(names, str) else list(names)
        fig, axes = plt.subplots(len(names), 1, sharex=True, figsize=(7, 1.8 * len(names) + 0.6),
                                 squeeze=False)
        for ax, n in zip(axes[:, 0], names):
            ax.plot(self.t, self[n])
            ax.set_ylabel(f"{n} [{self.model.signal(n).unit}]")
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel("t [s]")
        fig.tight_layout()
        if file is not None:
            fig.savefig(file, dpi=120)
            plt.close(fig)
        return fig

    def __repr__(self):
        return (f"SimulationResult({self.model.name!r}: {len(self.t)} samples to "
                f"t = {self.t[-1]:g} s, {self.method})")


class PiecewiseSimulator:
    """CVODES integration of ``zdot = f(z, v, p)`` with ``v`` constant over each interval.

    Parameters
    ----------
    f : casadi.Function
        ``(z, v, p) -> zdot`` (SX or MX).
    points : int
        Output points per interval (equally spaced, the interval end included).
    tolerance : float
        Relative and absolute tolerance; the absolute one in units of ``scale``.
    scale : array (nz,), optional
        Typical magnitude of each state (its unit). CVODES integrates ``z / scale``, so the
        absolute tolerance means the same fraction of every state: with one absolute tolerance
        in SI units, a strain of 1e-7 and a position of 1e3 m cannot both be integrated
        accurately. Default: 1 (absolute tolerance in SI units).
    """

    def __init__(self, f, points=1, tolerance=1e-10, scale=None):
        nz, nv, np_ = (f.size1_in(i) for i in range(3))
        self.scale = np.ones(nz) if scale is None else np.asarray(scale, float).ravel()
        if self.scale.shape != (nz,) or not np.all(np.isfinite(self.scale)) or np.any(self.scale <= 0):
            raise InputError("PiecewiseSimulator scale", scale, f"{nz} finite positive magnitudes")
        s = ca.DM(self.scale)
        x = ca.MX.sym("z_scaled", nz)
        prm = ca.MX.sym("prm", nv + np_ + 1)
        v, p, h = prm[:nv], prm[nv:nv + np_], prm[nv + np_]
        dae = {"x": x, "p": prm, "ode": h * f(x * s, v, p) / s}
        grid = list(np.linspace(0.0, 1.0, points + 1)[1:])
        opts = {"abstol": tolerance, "reltol": tolerance, "max_num_steps": 100000}
        self.points = points
        self.F = ca.integrator("verify", "cvodes", dae, 0.0, grid, opts)

    def run(self, z0, V, p, times):
        """States at ``times`` (N + 1 nodes) and ``points`` per interval.

        Returns
        -------
        t : ndarray (N points + 1,)
        Z : ndarray (nz, N points + 1)
        """
        z = np.asarray(z0, float).ravel() / self.scale
        ts, Zs = [times[0]], [z]
        for k in range(V.shape[1]):
            h = times[k + 1] - times[k]
            try:
                r = self.F(x0=z, p=np.concatenate([V[:, k], p, [h]]))
            except RuntimeError as exc:
                raise SolveError("verification simulation", "CVODES failure",
                                 [f"interval {k}: {exc}"]) from None
            Zk = np.array(r["xf"]).reshape(len(z), -1)
            ts += list(times[k] + h * np.linspace(0, 1, self.points + 1)[1:])
            Zs += list(Zk.T)
            z = Zk[:, -1]
        return np.array(ts), np.array(Zs).T * self.scale[:, None]


def state_feedback(K, op, states=None, controls=None):
    """A control law ``u = u_op - K (x_s - x_op,s)`` for :func:`simulate`.

    Parameters
    ----------
    K : array (n_controls, n_states)
        Gain (SI units), e.g. from ``control.lqr`` on ``at.linearize(...).statespace(...)``.
    op : TrimResult
        Operating point (its model, states and controls).
    states, controls : list of str, optional
        Names of the states K multiplies and the controls it drives (default: all).
    """
    model = op.model
    states = list(model.state_names if states is None else states)
    controls = list(model.control_names if controls is None else controls)
    K = np.atleast_2d(np.asarray(K, float))
    if K.shape != (len(controls), len(states)):
        raise InputError("K", K.shape, f"({len(controls)}, {len(states)}) for controls {controls} "
                         f"and states {states}")
    si = [model.state_index(s) for s in states]
    ci = [model.control_index(c) for c in controls]
    x0 = np.asarray(op.x, float)
    u0 = np.asarray(op.u, float)

    def law(t, x):
        dx = ca.vertcat(*[x[i] - x0[i] for i in si])
        du = -ca.mtimes(ca.DM(K), dx)
        u = [u0[j] for j in range(len(u0))]
        for r, j in enumerate(ci):
            u[j] = u[j] + du[r]
        return ca.vertcat(*u)

    return law


def _start(model, start, parameters):
    if hasattr(start, "x") and hasattr(start, "u"):
        x0, u0 = np.asarray(start.x, float), np.asarray(start.u, float)
        p = np.asarray(getattr(start, "p", model.parameter_values), float).copy()
    elif isinstance(start, dict):
        x0, u0, p = model.state_vector(start), model.control_vector(), model.parameter_values
    else:
        x0 = np.asarray(start, float).ravel()
        u0, p = model.control_vector(), model.parameter_values
    if x0.shape != (model.nx,):
        raise InputError("start", x0.shape, f"{model.nx} states of model {model.name}")
    for k, v in (parameters or {}).items():
        p[model.parameter_index(k)] = float(v)
    return x0, u0, p


def _callable_expr(fn, T, X, n, what):
    """SX/MX expression of ``fn(t)`` or ``fn(t, x)``, or None if it only takes numbers."""
    try:
        try:
            out = fn(T, X)
        except TypeError:
            out = fn(T)
        out = ca.MX(out) if not isinstance(out, ca.MX) else out
        if out.numel() != n:
            raise InputError(what, out.shape, f"{n} values")
        return ca.vec(out)
    except InputError:
        raise
    except Exception:
        return None


def _numeric(fn, t, x):
    try:
        v = fn(t, x)
    except TypeError:
        v = fn(t)
    return np.array(ca.DM(v) if isinstance(v, (ca.MX, ca.SX, ca.DM)) else v, float).ravel()


def _input_vector(model, spec, base, kind, T, X, Y):
    """``(expression, numeric_fallbacks)`` of the full control or disturbance vector.

    ``numeric_fallbacks`` is a list of ``(indices, fn)`` for inputs held piecewise constant.
    """
    names = model.control_names if kind == "control" else model.disturbance_names
    n = len(names)
    index = model.control_index if kind == "control" else model.disturbance_index
    entries = [ca.MX(float(b)) for b in base]
    fallbacks = []
    if spec is None:
        return ca.vertcat(*entries) if n else ca.MX(0, 1), fallbacks
    if kind == "disturbance" and hasattr(spec, "velocity"):
        if not model.wind_points:
            raise InputError("disturbances", type(spec).__name__,
                             f"a model with wind points (model {model.name} has none)")
        for pt in model.wind_points:
            pos = [sgn * _signal_expr(model, s, X, Y) for s, sgn in zip(pt.position, pt.signs)]
            vel = spec.velocity(T, *pos)
            for dname, v in zip(pt.disturbances, vel):
                entries[index(dname)] = entries[index(dname)] + v
        return ca.vertcat(*entries), fallbacks
    if callable(spec):
        e = _callable_expr(spec, T, X, n, kind + "s")
        if e is not None:
            return e, fallbacks
        return ca.vertcat(*entries), [(list(range(n)), spec)]
    if not isinstance(spec, dict):
        raise InputError(kind + "s", type(spec).__name__,
                         "a dict of name -> number or function of t, or a law (t, x) -> vector")
    for name, v in spec.items():
        i = index(name)
        if callable(v):
            e = _callable_expr(v, T, X, 1, f"{kind} {name}")
            if e is None:
                fallbacks.append(([i], v))
            else:
                entries[i] = e
        else:
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise InputError(f"{kind} {name}", v, "a finite number or a function of time")
            entries[i] = ca.MX(float(v))
    return ca.vertcat(*entries), fallbacks


def _signal_expr(model, name, X, Y):
    kind = model.kind_of(name)
    if kind == "state":
        return X[model.state_index(name)]
    if kind == "output":
        return Y[name]
    raise InputError("wind point position", name, "a state or output of the model")


class _WindPositions:
    """The outputs that place the wind points, ``Y[name]``, as one small function of ``(x, u, p)``
    (disturbances zero) instead of the model's whole output function: an aircraft's strip
    positions depend on its states only, while its load factor needs the state derivatives (an
    exact solve of the equations), which the wind sampling and its Jacobian should not pay for."""

    def __init__(self, model, X, U, P):
        names = sorted({s for pt in model.wind_points for s in pt.position
                        if model.kind_of(s) == "output"})
        self.index = {n: k for k, n in enumerate(names)}
        if not names:
            self.values = ca.MX(0, 1)
            return
        rows = [model.output_index(n) for n in names]
        xd, x, u, p = (ca.SX.sym(k, n) for k, n in (("xd", model.nx), ("x", model.nx),
                                                     ("u", model.nu), ("p", model.npar)))
        w = ca.SX.zeros(model.nw)
        y = model.outputs_implicit_w(xd, x, u, w, p)[rows]
        if ca.depends_on(y, xd):
            self.values = model.outputs_w(X, U, ca.MX(np.zeros(model.nw)), P)[rows]
        else:
            self.values = ca.Function("wind_positions", [x, u, p], [y])(X, U, P)

    def __getitem__(self, name):
        return self.values[self.index[name]]


_CACHE = weakref.WeakKeyDictionary()     # model -> {"ode": ..., "midpoint": ...}: built once


def _ode_function(model):
    """``f(x, u, w, p) -> xdot`` of the model's equations ``F(xdot, x, u, w, p) = 0`` for CVODES,
    with its exact Jacobian given directly (built once per model).

    The value is ``xdot = -E^-1 F(0, x, u, w, p)`` with ``E = dF/dxdot`` (sparse LU) when ``F`` is
    affine in ``xdot`` (every model here; else the model's Newton solve :attr:`Model.dynamics_w`).
    The Jacobian is the implicit-function one, ``df/dv = -E^-1 dF/dv`` at ``xdot = f``, for
    ``v = (x, u, w, p)``: two sparse Jacobians of the residual and one sparse LU. Letting CasADi
    differentiate through the solve instead (derivatives of every entry of ``E``) cost ~2 s per
    Jacobian on Helios at 2 elements per member (109 states) against ~0.04 s this way, and the
    Jacobian is what BDF evaluates at every Newton set-up.
    """
    f = _CACHE.setdefault(model, {}).get("ode")
    if f is not None:
        return f
    nx, nu, nw, npar = model.nx, model.nu, model.nw, model.npar
    xd, x, u, w, p = (ca.SX.sym(k, n) for k, n in (("xd", nx), ("x", nx), ("u", nu), ("w", nw),
                                                   ("p", npar)))
    R = model.residual_w(xd, x, u, w, p)
    E = ca.jacobian(R, xd)
    # the Jacobian: -E^-1 dF/dv at the nominal xdot (CasADi passes f's value as "out_xdot")
    # block by block: ~3x cheaper to build than one Jacobian with respect to (x, u, w, p)
    Rv = ca.horzcat(*[ca.jacobian(R, s) for s in (x, u, w, p)])
    jparts = ca.Function("residual_jacobians", [xd, x, u, w, p], [E, Rv])
    Xm, Um, Wm, Pm, XDm = (ca.MX.sym(k, n) for k, n in (("x", nx), ("u", nu), ("w", nw),
                                                        ("p", npar), ("out_xdot", nx)))
    Em, Rv = jparts(XDm, Xm, Um, Wm, Pm)
    J = ca.solve(Em, -Rv, "csparse")
    cuts = np.cumsum([0, nx, nu, nw, npar]).tolist()
    blocks = ca.horzsplit(J, cuts)
    jac = ca.Function("jac_ode", [Xm, Um, Wm, Pm, XDm], blocks,
                      ["x", "u", "w", "p", "out_xdot"],
                      ["jac_xdot_x", "jac_xdot_u", "jac_xdot_w", "jac_xdot_p"])
    if not ca.depends_on(E, xd):
        R0 = ca.substitute(R, xd, ca.SX.zeros(nx))
        aparts = ca.Function("affine_parts", [x, u, w, p], [E, R0])
        E0, F0 = aparts(Xm, Um, Wm, Pm)
        xdot = ca.solve(E0, -F0, "csparse")
    else:
        xdot = (model.dynamics_w(Xm, Um, Wm, Pm) if nw else model.dynamics(Xm, Um, Pm))
    f = ca.Function("ode", [Xm, Um, Wm, Pm], [xdot], ["x", "u", "w", "p"], ["xdot"],
                    {"custom_jacobian": jac, "jac_penalty": 0})
    _CACHE[model]["ode"] = f
    return f


def simulate(model, start, t_final, *, controls=None, disturbances=None, parameters=None,
             points=201, method="cvodes", tolerance=1e-8, dt=None, max_order="auto"):
    """Simulate ``model`` from ``start`` to ``t_final`` (s).

    Parameters
    ----------
    model : Model
    start : TrimResult, dict or array
        Start point: a trim (states, controls, parameters), a dict of state values (others
        nominal) or a state vector.
    t_final : float
        End time (s).
    controls, disturbances
        See the module docstring. Controls default to the start values, disturbances to zero.
    parameters : dict, optional
        Parameter overrides by name.
    points : int
        Output samples (including t = 0 and t_final).
    method : {"cvodes", "idas", "midpoint"}
    tolerance : float
        Relative and absolute tolerance (CVODES, IDAS).
    max_order : int or "auto"
        Highest BDF order of CVODES/IDAS (1-5). ``"auto"``: 2 when the start Jacobian has a mode
        faster than the step bound (``|lambda| max_step > 1``) and damped less than
        ``zeta = 0.7`` (BDF3-5 are unstable near the imaginary axis, so CVODES would creep along
        at the mode's period: Helios' undamped ~5000 rad/s extension modes cost 6700 steps per
        simulated second at order 5 against 640 at order 2), else 5.
    dt : float, optional
        Step of the mid-point rule (default: the output spacing).

    Returns
    -------
    SimulationResult
    """
    if not (isinstance(t_final, (int, float)) and math.isfinite(t_final) and t_final > 0):
        raise InputError("t_final", t_final, "a positive finite time in s")
    if not (isinstance(points, int) and 2 <= points <= 10_000_000):
        raise InputError("points", points, "an integer from 2 to 1e7")
    if method not in ("cvodes", "idas", "midpoint"):
        raise InputError("method", method, "'cvodes', 'idas' or 'midpoint'")
    x0, u0, p = _start(model, start, parameters)
    times = np.linspace(0.0, float(t_final), points)

    T, X, P = ca.MX.sym("t"), ca.MX.sym("x", model.nx), ca.MX.sym("p", model.npar)
    w_zero = np.zeros(model.nw)
    U, u_fb = _input_vector(model, controls, u0, "control", T, X, None)
    Y0 = _WindPositions(model, X, U, P) if hasattr(disturbances, "velocity") else None
    W, w_fb = _input_vector(model, disturbances, w_zero, "disturbance", T, X, Y0)
    notes = []
    if u_fb or w_fb:
        notes.append("held piecewise constant over each output interval: "
                     + ", ".join(_fb_names(model, u_fb, "control") + _fb_names(model, w_fb, "disturbance")))
    # held inputs enter as parameters of the integrator
    H = ca.MX.sym("held", model.nu + model.nw)
    U = _apply_held(U, u_fb, H[:model.nu])
    W = _apply_held(W, w_fb, H[model.nu:])
    PP = ca.vertcat(P, H)
    held = np.zeros(model.nu + model.nw)

    def held_at(t, x):
        h = held.copy()
        for idx, fn in u_fb:
            h[idx] = _numeric(fn, t, x)[: len(idx)] if len(idx) > 1 else _numeric(fn, t, x)[0]
        for idx, fn in w_fb:
            h[[model.nu + i for i in idx]] = _numeric(fn, t, x)[: len(idx)]
        return h

    uw = ca.Function("uw", [T, X, PP], [U, W])
    if method == "midpoint":
        xs, note = _midpoint(model, X, T, U, W, PP, x0, p, times, dt, held_at)
        notes.append(note)
    else:
        # a step never spans more than an output interval or a tenth of a discrete gust, so
        # the integrator cannot step over an input that starts from a steady state
        max_step = float(times[1] - times[0])
        if hasattr(disturbances, "duration") and not isinstance(disturbances, dict):
            max_step = min(max_step, float(disturbances.duration) / 10)
        opts = {"abstol": tolerance, "reltol": tolerance, "max_num_steps": 200000,
                "max_step_size": max_step,
                "max_order": _bdf_order(model, x0, u0, p, max_step, max_order)}
        if method == "cvodes":
            xdot = _ode_function(model)(X, U, W, P)
            dae = {"t": T, "x": X, "p": PP, "ode": xdot}
        else:
            Z = ca.MX.sym("z", model.nx)
            F = model.residual_w(Z, X, U, W, P) if model.nw else model.residual(Z, X, U, P)
            dae = {"t": T, "x": X, "z": Z, "p": PP, "ode": Z, "alg": F}
        xs = [x0]
        x = x0
        if not (u_fb or w_fb):
            integ = ca.integrator("sim", method, dae, 0.0, list(times[1:]), opts)
            args = {"x0": x0, "p": np.concatenate([p, held])}
            if method == "idas":
                args["z0"] = np.array(_ode_function(model)(x0, u0, w_zero, p)).ravel()
            try:
                r = integ(**args)
            except RuntimeError as exc:
                raise SolveError("simulation", f"{method} failure", [str(exc).splitlines()[0]]) from None
            xs = [x0] + list(np.array(r["xf"]).T)
        else:
            # one integrator over an output interval, its start time a parameter (built once)
            t0, tl = ca.MX.sym("t0"), ca.MX.sym("tau")
            keys = [k for k in ("ode", "alg") if k in dae]
            local = ca.Function("local", [T, X, dae.get("z", ca.MX(0, 1)), PP], [dae[k] for k in keys])
            vals = local(t0 + tl, X, dae.get("z", ca.MX(0, 1)), PP)
            vals = [vals] if len(keys) == 1 else vals
            dae_k = {"t": tl, "x": X, "p": ca.vertcat(PP, t0), **dict(zip(keys, vals))}
            if "z" in dae:
                dae_k["z"] = dae["z"]
            integ = ca.integrator("sim", method, dae_k, 0.0, [float(times[1] - times[0])], opts)
            for k in range(points - 1):
                h = held_at(0.5 * (times[k] + times[k + 1]), x)
                try:
                    r = integ(x0=x, p=np.concatenate([p, h, [times[k]]]))
                except RuntimeError as exc:
                    raise SolveError("simulation", f"{method} failure at t = {times[k]:g} s",
                                     [str(exc).splitlines()[0]]) from None
                x = np.array(r["xf"]).ravel()
                xs.append(x)
    Xs = np.array(xs)
    H_all = np.array([held_at(t, x) if (u_fb or w_fb) else held for t, x in zip(times, Xs)])
    PPs = np.hstack([np.tile(p, (points, 1)), H_all.reshape(points, -1)]).T
    Us, Ws = (np.array(v).T for v in uw.map(points)(times[None, :], Xs.T, PPs))
    hfun = model.outputs if model.nw == 0 else model.outputs_w
    hmap = hfun.map(points)
    P_all = np.tile(p[:, None], (1, points))
    Ys = np.array(hmap(Xs.T, Us.T, P_all) if model.nw == 0 else hmap(Xs.T, Us.T, Ws.T, P_all)).T
    res = SimulationResult(model, times, Xs, np.array(Us).reshape(points, model.nu),
                           np.array(Ws).reshape(points, model.nw),
                           np.array(Ys).reshape(points, model.ny), p, method, notes)
    if not np.all(np.isfinite(Xs)):
        raise SolveError("simulation", "non-finite states", [repr(res)])
    return res


def _bdf_order(model, x0, u0, p, max_step, max_order):
    """The BDF order bound for :func:`simulate` (see its ``max_order``)."""
    if max_order != "auto":
        if max_order not in (1, 2, 3, 4, 5):
            raise InputError("max_order", max_order, "1 to 5 or 'auto'")
        return max_order
    if model.nx > 3000:                     # eigenvalues too costly: the safe order
        return 2
    xs = ca.MX.sym("x", model.nx)
    f = _ode_function(model)
    J = np.array(ca.Function("jac_start", [xs], [ca.jacobian(
        f(xs, u0, np.zeros(model.nw), p), xs)])(x0), float)
    lam = np.linalg.eigvals(J) if J.size else np.zeros(0)
    mag = np.abs(lam)
    fast = mag * max_step > 1.0
    lightly_damped = -lam.real < 0.7 * mag
    return 2 if np.any(fast & lightly_damped) else 5


def _fb_names(model, fbs, kind):
    names = model.control_names if kind == "control" else model.disturbance_names
    return [names[i] for idx, _ in fbs for i in idx]


def _apply_held(vec, fbs, H):
    if not fbs:
        return vec
    entries = ca.vertsplit(vec)
    for idx, _ in fbs:
        for i in idx:
            entries[i] = H[i]
    return ca.vertcat(*entries)


def _midpoint(model, X, T, U, W, PP, x0, p, times, dt, held_at):
    """Implicit mid-point rule; inputs evaluated at the step mid-time with the state of the step
    start (explicit in the control law). See :class:`_MidpointStepper` for the Newton solve."""
    span = times[-1] - times[0]
    dt = float(dt) if dt is not None else float(times[1] - times[0])
    if not (math.isfinite(dt) and dt > 0):
        raise InputError("dt", dt, "a positive step in s")
    n_steps = max(int(math.ceil(span / dt - 1e-9)), 1)
    h = span / n_steps
    stepper = _MidpointStepper(model)
    uw = ca.Function("uw_mid", [T, X, PP], [U, W])

    def inputs(t, x):
        hv = held_at(t, x)
        return [np.array(v).ravel() for v in uw(t, x, np.concatenate([p, hv]))]

    x = np.asarray(x0, float)
    grid = times[0] + h * np.arange(n_steps + 1)
    states = [x.copy()]
    for k in range(n_steps):
        x = stepper.step(x, grid[k], h, p, inputs)
        states.append(x.copy())
    states = np.array(states)
    note = (f"mid-point: {n_steps} steps of {h:g} s, {stepper.n_splits} split, "
            f"{stepper.n_residuals} residuals, {stepper.n_jacobians} Jacobians")
    # output samples: linear interpolation of the step states onto the output grid
    return np.array([np.array([np.interp(tt, grid, states[:, i]) for i in range(model.nx)])
                     for tt in times]), note


class _MidpointStepper:
    """One mid-point step ``F((x1 - x0)/h, (x0 + x1)/2, u, w, p) = 0`` solved for ``x1`` by Newton's
    method with a kept (chord) Jacobian ``dF/dx1 = F_xdot / h + F_x / 2``.

    The exact Jacobian is evaluated and factorised (sparse LU) only when the iteration slows down
    (contraction above 0.3), fails or the step changes, and kept from step to step otherwise: on
    Helios it costs ~15 residuals, so the solve takes 2-4 residuals per step instead of a Jacobian
    per iteration. Converged when every correction is below 1e-12 (1 + |x_i|) or stalls at the
    round-off floor (no longer halving, below 1e-9 (1 + |x_i|)): scaled by the states, unlike an
    absolute residual tolerance, so it holds for positions of kilometres and forces of kN alike.
    A step whose Newton iteration fails is split in two, down to 1/64 of the step."""

    TOL, FLOOR, MAX_ITER, MAX_SPLIT = 1e-12, 1e-9, 20, 6

    def __init__(self, model):
        cache = _CACHE.setdefault(model, {})
        if "midpoint" not in cache:
            nx, nu, nw, npar = model.nx, model.nu, model.nw, model.npar
            x1, xa = ca.SX.sym("x1", nx), ca.SX.sym("x0", nx)
            u, w, p = ca.SX.sym("u", nu), ca.SX.sym("w", nw), ca.SX.sym("p", npar)
            h = ca.SX.sym("h")
            G = model.residual_w((x1 - xa) / h, 0.5 * (xa + x1), u, w, p)
            cache["midpoint"] = (
                ca.Function("midpoint_residual", [x1, xa, u, w, p, h], [G]),
                ca.Function("midpoint_jacobian", [x1, xa, u, w, p, h], [ca.jacobian(G, x1)]))
        self.G, self.J = cache["midpoint"]
        self.lu = None                      # (h, factorisation)
        self.last = None                    # (x0, x1, h) of the last step
        self.n_residuals = self.n_jacobians = self.n_splits = 0

    def _factorise(self, args, h):
        from scipy.sparse import csc_matrix
        from scipy.sparse.linalg import splu
        Jd = self.J(*args)
        self.n_jacobians += 1
        sp = Jd.sparsity()
        colind, row = sp.colind(), sp.row()
        M = csc_matrix((np.array(Jd.nonzeros()), row, colind), shape=(sp.size1(), sp.size2()))
        try:
            self.lu = (h, splu(M))
        except RuntimeError:                # singular: leave the step to be split
            self.lu = None
        return self.lu is not None

    def _solve(self, x, t, h, p, inputs):
        u, w = inputs(t + 0.5 * h, x)
        last = self.last
        # predictor: the last step's change (the iteration then starts O(h^2) from the solution)
        x1 = x + (last[1] - last[0]) if last is not None and last[2] == h and \
            np.array_equal(last[1], x) else x.copy()
        fresh = False
        if self.lu is None or self.lu[0] != h:
            if not self._factorise([x1, x, u, w, p, h], h):
                return None
            fresh = True
        prev = math.inf
        for it in range(self.MAX_ITER):
            r = np.array(self.G(x1, x, u, w, p, h)).ravel()
            self.n_residuals += 1
            if not np.all(np.isfinite(r)):
                return None
            dx = self.lu[1].solve(-r)
            x1 = x1 + dx
            size = np.max(np.abs(dx) / (1.0 + np.abs(x1)))
            if size <= self.TOL * 1e-2:
                return x1
            if prev == math.inf:            # no contraction measured yet
                prev = size
                continue
            theta = size / prev             # contraction of the (chord) iteration
            if theta < 1 and theta / (1 - theta) * size <= self.TOL:
                return x1                   # estimated remaining error below TOL
            if fresh and size <= self.FLOOR and theta > 0.5:
                return x1                   # stalled at the round-off floor
            if theta > 0.2:
                if fresh and theta >= 1:    # diverging with an exact Jacobian
                    return None
                if not fresh:
                    if not self._factorise([x1, x, u, w, p, h], h):
                        return None
                    fresh = True
                    size = math.inf
            prev = size
        return None

    def step(self, x, t, h, p, inputs, depth=0):
        x1 = self._solve(x, t, h, p, inputs)
        if x1 is not None and np.all(np.isfinite(x1)):
            self.last = (x, x1, h)
            return x1
        if depth >= self.MAX_SPLIT:
            raise SolveError("simulation", f"mid-point Newton not converged at t = {t:g} s",
                             [f"step {h:g} s split {depth} times; try a smaller dt"])
        self.n_splits += 1
        xm = self.step(x, t, 0.5 * h, p, inputs, depth + 1)
        return self.step(xm, t + 0.5 * h, 0.5 * h, p, inputs, depth + 1)
