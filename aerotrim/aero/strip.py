"""Strip theory: Theodorsen (or finite-state) section aerodynamics summed over spanwise strips.

Each strip ``i`` at span station ``y_i`` with width ``dy_i`` (m) is a Theodorsen section
(:mod:`aerotrim.aero.section`) whose section coordinates ``u_i = [h/b, alpha, beta]`` follow the
generalised coordinates ``x = [xi (modes), delta (control surfaces)]`` through ``u_i = T_i x``.
The generalised aerodynamic forces are then, with ``p = i k``, ``k = omega b / V``::

    Q(ik) = -p^2 M_a - p B_a - K_a + C(k) (E0 + p E1)
    M_a = 2 sum_i dy_i b^2 T_i^T M T_i            (B_a, K_a alike)
    E0  = 2 sum_i dy_i b^2 cla_i f_i T_i^T r s^T T_i,   E1 alike with d

(rows: the structural modes only), in the convention of :mod:`aerotrim.aero.gaf`
(``M xi'' + B xi' + K xi = q_dyn Q xi``, ``q_dyn = rho V^2 / 2``). ``cla_i`` is the lift slope
(Prandtl-Glauert corrected: ``cla / sqrt(1 - M^2)``) and ``f_i = 1 - exp(-tau s_i)`` an optional
tip-loss factor (seed 001), ``s_i`` the distance from the tip in chords.

The gust column (seed 004, Eq. 17) is the force per unit gust angle ``w_g / V`` of an UPWARD gust,
with Sears' function referred to the mid-chord line of the (straight) wing:
``Q_g = 2 sum_i dy_i b^2 cla_i f_i T_i^T r S(k)``.

Aerodynamic options (``aero``): ``"theodorsen"`` (exact C(k)), ``"peters"`` (the N-state
finite-state C_N(k)), ``"jones"`` (R.T. Jones' two-lag C(k)), ``"quasi-steady"`` (C = 1 with the
apparent-mass terms) and ``"steady"`` (C = 1, circulatory stiffness only: no rate or mass terms).

The section data and the corrections (Prandtl-Glauert, tip loss) are those of
:mod:`aerotrim.aero.sections`, shared with the nonlinear time-domain strips
(:mod:`aerotrim.aero.strip_nonlinear`). The GAFs are taken about an unloaded wing (zero steady lift),
where the two force-direction options of the nonlinear strips coincide to first order (lift along
the section normal). The nonlinear strips linearised about the undeformed wing give these GAFs
(``tests/test_strip_equivalence.py``: quasi-steady and Peters inflow to 1e-8).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .gaf import GAF
from .indicial import sears
from .peters import equivalent_theodorsen
from .section import section_coefficients
from .sections import prandtl_glauert_factor, tip_loss_factor
from .theodorsen import jones, theodorsen

__all__ = ["AERO_KINDS", "StripSet", "StripAero", "lift_deficiency", "prandtl_glauert",
           "tip_loss", "strip_aero", "gaf"]

AERO_KINDS = ("theodorsen", "peters", "jones", "quasi-steady", "steady")


def prandtl_glauert(lift_slope, mach):
    """Compressible lift slope ``cla / sqrt(1 - M^2)`` (1/rad), for 0 <= M < 1
    (:func:`aerotrim.aero.sections.prandtl_glauert_factor`, shared with the nonlinear strips)."""
    if not 0.0 <= mach < 1.0:
        raise InputError("mach", mach, "a subsonic Mach number 0 <= M < 1")
    return lift_slope * float(prandtl_glauert_factor(mach * mach))


def tip_loss(y, semi_span, chord, tau):
    """Spanwise lift-correction factor ``f = 1 - exp(-tau s)``, ``s = (semi_span - y) / chord``
    (:func:`aerotrim.aero.sections.tip_loss_factor` with the chord as reference length, shared
    with the nonlinear strips). ``tau = None`` or ``0`` returns ones (no tip loss).
    """
    y = np.asarray(y, float)
    if not tau:
        return np.ones_like(y)
    return tip_loss_factor(semi_span - y, chord, tau)


def lift_deficiency(k, aero="theodorsen", n_inflow=6):
    """The lift-deficiency function of an aerodynamic option at reduced frequencies ``k``."""
    k = np.atleast_1d(np.asarray(k, float))
    if aero == "theodorsen":
        return theodorsen(k)
    if aero == "peters":
        return equivalent_theodorsen(k, n_inflow)
    if aero == "jones":
        return jones(k)
    if aero in ("quasi-steady", "steady"):
        return np.ones(k.shape, complex)
    raise InputError("aero", aero, f"one of {AERO_KINDS}")


@dataclass
class StripSet:
    """Spanwise strips of a lifting surface and how they follow the generalised coordinates.

    Parameters
    ----------
    y, dy : ndarray (n_s,)
        Strip stations and widths (m); for a typical section one strip of unit width.
    semichord : float
        Semichord b (m), the same for every strip (it defines k).
    a : ndarray (n_s,)
        Elastic axis aft of mid-chord (semichords).
    T : ndarray (n_s, 3, n_cols)
        ``[h/b, alpha, beta]`` of each strip per unit generalised coordinate; the first
        ``n_modes`` columns are structural modes, the rest control surfaces (rad).
    n_modes : int
        Number of structural coordinates.
    lift_slope : ndarray (n_s,)
        Section lift slope (1/rad), compressibility already applied.
    factor : ndarray (n_s,)
        Tip-loss (or other) factor on the circulatory lift.
    hinge : ndarray (n_s,)
        Flap hinge aft of mid-chord (semichords); 1 where a strip has no flap.
    col_names : list of str
        Names of the generalised coordinates.
    """

    y: np.ndarray
    dy: np.ndarray
    semichord: float
    a: np.ndarray
    T: np.ndarray
    n_modes: int
    lift_slope: np.ndarray
    factor: np.ndarray
    hinge: np.ndarray
    col_names: list = field(default_factory=list)

    @property
    def n_cols(self):
        return self.T.shape[2]


@dataclass
class StripAero:
    """Lumped strip-theory matrices (see the module docstring); rows are the structural modes.

    ``M, B, K, E0, E1`` are (n_modes, n_cols); ``G`` (n_modes,) is the gust distribution before
    Sears' function. ``steady`` drops the mass, rate and E1 terms.
    """

    M: np.ndarray
    B: np.ndarray
    K: np.ndarray
    E0: np.ndarray
    E1: np.ndarray
    G: np.ndarray
    semichord: float
    n_modes: int
    col_names: list

    def structural(self):
        """The matrices restricted to the structural columns, ``(M, B, K, E0, E1)``."""
        n = self.n_modes
        return self.M[:, :n], self.B[:, :n], self.K[:, :n], self.E0[:, :n], self.E1[:, :n]

    def Q(self, k, aero="theodorsen", n_inflow=6, columns=None):
        """GAF matrices ``Q(ik)`` (n_k, n_modes, n_cols) for an aerodynamic option."""
        k = np.atleast_1d(np.asarray(k, float))
        C = lift_deficiency(k, aero, n_inflow)
        p = (1j * k)[:, None, None]
        cols = slice(None) if columns is None else columns
        M, B, K, E0, E1 = (X[:, cols] for X in (self.M, self.B, self.K, self.E0, self.E1))
        if aero == "steady":
            return np.broadcast_to(-K + E0, (k.size,) + K.shape).astype(complex)
        return -p ** 2 * M - p * B - K + C[:, None, None] * (E0 + p * E1)

    def gust(self, k, aero="theodorsen", n_inflow=6):
        """Gust column (n_k, n_modes) per unit upward gust angle ``w_g / V``."""
        k = np.atleast_1d(np.asarray(k, float))
        if aero in ("steady", "quasi-steady"):
            S = np.ones(k.shape, complex)
        else:
            S = sears(k, lift_deficiency(k, aero, n_inflow))
        return S[:, None] * self.G[None, :]


def strip_aero(strips: StripSet) -> StripAero:
    """Lump the strip sections into the matrices of :class:`StripAero`."""
    n_c, n = strips.n_cols, strips.n_modes
    M = np.zeros((n, n_c)); B = np.zeros((n, n_c)); K = np.zeros((n, n_c))
    E0 = np.zeros((n, n_c)); E1 = np.zeros((n, n_c)); G = np.zeros(n)
    b2 = strips.semichord ** 2
    cache = {}
    for i in range(strips.y.size):
        key = (float(strips.a[i]), float(strips.hinge[i]))
        if key not in cache:
            cache[key] = section_coefficients(*key)
        sc = cache[key]
        T = strips.T[i]
        Ts = T[:, :n]
        w = 2.0 * strips.dy[i] * b2
        wc = w * strips.lift_slope[i] * strips.factor[i]
        M += w * Ts.T @ sc.M @ T
        B += w * Ts.T @ sc.B @ T
        K += w * Ts.T @ sc.K @ T
        rT = Ts.T @ sc.r
        E0 += wc * np.outer(rT, sc.s @ T)
        E1 += wc * np.outer(rT, sc.d @ T)
        G += wc * rT
    return StripAero(M, B, K, E0, E1, G, strips.semichord, n, list(strips.col_names))


def gaf(wing, k, control=False, gust=False, aero="theodorsen", n_inflow=6):
    """Strip-theory generalised aerodynamic forces of a wing or section model.

    Parameters
    ----------
    wing : ClampedWing or TypicalSection
        Any object with ``strips`` (:class:`StripSet`) and ``semichord``.
    k : array_like
        Reduced frequencies ``omega b / V`` (ascending, >= 0).
    control : bool
        Append the control-surface columns (rad); InputError if the model has none.
    gust : bool
        Append the gust column (per unit upward gust angle ``w_g / V``, Sears' function).
    aero : str
        One of :data:`AERO_KINDS`.
    n_inflow : int
        Inflow states for ``aero="peters"``.

    Returns
    -------
    GAF
        Rows: structural modes; columns: modes, then controls, then gust.
    """
    k = np.atleast_1d(np.asarray(k, float))
    sa = wing.aero_matrices if hasattr(wing, "aero_matrices") else strip_aero(wing.strips)
    n = sa.n_modes
    if control and len(sa.col_names) == n:
        from ..errors import InputError
        raise InputError("control", True, "a wing or section with a control surface (this one has none)")
    cols = list(range(n)) + (list(range(n, len(sa.col_names))) if control else [])
    Q = sa.Q(k, aero, n_inflow, columns=cols)
    names = [sa.col_names[c] for c in cols]
    parts = {"structural": list(range(n))}
    if len(cols) > n:
        parts["control"] = list(range(n, len(cols)))
    if gust:
        Q = np.concatenate([Q, sa.gust(k, aero, n_inflow)[:, :, None]], axis=2)
        parts["gust"] = [len(cols)]
        names.append("gust")
    return GAF(k, Q, sa.semichord, getattr(wing, "mach", 0.0), parts,
               list(sa.col_names[:n]), names)
