"""Accurate simulation with piecewise-constant inputs (CVODES), for guesses and verification.

The integration engine is :class:`aerotrim.simulate.PiecewiseSimulator`, shared with
:func:`aerotrim.simulate`."""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..simulate import PiecewiseSimulator

__all__ = ["PiecewiseSimulator", "simulate_controls"]   # PiecewiseSimulator re-exported


def simulate_controls(ocp, controls, T, samples):
    """Simulate the manoeuvre's model from its start state under a control history.

    Parameters
    ----------
    ocp : Manoeuvre
    controls : dict
        Control name -> number or callable ``u(t)`` (t in s); others hold the start trim values.
    T : float
        Horizon (s).
    samples : int
        Number of equal sub-intervals (controls sampled at each one's start).

    Returns
    -------
    times : ndarray (samples + 1,)
    X : ndarray (nx, samples + 1)
    U : ndarray (nu, samples + 1)
    """
    m = ocp.model
    base_x = None if ocp.start_trim is None else np.asarray(ocp.start_trim.x, float)
    x0 = m.state_vector({k: v for k, v in ocp.initial_values.items() if not k.startswith("control:")},
                        base=base_x)
    base_u = None if ocp.start_trim is None else np.asarray(ocp.start_trim.u, float)
    u_base = m.control_vector(base=base_u)
    for k in controls:
        m.control_index(k)
    times = np.linspace(0.0, T, samples + 1)
    U = np.tile(u_base[:, None], (1, samples + 1))
    for name, c in controls.items():
        i = m.control_index(name)
        U[i] = [float(c(t)) if callable(c) else float(c) for t in times]
    if not np.all(np.isfinite(U)):
        raise InputError("guess_from_simulation controls", "non-finite values", "finite controls")
    sim = PiecewiseSimulator(m.dynamics, points=1, tolerance=1e-8,
                             scale=[ocp.scale_of(n) for n in m.state_names])
    _, X = sim.run(x0, U[:, :-1], ocp.parameter_values, times)
    return times, X, U
