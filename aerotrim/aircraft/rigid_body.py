"""The rigid body in 6-DoF flight: the part every aircraft model is built on.

States (Euler attitude): ``u, v, w`` (m/s, body axes, velocity of the reference point O),
``p, q, r`` (rad/s, body axes), ``phi, theta, psi`` (rad, 3-2-1 Euler angles), ``north, east``
(m) and ``altitude`` (m, positive up). With ``attitude="quaternion"`` the Euler angles are replaced
by ``q0..q3`` (scalar first, unit norm declared as an invariant).

Inputs (controls of the part, connected by :func:`aerotrim.compose.connect`): the resultant
non-gravitational force ``force_x, force_y, force_z`` (N) and moment about O
``moment_x, moment_y, moment_z`` (N m), body axes. A source may contain state derivatives, so
inertia-coupling terms of flexible parts enter the same way and the equations stay implicit.

Disturbances: the wind velocity at O, ``wind_north, wind_east, wind_down`` (m/s, Earth axes); the
air-relative velocity is ``v_a = v_B - R_EB w_E``.

Equations about O, the centre of mass at ``c = (x_cg, y_cg, z_cg)`` from O (body axes)::

    m (v' + w x v + w' x c + w x (w x c)) = F + m g_B
    I_O w' + w x (I_O w) + m c x (v' + w x v) = M_O + c x (m g_B)

with ``g_B = R_EB (0, 0, g)`` and ``I_O`` the inertia tensor about O
(``[[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]]``). With ``c = 0`` (O at the centre of
mass) these are the usual Euler equations.

Published outputs (the names flight conditions use, listed once in :data:`FLIGHT`): airspeed,
alpha, beta, alpha_dot, phi, theta, psi, phi_dot, theta_dot, psi_dot, climb_rate, gamma,
dynamic_pressure, density, load_factor (``-force_z / (m g)``), specific_force_x/y/z. ``alpha_dot``
is ``(u_a w' - w_a u')/(u_a^2 + w_a^2)`` from the body accelerations (the wind's own rate is not
included).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from .. import frames
from ..atmosphere import G0, density
from ..errors import InputError
from ..model import Model
from ..wind.fields import WindPoint

__all__ = ["rigid_body", "FlightSignals", "FLIGHT", "FORCES", "WIND", "MotionStates",
           "declare_motion_states", "set_motion_kinematics", "publish_flight_outputs"]

#: body-axis force and moment inputs of the rigid body
FORCES = ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z")
#: wind disturbance at the reference point (Earth axes)
WIND = ("wind_north", "wind_east", "wind_down")


@dataclass(frozen=True)
class FlightSignals:
    """The names a rigid body publishes; flight conditions and tools read them from here.

    ``model.flight`` holds one on every model with a rigid-body part.
    """

    velocity: tuple = ("u", "v", "w")
    rates: tuple = ("p", "q", "r")
    position: tuple = ("north", "east")
    altitude: str = "altitude"
    heading: str = "psi"
    airspeed: str = "airspeed"
    alpha: str = "alpha"
    beta: str = "beta"
    phi: str = "phi"
    theta: str = "theta"
    psi: str = "psi"
    phi_dot: str = "phi_dot"
    theta_dot: str = "theta_dot"
    psi_dot: str = "psi_dot"
    climb_rate: str = "climb_rate"
    gamma: str = "gamma"
    load_factor: str = "load_factor"
    attitude: str = "euler"

    @property
    def body_dynamics(self):
        """The six states of the force and moment equations."""
        return self.velocity + self.rates

    @property
    def kinematic_states(self):
        """States a steady flight condition does not hold steady: position, altitude, attitude."""
        attitude = ("q0", "q1", "q2", "q3") if self.attitude == "quaternion" else ("phi", "theta", "psi")
        return self.position + (self.altitude,) + attitude

    @property
    def summary_outputs(self):
        """Outputs a trim table prints for a flight condition."""
        return (self.airspeed, self.alpha, self.beta, self.gamma, self.load_factor, self.psi_dot)


FLIGHT = FlightSignals()


@dataclass
class MotionStates:
    """Symbols of the rigid-body motion states declared by :func:`declare_motion_states`."""

    velocity: object          # SX (3,): u, v, w (m/s, body axes)
    rates: object             # SX (3,): p, q, r (rad/s)
    euler: tuple              # phi, theta, psi (rad): states, or expressions of the quaternion
    quaternion: tuple         # q0..q3, or () with Euler attitude
    R_eb: object              # direction cosines, v_body = R_eb v_earth
    altitude: object          # SX: altitude (m, positive up)
    attitude: str


def declare_motion_states(m, attitude, speed_scale, where=""):
    """Declare the 6-DoF motion states on model ``m`` in the standard order (u, v, w, p, q, r,
    attitude, north, east, altitude); ``where`` ends the velocity and position descriptions (e.g.
    ``" of O"``). Every model with a rigid-body motion uses it, so the names stay one concept."""
    u = m.state("u", "m/s", "body x velocity" + where, scale=speed_scale, value=speed_scale)
    v = m.state("v", "m/s", "body y velocity" + where, scale=speed_scale)
    w = m.state("w", "m/s", "body z velocity" + where, scale=speed_scale)
    p = m.state("p", "rad/s", "roll rate")
    q = m.state("q", "rad/s", "pitch rate")
    r = m.state("r", "rad/s", "yaw rate")
    qs = ()
    if attitude == "euler":
        phi = m.state("phi", "rad", "roll angle")
        theta = m.state("theta", "rad", "pitch angle", lower=-math.pi / 2, upper=math.pi / 2)
        psi = m.state("psi", "rad", "heading angle")
        R_eb = frames.dcm_earth_to_body(phi, theta, psi)
    else:
        qs = tuple(m.state(f"q{i}", "-", f"attitude quaternion component {i}",
                           value=1.0 if i == 0 else 0.0) for i in range(4))
        R_eb = frames.quat_to_dcm(*qs)
        phi, theta, psi = frames.quat_to_euler(*qs)
    m.state("north", "m", "position north" + where, scale=100.0)
    m.state("east", "m", "position east" + where, scale=100.0)
    h = m.state("altitude", "m", "altitude" + where + " (above sea level, positive up)", lower=0.0,
                upper=20000.0, scale=100.0)
    return MotionStates(ca.vertcat(u, v, w), ca.vertcat(p, q, r), (phi, theta, psi), qs, R_eb, h,
                        attitude)


def set_motion_kinematics(m, s):
    """Attitude and position kinematics of the motion states ``s`` (and the quaternion norm as an
    invariant); returns ``((phi_dot, theta_dot, psi_dot), v_earth)``."""
    p, q, r = ca.vertsplit(s.rates)
    rates = frames.euler_rates(s.euler[0], s.euler[1], p, q, r)
    if s.attitude == "euler":
        for name, rate in zip(("phi", "theta", "psi"), rates):
            m.set_der(name, rate)
    else:
        qs = s.quaternion
        for i, qd in enumerate(frames.quat_derivative(*qs, p, q, r)):
            m.set_der(f"q{i}", qd)
        m.invariant("quaternion_norm", qs[0]**2 + qs[1]**2 + qs[2]**2 + qs[3]**2 - 1)
    v_earth = ca.mtimes(s.R_eb.T, s.velocity)
    m.set_der("north", v_earth[0])
    m.set_der("east", v_earth[1])
    m.set_der("altitude", -v_earth[2])
    return rates, v_earth


def publish_flight_outputs(m, s, euler_rates, v_earth, air_velocity, force, mass, g, speed_scale,
                           where="", q_scale=1000.0):
    """The flight outputs of :data:`FLIGHT` (airspeed ... specific forces) on model ``m``, from the
    body-axis air-relative velocity, the non-gravitational body force (N) and the mass (kg); the
    mode groups and ``m.flight`` too. ``alpha_dot`` uses the body accelerations (not the wind rate)."""
    ua, va, wa = ca.vertsplit(air_velocity)
    V = ca.sqrt(ua**2 + va**2 + wa**2)
    rho = density(s.altitude)
    climb_rate = -v_earth[2]
    m.output("airspeed", V, "m/s", "true airspeed" + where, scale=speed_scale)
    m.output("alpha", ca.atan2(wa, ua), "rad", "angle of attack" + where)
    m.output("beta", ca.asin(va / V), "rad", "sideslip angle" + where)
    m.output("alpha_dot", (ua * m.der("w") - wa * m.der("u")) / (ua**2 + wa**2), "rad/s",
             "rate of change of angle of attack")
    for name, val, desc in zip(("phi", "theta", "psi"), s.euler, ("roll", "pitch", "heading")):
        m.output(name, val, "rad", f"{desc} angle (3-2-1)")
    for name, val, desc in zip(("phi_dot", "theta_dot", "psi_dot"), euler_rates,
                               ("roll angle rate", "pitch angle rate", "heading rate (turn rate)")):
        m.output(name, val, "rad/s", desc)
    m.output("climb_rate", climb_rate, "m/s", "rate of climb")
    m.output("gamma", ca.asin(climb_rate / V), "rad", "flight-path angle (air-relative)")
    m.output("dynamic_pressure", 0.5 * rho * V**2, "Pa", "dynamic pressure" + where, scale=q_scale)
    m.output("density", rho, "kg/m^3", "ISA air density")
    m.output("load_factor", -force[2] / (mass * g), "-",
             "body-z load factor -Z/(m g) (1 in level flight)")
    for i, axis in enumerate("xyz"):
        m.output(f"specific_force_{axis}", force[i] / mass, "m/s^2",
                 f"non-gravitational body-{axis} acceleration")
    euler = s.attitude == "euler"
    long_att = ("theta",) if euler else ("q0", "q2")
    lat_att = ("phi", "psi") if euler else ("q1", "q3")
    m.mode_groups = {
        "longitudinal": ("u", "w", "q", "north", "altitude") + long_att,
        "lateral": ("v", "p", "r", "east") + lat_att,
        "speed": ("u",), "incidence": ("w",), "sideslip": ("v",), "roll": ("p",),
        "heading": ("psi",) if euler else ("q3",), "altitude": ("altitude",),
        "position": ("north", "east"),
    }
    m.flight = FlightSignals(attitude=s.attitude, heading="psi" if euler else "q3")
    return V, rho


def _inertia(Ixx, Iyy, Izz, Ixz, Ixy, Iyz):
    return ca.vertcat(ca.horzcat(Ixx, -Ixy, -Ixz), ca.horzcat(-Ixy, Iyy, -Iyz),
                      ca.horzcat(-Ixz, -Iyz, Izz))


def rigid_body(name="body", *, mass, Ixx, Iyy, Izz, Ixz=0.0, Ixy=0.0, Iyz=0.0, cg=(0.0, 0.0, 0.0),
               attitude="euler", gravity=G0, speed_scale=50.0):
    """The 6-DoF rigid body as a part (:class:`aerotrim.Model`) with force/moment inputs.

    Parameters
    ----------
    mass : float
        Mass (kg).
    Ixx, Iyy, Izz, Ixz, Ixy, Iyz : float
        Inertia about the reference point O, body axes (kg m^2); products with the sign
        convention of the tensor above.
    cg : 3 floats
        Centre of mass from O, body axes (m).
    attitude : {"euler", "quaternion"}
    gravity : float
        Gravitational acceleration (m/s^2), along Earth z (down).
    speed_scale : float
        Typical speed (m/s): nominal ``u`` and the scale of the velocity states.

    Mass, inertia, centre of mass and ``g`` are model parameters (trim may free them).
    """
    if attitude not in ("euler", "quaternion"):
        raise InputError("attitude", attitude, "'euler' or 'quaternion'")
    for key, val in dict(mass=mass, Ixx=Ixx, Iyy=Iyy, Izz=Izz).items():
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise InputError(key, val, "a positive finite number")
    if len(tuple(cg)) != 3:
        raise InputError("cg", cg, "three coordinates (m)")

    m = Model(name)
    s = declare_motion_states(m, attitude, speed_scale)
    F = ca.vertcat(*[m.control(n, "N", f"non-gravitational force, body {n[-1]}") for n in FORCES[:3]])
    Mo = ca.vertcat(*[m.control(n, "N m", f"moment about the reference point, body {n[-1]}")
                      for n in FORCES[3:]])
    wind_e = ca.vertcat(*[m.disturbance(n, "m/s", f"wind velocity at the reference point, {n[5:]}",
                                        scale=1.0) for n in WIND])

    mass_ = m.parameter("mass", mass, "kg", "total mass")
    In = [m.parameter(k, val, "kg m^2", desc) for k, val, desc in (
        ("Ixx", Ixx, "roll inertia"), ("Iyy", Iyy, "pitch inertia"), ("Izz", Izz, "yaw inertia"),
        ("Ixz", Ixz, "product of inertia (x-z)"), ("Ixy", Ixy, "product of inertia (x-y)"),
        ("Iyz", Iyz, "product of inertia (y-z)"))]
    c = ca.vertcat(*[m.parameter(k, float(val), "m", f"centre of mass from the reference point, {k[0]}")
                     for k, val in zip(("x_cg", "y_cg", "z_cg"), cg)])
    g = m.parameter("g", gravity, "m/s^2", "gravitational acceleration")

    vel, omega, R_eb = s.velocity, s.rates, s.R_eb
    vel_dot = ca.vertcat(*[m.der(n) for n in ("u", "v", "w")])
    omega_dot = ca.vertcat(*[m.der(n) for n in ("p", "q", "r")])
    grav = ca.mtimes(R_eb, ca.vertcat(0, 0, g))
    I_o = _inertia(*In)
    acc = vel_dot + ca.cross(omega, vel)
    force_eq = (mass_ * (acc + ca.cross(omega_dot, c) + ca.cross(omega, ca.cross(omega, c)) - grav)
                - F)
    moment_eq = (ca.mtimes(I_o, omega_dot) + ca.cross(omega, ca.mtimes(I_o, omega))
                 + mass_ * ca.cross(c, acc - grav) - Mo)
    m.set_implicit(["u", "v", "w", "p", "q", "r"], ca.vertcat(force_eq, moment_eq))

    rates, v_earth = set_motion_kinematics(m, s)
    publish_flight_outputs(m, s, rates, v_earth, vel - ca.mtimes(R_eb, wind_e), F, mass_, g,
                           speed_scale)
    m.wind_points = [WindPoint("reference_point", WIND, ("north", "east", "altitude"),
                               (1.0, 1.0, -1.0))]
    return m
