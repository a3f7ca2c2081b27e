"""Exact dense Jacobians of SX expressions, built cheaply for large strain counts.

For a few hundred unknowns the symbolic ``casadi.jacobian`` of a long kinematic chain creates a
graph of order (number of unknowns) x (expression size), which dominates the build time. Beyond
``threshold`` unknowns the Jacobian is instead evaluated column by column with one forward-mode
directional derivative (``jtimes``) mapped over the unit seeds: the same exact derivatives, a build
cost linear in the expression size, and an evaluation cost of one forward sweep per column.

Newton, the modes and the linearisation of the beam no longer use it: they take the residual, the
tangent stiffness, the generalised mass and the rows of ``dh/deps`` from the chain recursion of
:mod:`aerotrim.beam.tangent` (the same derivatives, 50-100x cheaper at 64 elements). It remains for
the CasADi Functions of :meth:`BeamStructure.functions` and :func:`static_residual_function`.
"""

from __future__ import annotations

import casadi as ca

__all__ = ["jacobian_function", "THRESHOLD"]

#: unknowns above which the mapped forward-mode Jacobian is used
THRESHOLD = 96


def jacobian_function(name, inputs, expr, wrt, threshold=THRESHOLD):
    """CasADi Function ``name(*inputs) -> d expr / d inputs[wrt]`` (dense, exact).

    Parameters
    ----------
    name : str
    inputs : list of SX symbols
    expr : SX expression of the inputs
    wrt : int
        Index in ``inputs`` of the variable to differentiate with respect to.
    threshold : int
        Up to this many unknowns the symbolic Jacobian is built; beyond, the mapped forward mode.
    """
    x = inputs[wrt]
    n = x.numel()
    if n <= threshold:
        return ca.Function(name, inputs, [ca.jacobian(expr, x)])
    seed = ca.SX.sym("seed", n)
    jv = ca.Function(name + "_jv", list(inputs) + [seed], [ca.jtimes(expr, x, seed)])
    mapped = jv.map(n, "serial")
    args = [ca.MX.sym(f"in{k}", s.size1(), s.size2()) for k, s in enumerate(inputs)]
    J = mapped(*args, ca.MX.eye(n))
    return ca.Function(name, args, [J])
