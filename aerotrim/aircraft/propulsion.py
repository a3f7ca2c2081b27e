"""Engines as parts: thrust set by a throttle control.

:func:`engine` is a thrust ``throttle * thrust_max`` along a fixed body direction through a
fixed point; its outputs are the force and its moment about the body reference point, named
``<name>_force_x/y/z`` (N) and ``<name>_moment_x/y/z`` (N m), plus ``thrust`` (N) when the engine
is called ``"engine"``. Engines sharing a throttle name share the control (a throttle group).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ..errors import InputError
from ..model import Model

__all__ = ["engine"]


def engine(name="engine", *, thrust_max, direction=(1.0, 0.0, 0.0), position=(0.0, 0.0, 0.0),
           throttle="throttle", throttle_limits=(0.0, 1.0)):
    """An engine part.

    Parameters
    ----------
    thrust_max : float
        Thrust at full throttle (N), >= 0.
    direction : 3 floats
        Thrust direction in body axes (normalised here); default body x.
    position : 3 floats
        Point of application from the body reference point (m, body axes).
    throttle : str
        Name of the throttle control (0..1 by default); engines with the same name share it.
    throttle_limits : (float, float)
        Throttle bounds.
    """
    if not (isinstance(thrust_max, (int, float)) and math.isfinite(thrust_max) and thrust_max >= 0):
        raise InputError("thrust_max", thrust_max, "a non-negative finite thrust in N")
    d = np.asarray(direction, float)
    if d.shape != (3,) or not np.linalg.norm(d) > 0:
        raise InputError("direction", direction, "a non-zero 3-vector")
    lo, hi = throttle_limits
    if not lo < hi:
        raise InputError("throttle_min/max", (lo, hi), "min < max")
    m = Model(name)
    dt = m.control(throttle, "-", "throttle setting (thrust / thrust_max)", lower=lo, upper=hi,
                   value=0.5)
    tmax = m.parameter("thrust_max" if name == "engine" else f"{name}_thrust_max", thrust_max,
                       "N", "thrust at full throttle")
    T = dt * tmax
    force = T * ca.DM(d / np.linalg.norm(d))
    moment = ca.cross(ca.DM(np.asarray(position, float)), force)
    if name == "engine":
        m.output("thrust", T, "N", "engine thrust")
    for i, axis in enumerate("xyz"):
        m.output(f"{name}_force_{axis}", force[i], "N", f"thrust force, body {axis}")
    for i, axis in enumerate("xyz"):
        m.output(f"{name}_moment_{axis}", moment[i], "N m", f"thrust moment, body {axis}")
    return m
