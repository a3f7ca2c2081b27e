"""aerotrim: flight dynamics and aeroservoelasticity of rigid and flexible aircraft.

Flat public namespace::

    import aerotrim as at
    ac = at.load("navion")
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=0.0))
    lin = at.linearize(ac, op)
    print(lin.modes)

Sub-packages by field concept: ``aircraft`` (rigid-body flight models), ``aero`` (unsteady
aerodynamics, strip theory, GAFs), ``structures`` (typical sections, beams, modal models),
``aeroelastic`` (flutter, divergence), ``rfa`` (rational function approximation), ``ase``
(aeroservoelastic state space), ``ocp`` (optimal-control manoeuvres), ``beam`` (geometrically
nonlinear strain-based beam). Heavy sub-packages load on first use.
"""

import importlib

from .errors import AerotrimError, InputError, SolveError, TrimError
from .model import Model, Signal
from .problems import list_problems, load
# eager: these functions share their module's name (aerotrim.trim.trim), so they must be bound
# after the sub-module import
from .conditions import Climb, Equilibrium, LevelFlight, PullUp, Turn
from .trim import TrimProblem, TrimResult, trim, trim_sweep
from .linearize import Linearization, linearize
from .simulate import SimulationResult, simulate, state_feedback

__version__ = "0.1.0"

# name -> module that defines it (loaded on first access)
_LAZY = {
    # flight mechanics (foundation)
    "atmosphere": "aerotrim.atmosphere",
    "isa": "aerotrim.atmosphere",
    "modes": "aerotrim.modes",
    "rigid_aircraft": "aerotrim.aircraft.rigid",
    # aeroelasticity
    "flutter": "aerotrim.aeroelastic",
    "divergence": "aerotrim.aeroelastic",
    "FlutterResult": "aerotrim.aeroelastic.result",
    "GAF": "aerotrim.aero.gaf",
    "ModalModel": "aerotrim.structures.modal",
    # geometrically nonlinear beam
    "FlexibleWing": "aerotrim.beam.flexible_wing",
    "nonlinear_flutter": "aerotrim.beam.aeroelastic",
    "static_aeroelastic": "aerotrim.beam.aeroelastic",
    # composition and simulation
    "connect": "aerotrim.compose",
    "rigid_body": "aerotrim.aircraft.rigid_body",
    # optimal control
    "Manoeuvre": "aerotrim.ocp",
    "Collocation": "aerotrim.ocp",
    "MultipleShooting": "aerotrim.ocp",
    "Sweep": "aerotrim.studies",          # design studies (grids of cases, resumable store)
    "rms": "aerotrim.lti.random", "covariance": "aerotrim.lti.random", "lti": "aerotrim.lti",  # random response
    "design": "aerotrim.design",          # aeroservoelastic design optimisation (seed 004)
}
_SUBPACKAGES = {"aircraft", "aero", "structures", "aeroelastic", "rfa", "ase", "ocp", "beam",
                "frames", "cli", "wind", "compose"}


def __getattr__(name):
    if name in _SUBPACKAGES:
        return importlib.import_module(f"aerotrim.{name}")
    if name in _LAZY:
        mod = importlib.import_module(_LAZY[name])
        return getattr(mod, name) if hasattr(mod, name) else mod
    raise AttributeError(f"module 'aerotrim' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | _SUBPACKAGES)


__all__ = ["Model", "Signal", "load", "list_problems", "AerotrimError", "InputError",
           "SolveError", "TrimError", "trim", "trim_sweep", "TrimProblem", "TrimResult", "Equilibrium",
           "LevelFlight", "Climb", "Turn", "PullUp", "linearize", "Linearization", "simulate",
           "SimulationResult", "state_feedback", *sorted(_LAZY)]
