"""Strip-theory section data and the corrections shared by every strip model in aerotrim.

One concept, two uses:

* the linear frequency-domain strip GAFs (:mod:`aerotrim.aero.strip`, modal wings and sections);
* the nonlinear time-domain strips on a deformed beam (:mod:`aerotrim.aero.strip_nonlinear`,
  coupled to a strain-based beam by :mod:`aerotrim.aeroelastic.strips`).

Both take their corrections from here, written once:

* :func:`prandtl_glauert_factor` ``1 / sqrt(1 - M^2)`` on the circulatory lift (and moment) slopes;
* :func:`tip_loss_factor` ``f = 1 - exp(-tau * d / l)``, ``d`` the distance from the tip of the
  lifting surface (m) and ``l`` the length that makes it nondimensional: the chord for the linear
  strips of :class:`aerotrim.structures.ClampedWing` (``tip_loss`` of its problem file, seed 001),
  the semichord for :class:`Aerofoil` (``tip_loss`` of a ``flexible_wing`` member, kept from the
  first beam release so that existing problem files give the same loads);
* :func:`force_directions`, the direction of the circulatory lift and of the profile drag:

  - ``"wind"`` (default): lift normal to the effective relative wind ``(y', w34 - lambda_0)`` of the
    section, so its chordwise component is the leading-edge suction ``rho b cl_alpha (w34 -
    lambda_0)^2`` of Peters' theory (Patil, Hodges & Cesnik 2001); drag along the relative wind;
  - ``"normal"``: lift along the section normal and drag along the chord (aft), the UM/NAST
    convention (Su & Cesnik), no leading-edge suction.

  The two agree to first order about an unloaded section (zero steady lift), so the linear GAFs,
  which are taken about zero lift, are the same for both; they differ in the chordwise force of a
  loaded section by ``L sin(alpha_eff)`` and hence in the in-plane equilibrium of a lifting wing.

Signs: lift positive up (along the section normal ``n``), angles of attack and pitching moments
nose up, distances in m, lift slopes in 1/rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InputError

__all__ = ["Aerofoil", "FORCE_DIRECTIONS", "prandtl_glauert_factor", "tip_loss_factor",
           "force_directions"]

#: strip force-direction options (see the module docstring); the first is the default
FORCE_DIRECTIONS = ("wind", "normal")


def _symbolic(*xs):
    return any(isinstance(x, (ca.SX, ca.MX)) for x in xs)


def prandtl_glauert_factor(mach2):
    """Prandtl-Glauert factor ``1 / sqrt(1 - M^2)`` (-) from the squared Mach number ``M^2``.

    Numbers (numpy, raises :class:`InputError` unless ``0 <= M < 1``) or CasADi expressions.
    """
    if _symbolic(mach2):
        return 1.0 / ca.sqrt(1.0 - mach2)
    m2 = np.asarray(mach2, float)
    if np.any(m2 < 0) or np.any(m2 >= 1.0):
        raise InputError("mach", float(np.sqrt(np.max(np.abs(m2)))), "a subsonic Mach number 0 <= M < 1")
    return 1.0 / np.sqrt(1.0 - m2)


def tip_loss_factor(distance, length, tau):
    """Tip-loss factor ``f = 1 - exp(-tau * distance / length)`` on the circulatory lift (-).

    Parameters
    ----------
    distance : float, array or CasADi expression
        Distance from the tip of the lifting surface (m, >= 0).
    length : float
        Reference length (m): the chord (linear strips) or semichord (:class:`Aerofoil`).
    tau : float or None
        Decay rate per reference length; ``None`` or ``0`` switches the correction off (ones).
    """
    if not tau:
        return 1.0 if _symbolic(distance) or np.ndim(distance) == 0 else np.ones(np.shape(distance))
    if tau < 0:
        raise InputError("tip_loss", tau, "a non-negative decay rate tau")
    if _symbolic(distance):
        return 1.0 - ca.exp(-tau * distance / length)
    return 1.0 - np.exp(-tau * np.asarray(distance, float) / length)


def force_directions(option, chord, normal, y_dot, z_dot, w_eff):
    """Unit directions ``(lift, drag)`` of a strip's circulatory lift and profile drag.

    Parameters
    ----------
    option : "wind" or "normal"
        See the module docstring (default of every strip model: ``"wind"``).
    chord, normal : 3-vectors
        Unit chord direction (towards the leading edge) and upward section normal.
    y_dot, z_dot : scalars
        Tangential (along ``chord``) and normal (along ``normal``) velocity of the section through
        the air (m/s).
    w_eff : scalar
        Effective three-quarter-chord upwash ``w34 - lambda_0`` (m/s).
    """
    if option == "wind":
        sq = ca.sqrt if _symbolic(y_dot, z_dot, w_eff) else np.sqrt
        lift = (w_eff * chord + y_dot * normal) / sq(y_dot ** 2 + w_eff ** 2)
        drag = -(y_dot * chord + z_dot * normal) / sq(y_dot ** 2 + z_dot ** 2)
        return lift, drag
    if option == "normal":
        return 1.0 * normal, -1.0 * chord
    raise InputError("force_direction", option, f"one of {FORCE_DIRECTIONS}")


@dataclass
class Aerofoil:
    """Strip-theory aerodynamic properties of a lifting section (one strip or a whole member).

    Parameters
    ----------
    chord : float
        Chord (m).
    ref_axis : float
        Chordwise position of the beam reference axis, fraction of chord from the leading edge.
    cl_alpha, cl0 : float
        Lift slope (1/rad) and lift at zero angle of attack.
    cd0, cm0 : float
        Profile drag and pitching moment about the quarter chord (nose up positive).
    cm_alpha : float
        Slope of the quarter-chord pitching moment with the circulatory angle of attack (1/rad,
        nose up positive; a positive value moves the aerodynamic centre ahead of the quarter chord
        by ``cm_alpha / cl_alpha`` chords). Carries the same tip loss, Prandtl-Glauert factor and
        stall saturation as the lift slope.
    cl_delta, cm_delta : float
        Flap effectiveness (1/rad) on lift and quarter-chord moment.
    alpha_stall : float
        Simplified stall: the circulatory angle of attack saturates at +-alpha_stall (rad).
    inflow_states : int
        Peters finite-state inflow states per strip; 0 gives quasi-steady aerodynamics.
    tip_loss : float
        Tip-loss rate ``tau`` of ``1 - exp(-tau d / b)`` on circulatory lift, ``d`` the distance from
        the tip of the lifting surface (m), ``b`` the semichord; 0 switches it off.
    speed_of_sound : float
        For the Prandtl-Glauert factor ``1/sqrt(1 - M^2)`` at the local speed; ``inf`` for
        incompressible flow.
    force_direction : "wind" or "normal"
        Direction of the circulatory lift and drag (:func:`force_directions`); default ``"wind"``
        (normal to the relative wind, with leading-edge suction).
    """

    chord: float
    ref_axis: float = 0.5
    cl_alpha: float = 2 * np.pi
    cl0: float = 0.0
    cd0: float = 0.0
    cm0: float = 0.0
    cl_delta: float = 0.0
    cm_delta: float = 0.0
    alpha_stall: float = np.inf
    inflow_states: int = 6
    tip_loss: float = 0.0
    speed_of_sound: float = np.inf
    cm_alpha: float = 0.0
    force_direction: str = "wind"

    def __post_init__(self):
        if not self.chord > 0:
            raise InputError("aerofoil chord", self.chord, "a positive chord (m)")
        if not 0.0 <= self.ref_axis <= 1.0:
            raise InputError("aerofoil ref_axis", self.ref_axis, "a chord fraction in [0, 1]")
        if isinstance(self.inflow_states, bool) or int(self.inflow_states) != self.inflow_states \
                or self.inflow_states < 0:
            raise InputError("aerofoil inflow_states", self.inflow_states, "an integer >= 0")
        self.inflow_states = int(self.inflow_states)
        if not self.alpha_stall > 0:
            raise InputError("aerofoil alpha_stall", self.alpha_stall, "a positive angle (rad)")
        if not self.tip_loss >= 0:
            raise InputError("aerofoil tip_loss", self.tip_loss, "a non-negative decay rate")
        if self.force_direction not in FORCE_DIRECTIONS:
            raise InputError("aerofoil force_direction", self.force_direction,
                             f"one of {FORCE_DIRECTIONS}")

    @property
    def semichord(self):
        """Semichord b (m)."""
        return 0.5 * self.chord

    @property
    def midchord_ahead(self):
        """Distance of the mid-chord ahead of the reference axis (m) (``d`` of Peters; equal to
        ``a b`` of Theodorsen, ``a`` the reference axis aft of mid-chord in semichords)."""
        return (self.ref_axis - 0.5) * self.chord

    @property
    def elastic_axis(self):
        """Theodorsen's ``a``: reference axis aft of mid-chord (semichords)."""
        return 2.0 * self.ref_axis - 1.0
