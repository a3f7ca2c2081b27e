"""Strip aerodynamics of a strain-based beam in a uniform freestream (compatibility layer).

The strip model itself lives in :mod:`aerotrim.aero.strip_nonlinear` (local air velocity, shared
corrections and force-direction option of :mod:`aerotrim.aero.sections`); its coupling to a beam is
:mod:`aerotrim.aeroelastic.strips`. :func:`strip_function` keeps the first release's signature: the
air blows along ``-x_B`` at speed ``V`` (``v_air = (-V, 0, 0)``, steady).
"""

from __future__ import annotations

import casadi as ca

from ..aero.strip_nonlinear import strip_load_expressions

__all__ = ["strip_function"]


def strip_function(aero, side):
    """CasADi Function of one strip's loads and inflow equations in a uniform steady freestream.

    Inputs ``(h, h_dot, h_ddot, lam, lam_dot, V, rho, delta, d_tip)``: the point's 12-vector and its
    rates (body frame), the inflow states (m/s) and rates, airspeed (m/s, air blowing along
    ``-x_B``), density (kg/m^3), flap deflection (rad) and distance from the tip of the lifting
    surface (m). Outputs ``(F_h, inflow)``: generalised force per unit span (12,) and the Peters
    residual (N,). See :mod:`aerotrim.aero.strip_nonlinear`.
    """
    n = aero.inflow_states
    h, hd, hdd = (ca.SX.sym(k, 12) for k in ("h", "h_dot", "h_ddot"))
    lam, lamd = ca.SX.sym("lam", n), ca.SX.sym("lam_dot", n)
    V, rho, delta, dtip = (ca.SX.sym(k) for k in ("V", "rho", "delta", "d_tip"))
    va, vad = ca.SX.sym("v_air", 3), ca.SX.sym("v_air_dot", 3)
    F_h, res = strip_load_expressions(aero, side, h, hd, hdd, lam, lamd, va, vad, rho, delta, dtip)
    F_h, res = ca.substitute([F_h, res], [va, vad], [ca.vertcat(-V, 0, 0), ca.SX.zeros(3)])
    return ca.Function("strip", [h, hd, hdd, lam, lamd, V, rho, delta, dtip], [F_h, res],
                       ["h", "h_dot", "h_ddot", "lam", "lam_dot", "V", "rho", "delta", "d_tip"],
                       ["F_h", "inflow"])
