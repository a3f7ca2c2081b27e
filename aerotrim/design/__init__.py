"""Integrated aeroservoelastic design optimisation with exact sensitivities (seed 004, Karpel).

* :mod:`.model`: the fixed-basis design database (modes of a baseline clamped beam-FE wing, optional
  static modes, strip GAFs with flap and gust columns, minimum-state fit) and the generalised matrices
  of Eqs. 3-4 as exact CasADi expressions of the spanwise gauges.
* :mod:`.constraints`: design responses with exact gradients (KS flutter damping, flutter speed,
  divergence, Dryden gust RMS of the root bending moment by the adjoint Lyapunov equation, mass).
* :mod:`.margins`: gain and phase margins of the flap loop with exact gradients.
* :mod:`.nlp`: Ipopt through CasADi callbacks carrying those gradients; KKT residuals.
* :mod:`.study`: ``kind = "design"`` specs, the optimisation driver with database updates and move
  limits, and the independent verification of a final design.

Example::

    from aerotrim.design import read_spec, run
    result = run(read_spec("designs/goland_min_mass"), report=print)
"""

from .constraints import ASEDesign, ks
from .model import DesignModel, basis_gaf, zone_matrices
from .nlp import Response, kkt, solve
from .study import SPEC_SCHEMA, build, read_spec, run, verify

__all__ = ["DesignModel", "ASEDesign", "Response", "basis_gaf", "zone_matrices", "ks", "solve", "kkt",
           "SPEC_SCHEMA", "read_spec", "build", "run", "verify"]
