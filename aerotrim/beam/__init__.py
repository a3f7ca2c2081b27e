"""Geometrically nonlinear strain-based beams and the aeroelasticity of very flexible wings.

Seed 001 (Su & Cesnik, UM/NAST): constant-strain elements with four strains each (extension,
twist, flatwise and chordwise curvature), exact kinematics from the strains, equations of motion
from virtual work with CasADi Jacobians, strip aerodynamics with Peters finite-state inflow on the
deformed geometry.

Main entry points::

    import aerotrim as at
    wing = at.load("patil_hale_wing_nonlinear")          # FlexibleWing (an aerotrim.Model)
    eq = wing.equilibrium(speed=25.0, root_angle=0.02)    # static aeroelastic equilibrium
    print(eq, wing.modes(eq))                             # modes of the deformed wing
    res = at.beam.nonlinear_flutter(wing, root_angle=0.02, speeds=(15, 40, 26))
    sim = at.beam.simulate(wing, 2.0, 0.01, eq.x, p=eq.p)  # implicit mid-point time history
    lin = at.linearize(wing, eq)                          # the generic Model linearisation

The strip aerodynamics are one concept with the linear strip GAFs: section data and corrections in
:mod:`aerotrim.aero.sections` (``Aerofoil`` is re-exported here), the strips in
:mod:`aerotrim.aero.strip_nonlinear`, their coupling to the beam in :mod:`aerotrim.aeroelastic.strips`;
``wing.equilibrium(...)`` is ``aerotrim.trim(wing, aerotrim.Equilibrium(), ...)`` with the beam's
Newton, ``beam.simulate`` is ``aerotrim.simulate(..., method="midpoint")``.

Structures alone: ``BeamStructure([Member(...)], [LumpedMass(...)])``, ``solve_static`` (dead or
follower ``PointLoad`` s, gravity), ``structural_modes``.
"""

from .members import Aerofoil, DistributedLoad, LumpedMass, Member, PointLoad, Section
from .statics import StaticSolution, solve_static
from .structure import BeamStructure

__all__ = ["Section", "Aerofoil", "Member", "LumpedMass", "PointLoad", "DistributedLoad",
           "BeamStructure",
           "StaticSolution", "solve_static"]


def __getattr__(name):
    import importlib
    lazy = {"FlexibleWing": "flexible_wing", "Equilibrium": "flexible_wing",
            "nonlinear_flutter": "aeroelastic", "static_aeroelastic": "aeroelastic",
            "divergence_speed": "aeroelastic", "structural_modes": "linear", "Modes": "linear",
            "simulate": "dynamics", "Simulation": "dynamics"}
    if name in lazy:
        return getattr(importlib.import_module(f"aerotrim.beam.{lazy[name]}"), name)
    raise AttributeError(f"module 'aerotrim.beam' has no attribute {name!r}")
