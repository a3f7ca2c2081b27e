"""Assembly of a strain-based beam: kinematics from strains, virtual work, generalised forces.

The independent variables are the element strains ``eps`` (4 per element, see
:mod:`aerotrim.beam.members`). The dependent variables ``h = (p, w_x, w_y, w_z)`` (12 per point:
position and local axes in the body frame) follow exactly from the strains by the closed-form element
maps of :mod:`aerotrim.beam.rotation`, evaluated at the nodes and at Gauss points inside each element.

Principle of virtual work (seed 001; Su & Cesnik 2011)::

    delta eps^T [ J_he^T (Q h'' - F_h) + K (eps - eps0) + C eps' ] = 0

with ``J_he = dh/d eps`` (CasADi), ``Q`` the generalised inertia of each point (4x4 acting on the
four 3-vectors of ``h``, kinetic energy ``1/2 sum Q_kl h_k'.h_l'``) and ``F_h`` the generalised
external forces at the points. A force ``f`` at a point is ``F_h = (f, 0, 0, 0)``; a moment ``M``
is ``(0, M x w_x / 2, M x w_y / 2, M x w_z / 2)`` (virtual rotation ``1/2 sum w_i x delta w_i``);
gravity ``g`` is ``g (Q_00, Q_01, Q_02, Q_03)``. Hence ``M(eps) = J^T Q J`` and
``h'' = J eps'' + (d(J eps')/d eps) eps'`` gives the gyroscopic terms; both are formed by forward and
reverse automatic differentiation so the cost of a residual grows linearly with the element count.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InputError
from .members import DistributedLoad, LumpedMass, Member, PointLoad
from .rotation import axis_rotation, element_maps_function, skew

__all__ = ["BeamStructure", "Point", "hmat", "moment_hforce"]

_SIDE_FRAMES = {
    "right": np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]).T,
    "left": np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]).T,
}


@dataclass(frozen=True)
class Point:
    """A material point of the reference line where ``h`` is evaluated.

    ``kind`` is ``"gauss"`` (quadrature point, ``weight`` = its length share in m), ``"node"`` or
    ``"strip"`` (element mid-point carrying the element's aerodynamic strip, ``weight`` = its length).
    ``arc`` is the undeformed distance from the member start (m).
    """

    member: int
    element: int
    s: float
    arc: float
    weight: float
    kind: str


def hmat(h):
    """Reshape a point's 12-vector ``h`` into the 3x4 matrix ``[p w_x w_y w_z]``."""
    return ca.reshape(h, 3, 4)


def moment_hforce(M, h):
    """Generalised force (12,) of a moment ``M`` (3, body frame) acting at a point with frame ``h``."""
    H = hmat(h)
    return ca.vertcat(ca.SX.zeros(3), *[0.5 * ca.cross(M, H[:, i]) for i in (1, 2, 3)])


class BeamStructure:
    """Members joined at nodes, with lumped masses: the structural part of a flexible wing.

    Parameters
    ----------
    members : sequence of Member
        In an order where every parent precedes its children.
    lumped_masses : sequence of LumpedMass
    quadrature : int
        Gauss points per element for inertia, gravity and distributed loads (and aerodynamic strips).

    Attributes
    ----------
    n_strains : int
        Number of strain unknowns (4 per element).
    stiffness, damping : ndarray (n_strains, n_strains)
        Generalised ``K`` and ``C`` (block diagonal, element length times section matrices).
    initial_strain : ndarray (n_strains,)
    points : list of Point
        Gauss points of all elements first, then all nodes, then one strip point per element.
    """

    def __init__(self, members, lumped_masses=(), quadrature=2):
        self.members = list(members)
        if not self.members:
            raise InputError("members", [], "at least one beam member")
        names = [m.name for m in self.members]
        if len(set(names)) != len(names):
            raise InputError("member names", names, "unique names")
        self._index = {}
        for i, m in enumerate(self.members):
            if not isinstance(m, Member):
                raise InputError("member", m, "an aerotrim.beam.Member")
            if m.parent is not None and m.parent not in self._index:
                raise InputError(f"member {m.name}: parent", m.parent,
                                 f"a member listed before it: {names[:i]}")
            self._index[m.name] = i
        if int(quadrature) != quadrature or not 1 <= quadrature <= 5:
            raise InputError("quadrature", quadrature, "1 to 5 Gauss points per element")
        self.quadrature = int(quadrature)
        self.lumped_masses = list(lumped_masses)
        for lm in self.lumped_masses:
            if not isinstance(lm, LumpedMass):
                raise InputError("lumped mass", lm, "an aerotrim.beam.LumpedMass")

        self._offsets = np.cumsum([0] + [4 * m.elements for m in self.members])
        self.n_strains = int(self._offsets[-1])
        K = np.zeros((self.n_strains, self.n_strains))
        C = np.zeros_like(K)
        eps0 = np.zeros(self.n_strains)
        for i, m in enumerate(self.members):
            for e in range(m.elements):
                sl = slice(self._offsets[i] + 4 * e, self._offsets[i] + 4 * e + 4)
                K[sl, sl] = m.element_length * m.element_section(e).stiffness
                C[sl, sl] = m.element_length * m.element_section(e).damping
                eps0[sl] = m.initial_strain
        self.stiffness, self.damping, self.initial_strain = K, C, eps0

        xi, wi = np.polynomial.legendre.leggauss(self.quadrature)
        pts, Q = [], []
        for i, m in enumerate(self.members):
            le = m.element_length
            for e in range(m.elements):
                for x, w in zip(xi, wi):
                    s = 0.5 * le * (1 + x)
                    pts.append(Point(i, e, s, e * le + s, 0.5 * le * w, "gauss"))
                    Q.append(m.element_section(e).point_inertia(0.5 * le * w))
        self.n_gauss = len(pts)
        self._node_start = {}
        for i, m in enumerate(self.members):
            self._node_start[i] = len(pts)
            for n in range(m.elements + 1):
                e = min(n, m.elements - 1)
                pts.append(Point(i, e, (n - e) * m.element_length, n * m.element_length, 0.0, "node"))
                Q.append(np.zeros((4, 4)))
        self.strip_start = len(pts)
        for i, m in enumerate(self.members):
            le = m.element_length
            for e in range(m.elements):
                pts.append(Point(i, e, 0.5 * le, (e + 0.5) * le, le, "strip"))
                Q.append(np.zeros((4, 4)))
        for lm in self.lumped_masses:
            Q[self.node_index(lm.member, lm.node)] = Q[self.node_index(lm.member, lm.node)] \
                + lm.point_inertia()
        self.points = pts
        self.point_inertia = np.array(Q)                     # (P, 4, 4)
        self.side_sign = np.array([1.0 if self._root_side(i) == "right" else -1.0
                                   for i in range(len(self.members))])

    # ------------------------------------------------------------------ bookkeeping
    def member_index(self, name):
        """Position of member ``name`` in :attr:`members`."""
        if name not in self._index:
            raise InputError("member", name, f"one of {list(self._index)}")
        return self._index[name]

    def strain_slice(self, name):
        """Slice of the strain vector belonging to member ``name`` (4 per element)."""
        i = self.member_index(name)
        return slice(int(self._offsets[i]), int(self._offsets[i + 1]))

    def node_index(self, member, node):
        """Position in :attr:`points` of node ``node`` (negative counts from the tip) of a member."""
        i = self.member_index(member)
        n_el = self.members[i].elements
        if isinstance(node, bool) or int(node) != node or not -n_el - 1 <= node <= n_el:
            raise InputError(f"member {member}: node", node, f"an integer in [0, {n_el}] or -1 for the tip")
        node = int(node) % (n_el + 1)
        return self._node_start[i] + node

    def _root_side(self, i):
        m = self.members[i]
        while m.parent is not None:
            m = self.members[self._index[m.parent]]
        return m.side

    @property
    def n_points(self):
        """Number of points carrying ``h`` (Gauss points, nodes, strips)."""
        return len(self.points)

    @property
    def total_mass(self):
        """Structural plus lumped mass (kg)."""
        return float(self.point_inertia[:, 0, 0].sum())

    # ------------------------------------------------------------------ kinematics
    def _joint(self, m, s):
        return ca.mtimes([axis_rotation(2, -m.sweep), axis_rotation(1, -s * m.dihedral),
                          axis_rotation(0, s * m.twist)])

    def kinematics(self, eps, root_angle=0.0):
        """Dependent variables ``h`` of every point as one SX vector (12 per point, body frame).

        Parameters
        ----------
        eps : SX (n_strains,)
        root_angle : float or SX
            Nose-up rotation of the root frame about the body y axis (rad).
        """
        root = ca.mtimes(axis_rotation(1, root_angle), ca.DM(np.eye(3)))
        element_maps = element_maps_function()
        P = self.n_points
        H = [None] * P
        tips = {}
        for i, m in enumerate(self.members):
            s = self.side_sign[i]
            if m.parent is None:
                p0 = ca.SX.zeros(3)
                C0 = ca.mtimes([root, ca.DM(_SIDE_FRAMES[m.side]), self._joint(m, s)])
            else:
                hp = H[self.node_index(m.parent, m.parent_node)]
                p0, C0 = hp[0:3], ca.reshape(hp[3:12], 3, 3)
                C0 = ca.mtimes(C0, self._joint(m, s))
            nodes = [(p0, C0)]
            off = int(self._offsets[i])
            for e in range(m.elements):
                ee = eps[off + 4 * e: off + 4 * e + 4]
                pe, Ce = nodes[-1]
                R, d = element_maps(ee, m.element_length)
                nodes.append((pe + ca.mtimes(Ce, d), ca.mtimes(Ce, R)))
            start = self._node_start[i]
            for n, (pn, Cn) in enumerate(nodes):
                H[start + n] = ca.vertcat(pn, ca.vec(Cn))
            tips[i] = nodes
        for k, pt in enumerate(self.points):
            if pt.kind == "node":
                continue
            off = int(self._offsets[pt.member]) + 4 * pt.element
            pe, Ce = tips[pt.member][pt.element]
            R, d = element_maps(eps[off:off + 4], pt.s)
            H[k] = ca.vertcat(pe + ca.mtimes(Ce, d), ca.vec(ca.mtimes(Ce, R)))
        return ca.vertcat(*H)

    def point_h(self, H, k):
        """The 12-vector of point ``k`` from the stacked ``H``."""
        return H[12 * k: 12 * k + 12]

    @staticmethod
    def rates(H, eps, eps_dot, eps_ddot):
        """``(h', h'')`` by forward differentiation: ``h' = J eps'``,
        ``h'' = J eps'' + (d(J eps')/d eps) eps'``."""
        Hd = ca.jtimes(H, eps, eps_dot)
        Hdd = ca.jtimes(Hd, eps, eps_dot) + ca.jtimes(H, eps, eps_ddot)
        return Hd, Hdd

    # ------------------------------------------------------------------ generalised forces
    def inertia_hforce(self, Hdd):
        """``Q h''`` at every point (12 P,), the generalised inertia force (with sign +)."""
        out = []
        for k in range(self.n_points):
            Q = self.point_inertia[k]
            if not Q.any():
                out.append(ca.SX.zeros(12))
                continue
            out.append(ca.vec(ca.mtimes(hmat(Hdd[12 * k:12 * k + 12]), ca.DM(Q))))
        return ca.vertcat(*out)

    def gravity_hforce(self, g_vec):
        """Generalised gravity force at every point (12 P,) for acceleration ``g_vec`` (m/s^2,
        body frame; ``(0, 0, g)`` with z down)."""
        g_vec = ca.vertcat(*[g_vec[i] for i in range(3)]) if not isinstance(g_vec, (ca.SX, ca.DM)) \
            else g_vec
        q = ca.DM(self.point_inertia[:, 0, :].reshape(-1, 1))      # (Q_00, Q_01, Q_02, Q_03) per point
        return ca.kron(q if isinstance(g_vec, ca.DM) else ca.SX(q), g_vec)

    def point_load_hforce(self, H, loads, scale=1.0):
        """Generalised forces (12 P,) of :class:`PointLoad` s and :class:`DistributedLoad` s
        (dead or follower), times ``scale``."""
        F = [ca.SX.zeros(12) for _ in range(self.n_points)]
        for ld in loads:
            if isinstance(ld, PointLoad):
                targets = [(self.node_index(ld.member, ld.node), 1.0)]
            elif isinstance(ld, DistributedLoad):
                i = self.member_index(ld.member)
                targets = [(k, pt.weight) for k, pt in enumerate(self.points[:self.n_gauss])
                           if pt.member == i]
            else:
                raise InputError("load", ld, "an aerotrim.beam.PointLoad or DistributedLoad")
            for k, w in targets:
                h = self.point_h(H, k)
                f, M = ca.DM(ld.force), ca.DM(ld.moment)
                C = ca.reshape(h[3:12], 3, 3)
                if ld.follower:
                    f, M = ca.mtimes(C, f), ca.mtimes(C, M)
                off = getattr(ld, "offset", None)
                if off is not None and np.any(off):
                    M = M + ca.cross(ca.mtimes(C, ca.DM(off)), f)
                F[k] = F[k] + (scale * w) * (ca.vertcat(f, ca.SX.zeros(9)) + moment_hforce(M, h))
        return ca.vertcat(*F)

    def generalised_force(self, H, eps, hforce):
        """``J_he^T hforce`` (n_strains,) by reverse differentiation."""
        return ca.jtimes(H, eps, hforce, True)

    def elastic_force(self, eps, eps_dot):
        """``K (eps - eps0) + C eps'`` (n_strains,)."""
        return ca.mtimes(ca.DM(self.stiffness), eps - ca.DM(self.initial_strain)) \
            + ca.mtimes(ca.DM(self.damping), eps_dot)

    def residual(self, eps, eps_dot, eps_ddot, hforce, H=None, Hdd=None, root_angle=0.0):
        """Equations of motion ``J^T (Q h'' - F_h) + K (eps - eps0) + C eps' = 0`` (SX).

        ``hforce`` is the external generalised force (12 P,), possibly a function of ``H`` and its
        rates that the caller formed from the same ``H``.
        """
        if H is None:
            H = self.kinematics(eps, root_angle)
        if Hdd is None:
            _, Hdd = self.rates(H, eps, eps_dot, eps_ddot)
        return self.generalised_force(H, eps, self.inertia_hforce(Hdd) - hforce) \
            + self.elastic_force(eps, eps_dot)

    # ------------------------------------------------------------------ Jacobians
    def body_jacobian(self, H):
        """``J_hb`` (12 P, 6): rate of ``h`` (body frame) per body velocity ``(v_B, omega_B)``.

        A body moving with ``(v, omega)`` sees ``p' = v + omega x p`` and ``w_i' = omega x w_i``;
        ready for free-flight equations (seed 001), unused by clamped wings.
        """
        rows = []
        for k in range(self.n_points):
            h = self.point_h(H, k)
            blk = [ca.horzcat(ca.SX.eye(3), -skew(h[0:3]))]
            for i in (1, 2, 3):
                blk.append(ca.horzcat(ca.SX.zeros(3, 3), -skew(h[3 * i:3 * i + 3])))
            rows.append(ca.vertcat(*blk))
        return ca.vertcat(*rows)

    @property
    def strips(self):
        """Indices (into :attr:`points`) of the element strip points."""
        return list(range(self.strip_start, self.n_points))

    def functions(self):
        """Cached CasADi Functions of the bare structure.

        Returns a dict with ``h(eps) -> H``, ``J_he(eps) -> dH/deps``, ``mass(eps) -> M(eps)``
        (``J^T Q J``) and ``J_hb(eps) -> J_hb``.
        """
        if getattr(self, "_functions", None) is None:
            from .jacobian import jacobian_function
            eps = ca.SX.sym("eps", self.n_strains)
            H = self.kinematics(eps)
            J_he = jacobian_function("J_he", [eps], H, 0)
            e = ca.MX.sym("eps", self.n_strains)
            J = J_he(e)
            rows, cols, vals = [], [], []
            for k in range(self.n_points):
                blk = np.kron(self.point_inertia[k], np.eye(3))
                r, c = np.nonzero(blk)
                rows += list(12 * k + r)
                cols += list(12 * k + c)
                vals += list(blk[r, c])
            nq = 12 * self.n_points
            Q = ca.DM.triplet([int(i) for i in rows], [int(i) for i in cols], ca.DM(vals), nq, nq)
            M = ca.mtimes([J.T, Q, J])
            self._functions = {
                "h": ca.Function("h", [eps], [H], ["eps"], ["h"]),
                "J_he": J_he,
                "mass": ca.Function("mass", [e], [M], ["eps"], ["M"]),
                "J_hb": ca.Function("J_hb", [eps], [self.body_jacobian(H)], ["eps"], ["J_hb"]),
            }
        return self._functions

    # ------------------------------------------------------------------ numeric helpers
    def node_positions(self, H, member):
        """Node positions (n_el + 1, 3) of a member from a numeric ``H`` (m, body frame)."""
        H = np.asarray(H, float).ravel()
        i = self.member_index(member)
        k0 = self._node_start[i]
        return np.array([H[12 * k:12 * k + 3] for k in range(k0, k0 + self.members[i].elements + 1)])

    def node_frame(self, H, member, node):
        """Position (3,) and frame (3, 3, columns w_x w_y w_z) of a node from a numeric ``H``."""
        H = np.asarray(H, float).ravel()
        k = self.node_index(member, node)
        return H[12 * k:12 * k + 3], H[12 * k + 3:12 * k + 12].reshape(3, 3, order="F")
