"""Residual, tangent stiffness, mass matrix and J rows by chain recursion (aerotrim.beam.tangent)
against CasADi's symbolic derivatives of the assembled SX residual, central differences, and the
solvers built on them (issue 9)."""

import casadi as ca
import numpy as np
import pytest

import aerotrim as at
from aerotrim.beam import BeamStructure, DistributedLoad, LumpedMass, Member, PointLoad, Section
from aerotrim.beam.statics import newton, solve_static, static_residual_function, static_tangent
from aerotrim.beam.tangent import _local_functions, chain_of
from aerotrim.errors import SolveError


@pytest.fixture(scope="module")
def wing():
    return at.load("patil_hale_wing_nonlinear", elements=5)


def _symbolic_jacobian(fun, n, extra):
    """``casadi.jacobian`` of an SX residual Function ``fun(eps, *extra)`` (the reference)."""
    e = ca.SX.sym("e", n)
    syms = [ca.SX.sym(f"a{i}", ca.DM(a).numel()) for i, a in enumerate(extra)]
    J = ca.Function("J", [e] + syms, [ca.jacobian(fun(e, *syms), e)])
    return lambda x: np.asarray(J(x, *extra))


WING_CASES = [dict(speed=25.0, root_angle=0.05),
              dict(speed=20.0, root_angle=-0.03, gravity=True, tip_force=3.0,
                   tip_follower_force=5.0, tip_moment=20.0),
              dict(speed=1.0, density=0.0, gravity=True)]


@pytest.mark.parametrize("case", WING_CASES)
def test_wing_residual_and_tangent_equal_casadi_jacobian_of_the_sx_residual(wing, case):
    rng = np.random.default_rng(3)
    eps = rng.normal(scale=0.05, size=wing.n_strains)
    p, u = wing.parameters_for(**case), np.array([0.07])
    f = wing._static()
    r_ref = np.asarray(f["r"](eps, u, p)).ravel()
    J_ref = _symbolic_jacobian(f["r"], wing.n_strains, [u, p])(eps)
    r, J = f["tangent"].residual_and_jacobian(eps, u, p)
    assert np.abs(r - r_ref).max() <= 1e-12 * np.abs(r_ref).max()
    assert np.abs(J - J_ref).max() <= 1e-12 * np.abs(J_ref).max()
    assert np.array_equal(f["J"](eps, u, p), J)
    assert np.allclose(f["tangent"].residual(eps, u, p), r, rtol=0, atol=1e-13 * np.abs(r).max())


def test_wing_tangent_passes_a_central_difference_check(wing):
    """Columns of the exact tangent against (r(eps + h e_j) - r(eps - h e_j)) / 2h."""
    rng = np.random.default_rng(4)
    eps = rng.normal(scale=0.03, size=wing.n_strains)
    p, u = wing.parameters_for(speed=25.0, root_angle=0.04, gravity=True, tip_moment=10.0), np.zeros(1)
    T = wing._static()["tangent"]
    J = T.jacobian(eps, u, p)
    for j in rng.choice(wing.n_strains, 8, replace=False):
        h = 1e-6
        e1, e2 = eps.copy(), eps.copy()
        e1[j] += h
        e2[j] -= h
        col = (T.residual(e1, u, p) - T.residual(e2, u, p)) / (2 * h)
        assert np.abs(col - J[:, j]).max() <= 1e-6 * np.abs(J[:, j]).max() + 1e-4


def _tree():
    """Two wings, a swept and dihedral outboard panel at the mid node of the right wing and a
    fin at the root node of the left one; offset CGs, lumped masses, coupled stiffness."""
    K = np.diag([1e6, 40.0, 60.0, 300.0])
    K[1, 2] = K[2, 1] = 5.0
    sec = Section(K, 0.8, cg=(0.05, -0.02), inertia=(0.02, 0.005, 0.001), damping=1e-3 * K)
    members = [Member("right", 2.0, 3, sec, side="right", twist=0.05),
               Member("left", 2.0, 2, sec, side="left", dihedral=0.1),
               Member("panel", 1.0, 2, sec, parent="right", parent_node=2, sweep=0.3,
                      dihedral=-0.2, twist=0.1, initial_strain=np.array([0.0, 0.01, 0.05, 0.0])),
               Member("fin", 0.5, 2, sec, parent="left", parent_node=0, dihedral=1.2)]
    lumped = [LumpedMass("panel", -1, 0.3, np.array([0.05, 0.02, -0.01]), np.diag([1e-3, 2e-3, 3e-3])),
              LumpedMass("right", 1, 0.2, np.array([0.0, 0.1, 0.0]), np.zeros((3, 3)))]
    st = BeamStructure(members, lumped)
    loads = [PointLoad("panel", -1, force=[0.5, -1.0, 2.0], moment=[0.1, 0.2, -0.3], follower=True),
             PointLoad("left", -1, force=[0.0, 0.3, -1.5], moment=[0.2, 0.0, 0.1]),
             PointLoad("fin", 1, force=[1.0, 0.0, 0.0], follower=True),
             DistributedLoad("right", force=[0.0, 0.0, -0.4], moment=[0.05, 0.0, 0.0], follower=True)]
    return st, loads


def test_branched_structure_tangent_equals_casadi_jacobian_and_solves_like_before():
    st, loads = _tree()
    g = (0.3, -0.2, 9.80665)
    fun, jac, hfun = static_residual_function(st, loads, g)
    T = static_tangent(st, loads, g)
    rng = np.random.default_rng(5)
    eps = st.initial_strain + rng.normal(scale=0.2, size=st.n_strains)
    r, J = T.residual_and_jacobian(eps, 0.7)
    r_ref = np.asarray(fun(eps, 0.7)).ravel()
    J_ref = np.asarray(jac(eps, 0.7))
    assert np.abs(r - r_ref).max() <= 1e-12 * np.abs(r_ref).max()
    assert np.abs(J - J_ref).max() <= 1e-12 * np.abs(J_ref).max()
    assert np.abs(T.chain.h(eps) - np.asarray(hfun(eps)).ravel()).max() < 1e-14
    M_ref = np.asarray(st.functions()["mass"](eps))
    assert np.abs(chain_of(st).mass_matrix(eps) - M_ref).max() <= 1e-13 * np.abs(M_ref).max()
    sol = solve_static(st, loads, gravity=g, steps=2)
    assert sol.residual <= 1e-9 * np.abs(r_ref).max()
    assert np.abs(np.asarray(fun(sol.eps, 1.0))).max() <= 1e-9 * max(1.0, np.abs(np.asarray(fun(st.initial_strain, 1.0))).max())


def test_point_jacobian_rows_equal_casadi_jacobian_of_the_kinematics():
    st, _ = _tree()
    e = ca.SX.sym("e", st.n_strains)
    J_ref = ca.Function("J", [e], [ca.jacobian(st.kinematics(e, 0.2), e)])
    eps = np.random.default_rng(6).normal(scale=0.2, size=st.n_strains)
    ch = chain_of(st)
    fr = ch.frames(eps, 0.2, twists=True)
    pts = np.arange(st.n_points)
    J = ch.point_jacobian(fr, pts).reshape(12 * st.n_points, -1)
    assert np.abs(J - np.asarray(J_ref(eps))).max() < 1e-13


def test_compiled_element_functions_reproduce_the_casadi_virtual_machine():
    from aerotrim.beam.rotation import element_maps
    eps, s, g = ca.SX.sym("eps", 4), ca.SX.sym("s"), ca.SX.sym("g", 12)
    R, d = element_maps(eps, s)
    h = ca.vertcat(d, ca.vec(R))
    vm_maps = ca.Function("m", [eps, s], [h, ca.densify(ca.jacobian(h, eps))])
    vm_hess = ca.Function("h", [eps, s, g], [ca.densify(ca.hessian(ca.dot(g, h), eps)[0])])
    fns = _local_functions()
    rng = np.random.default_rng(7)
    for scale in (0.0, 1e-4, 0.05, 2.0):                 # both branches of the series switch
        x, sv, gv = rng.normal(scale=scale, size=4), 0.7, rng.normal(size=12)
        for a, b in zip(fns["maps"](x, sv), vm_maps(x, sv)):
            assert np.allclose(np.asarray(a), np.asarray(b), rtol=1e-14, atol=1e-15)
        assert np.allclose(np.asarray(fns["hess"](x, sv, gv)), np.asarray(vm_hess(x, sv, gv)),
                           rtol=1e-13, atol=1e-14)


def test_chord_steps_give_the_newton_equilibrium(wing):
    T = wing._static()["tangent"]
    p, u = wing.parameters_for(speed=25.0, root_angle=0.03), np.zeros(1)
    fun = lambda x, q: T.residual(x, u, q)
    jac = lambda x, q: T.jacobian(x, u, q)
    x0 = wing.structure.initial_strain
    a, _, ra = newton(fun, jac, x0, p, tol=1e-10)
    b, _, rb = newton(fun, jac, x0, p, tol=1e-10, reuse=0.0)
    assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()
    assert max(ra, rb) <= 1e-10 * np.abs(fun(x0, p)).max()


def test_newton_failure_names_the_residual_and_its_strain(wing):
    T = wing._static()["tangent"]
    p, u = wing.parameters_for(speed=25.0, root_angle=0.03), np.zeros(1)
    with pytest.raises(SolveError) as err:
        newton(lambda x, q: T.residual(x, u, q), lambda x, q: T.jacobian(x, u, q),
               wing.structure.initial_strain, p, tol=1e-10, max_iter=1,
               what=f"static aeroelastic residual of {wing.name}", names=T.names)
    msg = str(err.value)
    assert "static aeroelastic residual of patil_hale_wing_nonlinear (Newton) failed" in msg
    k = int(np.argmax(np.abs(T.residual(newton_step(T, u, p), u, p))))
    assert f"equation {k} ({T.names[k]})" in msg and T.names[k].startswith("wing_e")


def newton_step(T, u, p):
    x = T.structure.initial_strain
    return x + np.linalg.solve(T.jacobian(x, u, p), -T.residual(x, u, p))


def test_eigenvalues_of_the_standard_form_equal_the_generalised_pencil(wing):
    """``E^-1 A`` gives the roots of the pencil with a backward error at least as small as QZ's;
    the flutter roots agree to 1e-6 (their condition numbers reach 1e10 with the stiff
    extension modes in the pencil)."""
    import scipy.linalg as sla
    eq = wing.equilibrium(speed=28.0, tip_force=20.0)
    s, V = wing.eigenvalues(eq)
    E, A = wing.linearize_equilibrium(eq)
    w, W = sla.eig(A, E)
    assert len(s) == len(w) and np.all(np.isfinite(w))

    def backward(s, V):
        nA, nE = np.linalg.norm(A, 2), np.linalg.norm(E, 2)
        return max(np.linalg.norm(A @ V[:, i] - s[i] * (E @ V[:, i]))
                   / ((nA + abs(s[i]) * nE) * np.linalg.norm(V[:, i])) for i in range(len(s)))
    assert backward(s, V) <= max(backward(w, W), 1e-15)
    osc = w[(w.imag > 1e-2) & (np.abs(w) < 200.0)]
    assert len(osc) >= 6
    for x in osc:
        assert np.min(np.abs(s - x)) <= 1e-6 * abs(x)
    assert np.allclose(np.linalg.norm(V, axis=0), 1.0)
