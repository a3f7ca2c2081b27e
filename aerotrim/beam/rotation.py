"""Closed-form kinematics of a constant-strain beam element (seed 001, Su & Cesnik 2011).

Along an element the reference-line position ``p`` and the frame ``C = [w_x w_y w_z]`` (columns are
the local axes in the parent frame) obey ``dC/ds = C [k]x`` and ``dp/ds = (1 + eps_x) C e_1`` with the
curvature vector ``k = (kappa_x, kappa_y, kappa_z)`` constant. With ``A = s [k]x`` and
``phi^2 = |s k|^2`` the exact solution is

    C(s) = C(0) (I + f1 A + f2 A^2),
    p(s) = p(0) + (1 + eps_x) s C(0) (I + f2 A + f3 A^2) e_1,

    f1 = sin(phi)/phi,  f2 = (1 - cos(phi))/phi^2,  f3 = (phi - sin(phi))/phi^3.

The ``f`` are evaluated from their Taylor series in ``phi^2`` near zero (``phi^2 < 1e-2``, six
terms, relative error < 1e-16) so every derivative CasADi takes stays finite at the undeformed
state.
"""

from __future__ import annotations

from math import factorial

import casadi as ca

__all__ = ["skew", "element_maps", "element_maps_function", "axis_rotation"]

_SERIES_LIMIT = 1e-2
_TERMS = 7


def skew(v):
    """Cross-product matrix ``[v]x`` (``[v]x a = v x a``) of a 3-vector (SX)."""
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]),
                      ca.horzcat(v[2], 0, -v[0]),
                      ca.horzcat(-v[1], v[0], 0))


def _f(x, offset):
    """``sum_n (-x)^n / (2n + offset)!`` exactly (for offset 1, 2, 3) with a series near 0."""
    series = sum(((-1) ** n / factorial(2 * n + offset)) * x ** n for n in range(_TERMS))
    small = x < _SERIES_LIMIT
    xs = ca.if_else(small, 1.0, x)            # keeps the exact branch finite (no 0/0)
    phi = ca.sqrt(xs)
    if offset == 1:
        exact = ca.sin(phi) / phi
    elif offset == 2:
        exact = (1 - ca.cos(phi)) / xs
    else:
        exact = (phi - ca.sin(phi)) / (xs * phi)
    return ca.if_else(small, series, exact)


def element_maps(strain, s):
    """Rotation and position increment over a length ``s`` of a constant-strain element.

    Parameters
    ----------
    strain : SX (4,)
        ``(eps_x, kappa_x, kappa_y, kappa_z)``: extension (-), twist and the two bending
        curvatures (1/m) about the local x (span), y and z axes.
    s : float
        Arc length from the element start (m, undeformed).

    Returns
    -------
    R : SX (3, 3)
        Frame rotation in element-start axes, ``C(s) = C(0) R``.
    d : SX (3,)
        Position increment in element-start axes, ``p(s) = p(0) + C(0) d``.
    """
    k = strain[1:4] * s
    A = skew(k)
    A2 = ca.mtimes(A, A)
    x = ca.sumsqr(k)
    R = ca.SX.eye(3) + _f(x, 1) * A + _f(x, 2) * A2
    T = ca.SX.eye(3) + _f(x, 2) * A + _f(x, 3) * A2
    d = (1 + strain[0]) * s * T[:, 0]
    return R, d


_MAPS = []


def element_maps_function():
    """CasADi Function ``(strain (4), s) -> (R (3x3), d (3,))`` of :func:`element_maps` (cached).

    Called with SX arguments it inlines the same expression graph as :func:`element_maps`, but
    builds it in C++: a model's kinematics of many elements is built several times faster.
    """
    if not _MAPS:
        e, s = ca.SX.sym("strain", 4), ca.SX.sym("s")
        R, d = element_maps(e, s)
        _MAPS.append(ca.Function("element_maps", [e, s], [R, d]))
    return _MAPS[0]


def axis_rotation(axis, angle):
    """Rotation matrix (SX or numeric) by ``angle`` (rad, right-handed) about local axis 0, 1 or 2."""
    c, s = ca.cos(angle), ca.sin(angle)
    if axis == 0:
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))
    if axis == 1:
        return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))
