"""The fixed-basis aeroservoelastic design model (seed 004, Karpel, Eqs. 1-4 and 20-26).

A modal database is built ONCE from a baseline clamped beam-FE wing
(:class:`aerotrim.structures.clamped_wing.ClampedWing`): the ``n_modes`` lowest natural modes
``Phi`` (optionally augmented by static modes), the strip-theory GAFs of that basis with the flap and
gust columns, and their minimum-state fit (:func:`aerotrim.rfa.minimum_state`). Design changes then
enter the generalised matrices in the FIXED basis (Eqs. 3-4)::

    M(z) = Phi^T M_fe(z) Phi = M0 + sum_i (t_i - t_ref_i) dM_i,  K(z) = K0 + sum_i (t_i - t_ref_i) dK_i

which is exact here, because the FE matrices are linear in the gauges (below). The aerodynamic
matrices do not depend on the structure in a fixed basis, so the fit is never redone.

Gauge model (a thin-walled box beam, stated): the wing is split into ``n_zones`` spanwise zones of
whole elements. In zone ``i`` the box wall thickness is ``t_i`` times its baseline value (``t_i``,
dimensionless, the design variable). Thin-walled box: ``EI`` and ``GJ`` (Bredt) are proportional to
the wall thickness, so are the box mass per length and the box inertia about the elastic axis; the box
is centred on the elastic axis (no static unbalance). Hence, per unit length in zone ``i``::

    EI_i = EI0 t_i,  GJ_i = GJ0 t_i,
    m_i  = m0 (1 - f_m) + m0 f_m t_i,          (kg/m; f_m = structural_mass_fraction)
    I_i  = I0 (1 - f_I) + I0 f_I t_i,          (kg m about the EA; f_I = structural_inertia_fraction)
    S_i  = m0 d0                               (kg, static unbalance of the non-structural mass).

The structural mass (the objective) is ``sum_i m0 f_m L_i t_i`` (kg) for the zone lengths ``L_i`` (m).
Control-law gains (e.g. a rate feedback into the flap command) are further design variables, entering
the ASE state space through the gain closure ``u = v + G_c y`` (Eq. 25).

Everything downstream is a CasADi expression of the design vector ``z = [t_1..t_n, gains]``, so
derivatives are exact (see :mod:`aerotrim.design.constraints`).
"""

from __future__ import annotations

import dataclasses
from functools import cached_property

import casadi as ca
import numpy as np
from scipy.linalg import eigh

from ..aero.gaf import GAF
from ..aero.strip import strip_aero
from ..errors import InputError
from ..structures.beam_fe import add_point_masses, assemble
from ..structures.modal import ModalModel

__all__ = ["DesignModel", "ZoneMatrices", "zone_matrices", "basis_gaf", "DEFAULT_K"]

#: tabulated reduced frequencies of the database GAFs (k = omega b / V)
DEFAULT_K = np.concatenate([[0.0, 0.01, 0.02, 0.05], np.linspace(0.1, 2.0, 20)])


@dataclasses.dataclass
class ZoneMatrices:
    """Free-DOF FE matrices of the gauge model, split by zone (root clamped).

    ``M_fe(t) = M_fixed + sum_i t_i Mz[i]``, ``K_fe(t) = sum_i t_i Kz[i]`` (kg, N/m in the FE DOF units).
    ``lengths`` (m) and ``mass_per_gauge`` (kg per unit t_i: ``m0 f_m L_i``).
    """

    M_fixed: np.ndarray
    Mz: list
    Kz: list
    zones: list
    lengths: np.ndarray
    mass_per_gauge: np.ndarray
    free: np.ndarray

    def M(self, t):
        """FE mass matrix (free DOFs) at gauges ``t``."""
        return self.M_fixed + sum(ti * Mi for ti, Mi in zip(t, self.Mz))

    def K(self, t):
        """FE stiffness matrix (free DOFs) at gauges ``t``."""
        return sum(ti * Ki for ti, Ki in zip(t, self.Kz))

    def mass(self, t):
        """Structural (box) mass (kg)."""
        return float(np.dot(self.mass_per_gauge, t))


def _zones(n_elements, n_zones):
    if not (isinstance(n_zones, (int, np.integer)) and 1 <= n_zones <= n_elements):
        raise InputError("zones", n_zones, f"an integer from 1 to n_elements = {n_elements}")
    edges = np.round(np.linspace(0, n_elements, n_zones + 1)).astype(int)
    return [list(range(edges[i], edges[i + 1])) for i in range(n_zones)]


def zone_matrices(wing, n_zones, mass_fraction=0.5, inertia_fraction=0.3):
    """The gauge model's FE matrices per zone (see the module docstring).

    Parameters
    ----------
    wing : ClampedWing
        Uniform baseline (its point masses are kept, in the fixed part).
    n_zones : int
        Spanwise zones (of whole elements, as equal as possible).
    mass_fraction, inertia_fraction : float
        Box share of the baseline mass per length and of the inertia per length about the EA
        (0 < f < 1).
    """
    for key, f in (("structural_mass_fraction", mass_fraction),
                   ("structural_inertia_fraction", inertia_fraction)):
        if not 0.0 < f < 1.0:
            raise InputError(key, f, "a fraction 0 < f < 1")
    mesh = wing.mesh
    zones = _zones(wing.n_elements, n_zones)
    nodes = mesh.nodes
    m0, I0, d0 = wing.mass_per_length, wing.inertia_per_length, wing.cg_offset
    S0 = m0 * d0
    EIc = wing.EI_chord

    def zone_of(y):
        e = min(int(np.searchsorted(nodes, y, side="right")) - 1, wing.n_elements - 1)
        return next(i for i, z in enumerate(zones) if e in z)

    def ind(i):
        return lambda y: 1.0 if zone_of(y) == i else 0.0
    # fixed part: non-structural mass and inertia, full static unbalance, point masses
    mf = m0 * (1 - mass_fraction)
    If = I0 * (1 - inertia_fraction)
    M_fixed, _ = assemble(mesh, mf, If, S0 / mf, 1.0, 1.0, None if EIc is None else 1.0)
    add_point_masses(M_fixed, mesh, wing.point_masses)
    free = np.arange(mesh.dofs_per_node, mesh.n_dof)
    ix = np.ix_(free, free)
    Mz, Kz, lengths = [], [], []
    for i, z in enumerate(zones):
        fi = ind(i)
        Mi, Ki = assemble(mesh, lambda y, fi=fi: m0 * mass_fraction * fi(y),
                          lambda y, fi=fi: I0 * inertia_fraction * fi(y), 0.0,
                          lambda y, fi=fi: wing.EI * fi(y), lambda y, fi=fi: wing.GJ * fi(y),
                          None if EIc is None else (lambda y, fi=fi: EIc * fi(y)))
        Mz.append(Mi[ix])
        Kz.append(Ki[ix])
        lengths.append(nodes[z[-1] + 1] - nodes[z[0]])
    lengths = np.array(lengths)
    return ZoneMatrices(M_fixed[ix], Mz, Kz, zones, lengths, m0 * mass_fraction * lengths, free)


def basis_strips(wing, phi_free, names):
    """Strips of ``wing`` following an arbitrary basis ``phi_free`` (free DOFs x n) plus its flap
    (the same construction as :attr:`ClampedWing.strips`, for any basis)."""
    phi = np.zeros((wing.mesh.n_dof, phi_free.shape[1]))
    phi[wing.mesh.dofs_per_node:] = phi_free
    return wing.strips_for(phi, names)


def basis_gaf(wing, phi_free, names, k=DEFAULT_K, control=True, gust=True):
    """Strip-theory GAF (Theodorsen, Sears) of the basis ``phi_free``; columns: basis, flap, gust."""
    sa = strip_aero(basis_strips(wing, phi_free, names))
    n = sa.n_modes
    k = np.asarray(k, float)
    cols = list(range(n)) + (list(range(n, len(sa.col_names))) if control else [])
    Q = sa.Q(k, columns=cols)
    parts = {"structural": list(range(n))}
    colnames = [sa.col_names[c] for c in cols]
    if len(cols) > n:
        parts["control"] = list(range(n, len(cols)))
    if gust:
        Q = np.concatenate([Q, sa.gust(k)[:, :, None]], axis=2)
        parts["gust"] = [len(cols)]
        colnames.append("gust")
    return GAF(k, Q, sa.semichord, wing.mach, parts, list(names), colnames)


class DesignModel:
    """The fixed-basis design database and its CasADi generalised matrices.

    Parameters
    ----------
    wing : ClampedWing
        Baseline wing (a flap is needed for control gains).
    n_zones : int
        Spanwise gauge zones (design variables ``t_1..t_n``, dimensionless, baseline 1).
    n_modes : int
        Natural modes of the baseline kept in the basis (seed 004: 20-40 low modes).
    n_static : int
        Static modes added to the basis (0: none): the deflections ``K0^-1 dK_i phi_j`` and
        ``K0^-1 dM_i phi_j omega_j^2`` of the design changes acting on the lowest ``static_from``
        modes, M-orthogonalised against the basis, the ``n_static`` strongest kept (SVD).
    mass_fraction, inertia_fraction : float
        Box shares of mass and inertia per length (module docstring).
    k : array
        Reduced frequencies of the database GAFs.
    lags : int
        Minimum-state lag states.
    fit_speed : float
        Speed (m/s) of Karpel's physical weights of the fit.
    static_from : int
        Number of low modes used to build the static modes.
    reference : array, optional
        Gauges (dimensionless) at which the basis is computed (default all 1, the baseline): a
        database update (seed 004) rebuilds the model at the current design.
    """

    def __init__(self, wing, n_zones=10, n_modes=20, n_static=0, mass_fraction=0.5,
                 inertia_fraction=0.3, k=DEFAULT_K, lags=6, fit_speed=None, static_from=4,
                 reference=None):
        if not isinstance(n_modes, (int, np.integer)) or not 2 <= n_modes <= wing.n_dof:
            raise InputError("n_modes", n_modes, f"an integer from 2 to {wing.n_dof}")
        if not isinstance(n_static, (int, np.integer)) or n_static < 0:
            raise InputError("static_modes", n_static, "a non-negative integer")
        self.wing = wing
        self.zm = zone_matrices(wing, n_zones, mass_fraction, inertia_fraction)
        self.n_zones = len(self.zm.zones)
        self.n_modes_natural, self.n_static = int(n_modes), int(n_static)
        self.k = np.asarray(k, float)
        self.lags = int(lags)
        self.density = wing.density
        self.fit_speed = fit_speed
        self.static_from = static_from
        self.t_ref = (np.ones(self.n_zones) if reference is None
                      else np.asarray(reference, float).ravel().copy())
        if self.t_ref.size != self.n_zones or not np.all(self.t_ref > 0):
            raise InputError("reference gauges", self.t_ref.tolist(), f"{self.n_zones} positive values")
        self.phi, self.names = self._basis()
        M0, K0 = self.zm.M(self.t_ref), self.zm.K(self.t_ref)
        P = self.phi
        self.M0, self.K0 = P.T @ M0 @ P, P.T @ K0 @ P
        self.dM = [P.T @ Mi @ P for Mi in self.zm.Mz]       # Eqs. 3-4: per unit gauge change
        self.dK = [P.T @ Ki @ P for Ki in self.zm.Kz]
        self.modal = ModalModel(self.M0, np.zeros_like(self.M0), self.K0, self.names,
                                self._shapes(P), wing.mesh.nodes.copy())

    # ------------------------------------------------------------------ basis
    def _basis(self):
        t1 = self.t_ref
        M, K = self.zm.M(t1), self.zm.K(t1)
        w2, phi = eigh(K, M)
        n = self.n_modes_natural
        P = phi[:, :n]
        names = [f"mode{i + 1}" for i in range(n)]
        if self.n_static:
            cols = []
            for j in range(min(self.static_from, n)):
                for Ki, Mi in zip(self.zm.Kz, self.zm.Mz):
                    cols.append(np.linalg.solve(K, Ki @ P[:, j]))
                    cols.append(np.linalg.solve(K, Mi @ P[:, j]) * w2[j])
            S = np.array(cols).T
            S = S - P @ (P.T @ M @ S)                      # M-orthogonal to the natural modes
            L = np.linalg.cholesky(M)
            U, sv, _ = np.linalg.svd(L.T @ S, full_matrices=False)
            keep = min(self.n_static, int(np.sum(sv > 1e-10 * sv[0])))
            Sm = np.linalg.solve(L.T, U[:, :keep])          # M-orthonormal static directions
            B = np.hstack([P, Sm])
            # Ritz step: M-orthonormal, K-diagonal combinations of modes + static modes
            lam, Y = eigh(B.T @ K @ B, B.T @ M @ B)
            P = B @ Y
            names = [f"ritz{i + 1}" for i in range(P.shape[1])]
        return P, names

    def _shapes(self, P):
        d = self.wing.mesh.dofs_per_node
        full = np.zeros((self.wing.mesh.n_dof, P.shape[1]))
        full[d:] = P
        s = {"w": full[0::d], "w_slope": full[1::d], "theta": full[2::d]}
        return s

    @property
    def n_basis(self):
        return self.phi.shape[1]

    # ------------------------------------------------------------------ aerodynamics
    @cached_property
    def gaf(self):
        """Strip GAF of the fixed basis, with the flap (if any) and the gust column."""
        return basis_gaf(self.wing, self.phi, self.names, self.k, control=self.wing.flap is not None)

    @cached_property
    def fit(self):
        """Minimum-state fit of :attr:`gaf` (physical weights at ``fit_speed``)."""
        from ..rfa import minimum_state
        speed = self.fit_speed or 120.0
        return minimum_state(self.gaf, lags=self.lags, weighting="physical", structure=self.modal,
                             speed=speed, density=self.density)

    # ------------------------------------------------------------------ design matrices
    def generalised(self, t):
        """``(M, K)`` in the fixed basis at gauges ``t`` (numbers or CasADi), Eqs. 3-4."""
        r = self.t_ref
        if isinstance(t, (ca.MX, ca.SX)):
            M = ca.DM(self.M0) + sum((t[i] - r[i]) * ca.DM(self.dM[i]) for i in range(self.n_zones))
            K = ca.DM(self.K0) + sum((t[i] - r[i]) * ca.DM(self.dK[i]) for i in range(self.n_zones))
            return M, K
        t = np.asarray(t, float)
        return (self.M0 + sum((ti - ri) * Mi for ti, ri, Mi in zip(t, r, self.dM)),
                self.K0 + sum((ti - ri) * Ki for ti, ri, Ki in zip(t, r, self.dK)))

    def mass(self, t):
        """Structural mass (kg): ``sum_i m0 f_m L_i t_i`` (numbers or CasADi)."""
        if isinstance(t, (ca.MX, ca.SX)):
            return ca.dot(ca.DM(self.zm.mass_per_gauge), t)
        return self.zm.mass(t)

    def design_dict(self):
        """:class:`aerotrim.ase.ASEModel` ``design=`` entries ``p_i = t_i - t_ref_i`` (Eqs. 3-4)."""
        return {f"t{i + 1}": {"mass": self.dM[i], "stiffness": self.dK[i], "value": 0.0}
                for i in range(self.n_zones)}

    def root_bending_row(self, t):
        """Root bending moment per unit modal amplitude (N m), ``K_rf(t) Phi``: the FE reaction
        moment at the clamped root from the stiffness of the root zone (numbers or CasADi)."""
        rows = []
        # reaction moment at the root slope DOF (index 1 of the full mesh); free DOFs follow
        for Ki in self._root_K_rows:
            rows.append(Ki @ self.phi)
        if isinstance(t, (ca.MX, ca.SX)):
            return sum(t[i] * ca.DM(rows[i][None, :]) for i in range(self.n_zones))
        return sum(ti * r for ti, r in zip(t, rows))

    @cached_property
    def _root_K_rows(self):
        wing = self.wing
        out = []
        for i in range(self.n_zones):
            z = self.zm.zones[i]
            sel = lambda y, z=z: 1.0 if (wing.mesh.nodes[z[0]] <= y <= wing.mesh.nodes[z[-1] + 1]) else 0.0
            _, K = assemble(wing.mesh, 0.0, 0.0, 0.0, lambda y, s=sel: wing.EI * s(y),
                            lambda y, s=sel: wing.GJ * s(y))
            out.append(K[1, self.zm.free])
        return out

    # ------------------------------------------------------------------ root bending (force summation)
    @cached_property
    def root_rotation(self):
        """Rigid rotation about the root chord line on the free DOFs: ``w = y``, ``w' = 1`` (the
        virtual displacement whose work is the moment about the root of the vertical forces)."""
        mesh = self.wing.mesh
        d = mesh.dofs_per_node
        r = np.zeros(mesh.n_dof)
        r[0::d] = mesh.nodes
        r[1::d] = 1.0
        return r[self.zm.free]

    @cached_property
    def load_gaf(self):
        """One-row GAF of the root bending moment: aerodynamic moment about the root (N m per unit
        dynamic pressure and unit basis amplitude / flap angle / gust angle), same columns as
        :attr:`gaf` (seed 004, Eq. 40)."""
        r = self.root_rotation[:, None]
        n = self.n_basis
        ext = basis_gaf(self.wing, np.hstack([self.phi, r]), list(self.names) + ["root_rotation"],
                        self.k, control=self.wing.flap is not None, gust=True)
        cols = [c for c in range(ext.Q.shape[2]) if c != n]
        g = self.gaf
        return GAF(self.k, ext.Q[:, n:n + 1, cols], g.semichord, g.mach, dict(g.partitions),
                   ["root_bending"], list(g.col_names))

    @cached_property
    def load_fit(self):
        """Rational fit of :attr:`load_gaf` sharing the model fit's lag roots and ``E``."""
        return self.fit.loads_fit(self.load_gaf)

    def load_mass_rows(self):
        """``(m_fixed, [m_i])``: root bending inertia row ``r^T M_fe(t) Phi = m_fixed + sum t_i m_i``
        (N m per unit modal acceleration)."""
        r = self.root_rotation
        return r @ self.zm.M_fixed @ self.phi, [r @ Mi @ self.phi for Mi in self.zm.Mz]

    # ------------------------------------------------------------------ rebuild
    def rebuild(self, t, n_modes=None):
        """A full independent model at gauges ``t``: new modes of the FE model (``n_modes``, default
        the basis size), their strip GAF; returns ``(ModalModel, GAF, phi)``."""
        t = np.asarray(t, float)
        M, K = self.zm.M(t), self.zm.K(t)
        w2, phi = eigh(K, M)
        n = n_modes or self.n_basis
        P = phi[:, :n]
        names = [f"mode{i + 1}" for i in range(n)]
        modal = ModalModel(np.eye(n), np.zeros((n, n)), np.diag(w2[:n]), names, self._shapes(P),
                           self.wing.mesh.nodes.copy())
        return modal, basis_gaf(self.wing, P, names, self.k, control=False, gust=False), P

    def fixed_basis_pk(self, t, speeds, density=None):
        """p-k flutter of the fixed-basis model at gauges ``t`` (tabulated strip GAF of the basis)."""
        from ..aeroelastic.pk import pk_flutter
        M, K = self.generalised(t)
        modal = ModalModel(M, np.zeros_like(M), K, self.names)
        g = basis_gaf(self.wing, self.phi, self.names, self.k, control=False, gust=False)
        return pk_flutter(modal, g, density or self.density, speeds)

    def rebuilt_pk(self, t, speeds, density=None, n_modes=None):
        """p-k flutter of the full rebuild at gauges ``t`` (new modes, new GAF)."""
        from ..aeroelastic.pk import pk_flutter
        modal, g, _ = self.rebuild(t, n_modes)
        return pk_flutter(modal, g, density or self.density, speeds)
