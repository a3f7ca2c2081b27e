"""Trim conditions: what "steady" means for a flight condition.

A condition contributes named equations ``expression = 0`` in the unknowns of a trim problem (state
derivatives ``xdot``, states ``x``, controls ``u``, parameters ``p``) and a set of states fixed at
given values. Equations are keyed by a name (usually the output they constrain, e.g. ``"airspeed"``),
so a user can drop one with ``free=["airspeed"]`` and add their own. The same equations serve the
optimal-control builder ("end in a trim at these conditions").

Flight conditions apply to models with a rigid-body part: they read every signal name from the
:class:`~aerotrim.aircraft.rigid_body.FlightSignals` the rigid body publishes (``model.flight``;
body-velocity and rate states, airspeed, sideslip, attitude and rate outputs, climb rate, load
factor), so no other module lists them. Angles in rad, speeds in m/s, altitude in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from .errors import InputError

__all__ = ["Condition", "Equilibrium", "LevelFlight", "Climb", "Turn", "PullUp"]



class Condition:
    """Base class: a set of named equations and fixed states defining a steady condition."""

    def targets(self, model):
        """Dict of equation name -> ``(kind, name, value)``; kind is ``"der"`` or ``"output"``."""
        raise NotImplementedError

    def fixed_states(self, model):
        """Dict state name -> value fixed by the condition."""
        return {}

    def guess(self, model):
        """Initial-guess dict for states and controls (names -> values)."""
        return {}

    def equations(self, model, xdot, x, u, p):
        """List of ``(name, expression)`` that vanish at the trim (SX or MX arguments)."""
        y = model.outputs_implicit(xdot, x, u, p)
        eqs = []
        for key, (kind, name, value) in self.targets(model).items():
            if kind == "der":
                e = xdot[model.state_index(name)] - value
            else:
                e = y[model.output_index(name)] - value
            eqs.append((key, e))
        return eqs

    def describe(self):
        return repr(self)


@dataclass
class Equilibrium(Condition):
    """Static equilibrium of any model: every state derivative is zero."""

    def targets(self, model):
        return {f"der_{s}": ("der", s, 0.0) for s in model.state_names}


def _names(model):
    """``(states, controls)`` name sets of ``model``, cached in ``model._cache`` (cleared whenever the
    model changes) because trims in a sweep query them on every call."""
    names = model._cache.get("condition_names")
    if names is None:
        names = model._cache["condition_names"] = (frozenset(model.state_names),
                                                   frozenset(model.control_names))
    return names


def _flight(model):
    """The model's :class:`FlightSignals`, checked once per model (cached in ``model._cache``).

    A hand-built model without ``model.flight`` is accepted when it has the default names.
    """
    f = model._cache.get("condition_aircraft")
    if f is not None:
        return f
    from .aircraft.rigid_body import FLIGHT
    f = model.flight if getattr(model, "flight", None) is not None else FLIGHT
    need = (f.airspeed, f.beta, f.phi_dot, f.theta_dot, f.psi_dot, f.climb_rate)
    missing = [n for n in need if n not in model.output_names]
    if missing or not all(s in model.state_names for s in f.body_dynamics):
        raise InputError("model", model.name,
                         "an aircraft model with a rigid-body part (states "
                         + ", ".join(f.body_dynamics) + "; outputs " + ", ".join(need) + ")")
    model._cache["condition_aircraft"] = f
    return f


def _check_speed_altitude(speed, altitude):
    if not (isinstance(speed, (int, float)) and speed > 0):
        raise InputError("speed", speed, "a positive airspeed in m/s")
    if not (isinstance(altitude, (int, float)) and 0 <= altitude <= 20000):
        raise InputError("altitude", altitude, "0 to 20000 m (ISA range)")


@dataclass
class Climb(Condition):
    """Steady, wings-level, straight climb (or descent, negative angle) at a flight-path angle.

    Parameters
    ----------
    speed : float
        True airspeed (m/s).
    altitude : float
        Altitude (m).
    climb_angle : float
        Air-relative flight-path angle gamma (rad), positive climbing.
    heading : float
        Heading psi (rad).
    """

    speed: float
    altitude: float = 0.0
    climb_angle: float = 0.0
    heading: float = 0.0

    def __post_init__(self):
        _check_speed_altitude(self.speed, self.altitude)
        if not abs(self.climb_angle) < math.pi / 2:
            raise InputError("climb_angle", self.climb_angle, "|gamma| < pi/2 rad")

    def _base(self, model):
        f = _flight(model)
        # steady: every state derivative zero but those of the kinematic states (position,
        # altitude, attitude), so the strains and inflow of a flexible aircraft are steady too
        kinematic = set(f.kinematic_states)
        t = {f"der_{s}": ("der", s, 0.0) for s in f.body_dynamics}
        t.update({f"der_{s}": ("der", s, 0.0) for s in model.state_names
                  if s not in kinematic and f"der_{s}" not in t})
        t[f.airspeed] = ("output", f.airspeed, float(self.speed))
        t[f.beta] = ("output", f.beta, 0.0)
        t[f.phi_dot] = ("output", f.phi_dot, 0.0)
        t[f.theta_dot] = ("output", f.theta_dot, 0.0)
        t[f.psi_dot] = ("output", f.psi_dot, 0.0)
        t[f.climb_rate] = ("output", f.climb_rate, float(self.speed * math.sin(self.climb_angle)))
        if f.psi not in _names(model)[0]:
            t[f.psi] = ("output", f.psi, float(self.heading))
        return t

    def targets(self, model):
        return self._base(model)

    def fixed_states(self, model):
        f = _flight(model)
        states = _names(model)[0]
        fixed = {f.position[0]: 0.0, f.position[1]: 0.0, f.altitude: float(self.altitude)}
        if f.psi in states:
            fixed[f.psi] = float(self.heading)
        return {k: v for k, v in fixed.items() if k in states}

    def guess(self, model):
        f = _flight(model)
        g = {f.velocity[0]: float(self.speed), f.theta: float(self.climb_angle), "throttle": 0.5}
        states, controls = _names(model)
        if "q0" in states:
            c, s = math.cos(self.climb_angle / 2), math.sin(self.climb_angle / 2)
            g.update({"q0": c, "q2": s})
        return {k: v for k, v in g.items() if k in states or k in controls}


@dataclass
class LevelFlight(Climb):
    """Steady, straight and level flight at a speed and altitude (a :class:`Climb` at gamma = 0)."""

    def __init__(self, speed, altitude=0.0, heading=0.0):
        super().__init__(speed=speed, altitude=altitude, climb_angle=0.0, heading=heading)


@dataclass
class Turn(Climb):
    """Steady coordinated turn (zero sideslip) at a bank angle or a load factor.

    Give exactly one of ``bank_angle`` (rad, positive right wing down: a right turn) or
    ``load_factor`` (body-z load factor ``-Z/(m g)``, > 1). The turn rate ``psi_dot`` follows.
    ``climb_angle`` (rad) gives a climbing or descending helix.
    """

    bank_angle: float | None = None
    load_factor: float | None = None

    def __post_init__(self):
        super().__post_init__()
        if (self.bank_angle is None) == (self.load_factor is None):
            raise InputError("turn", (self.bank_angle, self.load_factor),
                             "exactly one of bank_angle (rad) or load_factor")
        if self.bank_angle is not None and not abs(self.bank_angle) < math.pi / 2:
            raise InputError("bank_angle", self.bank_angle, "|phi| < pi/2 rad")
        if self.load_factor is not None and not self.load_factor >= 1.0:
            raise InputError("load_factor", self.load_factor, ">= 1 in a level or climbing turn")

    def targets(self, model):
        f = _flight(model)
        t = self._base(model)
        del t[f.psi_dot]
        if self.bank_angle is not None:
            t[f.phi] = ("output", f.phi, float(self.bank_angle))
        else:
            t[f.load_factor] = ("output", f.load_factor, float(self.load_factor))
        return t

    def guess(self, model):
        g = super().guess(model)
        n = self.load_factor if self.load_factor is not None else 1 / math.cos(self.bank_angle)
        phi = self.bank_angle if self.bank_angle is not None else math.acos(min(1.0, 1 / n))
        f = _flight(model)
        states = _names(model)[0]
        if f.phi in states:
            g[f.phi] = phi
        elif "q1" in states:
            qs = [float(v) for v in _euler_quat(phi, self.climb_angle)]
            g.update(dict(zip(("q0", "q1", "q2", "q3"), qs)))
        omega = 9.80665 * math.tan(phi) / self.speed
        g[f.rates[1]] = omega * math.sin(phi)
        g[f.rates[2]] = omega * math.cos(phi)
        return g


def _euler_quat(phi, theta):
    from .frames import euler_to_quat
    return [float(ca.DM(v)) for v in euler_to_quat(phi, theta, 0.0)]


@dataclass
class PullUp(Climb):
    """Symmetric pull-up at the bottom of a vertical loop: wings level, instantaneous level flight,
    constant speed and pitch rate, body-z load factor ``load_factor`` (> 1 pulls up).

    ``theta_dot`` (= q) is left free; the trim gives the pitch rate ``q ~ (n - 1) g / V``.
    """

    load_factor: float = 1.0

    def targets(self, model):
        f = _flight(model)
        t = self._base(model)
        del t[f.theta_dot]
        t[f.load_factor] = ("output", f.load_factor, float(self.load_factor))
        return t

    def guess(self, model):
        g = super().guess(model)
        g[_flight(model).rates[1]] = (self.load_factor - 1.0) * 9.80665 / self.speed
        return g
