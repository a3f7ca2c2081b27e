"""Finite elements of a straight cantilever beam: Euler-Bernoulli bending and St-Venant torsion.

Node ``j`` at span station ``y_j`` carries ``[w, w', theta]`` and, with chordwise bending,
``[v, v']``: ``w`` the out-of-plane (flapwise) deflection of the elastic axis (m, positive DOWN,
i.e. +z body), ``w' = dw/dy``, ``theta`` the twist about the elastic axis (rad, nose up), ``v`` the
in-plane (chordwise) deflection (m, positive aft). ``w`` and ``v`` use Hermite cubics, ``theta``
linear interpolation. Per unit length the kinetic and strain energies are::

    T = 1/2 [ m (w_dot + d theta_dot)^2 + (I_EA - m d^2) theta_dot^2 + m v_dot^2 ]
    U = 1/2 [ EI w''^2 + GJ theta'^2 + EI_chord v''^2 ]

with ``d`` the centre of gravity aft of the elastic axis (m) and ``I_EA`` the mass moment of inertia
per unit length about the elastic axis (kg m); rotary inertia of bending is neglected. Element
integrals use 4-point Gauss-Legendre quadrature (exact for these polynomials).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["GAUSS", "hermite", "BeamMesh", "assemble"]

GAUSS = np.polynomial.legendre.leggauss(4)


def hermite(xi, le):
    """Hermite cubic shape functions at ``xi`` in [0, 1] on an element of length ``le`` (m).

    Returns ``(N, dN/dy, d2N/dy2)``, each (4,) for the nodal values ``[w1, w1', w2, w2']``.
    """
    N = np.array([1 - 3 * xi ** 2 + 2 * xi ** 3, le * (xi - 2 * xi ** 2 + xi ** 3),
                  3 * xi ** 2 - 2 * xi ** 3, le * (-xi ** 2 + xi ** 3)])
    dN = np.array([-6 * xi + 6 * xi ** 2, le * (1 - 4 * xi + 3 * xi ** 2),
                   6 * xi - 6 * xi ** 2, le * (-2 * xi + 3 * xi ** 2)]) / le
    d2N = np.array([-6 + 12 * xi, le * (-4 + 6 * xi), 6 - 12 * xi, le * (-2 + 6 * xi)]) / le ** 2
    return N, dN, d2N


@dataclass
class BeamMesh:
    """Node stations and DOF layout of a cantilever beam mesh (root node clamped).

    ``dofs_per_node`` is 3 (``w, w', theta``) or 5 (plus ``v, v'``).
    """

    nodes: np.ndarray
    chordwise: bool

    @property
    def dofs_per_node(self):
        return 5 if self.chordwise else 3

    @property
    def n_dof(self):
        return self.dofs_per_node * self.nodes.size

    def element_dofs(self, e):
        """Global indices of element ``e``: (w-block [w1,w1',w2,w2'], theta [t1,t2], v-block)."""
        d = self.dofs_per_node
        i, j = d * e, d * (e + 1)
        w = [i, i + 1, j, j + 1]
        t = [i + 2, j + 2]
        v = [i + 3, i + 4, j + 3, j + 4] if self.chordwise else []
        return w, t, v

    def points(self):
        """Quadrature points: ``(element, xi, y, weight_in_m)`` for every Gauss point."""
        out = []
        x, wq = GAUSS
        for e in range(self.nodes.size - 1):
            le = self.nodes[e + 1] - self.nodes[e]
            for xg, wg in zip(x, wq):
                xi = 0.5 * (xg + 1)
                out.append((e, xi, self.nodes[e] + xi * le, 0.5 * wg * le))
        return out

    def interpolation(self, e, xi):
        """Rows mapping global DOFs to ``(w, theta, v)`` at a point of element ``e``."""
        le = self.nodes[e + 1] - self.nodes[e]
        N, _, _ = hermite(xi, le)
        w_idx, t_idx, v_idx = self.element_dofs(e)
        rw = np.zeros(self.n_dof); rt = np.zeros(self.n_dof); rv = np.zeros(self.n_dof)
        rw[w_idx] = N
        rt[t_idx] = [1 - xi, xi]
        if v_idx:
            rv[v_idx] = N
        return rw, rt, rv


def assemble(mesh, m, I_ea, d, EI, GJ, EI_chord=None):
    """Global mass and stiffness matrices (all nodes, root not yet removed).

    Parameters
    ----------
    mesh : BeamMesh
    m, I_ea, d, EI, GJ, EI_chord : callables of y (m) or floats
        Mass per length (kg/m), inertia per length about the EA (kg m), CG aft of EA (m),
        bending and torsion stiffnesses (N m^2).
    """
    f = lambda p: p if callable(p) else (lambda y, p=p: p)
    m, I_ea, d, EI, GJ = f(m), f(I_ea), f(d), f(EI), f(GJ)
    EIc = f(EI_chord) if EI_chord is not None else None
    n = mesh.n_dof
    Mg, Kg = np.zeros((n, n)), np.zeros((n, n))
    for e, xi, y, wt in mesh.points():
        le = mesh.nodes[e + 1] - mesh.nodes[e]
        N, _, d2N = hermite(xi, le)
        w_idx, t_idx, v_idx = mesh.element_dofs(e)
        Nt = np.array([1 - xi, xi])
        dNt = np.array([-1.0, 1.0]) / le
        mm, ii, dd = m(y), I_ea(y), d(y)
        Mg[np.ix_(w_idx, w_idx)] += wt * mm * np.outer(N, N)
        Mg[np.ix_(w_idx, t_idx)] += wt * mm * dd * np.outer(N, Nt)
        Mg[np.ix_(t_idx, w_idx)] += wt * mm * dd * np.outer(Nt, N)
        Mg[np.ix_(t_idx, t_idx)] += wt * ii * np.outer(Nt, Nt)
        Kg[np.ix_(w_idx, w_idx)] += wt * EI(y) * np.outer(d2N, d2N)
        Kg[np.ix_(t_idx, t_idx)] += wt * GJ(y) * np.outer(dNt, dNt)
        if v_idx:
            Mg[np.ix_(v_idx, v_idx)] += wt * mm * np.outer(N, N)
            Kg[np.ix_(v_idx, v_idx)] += wt * EIc(y) * np.outer(d2N, d2N)
    return Mg, Kg


def add_point_masses(M, mesh, point_masses):
    """Add point masses to the global mass matrix ``M`` (in place) at their nearest nodes.

    ``point_masses``: ``(y, mass, offset, inertia)`` each, with ``y`` (m) the span station,
    ``mass`` (kg), ``offset`` (m) of the mass aft of the elastic axis (static unbalance
    ``mass * offset`` couples plunge and twist) and ``inertia`` (kg m^2) about the elastic axis;
    a chordwise mesh gets the mass in its in-plane DOF too."""
    d = mesh.dofs_per_node
    for y, mass, offset, inertia in point_masses:
        j = int(np.argmin(abs(mesh.nodes - y)))
        w, t = d * j, d * j + 2
        M[w, w] += mass
        M[w, t] += mass * offset
        M[t, w] += mass * offset
        M[t, t] += inertia
        if mesh.chordwise:
            M[d * j + 3, d * j + 3] += mass
    return M
