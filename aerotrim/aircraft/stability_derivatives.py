"""Linear stability-derivative aerodynamics as a part (seed 002, Chapter 2.1; Nelson's form).

Inputs (controls connected to the rigid body's published signals by name): ``airspeed`` (m/s),
``alpha``, ``beta`` (rad), ``alpha_dot`` (rad/s), ``dynamic_pressure`` (Pa), ``p, q, r`` (rad/s);
controls ``elevator, aileron, rudder`` (rad, with their limits). Every coefficient defaults to 0::

    p_hat = p b/(2V), q_hat = q cbar/(2V), r_hat = r b/(2V), alphadot_hat = alphadot cbar/(2V)
    CL = CL0 + CL_alpha alpha + CL_q q_hat + CL_alphadot alphadot_hat + CL_de de
    CD = CD0 + CD_k CL^2
    CY = CY_beta beta + CY_p p_hat + CY_r r_hat + CY_da da + CY_dr dr
    Cl = Cl_beta beta + Cl_p p_hat + Cl_r r_hat + Cl_da da + Cl_dr dr
    Cm = Cm0 + Cm_alpha alpha + Cm_q q_hat + Cm_alphadot alphadot_hat + Cm_de de
    Cn = Cn_beta beta + Cn_p p_hat + Cn_r r_hat + Cn_da da + Cn_dr dr
    CX = -CD cos(alpha) + CL sin(alpha), CZ = -CD sin(alpha) - CL cos(alpha)

Outputs: ``CL, CD, Cm`` and the body-axis forces ``aero_force_x/y/z`` (N) and moments about the
reference point ``aero_moment_x/y/z`` (N m; Cl, Cn with span b, Cm with cbar).
"""

from __future__ import annotations

import math

import casadi as ca

from ..errors import InputError
from ..model import Model

__all__ = ["stability_derivative_aero", "AERO_COEFFICIENTS", "SURFACE_LIMITS"]

AERO_COEFFICIENTS = (
    "CL0", "CL_alpha", "CL_q", "CL_alphadot", "CL_de", "CD0", "CD_k",
    "CY_beta", "CY_p", "CY_r", "CY_da", "CY_dr",
    "Cl_beta", "Cl_p", "Cl_r", "Cl_da", "Cl_dr",
    "Cm0", "Cm_alpha", "Cm_q", "Cm_alphadot", "Cm_de",
    "Cn_beta", "Cn_p", "Cn_r", "Cn_da", "Cn_dr")

#: control surface -> (description, default lower, upper limit in rad)
SURFACE_LIMITS = {
    "elevator": ("elevator deflection", -math.radians(25), math.radians(25)),
    "aileron": ("aileron deflection", -math.radians(20), math.radians(20)),
    "rudder": ("rudder deflection", -math.radians(25), math.radians(25)),
}

_INPUTS = (("airspeed", "m/s"), ("alpha", "rad"), ("beta", "rad"), ("alpha_dot", "rad/s"),
           ("dynamic_pressure", "Pa"), ("p", "rad/s"), ("q", "rad/s"), ("r", "rad/s"))


def stability_derivative_aero(name="aero", *, S, cbar, b, coefficients=None, limits=None):
    """The stability-derivative aerodynamics part.

    Parameters
    ----------
    S, cbar, b : float
        Reference area (m^2), mean chord (m), span (m).
    coefficients : dict
        Stability derivatives (per rad, dimensionless rates), names in :data:`AERO_COEFFICIENTS`.
    limits : dict
        ``{surface: (lower, upper)}`` in rad, overriding :data:`SURFACE_LIMITS`.

    Geometry and coefficients become model parameters (exact sensitivities; trim may free them).
    """
    coefficients = dict(coefficients or {})
    for key in coefficients:
        if key not in AERO_COEFFICIENTS:
            raise InputError("aero coefficient", key, f"one of {', '.join(AERO_COEFFICIENTS)}")
    for key, val in dict(S=S, cbar=cbar, b=b).items():
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise InputError(key, val, "a positive finite number")
    m = Model(name)
    sig = {n: m.control(n, unit, "input from the rigid body") for n, unit in _INPUTS}
    surf = {}
    for cname, (desc, lo, hi) in SURFACE_LIMITS.items():
        lo, hi = (limits or {}).get(cname, (lo, hi))
        if not lo < hi:
            raise InputError(f"limits.{cname}_min/max", (lo, hi), "min < max")
        surf[cname] = m.control(cname, "rad", desc, lower=lo, upper=hi)
    Sref = m.parameter("S", S, "m^2", "reference wing area")
    cb = m.parameter("cbar", cbar, "m", "mean aerodynamic chord")
    span = m.parameter("b", b, "m", "wing span")
    C = {k: m.parameter(k, float(coefficients.get(k, 0.0)), "-", "stability derivative")
         for k in AERO_COEFFICIENTS}

    V, alpha, beta = sig["airspeed"], sig["alpha"], sig["beta"]
    ph, qh, rh = sig["p"] * span / (2 * V), sig["q"] * cb / (2 * V), sig["r"] * span / (2 * V)
    adh = sig["alpha_dot"] * cb / (2 * V)
    de, da, dr = surf["elevator"], surf["aileron"], surf["rudder"]
    CL = C["CL0"] + C["CL_alpha"] * alpha + C["CL_q"] * qh + C["CL_de"] * de
    if coefficients.get("CL_alphadot", 0.0) != 0.0:
        # only a non-zero CL_alphadot enters: through CD = CD0 + CD_k CL^2 it makes the equations
        # nonlinear in the state derivatives (solved by Newton inside Model.dynamics)
        CL = CL + C["CL_alphadot"] * adh
    CD = C["CD0"] + C["CD_k"] * CL**2
    CY = C["CY_beta"] * beta + C["CY_p"] * ph + C["CY_r"] * rh + C["CY_da"] * da + C["CY_dr"] * dr
    Cl = C["Cl_beta"] * beta + C["Cl_p"] * ph + C["Cl_r"] * rh + C["Cl_da"] * da + C["Cl_dr"] * dr
    Cm = (C["Cm0"] + C["Cm_alpha"] * alpha + C["Cm_q"] * qh + C["Cm_alphadot"] * adh
          + C["Cm_de"] * de)
    Cn = C["Cn_beta"] * beta + C["Cn_p"] * ph + C["Cn_r"] * rh + C["Cn_da"] * da + C["Cn_dr"] * dr
    qS = sig["dynamic_pressure"] * Sref
    m.output("CL", CL, "-", "lift coefficient")
    m.output("CD", CD, "-", "drag coefficient")
    m.output("Cm", Cm, "-", "pitching-moment coefficient")
    for axis, e in zip("xyz", (qS * (-CD * ca.cos(alpha) + CL * ca.sin(alpha)), qS * CY,
                               qS * (-CD * ca.sin(alpha) - CL * ca.cos(alpha)))):
        m.output(f"aero_force_{axis}", e, "N", f"aerodynamic force, body {axis}")
    for axis, e in zip("xyz", (qS * span * Cl, qS * cb * Cm, qS * span * Cn)):
        m.output(f"aero_moment_{axis}", e, "N m", f"aerodynamic moment, body {axis}")
    return m
