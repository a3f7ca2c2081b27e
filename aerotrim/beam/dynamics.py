"""Nonlinear time integration of a flexible wing (or any implicit :class:`aerotrim.Model`).

Implicit mid-point rule on the model residual ``F(x', x, u, p) = 0``::

    F((x_{n+1} - x_n) / dt, (x_n + x_{n+1}) / 2, u, p) = 0,

solved for ``x_{n+1}`` by Newton's method with the exact CasADi Jacobian (``casadi.rootfinder``).
The rule is second-order, A-stable and conserves the energy of a linear undamped structure, so stiff
extension modes do not limit the step.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InputError, SolveError  # noqa: F401  (SolveError: kept importable)

__all__ = ["Simulation", "simulate", "step_function"]


@dataclass
class Simulation:
    """Time history of a simulation.

    Attributes
    ----------
    t : ndarray (n_t,)
        Time (s).
    x : ndarray (n_t, nx)
        States.
    y : ndarray (n_t, ny)
        Outputs of the model (named by ``model.output_names``).
    """

    model: object
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray

    def output(self, name):
        """Time history of one named output."""
        return self.y[:, self.model.output_index(name)]

    def state(self, name):
        """Time history of one named state."""
        return self.x[:, self.model.state_index(name)]


def step_function(model, dt):
    """CasADi Function ``(x_n, u, p) -> x_{n+1}`` of one implicit mid-point step (cached per dt)."""
    cache = model.__dict__.setdefault("_midpoint_cache", {})
    if dt not in cache:
        x1, x0 = ca.SX.sym("x1", model.nx), ca.SX.sym("x0", model.nx)
        u, p = ca.SX.sym("u", model.nu), ca.SX.sym("p", model.npar)
        G = model.residual((x1 - x0) / dt, 0.5 * (x0 + x1), u, p)
        g = ca.Function("midpoint", [x1, ca.vertcat(x0, u, p)], [G])
        cache[dt] = ca.rootfinder("midpoint_step", "newton", g,
                                  {"abstol": 1e-9, "abstolStep": 1e-13, "max_iter": 30,
                                   "error_on_fail": False})
    return cache[dt]


def simulate(model, t_final, dt, x0, u=None, p=None, outputs=True):
    """Integrate an implicit model from ``x0`` over ``[0, t_final]`` with the mid-point rule:
    :func:`aerotrim.simulate` with ``method="midpoint"`` (kept with its first signature).

    Parameters
    ----------
    model : aerotrim.Model
        E.g. a :class:`FlexibleWing` (strains, strain rates, inflow).
    t_final, dt : float
        Final time and step (s); one output sample per step.
    x0 : array (nx,)
        Initial state (e.g. ``eq.x`` of an equilibrium plus a perturbation).
    u : array or callable ``u(t)`` or None
        Controls (flaps, rad); default zeros. A callable is a law of time for
        :func:`aerotrim.simulate` (held over each step when it only takes numbers).
    p : array or None
        Parameters (default: the model's values).
    outputs : bool
        Kept for compatibility; the outputs are always evaluated.

    Returns
    -------
    Simulation
        ``t``, ``x``, ``y`` (and the :class:`aerotrim.simulate.SimulationResult` as ``result``).
    """
    from ..simulate import simulate as _simulate
    if not (t_final > 0 and dt > 0):
        raise InputError("t_final, dt", (t_final, dt), "positive times (s)")
    n = int(round(t_final / dt))
    params = None if p is None else dict(zip(model.parameter_names, np.asarray(p, float)))
    if callable(u):
        controls = (lambda t, x, f=u: f(t))
    else:
        u0 = np.zeros(model.nu) if u is None else np.asarray(u, float)
        controls = dict(zip(model.control_names, u0)) if model.nu else None
    res = _simulate(model, np.asarray(x0, float), n * dt, controls=controls, parameters=params,
                    points=n + 1, method="midpoint", dt=dt)
    sim = Simulation(model, res.t, res.x, res.y if outputs else np.zeros((n + 1, 0)))
    sim.result = res
    return sim
