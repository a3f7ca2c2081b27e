"""Nonlinear time-domain strip aerodynamics in the LOCAL air velocity (seed 001).

A strip has the frame ``(w_x, w_y, w_z)`` (columns of its 12-vector ``h = (p, w_x, w_y, w_z)``, any
frame the caller works in, e.g. body axes) and the side sign ``s`` (+1 right, -1 left wing). The chord
points along ``w_y`` (towards the leading edge), the upward normal is ``n = s w_z`` and the nose-up
pitch axis ``a = s w_x``. The air at the strip moves with ``v_air`` (m/s, same frame: freestream, body
motion seen from the frame, gust), so the section moves through the air with ``v = p' - v_air`` and,
in Peters' notation,

    y' = v . w_y  (tangential),   z' = v . n  (normal, up),   alpha' = s w_y' . w_z  (pitch rate).

(A clamped wing in a wind tunnel has ``v_air = (-V, 0, 0)`` in body axes: the freestream blows along
``-x_B``; a vertical gust ``w_g`` positive up adds ``(0, 0, -w_g)``.)

With ``d`` the distance of the mid-chord ahead of the reference axis and ``b`` the semichord, the
upwash at the three-quarter and mid chord are ``w34 = -z' + (b/2 - d) alpha'`` and
``wmc = -z' - d alpha'``; their rates are exact time derivatives (CasADi, through ``h'``, ``h''``
and ``v_air'``), which in the moving frame equal Peters' ``-z'' + y' alpha' + ...`` terms. Loads per
unit span:

* circulatory lift ``L_c = rho b y'^2 c_l`` at the quarter chord, direction by
  :func:`aerotrim.aero.sections.force_directions` (default normal to the effective relative wind
  ``(y', w34 - lambda_0)``, with leading-edge suction),
  ``c_l = f_tip * PG * (cl_alpha * sat(alpha_c) + cl0) + cl_delta delta``, ``alpha_c = (w34 -
  lambda_0)/y'``, simplified stall ``sat`` at +-alpha_stall, tip loss ``f_tip`` and Prandtl-Glauert
  ``PG`` from :mod:`aerotrim.aero.sections`;
* apparent-mass lift ``pi rho b^2 wmc'`` at mid chord along ``n``;
* drag ``rho b U^2 c_d0`` (``U^2 = y'^2 + z'^2``);
* moment about the reference axis (nose up, about ``a``): the lever arms of the two lifts plus
  ``-pi rho b^2 (b^2/8 alpha'' + y' b/2 alpha') + 2 rho b^2 y'^2 c_m``,
  ``c_m = PG (c_m0 + cm_delta delta) + f_tip PG cm_alpha sat(alpha_c)``.

For small motions about an undeformed wing this is Peters' 2-D theory (Hodges & Pierce ch. 5), which
reproduces Theodorsen's C(k) as the inflow state count grows (the linearised strips equal the linear
strip GAFs of :mod:`aerotrim.aero.strip`, ``tests/test_strip_equivalence.py``); with
``inflow_states = 0`` the inflow vanishes (quasi-steady).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .peters import inflow_residual
from .sections import force_directions, prandtl_glauert_factor, tip_loss_factor

__all__ = ["strip_loads", "strip_load_expressions", "moment_hforce"]


def moment_hforce(M, h):
    """Generalised force (12,) of a moment ``M`` (3-vector, frame of ``h``) at a point with frame
    ``h``: ``(0, M x w_x / 2, M x w_y / 2, M x w_z / 2)`` (virtual rotation ``1/2 sum w_i x dw_i``)."""
    H = ca.reshape(h, 3, 4)
    return ca.vertcat(ca.SX.zeros(3), *[0.5 * ca.cross(M, H[:, i]) for i in (1, 2, 3)])


def strip_load_expressions(aero, side, h, hd, hdd, lam, lamd, v_air, v_air_dot, rho, delta, d_tip,
                           gust=None):
    """SX expressions ``(F_h, inflow)`` of one strip (see the module docstring).

    ``h, hd, hdd`` (12,): the point's 12-vector and its first and second time derivatives;
    ``lam, lamd`` (N,): Peters inflow states (m/s) and rates; ``v_air, v_air_dot`` (3,): the air
    velocity at the strip (m/s) and its rate (m/s^2), in the frame of ``h``; ``rho`` (kg/m^3);
    ``delta`` flap (rad, trailing edge down); ``d_tip`` distance from the tip of the lifting surface
    (m). ``F_h`` is the generalised force per unit span (12,), ``inflow`` the Peters residual (N,).

    ``gust`` (3,), optional: the gust part of ``v_air`` whose rate is NOT in ``v_air_dot`` (a gust
    field sampled in time gives its value, not its rate). Its normal component ``q = n . gust``
    then enters the inflow exactly, without its rate, through the shifted inflow states
    ``mu = lambda - A^-1 c q``: ``A mu' + (y'/b) mu + (y'/b) A^-1 c q = c (w34' - n' . gust)``
    (``w34'`` with ``gust`` held, so ``w34' - n' . gust + q'`` is the whole rate), ``lambda_0 =
    b^T (mu + A^-1 c q) / 2``; ``lam`` are then the ``mu`` (equal to ``lambda`` without gust). The
    gust carries no apparent-mass load (a gust frozen in the air, as in Kussner's and Sears'
    problems); with ``inflow_states = 0`` it enters the circulatory lift at once.
    """
    n = aero.inflow_states
    b, d = aero.semichord, aero.midchord_ahead
    s = float(side)
    wy, wz = h[6:9], h[9:12]
    v = hd[0:3] - v_air
    yd = ca.dot(v, wy)
    zd = s * ca.dot(v, wz)
    ad = s * ca.dot(hd[6:9], wz)
    w34 = -zd + (0.5 * b - d) * ad
    wmc = -zd - d * ad
    xi = ca.vertcat(h, hd, v_air)
    xid = ca.vertcat(hd, hdd, v_air_dot)
    w34_dot = ca.jtimes(w34, xi, xid)
    wmc_dot = ca.jtimes(wmc, xi, xid)
    add = ca.jtimes(ad, xi, xid)

    if n and gust is not None:
        from .peters import peters_matrices
        A, bv, cv = peters_matrices(n)
        q = ca.dot(s * wz, gust)
        shift = ca.DM(np.linalg.solve(A, cv)) * q
        w_rate = w34_dot - ca.dot(s * hd[9:12], gust)
        res = ca.mtimes(ca.DM(A), lamd) + (yd / b) * (lam + shift) - ca.DM(cv) * w_rate
        lam0 = 0.5 * ca.dot(ca.DM(bv), lam + shift)
    elif n:
        res, lam0 = inflow_residual(lam, lamd, w34_dot, yd, b)
    else:
        res, lam0 = ca.SX(0, 1), 0.0
    pg = prandtl_glauert_factor((yd ** 2 + zd ** 2) / aero.speed_of_sound ** 2) \
        if np.isfinite(aero.speed_of_sound) else 1.0
    f_tip = tip_loss_factor(d_tip, b, aero.tip_loss)
    alpha_c = (w34 - lam0) / yd
    if np.isfinite(aero.alpha_stall):
        alpha_c = ca.fmin(ca.fmax(alpha_c, -aero.alpha_stall), aero.alpha_stall)
    cl = f_tip * pg * (aero.cl_alpha * alpha_c + aero.cl0) + aero.cl_delta * delta
    cm = pg * (aero.cm0 + aero.cm_delta * delta)
    if aero.cm_alpha:
        cm = cm + f_tip * pg * aero.cm_alpha * alpha_c

    nrm, axis = s * wz, s * h[3:6]
    U2 = yd ** 2 + zd ** 2
    w_eff = w34 - lam0
    lift_dir, drag_dir = force_directions(aero.force_direction, wy, nrm, yd, zd, w_eff)
    F_c = rho * b * yd ** 2 * cl * lift_dir
    if aero.cd0:
        F_c = F_c + rho * b * U2 * aero.cd0 * drag_dir
    # (a ``gust`` adds no apparent mass: its rate is not in ``v_air_dot``, a frozen gust)
    F_nc = np.pi * rho * b ** 2 * wmc_dot * nrm
    m_pure = -np.pi * rho * b ** 2 * (b ** 2 / 8.0 * add + yd * 0.5 * b * ad) \
        + 2.0 * rho * b ** 2 * yd ** 2 * cm
    M = ca.cross((0.5 * b + d) * wy, F_c) + ca.cross(d * wy, F_nc) + m_pure * axis
    F_h = ca.vertcat(F_c + F_nc, ca.SX.zeros(9)) + moment_hforce(M, h)
    return F_h, res


def strip_loads(aero, side):
    """CasADi Function of one strip's loads and inflow equations in the local air velocity.

    Inputs ``(h, h_dot, h_ddot, lam, lam_dot, v_air, v_air_dot, rho, delta, d_tip)`` (see
    :func:`strip_load_expressions`); outputs ``(F_h, inflow)``.
    """
    n = aero.inflow_states
    h, hd, hdd = (ca.SX.sym(k, 12) for k in ("h", "h_dot", "h_ddot"))
    lam, lamd = ca.SX.sym("lam", n), ca.SX.sym("lam_dot", n)
    va, vad = ca.SX.sym("v_air", 3), ca.SX.sym("v_air_dot", 3)
    rho, delta, dtip = (ca.SX.sym(k) for k in ("rho", "delta", "d_tip"))
    F_h, res = strip_load_expressions(aero, side, h, hd, hdd, lam, lamd, va, vad, rho, delta, dtip)
    return ca.Function("strip_loads", [h, hd, hdd, lam, lamd, va, vad, rho, delta, dtip], [F_h, res],
                       ["h", "h_dot", "h_ddot", "lam", "lam_dot", "v_air", "v_air_dot", "rho",
                        "delta", "d_tip"], ["F_h", "inflow"])
