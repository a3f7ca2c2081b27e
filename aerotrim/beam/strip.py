"""Strip aerodynamics on the deformed geometry of a strain-based beam (seed 001).

At a strip with frame ``(w_x, w_y, w_z)`` (body axes) on a member of side sign ``s`` (+1 right,
-1 left) the chord points along ``w_y`` (towards the leading edge), the upward normal is
``n = s w_z`` and the nose-up pitch axis ``a = s w_x``. The freestream blows along ``-x_B`` at speed
``V``, so the section moves through the air with ``v = p' + V x_B`` and, in Peters' notation,

    y' = v . w_y  (tangential),   z' = v . n  (normal, up),   alpha' = s w_y' . w_z  (pitch rate).

With ``d`` the distance of the mid-chord ahead of the reference axis and ``b`` the semichord, the
upwash at the three-quarter and mid chord are ``w34 = -z' + (b/2 - d) alpha'`` and
``wmc = -z' - d alpha'``; their rates are exact time derivatives (CasADi), which in the moving frame
equal Peters' ``-z'' + y' alpha' + ...`` terms. Loads per unit span:

* circulatory lift ``L_c = rho b y'^2 c_l`` at the quarter chord, normal to the effective relative
  wind ``(y', w34 - lambda_0)`` (so its chordwise component is the leading-edge suction
  ``rho b cl_alpha (w34 - lambda_0)^2`` of Peters' theory, as in Patil et al. 2001),
  ``c_l = f_tip * PG * cl_alpha * sat(alpha_c) + cl_delta delta`` with ``alpha_c = (w34 - lambda_0)/y'``,
  simplified stall ``sat`` at +-alpha_stall, tip loss ``f_tip`` and Prandtl-Glauert ``PG``;
* apparent-mass lift ``pi rho b^2 wmc'`` at mid chord along ``n``;
* drag ``rho b U^2 c_d0`` along the relative wind (``U^2 = y'^2 + z'^2``);
* moment about the reference axis (nose up, about ``a``): the lever arms of the two lifts plus
  ``-pi rho b^2 (b^2/8 alpha'' + y' b/2 alpha') + 2 rho b^2 y'^2 (c_m0 + cm_delta delta)``.

For small motions about an undeformed wing this is Peters' 2-D theory (Hodges & Pierce ch. 5;
seed 001 lift and moment expressions), which reproduces Theodorsen's C(k) as the inflow state count
grows; with ``inflow_states = 0`` the inflow vanishes (quasi-steady).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..aero.peters import inflow_residual
from .structure import moment_hforce

__all__ = ["strip_function"]


def strip_function(aero, side):
    """CasADi Function of one strip's loads and inflow equations.

    Inputs ``(h, h_dot, h_ddot, lam, lam_dot, V, rho, delta, d_tip)``: the point's 12-vector and its
    rates (body frame), the inflow states (m/s) and rates, airspeed (m/s), density (kg/m^3), flap
    deflection (rad) and distance from the member tip (m).
    Outputs ``(F_h, inflow)``: generalised force per unit span (12,) and the Peters residual (N,).
    """
    n = aero.inflow_states
    h, hd, hdd = (ca.SX.sym(k, 12) for k in ("h", "h_dot", "h_ddot"))
    lam, lamd = ca.SX.sym("lam", n), ca.SX.sym("lam_dot", n)
    V, rho, delta, dtip = (ca.SX.sym(k) for k in ("V", "rho", "delta", "d_tip"))
    b, d = aero.semichord, aero.midchord_ahead
    s = float(side)

    def section_velocities(h, hd):
        wy, wz = h[6:9], h[9:12]
        v = hd[0:3] + ca.vertcat(V, 0, 0)
        yd = ca.dot(v, wy)
        zd = s * ca.dot(v, wz)
        ad = s * ca.dot(hd[6:9], wz)
        return yd, zd, ad

    yd, zd, ad = section_velocities(h, hd)
    w34 = -zd + (0.5 * b - d) * ad
    wmc = -zd - d * ad
    xi = ca.vertcat(h, hd)
    xid = ca.vertcat(hd, hdd)
    w34_dot = ca.jtimes(w34, xi, xid)
    wmc_dot = ca.jtimes(wmc, xi, xid)
    add = ca.jtimes(ad, xi, xid)

    if n:
        res, lam0 = inflow_residual(lam, lamd, w34_dot, yd, b)
    else:
        res, lam0 = ca.SX(0, 1), 0.0
    if np.isfinite(aero.speed_of_sound):
        mach2 = (yd ** 2 + zd ** 2) / aero.speed_of_sound ** 2
        pg = 1.0 / ca.sqrt(1.0 - mach2)
    else:
        pg = 1.0
    f_tip = 1.0 - ca.exp(-aero.tip_loss * dtip / b) if aero.tip_loss > 0 else 1.0
    alpha_c = (w34 - lam0) / yd
    if np.isfinite(aero.alpha_stall):
        alpha_c = ca.fmin(ca.fmax(alpha_c, -aero.alpha_stall), aero.alpha_stall)
    cl = f_tip * pg * (aero.cl_alpha * alpha_c + aero.cl0) + aero.cl_delta * delta
    cm = pg * (aero.cm0 + aero.cm_delta * delta)

    wy = h[6:9]
    nrm, axis = s * h[9:12], s * h[3:6]
    U = ca.sqrt(yd ** 2 + zd ** 2)
    w_eff = w34 - lam0
    lift_dir = (w_eff * wy + yd * nrm) / ca.sqrt(yd ** 2 + w_eff ** 2)
    drag_dir = -(yd * wy + zd * nrm) / U
    F_c = rho * b * yd ** 2 * cl * lift_dir + rho * b * U ** 2 * aero.cd0 * drag_dir
    F_nc = np.pi * rho * b ** 2 * wmc_dot * nrm
    m_pure = -np.pi * rho * b ** 2 * (b ** 2 / 8.0 * add + yd * 0.5 * b * ad) \
        + 2.0 * rho * b ** 2 * yd ** 2 * cm
    M = ca.cross((0.5 * b + d) * wy, F_c) + ca.cross(d * wy, F_nc) + m_pure * axis
    F_h = ca.vertcat(F_c + F_nc, ca.SX.zeros(9)) + moment_hforce(M, h)
    return ca.Function("strip", [h, hd, hdd, lam, lamd, V, rho, delta, dtip], [F_h, res],
                       ["h", "h_dot", "h_ddot", "lam", "lam_dot", "V", "rho", "delta", "d_tip"],
                       ["F_h", "inflow"])
