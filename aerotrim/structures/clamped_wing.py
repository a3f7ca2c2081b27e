"""A straight wing clamped at the root: beam finite elements, natural modes and strip aerodynamics.

Geometry and sign conventions: span station ``y`` (m) from the root (0) to the tip (``semi_span``);
chordwise positions as fractions of the chord from the leading edge; bending deflection ``w``
positive DOWN (+z body axis), twist ``theta`` nose up, chordwise bending ``v`` positive aft (see
:mod:`aerotrim.structures.beam_fe`). The modal model keeps the ``n_modes`` lowest modes, mass
normalised (generalised mass = identity).

Problem file (``kind = "clamped_wing"``), SI units::

    semi_span = 6.096            # m
    chord = 1.8288               # m
    elastic_axis = 0.33          # fraction of chord from the leading edge
    center_of_gravity = 0.43     # fraction of chord from the leading edge
    mass_per_length = 35.71      # kg/m
    inertia_per_length = 8.64    # kg m, about the elastic axis
    EI = 9.77e6                  # N m^2 (flapwise)
    GJ = 0.99e6                  # N m^2
    EI_chord = 4e6               # N m^2, optional chordwise bending
    density = 1.225              # kg/m^3
    lift_slope = 6.283           # 1/rad, default 2 pi
    mach = 0.0                   # Prandtl-Glauert, default 0
    tip_loss = 0.0               # tau of f = 1 - exp(-tau s), s from the tip in chords; 0 = off
    n_elements = 20
    n_modes = 6
    speeds = [50, 250, 201]      # default flutter sweep (m/s)
    [flap]                       # optional trailing-edge control surface
    start = 4.0                  # m
    end = 6.0                    # m
    hinge = 0.75                 # fraction of chord
    [[point_mass]]               # optional lumped masses (snapped to the nearest node)
    y = 6.096                    # m
    mass = 10.0                  # kg
    offset = 0.1                 # m, CG aft of the elastic axis
    inertia = 0.5                # kg m^2 about the elastic axis
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.linalg import eigh

from ..aero.strip import StripSet, prandtl_glauert, strip_aero, tip_loss
from ..errors import InputError
from ..problems import number
from ._speeds import speed_range
from .beam_fe import BeamMesh, add_point_masses, assemble
from .modal import ModalModel

__all__ = ["ClampedWing", "from_problem"]


@dataclass
class ClampedWing:
    """Straight, uniform cantilever wing (beam FE + strip theory).

    Parameters
    ----------
    semi_span, chord : float
        m.
    elastic_axis, center_of_gravity : float
        Fractions of the chord from the leading edge.
    mass_per_length, inertia_per_length : float
        kg/m and kg m (about the elastic axis).
    EI, GJ : float
        Flapwise bending and torsion stiffness (N m^2).
    EI_chord : float or None
        Chordwise bending stiffness (N m^2); None leaves chordwise bending out.
    density : float
        Air density (kg/m^3).
    lift_slope : float
        Section lift slope (1/rad).
    n_elements, n_modes : int
    mach, tip_loss_tau : float
    flap : (start, end, hinge) or None
        Trailing-edge flap span range (m) and hinge (fraction of chord).
    point_masses : list of (y, mass, offset, inertia)
    damping_ratio : float
        Modal structural damping ratio (default 0).
    name : str
    speeds : (start, stop, count) or None
        Default flutter sweep (m/s), ``speeds = [start, stop, count]`` in the problem file.
    """

    semi_span: float
    chord: float
    elastic_axis: float
    center_of_gravity: float
    mass_per_length: float
    inertia_per_length: float
    EI: float
    GJ: float
    EI_chord: float | None = None
    density: float = 1.225
    lift_slope: float = 2 * np.pi
    n_elements: int = 20
    n_modes: int = 6
    mach: float = 0.0
    tip_loss_tau: float = 0.0
    flap: tuple | None = None
    point_masses: list = field(default_factory=list)
    damping_ratio: float = 0.0
    name: str = "clamped_wing"
    speeds: tuple | None = None

    def __post_init__(self):
        for key in ("semi_span", "chord", "mass_per_length", "inertia_per_length", "EI", "GJ",
                    "density", "lift_slope"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and v > 0):
                raise InputError(key, v, "a positive number (SI units)")
        if self.EI_chord is not None and not self.EI_chord > 0:
            raise InputError("EI_chord", self.EI_chord, "a positive stiffness in N m^2")
        for key in ("elastic_axis", "center_of_gravity"):
            v = getattr(self, key)
            if not 0.0 < v < 1.0:
                raise InputError(key, v, "a fraction of the chord from the leading edge, 0 < x < 1")
        if self.inertia_per_length <= self.mass_per_length * self.cg_offset ** 2:
            raise InputError("inertia_per_length", self.inertia_per_length,
                             f"more than m d^2 = {self.mass_per_length * self.cg_offset ** 2:g} kg m "
                             "(inertia about the elastic axis includes the CG offset)")
        if int(self.n_elements) != self.n_elements or self.n_elements < 1:
            raise InputError("n_elements", self.n_elements, "a positive integer")
        if int(self.n_modes) != self.n_modes or not 1 <= self.n_modes <= self.n_dof:
            raise InputError("n_modes", self.n_modes, f"an integer from 1 to {self.n_dof}")
        if self.flap is not None:
            y0, y1, xh = self.flap
            if not (0 <= y0 < y1 <= self.semi_span) or not self.elastic_axis < xh < 1:
                raise InputError("flap (start, end, hinge)", self.flap,
                                 "0 <= start < end <= semi_span (m), elastic_axis < hinge < 1")
        self.n_elements, self.n_modes = int(self.n_elements), int(self.n_modes)

    # ------------------------------------------------------------------ geometry
    @property
    def semichord(self):
        """b = chord / 2 (m)."""
        return 0.5 * self.chord

    @property
    def span(self):
        """Semi-span (m) of the clamped wing."""
        return self.semi_span

    @property
    def a(self):
        """Elastic axis aft of mid-chord in semichords, ``2 x_EA - 1``."""
        return 2 * self.elastic_axis - 1

    @property
    def cg_offset(self):
        """Centre of gravity aft of the elastic axis (m)."""
        return (self.center_of_gravity - self.elastic_axis) * self.chord

    @cached_property
    def mesh(self):
        return BeamMesh(np.linspace(0.0, self.semi_span, self.n_elements + 1), self.EI_chord is not None)

    @property
    def n_dof(self):
        return (5 if self.EI_chord is not None else 3) * self.n_elements

    @property
    def control_names(self):
        return ["flap"] if self.flap is not None else []

    # ------------------------------------------------------------------ structure
    @cached_property
    def fe_matrices(self):
        """Free-DOF mass and stiffness matrices (root clamped) and the free DOF indices."""
        mesh = self.mesh
        M, K = assemble(mesh, self.mass_per_length, self.inertia_per_length, self.cg_offset,
                        self.EI, self.GJ, self.EI_chord)
        add_point_masses(M, mesh, self.point_masses)
        free = np.arange(mesh.dofs_per_node, mesh.n_dof)
        return M[np.ix_(free, free)], K[np.ix_(free, free)], free

    @cached_property
    def fe_modes(self):
        """All natural frequencies (rad/s) and mass-normalised mode vectors (free DOFs)."""
        M, K, _ = self.fe_matrices
        w2, phi = eigh(K, M)
        return np.sqrt(np.clip(w2, 0, None)), phi

    def natural_frequencies(self, n=None):
        """The lowest ``n`` (default ``n_modes``) natural frequencies (rad/s)."""
        return self.fe_modes[0][: (n or self.n_modes)]

    def _full(self, phi):
        M, _, free = self.fe_matrices
        out = np.zeros((self.mesh.n_dof, phi.shape[1]))
        out[free] = phi
        return out

    @cached_property
    def modal(self) -> ModalModel:
        """Truncated modal model: the ``n_modes`` lowest modes, mass normalised."""
        w, phi = self.fe_modes
        n = self.n_modes
        phi = self._full(phi[:, :n])
        d = self.mesh.dofs_per_node
        shapes = {"w": phi[0::d], "w_slope": phi[1::d], "theta": phi[2::d]}
        if self.mesh.chordwise:
            shapes["v"] = phi[3::d]
        names = self._mode_names(phi)
        zeta = self.damping_ratio
        return ModalModel(np.eye(n), np.diag(2 * zeta * w[:n]), np.diag(w[:n] ** 2), names, shapes,
                          self.mesh.nodes.copy())

    def _mode_names(self, phi):
        _, K, free = self.fe_matrices      # strain energy separates bending from torsion exactly
        d = self.mesh.dofs_per_node
        Kfull = np.zeros((self.mesh.n_dof,) * 2)
        Kfull[np.ix_(free, free)] = K
        counts, names = {}, []
        groups = {"bending": [0, 1], "torsion": [2], "chordwise": [3, 4]}
        for j in range(phi.shape[1]):
            energy = {}
            for g, offs in groups.items():
                idx = [i for i in range(self.mesh.n_dof) if i % d in offs]
                if idx:
                    v = phi[idx, j]
                    energy[g] = v @ Kfull[np.ix_(idx, idx)] @ v
            kind = max(energy, key=energy.get)
            counts[kind] = counts.get(kind, 0) + 1
            names.append(f"{kind}{counts[kind]}")
        return names

    # ------------------------------------------------------------------ aerodynamics
    @cached_property
    def strips(self) -> StripSet:
        """Strips at the Gauss points of the elements (4 per element), following the modes."""
        w, phi = self.fe_modes
        return self.strips_for(self._full(phi[:, : self.n_modes]), list(self.modal.mode_names))

    def strips_for(self, phi, names):
        """Strips following any basis ``phi`` (all DOFs x n, clamped root included) plus the flap,
        the columns named ``names`` + the controls (a design basis uses it as the modes do)."""
        n, b = phi.shape[1], self.semichord
        n_c = n + len(self.control_names)
        pts = self.mesh.points()
        ys, dys, T, hinge = [], [], np.zeros((len(pts), 3, n_c)), []
        c_flap = None if self.flap is None else 2 * self.flap[2] - 1
        for i, (e, xi, y, wt) in enumerate(pts):
            rw, rt, _ = self.mesh.interpolation(e, xi)
            T[i, 0, :n] = rw @ phi / b
            T[i, 1, :n] = rt @ phi
            on_flap = self.flap is not None and self.flap[0] <= y <= self.flap[1]
            if on_flap:
                T[i, 2, n] = 1.0
            hinge.append(c_flap if on_flap else 1.0)
            ys.append(y)
            dys.append(wt)
        ys = np.array(ys)
        cla = prandtl_glauert(self.lift_slope, self.mach)
        return StripSet(ys, np.array(dys), b, np.full(ys.size, self.a), T, n,
                        np.full(ys.size, cla), tip_loss(ys, self.semi_span, self.chord, self.tip_loss_tau),
                        np.array(hinge), list(names) + self.control_names)

    @cached_property
    def aero_matrices(self):
        """Lumped strip-theory matrices (:class:`aerotrim.aero.strip.StripAero`)."""
        return strip_aero(self.strips)

    @property
    def reference(self):
        return {}

    def __str__(self):
        w = self.natural_frequencies()
        lines = [f"Clamped wing {self.name!r}: semi-span {self.semi_span:g} m, chord {self.chord:g} m, "
                 f"{self.n_elements} elements, {self.n_modes} modes",
                 "  mode             rad/s        Hz"]
        for name, wi in zip(self.modal.mode_names, w):
            lines.append(f"  {name:<14s} {wi:9.3f} {wi / (2 * np.pi):9.3f}")
        return "\n".join(lines)


def from_problem(data):
    """Build a :class:`ClampedWing` from a ``kind = "clamped_wing"`` problem dict."""
    where = str(data.get("name", "clamped_wing"))
    kw = {}
    for key in ("semi_span", "chord", "mass_per_length", "inertia_per_length", "EI", "GJ"):
        v = number(data, key, where)
        if not v > 0:
            raise InputError(f"{where}.{key}", v, "a positive number (SI units)")
        kw[key] = v
    for key in ("elastic_axis", "center_of_gravity"):
        kw[key] = number(data, key, where)
    if "EI_chord" in data:
        kw["EI_chord"] = number(data, "EI_chord", where, positive=True)
    kw["density"] = number(data, "density", where, 1.225, positive=True)
    kw["lift_slope"] = number(data, "lift_slope", where, 2 * np.pi, positive=True)
    kw["mach"] = number(data, "mach", where, 0.0, nonnegative=True)
    kw["tip_loss_tau"] = number(data, "tip_loss", where, 0.0, nonnegative=True)
    kw["damping_ratio"] = number(data, "damping_ratio", where, 0.0, nonnegative=True)
    for key, default in (("n_elements", 20), ("n_modes", 6)):
        v = data.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise InputError(f"{where}.{key}", v, "a positive integer")
        kw[key] = v
    if "flap" in data:
        f = data["flap"]
        kw["flap"] = (number(f, "start", "flap"), number(f, "end", "flap"), number(f, "hinge", "flap"))
    pm = []
    for i, p in enumerate(data.get("point_mass", [])):
        w = f"point_mass[{i}]"
        pm.append((number(p, "y", w), number(p, "mass", w, positive=True),
                   number(p, "offset", w, 0.0), number(p, "inertia", w, 0.0, nonnegative=True)))
    kw["point_masses"] = pm
    kw["name"] = where
    kw["speeds"] = speed_range(data)
    return ClampedWing(**kw)
