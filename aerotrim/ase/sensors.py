"""Outputs of the ASE model: motion sensors and section loads (seed 004, Eqs. 24, 39, 40)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

__all__ = ["Sensor", "SectionLoad", "load_mass", "beam_load_mass"]

_KINDS = ("displacement", "velocity", "acceleration")


@dataclass(frozen=True)
class Sensor:
    """A structural motion output ``phi_sh . xi`` (or its first or second time derivative).

    Parameters
    ----------
    name : str
    row : array (n_modes,)
        Modal values at the sensor (m or rad per unit modal amplitude, sign of the mode shapes).
    kind : {"displacement", "velocity", "acceleration"}
    unit : str, optional
        Unit of the output (default ``m``, ``m/s`` or ``m/s^2`` by kind; ``rad`` for a rotation row).
    """

    name: str
    row: tuple
    kind: str = "displacement"
    unit: str | None = None

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise InputError(f"sensor {self.name} kind", self.kind, f"one of {_KINDS}")
        object.__setattr__(self, "row", tuple(np.asarray(self.row, float).ravel()))
        if self.unit is None:
            object.__setattr__(self, "unit", {"displacement": "m", "velocity": "m/s",
                                              "acceleration": "m/s^2"}[self.kind])

    @classmethod
    def at(cls, name, modal, y, x=0.0, kind="displacement"):
        """Sensor at span station ``y`` (m) and chordwise offset ``x`` (m) on a beam-like model.

        The row is ``w(y) + x theta(y)`` from the modal shapes ``modal.shapes["w"]`` and
        ``["theta"]`` interpolated linearly between ``modal.nodes`` (same signs as the shapes).
        """
        modal = getattr(modal, "modal", modal)
        if modal.nodes is None or "w" not in modal.shapes:
            raise InputError("modal shapes", sorted(modal.shapes), "'w' (and 'theta') on nodes")
        nodes = np.asarray(modal.nodes, float)
        if not nodes.min() <= y <= nodes.max():
            raise InputError(f"sensor {name} y", y, f"a station in [{nodes.min()}, {nodes.max()}] m")
        w = np.array([np.interp(y, nodes, c) for c in np.asarray(modal.shapes["w"]).T])
        row = w
        if x:
            th = np.array([np.interp(y, nodes, c) for c in np.asarray(modal.shapes["theta"]).T])
            row = w + x * th
        return cls(name, row, kind)


@dataclass(frozen=True)
class SectionLoad:
    """An integrated section load (shear force, bending or torsion moment) output.

    Parameters
    ----------
    name : str
    mass_row : array (n_modes,)
        ``M_Lh``: the load-mode generalised mass (``phi_aL^T M_aa phi_ah``, the inertia loads per
        unit modal acceleration).
    method : {"md", "sof"}
        Mode displacement, Eq. 39: ``L = M_Lh M_hh^-1 K_hh xi``; summation of forces, Eq. 40:
        ``L = q (aerodynamic load fit) - M_Lh xi''``.
    aero : RationalFit, optional
        For ``"sof"``: one-row rational fit of the integrated aerodynamic load ``Q_L`` sharing the
        model fit's ``R`` and ``E`` (:meth:`aerotrim.rfa.RationalFit.loads_fit`).
    unit : str, optional
        Unit of the load (``N`` for a shear force, ``N m`` for a moment; default ``"N or N m"``).
    """

    name: str
    mass_row: tuple
    method: str = "md"
    aero: object = field(default=None, compare=False)
    unit: str | None = None

    @classmethod
    def beam(cls, name, wing, y, load="bending", method="md", aero=None):
        """A section load of a straight beam wing at span station ``y`` (m), mass row by
        :func:`beam_load_mass`, unit ``N`` (shear) or ``N m`` (bending, torsion)."""
        return cls(name, beam_load_mass(wing, y, load), method, aero,
                   "N" if load == "shear" else "N m")

    def __post_init__(self):
        if self.method not in ("md", "sof"):
            raise InputError(f"load {self.name} method", self.method, "'md' or 'sof'")
        if self.method == "sof" and self.aero is None:
            raise InputError(f"load {self.name} aero", None, "a loads RationalFit for 'sof'")
        object.__setattr__(self, "mass_row", tuple(np.asarray(self.mass_row, float).ravel()))
        if self.unit is None:
            object.__setattr__(self, "unit", "N or N m")


def load_mass(mass, load_mode, shapes):
    """``M_Lh = phi_L^T M phi_h`` from a physical mass matrix, load mode and mode shapes."""
    return np.asarray(load_mode, float) @ np.asarray(mass, float) @ np.asarray(shapes, float)


def beam_load_mass(wing, y, load="bending"):
    """``M_Lh`` of a section load of a straight beam wing at span station ``y`` (m).

    From the distributed inertia outboard of ``y`` (mass per length ``m``, centre of gravity
    ``x_cg`` aft of the elastic axis, inertia ``I_ea`` per length; lumped masses not included) and the
    mode shapes ``w`` (positive down) and ``theta`` (nose up):

    * ``"shear"``: ``int_y^s m (w_h + x_cg theta_h) dy`` (N per unit modal acceleration, down),
    * ``"bending"``: ``int_y^s (eta - y) m (w_h + x_cg theta_h) d eta`` (N m),
    * ``"torsion"``: ``int_y^s (m x_cg w_h + I_ea theta_h) d eta`` (N m, nose up).
    """
    modal = wing.modal
    nodes = np.asarray(modal.nodes, float)
    if not nodes.min() <= y < nodes.max():
        raise InputError("load station y", y, f"in [{nodes.min()}, {nodes.max()}) m")
    if load not in ("shear", "bending", "torsion"):
        raise InputError("load", load, "'shear', 'bending' or 'torsion'")
    eta = np.unique(np.concatenate([[y], nodes[nodes > y]]))
    w = np.array([np.interp(eta, nodes, c) for c in np.asarray(modal.shapes["w"]).T]).T
    th = np.array([np.interp(eta, nodes, c) for c in np.asarray(modal.shapes["theta"]).T]).T
    m, xcg, i_ea = float(wing.mass_per_length), float(wing.cg_offset), float(wing.inertia_per_length)
    if load == "torsion":
        f = m * xcg * w + i_ea * th
    else:
        f = m * (w + xcg * th)
        if load == "bending":
            f = f * (eta - y)[:, None]
    return np.trapezoid(f, eta, axis=0)
