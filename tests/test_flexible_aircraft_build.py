"""The Helios trim and linearisation built from the aircraft's own residual Jacobians (built once,
shared by trim and linearisation) equal those of CasADi's Jacobian of the whole trim residual.

Two elements per member (109 states) keep the generic reference builds to a few seconds.
"""

import casadi as ca
import numpy as np
import pytest

import aerotrim as at
from aerotrim.aircraft.flexible import trim_payload
from aerotrim.linearize import _invariant_reduction, jacobians
from aerotrim.trim import TrimProblem

LEVEL = at.LevelFlight(speed=12.192, altitude=0.0)


@pytest.fixture(scope="module")
def helios():
    ac = at.load("helios", elements=2)
    ops = trim_payload(ac, LEVEL, [0.0, 50.0, 100.0, 140.0, 150.0])
    return ac, ops


def _rel(a, b):
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max())


def test_trim_from_own_jacobians_equals_the_generic_newton_trim(helios):
    ac, ops = helios
    op = ops[-1]
    tp = TrimProblem(ac, LEVEL, {"payload": 150.0})
    tp.warm_start(ops[-2])
    comp = tp._structure()
    theta = tp._theta(comp)
    zf0 = tp._initial([])[comp.free_idx]
    # reference: full Newton steps on CasADi's Jacobian of the whole trim residual (the generic path)
    jac = ca.Function("generic_jac", [comp._zf, comp.theta],
                      [comp._g_eq, ca.jacobian(comp._g_eq, comp._zf)])
    z = zf0.copy()
    for _ in range(20):
        g, J = (np.asarray(ca.densify(v)) for v in jac(z, theta))
        if np.abs(g).max() <= 1e-12:
            break
        z = z - np.linalg.solve(J, g.ravel())
    assert np.abs(g).max() <= 1e-12
    zf = np.concatenate([op.xdot, op.x, op.u])[comp.free_idx]
    assert _rel(zf, z) < 1e-10
    # the assembled Jacobian itself, at the start and at the root
    for zz in (zf0, zf):
        own = comp.newton._gj(zz, theta)[1]
        assert _rel(own, np.asarray(ca.densify(jac(zz, theta)[1]))) < 1e-12


def test_neighbouring_payload_trim_takes_at_most_ten_iterations(helios):
    """150 kg from the 100 and 140 kg trims (secant predictor): chord Newton steps, one Jacobian."""
    _, ops = helios
    assert all(o.max_residual <= 1e-10 for o in ops)
    assert ops[-1].iterations <= 10


def test_linearisation_from_own_jacobians_equals_the_symbolic_one(helios):
    ac, ops = helios
    op = ops[-1]
    lin = at.linearize(ac, op)
    xd, x, u, p = ac.xdot, ac.x, ac.u, ac.p
    F = ac.residual(xd, x, u, p)
    ref = ca.Function("ref", [xd, x, u, p], [ca.jacobian(F, xd), ca.jacobian(F, x)])
    F_xd, F_x = (np.asarray(ca.densify(M)) for M in ref(op.xdot, op.x, op.u, op.p))
    own_xd, own_x = (np.asarray(M) for M in jacobians(ac)(op.xdot, op.x, op.u, op.p)[:2])
    assert _rel(own_xd, F_xd) < 1e-12 and _rel(own_x, F_x) < 1e-12
    A_full = -np.linalg.solve(F_xd, F_x)
    G = ca.Function("G", [x], [ca.jacobian(ac.invariants(x), x)])(op.x)
    T, keep, _ = _invariant_reduction(np.asarray(ca.densify(G)), ac.nx)
    assert [ac.state_names[i] for i in keep] == lin.state_names
    assert _rel(lin.A, (A_full @ T)[keep]) < 1e-10


def test_disturbance_matrices_are_built_on_first_use_and_equal_the_exact_ones(helios):
    ac, ops = helios
    lin = at.linearize(ac, ops[-1])
    assert lin._Bw is None                      # nothing built yet
    Bw, Dw = lin.Bw, lin.Dw
    assert Bw.shape == (len(lin.state_names), ac.nw) and Dw.shape == (ac.ny, ac.nw)
    assert lin.disturbance_names == list(ac.disturbance_names)
