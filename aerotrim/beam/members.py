"""Building blocks of a strain-based beam model: cross sections, aerofoils, members, lumped masses, loads.

Local beam frame of a member (seed 001): ``x`` along the reference line (outboard), ``y`` along the
chord towards the leading edge, ``z = x cross y``. For a right wing in body axes (x forward, y right,
z down) the local axes are ``(y_B, x_B, -z_B)``: local z points up. For a left wing they are
``(-y_B, x_B, z_B)`` (local z points down); the aerodynamics handles the mirror through
:attr:`Member.side`.

Strains of one element: ``(eps_x, kappa_x, kappa_y, kappa_z)`` = extension (-), twist, flatwise
(out-of-plane) and chordwise (in-plane) curvature (1/m), about the local x, y, z axes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..aero.sections import Aerofoil  # noqa: F401  (moved to aerotrim.aero.sections; alias kept)
from ..errors import InputError

__all__ = ["Section", "Aerofoil", "Member", "LumpedMass", "PointLoad", "DistributedLoad"]


def _array(value, shape, name):
    a = np.asarray(value, float)
    if a.shape != shape or not np.all(np.isfinite(a)):
        raise InputError(name, value, f"a finite array of shape {shape}")
    return a


@dataclass
class Section:
    """Cross-section properties of a member (uniform along it).

    Parameters
    ----------
    stiffness : array (4, 4)
        ``[F_x, M_x, M_y, M_z] = stiffness @ (eps - eps0)``: extension EA (N), torsion GJ, flatwise
        EI_y and chordwise EI_z (N m^2) on the diagonal, couplings off it. Symmetric, positive definite.
    mass : float
        Mass per unit length (kg/m).
    cg : (float, float)
        Centre of mass relative to the reference axis in local (y, z) (m; y towards the leading edge).
    inertia : (float, float, float)
        Second mass moments per length about the reference axis ``(int rho y^2, int rho z^2,
        int rho y z)`` (kg m). The torsional inertia is the sum of the first two.
    damping : array (4, 4)
        Strain-rate damping ``C`` in ``F = K (eps - eps0) + C eps_dot`` (N s, N m^2 s).
    """

    stiffness: np.ndarray
    mass: float
    cg: tuple = (0.0, 0.0)
    inertia: tuple = (0.0, 0.0, 0.0)
    damping: np.ndarray | None = None

    def __post_init__(self):
        self.stiffness = _array(self.stiffness, (4, 4), "section stiffness")
        if not np.allclose(self.stiffness, self.stiffness.T, rtol=1e-12, atol=0):
            raise InputError("section stiffness", self.stiffness.tolist(), "a symmetric 4x4 matrix")
        if np.linalg.eigvalsh(self.stiffness).min() <= 0:
            raise InputError("section stiffness", self.stiffness.tolist(), "a positive definite matrix")
        self.damping = (np.zeros((4, 4)) if self.damping is None
                        else _array(self.damping, (4, 4), "section damping"))
        if not self.mass >= 0:
            raise InputError("section mass", self.mass, "a non-negative mass per length (kg/m)")
        self.cg = tuple(_array(self.cg, (2,), "section cg"))
        self.inertia = tuple(_array(self.inertia, (3,), "section inertia"))
        if min(self.inertia[:2]) < 0:
            raise InputError("section inertia", self.inertia, "non-negative second moments (kg m)")

    @classmethod
    def isotropic(cls, EA, GJ, EI_flap, EI_chord, mass, inertia=0.0, cg=(0.0, 0.0),
                  inertia_flap=0.0, damping_ratio=0.0):
        """Uncoupled section: diagonal stiffness ``diag(EA, GJ, EI_flap, EI_chord)``.

        ``inertia`` is the torsional mass moment per length about the reference axis (kg m),
        assigned to the chordwise spread ``int rho y^2`` minus ``inertia_flap`` (``int rho z^2``).
        ``damping_ratio`` gives stiffness-proportional damping ``C = damping_ratio * K`` (s).
        """
        K = np.diag([EA, GJ, EI_flap, EI_chord]).astype(float)
        return cls(K, mass, cg, (inertia - inertia_flap, inertia_flap, 0.0), damping_ratio * K)

    def point_inertia(self, weight):
        """4x4 generalised inertia of a length ``weight`` of section (see :class:`LumpedMass`)."""
        m, (yc, zc), (iyy, izz, iyz) = self.mass, self.cg, self.inertia
        return weight * np.array([[m, 0, m * yc, m * zc],
                                  [0, 0, 0, 0],
                                  [m * yc, 0, iyy, iyz],
                                  [m * zc, 0, iyz, izz]])


@dataclass
class Member:
    """A straight (or pre-curved) beam member of constant-strain elements.

    Parameters
    ----------
    name : str
    length : float
        Undeformed length (m).
    elements : int
        Number of constant-strain elements (4 strains each).
    section : Section or sequence of Section
        Cross section of the member, or one per element (spanwise-varying stiffness, mass,
        inertia, CG and damping within one member; :meth:`element_section`).
    aero : Aerofoil or None
        Lifting surface properties; None for a non-lifting member.
    parent : str or None
        Member whose node ``parent_node`` this one starts from; None: clamped at the root frame.
    parent_node : int
        Node of the parent (0..elements; -1 = its tip).
    side : "right" or "left"
        Root members only: the undeformed direction +y_B (right) or -y_B (left) before the joint
        rotations.
    sweep, dihedral, twist : float
        Joint rotations (rad) relative to the parent's frame (root frame for a root member): sweep
        back, dihedral up, twist nose up.
    initial_strain : array (4,)
        Initial twist and curvature ``eps0`` (extension, twist, flatwise, chordwise) of the member.
    """

    name: str
    length: float
    elements: int
    section: Section | list
    aero: Aerofoil | None = None
    parent: str | None = None
    parent_node: int = -1
    side: str = "right"
    sweep: float = 0.0
    dihedral: float = 0.0
    twist: float = 0.0
    initial_strain: np.ndarray = field(default_factory=lambda: np.zeros(4))

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise InputError("member name", self.name, "a Python identifier such as 'wing'")
        if not self.length > 0:
            raise InputError(f"member {self.name}: length", self.length, "a positive length (m)")
        if isinstance(self.elements, bool) or int(self.elements) != self.elements or self.elements < 1:
            raise InputError(f"member {self.name}: elements", self.elements, "an integer >= 1")
        self.elements = int(self.elements)
        if self.side not in ("right", "left"):
            raise InputError(f"member {self.name}: side", self.side, "'right' or 'left'")
        self.initial_strain = _array(self.initial_strain, (4,), f"member {self.name}: initial_strain")
        if not isinstance(self.section, Section):
            secs = list(self.section)
            if len(secs) != self.elements or not all(isinstance(s, Section) for s in secs):
                raise InputError(f"member {self.name}: section", self.section,
                                 f"a Section or {self.elements} of them (one per element)")
            self.section = secs

    def element_section(self, e):
        """The :class:`Section` of element ``e`` (0-based from the member start)."""
        return self.section if isinstance(self.section, Section) else self.section[e]

    @property
    def element_length(self):
        return self.length / self.elements


@dataclass
class LumpedMass:
    """A rigid mass attached to a node.

    Parameters
    ----------
    member : str
    node : int
        Node index along the member (0 = its start, -1 = its tip).
    mass : float
        (kg)
    offset : array (3,)
        Centre of mass from the node in the local beam frame (m).
    inertia : array (3, 3)
        Inertia tensor about the centre of mass in the local beam frame (kg m^2).
    """

    member: str
    node: int
    mass: float
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def __post_init__(self):
        if not self.mass >= 0:
            raise InputError(f"lumped mass on {self.member}: mass", self.mass, "a non-negative mass (kg)")
        self.offset = _array(self.offset, (3,), f"lumped mass on {self.member}: offset")
        self.inertia = _array(self.inertia, (3, 3), f"lumped mass on {self.member}: inertia")

    def point_inertia(self):
        """Generalised 4x4 inertia ``Q`` with kinetic energy ``1/2 sum_kl Q_kl h_k' . h_l'`` over
        ``h = (p, w_x, w_y, w_z)``: ``Q = [[m, m r^T], [m r, m r r^T + S]]`` with the second
        moment ``S = tr(J)/2 I - J`` of the inertia tensor ``J``."""
        m, r, J = self.mass, self.offset, self.inertia
        S = 0.5 * np.trace(J) * np.eye(3) - J
        Q = np.zeros((4, 4))
        Q[0, 0] = m
        Q[0, 1:] = Q[1:, 0] = m * r
        Q[1:, 1:] = m * np.outer(r, r) + S
        return Q


@dataclass
class PointLoad:
    """A concentrated force and moment at a node.

    Parameters
    ----------
    member : str
    node : int
        Node index (-1 = tip).
    force, moment : array (3,)
        (N, N m). Dead loads: in the root (body) frame. Follower loads: in the deformed local frame.
    follower : bool
    offset : array (3,)
        Point of application from the node in the local beam frame (m; ``y`` along the chord
        towards the leading edge, so ``(0, -0.25 c, 0)`` is a quarter chord aft of the reference
        axis). The force there adds the moment ``(C offset) x force`` about the node, ``C`` the
        deformed frame.
    """

    member: str
    node: int
    force: np.ndarray = field(default_factory=lambda: np.zeros(3))
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))
    follower: bool = False
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        self.force = _array(self.force, (3,), f"point load on {self.member}: force")
        self.moment = _array(self.moment, (3,), f"point load on {self.member}: moment")
        self.offset = _array(self.offset, (3,), f"point load on {self.member}: offset")


@dataclass
class DistributedLoad:
    """A uniform force and moment per unit length over a whole member (integrated at Gauss points).

    Parameters
    ----------
    member : str
    force, moment : array (3,)
        (N/m, N m/m). Dead loads: in the root (body) frame. Follower loads: in the deformed local
        frame (e.g. a pressure normal to the beam).
    follower : bool
    """

    member: str
    force: np.ndarray = field(default_factory=lambda: np.zeros(3))
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))
    follower: bool = False

    def __post_init__(self):
        self.force = _array(self.force, (3,), f"distributed load on {self.member}: force")
        self.moment = _array(self.moment, (3,), f"distributed load on {self.member}: moment")
