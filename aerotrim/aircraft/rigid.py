"""Rigid 6-DoF aircraft with linear stability-derivative aerodynamics (seed 002, Chapter 2.1).

Built from parts joined by signal name (:func:`aerotrim.compose.connect`): the rigid body of
:mod:`aerotrim.aircraft.rigid_body` (reference point at the centre of gravity), the
stability-derivative aerodynamics of :mod:`aerotrim.aircraft.stability_derivatives` and one engine
of :mod:`aerotrim.aircraft.propulsion` (thrust ``throttle * thrust_max`` along body x through the
CG). States, outputs and conventions are those of the rigid body; controls ``elevator, aileron,
rudder`` (rad; positive trailing edge down for elevator, sign convention of the derivatives
otherwise) and ``throttle`` (0..1); disturbances ``wind_north, wind_east, wind_down`` (m/s).

``alphadot = (u wdot - w udot)/(u^2 + w^2)`` makes the force and moment equations implicit in the
state derivatives; they are kept implicit and solved exactly by :class:`aerotrim.Model`.
"""

from __future__ import annotations

import math

from ..atmosphere import G0
from ..compose import connect
from ..errors import InputError
from ..problems import number, section
from .propulsion import engine
from .rigid_body import rigid_body
from .stability_derivatives import AERO_COEFFICIENTS, SURFACE_LIMITS, stability_derivative_aero

__all__ = ["rigid_aircraft", "from_problem", "AERO_COEFFICIENTS"]

LONGITUDINAL = ("u", "w", "q", "theta")
LATERAL = ("v", "p", "r", "phi")


def rigid_aircraft(name="aircraft", *, mass, Ixx, Iyy, Izz, Ixz=0.0, S, cbar, b, thrust_max,
                   aero=None, limits=None, attitude="euler", gravity=G0, description=""):
    """Build the rigid 6-DoF stability-derivative aircraft as an :class:`aerotrim.Model`.

    Parameters
    ----------
    mass : float
        Mass (kg).
    Ixx, Iyy, Izz, Ixz : float
        Body-axis inertia about the CG (kg m^2); ``Ixz`` the product of inertia, with the tensor
        ``[[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]]``.
    S, cbar, b : float
        Reference area (m^2), mean chord (m), span (m).
    thrust_max : float
        Thrust at full throttle (N), along body x through the CG.
    aero : dict
        Stability derivatives (per rad, dimensionless rates), names in :data:`AERO_COEFFICIENTS`.
    limits : dict
        Optional bounds: ``elevator_min/max``, ``aileron_min/max``, ``rudder_min/max``,
        ``throttle_min/max`` (rad or -), ``alpha_min/max`` (rad).
    attitude : {"euler", "quaternion"}
        Attitude parametrisation.
    gravity : float
        Gravitational acceleration (m/s^2).

    All mass, geometry and aerodynamic data become model parameters, so trim can free them and
    linearisation gives exact sensitivities to them.
    """
    limits = dict(limits or {})
    surfaces = {}
    for cname, (_, lo, hi) in SURFACE_LIMITS.items():
        surfaces[cname] = (float(limits.pop(f"{cname}_min", lo)), float(limits.pop(f"{cname}_max", hi)))
    throttle = (float(limits.pop("throttle_min", 0.0)), float(limits.pop("throttle_max", 1.0)))
    alpha = (float(limits.pop("alpha_min", -math.inf)), float(limits.pop("alpha_max", math.inf)))
    if limits:
        raise InputError("limits", sorted(limits), "keys <control>_min/max or alpha_min/max")
    if not alpha[0] < alpha[1]:
        raise InputError("limits.alpha_min/max", alpha, "min < max")

    body = rigid_body("body", mass=mass, Ixx=Ixx, Iyy=Iyy, Izz=Izz, Ixz=Ixz, attitude=attitude,
                      gravity=gravity)
    aerodynamics = stability_derivative_aero("aero", S=S, cbar=cbar, b=b, coefficients=aero,
                                             limits=surfaces)
    propulsion = engine("engine", thrust_max=thrust_max, throttle_limits=throttle)
    m = connect([body, aerodynamics, propulsion], name=name, description=description, connections={
        "force_x": ["aero_force_x", "engine_force_x"], "force_y": ["aero_force_y", "engine_force_y"],
        "force_z": ["aero_force_z", "engine_force_z"],
        "moment_x": ["aero_moment_x", "engine_moment_x"],
        "moment_y": ["aero_moment_y", "engine_moment_y"],
        "moment_z": ["aero_moment_z", "engine_moment_z"]})
    m.kind = "rigid_aircraft"
    if math.isfinite(alpha[0]) or math.isfinite(alpha[1]):
        m.limit("alpha", *alpha)
    euler = attitude == "euler"
    m.subset("longitudinal", LONGITUDINAL if euler else ("u", "w", "q", "q2"), ("elevator", "throttle"))
    m.subset("lateral", LATERAL if euler else ("v", "p", "r", "q1"), ("aileron", "rudder"))
    return m


def from_problem(data, attitude="euler"):
    """Build a rigid aircraft from a parsed ``kind = "rigid_aircraft"`` problem file.

    Tables: ``[mass]`` (mass, Ixx, Iyy, Izz, Ixz), ``[geometry]`` (S, cbar, b),
    ``[propulsion]`` (thrust_max), ``[aero]`` (coefficients), optional ``[limits]``.
    """
    name = data.get("name", "aircraft")
    mass_t = section(data, "mass")
    geo = section(data, "geometry")
    prop = section(data, "propulsion")
    aero = section(data, "aero", required=False)
    limits = section(data, "limits", required=False)
    kw = {k: number(mass_t, k, "mass", positive=True) for k in ("mass", "Ixx", "Iyy", "Izz")}
    kw["Ixz"] = number(mass_t, "Ixz", "mass", default=0.0)
    kw.update({k: number(geo, k, "geometry", positive=True) for k in ("S", "cbar", "b")})
    kw["thrust_max"] = number(prop, "thrust_max", "propulsion", nonnegative=True)
    for key in aero:
        if key not in AERO_COEFFICIENTS:
            raise InputError("aero coefficient", key, f"one of {', '.join(AERO_COEFFICIENTS)}")
    kw["aero"] = {k: number(aero, k, "aero") for k in aero}
    kw["limits"] = {k: number(limits, k, "limits") for k in limits}
    attitude = data.get("attitude", attitude)
    return rigid_aircraft(name, attitude=attitude, description=data.get("description", ""), **kw)
