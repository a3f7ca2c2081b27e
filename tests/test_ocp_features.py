"""Manoeuvre-builder features on problems with known optima.

Each optimum is derived in the test's docstring (Pontryagin / elementary kinematics); the
references for the bang-bang results are Bryson & Ho, Applied Optimal Control (1975), sec. 7.3.
"""

import math

import casadi as ca
import numpy as np
import pytest

import aerotrim as at
from aerotrim.errors import InputError, SolveError


def double_integrator(a_max=1.0, mass=None, cubic=False):
    """x'' = a; with ``mass`` written implicitly (mass der(v) = F), with ``cubic`` nonlinearly
    implicit (der(v) + 0.1 der(v)^3 = a, so |a| <= 1.1 gives |der(v)| <= 1)."""
    m = at.Model("double_integrator")
    x = m.state("x", unit="m")
    v = m.state("v", unit="m/s")
    a = m.control("a", unit="m/s^2", lower=-a_max, upper=a_max)
    m.set_der(x, v)
    if mass is not None:
        m.set_implicit([v], [mass * m.der(v) - a])
    elif cubic:
        m.set_implicit([v], [m.der(v) + 0.1 * m.der(v) ** 3 - a])
    else:
        m.set_der(v, a)
    return m


def rest_to_rest(model, d=1.0, T_guess=1.0):
    ocp = at.Manoeuvre(model, final_time="free")
    ocp.start({"x": 0.0, "v": 0.0})
    ocp.end({"x": d, "v": 0.0})
    ocp.minimise_time()
    ocp.guess_final_time(T_guess)
    return ocp


@pytest.mark.parametrize("integrator", ["cvodes", "idas"])
def test_sundials_shooting_finds_bang_bang_time(integrator):
    """T = 2 sqrt(d / a) with CVODES (explicit) and IDAS (implicit residual) sensitivities."""
    sol = rest_to_rest(double_integrator()).solve(at.MultipleShooting(intervals=10, integrator=integrator))
    assert sol.final_time == pytest.approx(2.0, rel=1e-4)


def test_implicit_collocation_of_a_mass_gives_2_sqrt_d_m_over_F():
    """mass der(v) = F with |F| <= 1: T = 2 sqrt(d m / F_max); residual used at collocation points."""
    sol = rest_to_rest(double_integrator(mass=2.0)).solve(at.Collocation(intervals=20, implicit=True))
    assert sol.transcription.implicit
    assert sol.final_time == pytest.approx(2 * math.sqrt(2.0), rel=1e-6)


def test_nonlinear_implicit_model_solves_through_mx_residual():
    """der(v) + 0.1 der(v)^3 = a, |a| <= 1.1: peak acceleration 1, so T = 2 sqrt(d)."""
    m = double_integrator(a_max=1.1, cubic=True)
    ocp = rest_to_rest(m)
    assert ocp.sym is ca.MX
    sol = ocp.solve(at.Collocation(intervals=20))
    assert sol.final_time == pytest.approx(2.0, rel=1e-6)
    assert sol.max_defect < 1e-6


def test_mayer_term_maximises_distance_as_a_t_squared_over_2():
    """Maximise x(T) from rest, T = 2 s, |a| <= 1: full thrust throughout, x(T) = T^2 / 2."""
    ocp = at.Manoeuvre(double_integrator(), final_time=2.0)
    ocp.start({"x": 0.0, "v": 0.0})
    ocp.add_mayer(-ocp.state("x"))
    sol = ocp.solve(at.MultipleShooting(intervals=10))
    assert sol.value("x") == pytest.approx(2.0, rel=1e-8)


@pytest.mark.parametrize("as_samples", [False, True])
def test_tracking_a_sine_recovers_it_exactly(as_samples):
    """x' = u, x(0) = 0, minimise integral (x - sin t)^2: the optimum u = cos t has zero cost."""
    m = at.Model("integrator")
    x = m.state("x")
    m.set_der(x, m.control("u", lower=-2, upper=2))
    T = 2 * math.pi
    ocp = at.Manoeuvre(m, final_time=T)
    ocp.start({"x": 0.0})
    if as_samples:
        ts = np.linspace(0, T, 400)
        ocp.track({"x": (ts, np.sin(ts))})
    else:
        ocp.track({"x": ca.sin})
    sol = ocp.solve(at.Collocation(intervals=60))
    t, xs = sol.sample("x", grid="fine")
    assert np.max(np.abs(xs - np.sin(t))) < 5e-3
    assert sol.objective < 1e-5


def test_rate_bound_limits_the_control_slope_and_lengthens_the_manoeuvre():
    """Jerk-limited rest-to-rest: |da/dt| <= 2 makes T longer than the bang-bang 2 s."""
    ocp = rest_to_rest(double_integrator())
    ocp.rate_bound("a", -2.0, 2.0)
    ocp.start({"a": 0.0})
    sol = ocp.solve(at.Collocation(intervals=40))
    t, a = sol.sample("a", grid="control")
    assert np.max(np.abs(np.diff(a) / np.diff(t))) <= 2.0 + 1e-6
    assert sol.final_time > 2.0 + 0.1
    # each switch of a ramp takes 1 s (a from -1 to 1 at 2 /s): the bang-bang profile with ramps
    # gives T = 2 sqrt(d/a + ramp^2 / 4 ...) > 2; check against a re-simulation instead
    assert sol.max_defect < 1e-6


def test_warm_start_with_primal_and_dual_values_converges_in_a_few_iterations():
    ocp = rest_to_rest(double_integrator())
    method = at.Collocation(intervals=40)
    cold = ocp.solve(method)
    warm = ocp.solve(method, warm_start=cold)
    assert warm.iterations <= 3 < cold.iterations
    assert warm.final_time == pytest.approx(cold.final_time, rel=1e-6)
    # a different discretisation is warm-started by interpolation of the trajectories
    ms = ocp.solve(at.MultipleShooting(intervals=20), warm_start=cold)
    assert ms.final_time == pytest.approx(2.0, rel=1e-6)


def test_infeasible_manoeuvre_names_status_constraint_and_interval():
    """x = 2 in 1 s with |a| <= 1 is impossible (needs 2 sqrt 2 s)."""
    ocp = at.Manoeuvre(double_integrator(), final_time=1.0)
    ocp.start({"x": 0.0, "v": 0.0})
    ocp.end({"x": 2.0, "v": 0.0})
    ocp.add_lagrange(ocp.control("a") ** 2)
    with pytest.raises(SolveError) as err:
        ocp.solve(at.Collocation(intervals=10), ipopt={"max_iter": 100})
    msg = str(err.value)
    assert err.value.status != "Solve_Succeeded"
    assert "most violated constraint" in msg and "interval" in msg
    assert hasattr(err.value, "solution")


def test_bad_inputs_name_the_field():
    ocp = at.Manoeuvre(double_integrator(), final_time="free")
    with pytest.raises(InputError, match="state name"):
        ocp.start({"nonexistent": 1.0})
    with pytest.raises(InputError, match="rate"):
        ocp.rate("a")
    with pytest.raises(InputError, match="final_time"):
        at.Manoeuvre(double_integrator(), final_time=-1)
    with pytest.raises(InputError, match="scheme"):
        at.Collocation(scheme="lobatto")
    fixed = at.Manoeuvre(double_integrator(), final_time=1.0)
    with pytest.raises(InputError, match="minimise_time"):
        fixed.minimise_time()


def test_guess_from_simulating_the_bang_bang_history_starts_at_the_optimum():
    """Simulating a = +1 then -1 (switch at 1 s) reproduces the optimal trajectory, so the guess
    is the solution; a linear-interpolation guess reaches the same optimum."""
    from aerotrim.ocp.guess import initial_guess
    ocp = rest_to_rest(double_integrator())
    ocp.guess_from_simulation({"a": lambda t: 1.0 if t < 1.0 else -1.0}, final_time=2.0, samples=40)
    sim = ocp.solve(at.Collocation(intervals=40))
    lin = rest_to_rest(double_integrator())
    lin.guess_linear({"x": (0.0, 1.0), "v": (0.0, 0.0)})
    sol = lin.solve(at.Collocation(intervals=40))
    assert sim.final_time == pytest.approx(2.0, rel=1e-6)
    assert sol.final_time == pytest.approx(2.0, rel=1e-6)
    T, Z, V, _, _ = initial_guess(ocp, sim.transcription)
    assert T == 2.0
    assert np.allclose(Z, sim.Z, atol=1e-6)
    assert np.allclose(V, sim.V, atol=1e-6)


def test_solution_interpolates_collocation_polynomials_between_nodes():
    """Constant acceleration from rest: x = t^2 / 2 is a polynomial the collocation reproduces."""
    ocp = at.Manoeuvre(double_integrator(), final_time=1.0)
    ocp.start({"x": 0.0, "v": 0.0})
    ocp.add_mayer(-ocp.state("x"))
    sol = ocp.solve(at.Collocation(intervals=5, degree=2))
    t, x = sol.sample("x", grid="fine", refine=7)
    assert np.allclose(x, t ** 2 / 2, atol=1e-9)
    ms = ocp.solve(at.MultipleShooting(intervals=5))
    t, x = ms.sample("x", grid="fine", refine=7)
    assert np.allclose(x, t ** 2 / 2, atol=1e-9)


@pytest.mark.parametrize("scheme", ["radau", "legendre"])
def test_interval_assembled_derivatives_equal_casadi_whole_nlp_derivatives(scheme):
    """The collocation Jacobian and Lagrangian Hessian are assembled from one interval's
    derivatives (aerotrim.ocp.derivatives); they must equal CasADi's AD of the whole NLP to
    rounding, here on the Navion roll (rate-limited states, path constraints at the collocation
    points, a waypoint, end in trim) at a perturbed point with random multipliers."""
    from aerotrim.ocp.guess import initial_guess
    from aerotrim.ocp.transcription import Transcription
    ocp = at.load("manoeuvres/navion_roll")
    tr = Transcription(ocp, at.Collocation(intervals=4, degree=2, scheme=scheme))
    auto = ca.nlpsol("auto", "ipopt", tr.nlp, {"expand": True})
    rng = np.random.default_rng(1)
    w = tr.pack(*initial_guess(ocp, tr)) * (1 + 0.05 * rng.standard_normal(tr.n_w))
    p, lam_g = ocp.parameter_values, rng.standard_normal(len(tr.lbg))
    ref_J = auto.get_function("nlp_jac_g")(w, p)[1]
    ref_H = auto.get_function("nlp_hess_l")(w, p, 0.7, lam_g)
    J = tr._derivatives["jac_g"](w, p)[1]
    H = tr._derivatives["hess_lag"](w, p, 0.7, lam_g)
    for mine, ref in ((J, ref_J), (H, ref_H)):
        mine, ref = np.array(ca.densify(mine)), np.array(ca.densify(ref))
        assert np.abs(mine - ref).max() <= 1e-12 * np.abs(ref).max()


def test_scales_by_name_pattern_make_a_micrometre_manoeuvre_exact():
    """x'' = a, |a| <= 1e-6 m/s^2, rest to rest over d = 1e-6 m: T = 2 sqrt(d / a) = 2 s. The NLP
    is solved to its tolerance in units of each signal's scale, so positions of a micrometre need
    a micrometre scale: with ``scale("[xv]", 1e-6)`` (a pattern over the state names) T is exact
    to the tolerance (with the unit scales Ipopt stops about 0.5 % short). The re-simulation
    integrates the scaled states, so its defect is measured in micrometres too (with CVODES'
    absolute tolerance of 1e-10 in metres it read 7.6e-4 of the scale for an exact solution)."""
    ocp = rest_to_rest(double_integrator(a_max=1e-6), d=1e-6)
    ocp.scale("[xv]", 1e-6)
    ocp.scale("a", 1e-6)
    assert ocp.scales == {"x": 1e-6, "v": 1e-6, "a": 1e-6}
    sol = ocp.solve(at.Collocation(intervals=20))
    assert sol.final_time == pytest.approx(2.0, rel=1e-6)
    assert sol.max_defect < 1e-6                # piecewise-constant a: collocation is exact
    with pytest.raises(InputError, match="pattern matching"):
        ocp.scale("*_ext", 1e-7)
    with pytest.raises(InputError, match="positive"):
        ocp.scale("x", -1.0)


def test_spec_scales_table_sets_the_scales_and_checks_them(load_edited):
    ocp = load_edited("manoeuvres/navion_pullup", "[rate_bounds]",
                      '[scales]\n"[uvw]" = 50.0\ntheta = 0.2\n\n[rate_bounds]')
    assert ocp.scales["u"] == ocp.scales["w"] == 50.0 and ocp.scales["theta"] == 0.2
    with pytest.raises(InputError, match="zz"):
        load_edited("manoeuvres/navion_pullup", "[rate_bounds]", '[scales]\nzz = 1.0\n\n[rate_bounds]')


def test_smooth_control_states_start_at_rest_from_a_trim_and_keep_their_bounds():
    """derivative_bound (jerk of the Navion's elevator): the augmented states follow the model's
    states and the rated controls, the rate keeps its rate_bound, the jerk is the decision, and
    a start from trim (steady) puts the rate and the acceleration at rest."""
    from aerotrim.ocp.stage import Stage
    ocp = at.load("manoeuvres/navion_pullup")
    ocp.derivative_bound("elevator", 3, -5.0, 5.0)
    assert ocp.control_order("elevator") == 3 and ocp.control_order("aileron") == 0
    S = Stage(ocp)
    m = ocp.model
    assert S.z_names[m.nx:] == ["elevator", "rate of elevator", "acceleration of elevator"]
    assert S.v_names[0] == "jerk of elevator" and S.v_names[1:] == m.control_names[1:]
    j = S.z_names.index("rate of elevator")
    assert (S.z_lower[j], S.z_upper[j]) == ocp.rate_bounds["elevator"]
    j2 = S.z_names.index("acceleration of elevator")
    assert np.isinf(S.z_lower[j2]) and np.isinf(S.z_upper[j2])
    assert (S.v_lower[0], S.v_upper[0]) == (-5.0, 5.0)
    assert S.z0_lower[j] == S.z0_upper[j] == 0.0 == S.z0_lower[j2] == S.z0_upper[j2]
    # the chain: d(elevator)/dt = rate, d(rate)/dt = acceleration, d(acceleration)/dt = jerk
    z = np.arange(S.nz, dtype=float) * 0.01
    v = np.array([0.7] + [0.0] * (S.nv - 1))
    zdot = np.array(S.f(z, v, ocp.parameter_values)).ravel()
    np.testing.assert_allclose(zdot[m.nx:], [z[j], z[j2], 0.7], rtol=0, atol=1e-15)


def test_smooth_control_bad_inputs_name_the_field(load_edited):
    ocp = at.Manoeuvre(double_integrator(), final_time="free")
    for order in (1, 5, 2.0, True):
        with pytest.raises(InputError, match="order"):
            ocp.derivative_bound("a", order, -1.0, 1.0)
    with pytest.raises(InputError, match="lower < upper"):
        ocp.derivative_bound("a", 2, 1.0, -1.0)
    with pytest.raises(InputError, match="control name"):
        ocp.derivative_bound("x", 2, -1.0, 1.0)
    # a boundary value of the decision itself (order 2: the acceleration of a is the decision)
    ocp.derivative_bound("a", 2, -1.0, 1.0)
    ocp.start({"x": 0.0, "v": 0.0, "acceleration of a": 0.0})
    ocp.end({"x": 1.0, "v": 0.0})
    ocp.minimise_time()
    with pytest.raises(InputError, match="below the control's order"):
        ocp.solve(at.Collocation(intervals=10))
    # the spec table: known derivative words only, [lower, upper] pairs
    with pytest.raises(InputError, match="crackle"):
        load_edited("manoeuvres/navion_pullup", "[rate_bounds]",
                    "[derivative_bounds]\nelevator = { crackle = [-1.0, 1.0] }\n\n[rate_bounds]")
    with pytest.raises(InputError, match="jerk"):
        load_edited("manoeuvres/navion_pullup", "[rate_bounds]",
                    "[derivative_bounds]\nelevator = { jerk = 5.0 }\n\n[rate_bounds]")
    ocp = load_edited("manoeuvres/navion_pullup", "[rate_bounds]",
                      "[derivative_bounds]\nelevator = { jerk = [-5.0, 5.0] }\n\n[rate_bounds]")
    assert ocp.derivative_bounds == {"elevator": {3: (-5.0, 5.0)}}


def test_warm_start_from_a_solution_with_a_lower_control_order():
    """A rate-limited solution warm-starts the same manoeuvre with a smooth (jerk-bounded)
    control: its rate (the old decision) becomes the new rate state, the acceleration starts
    at 0; the answer is the one a cold start finds."""
    def problem(order):
        ocp = rest_to_rest(double_integrator(a_max=math.inf))
        ocp.rate_bound("a", -2.0, 2.0)
        if order > 1:
            ocp.derivative_bound("a", order, -20.0, 20.0)
            ocp.start({"rate of a": 0.0})
            ocp.end({"rate of a": 0.0})
        ocp.bound("a", -1.0, 1.0)
        ocp.start({"a": 0.0})
        ocp.end({"a": 0.0})
        return ocp
    method = at.Collocation(intervals=40)
    rated = problem(1).solve(method)
    cold = problem(2).solve(method)
    warm = problem(2).solve(method, warm_start=rated)
    assert warm.final_time == pytest.approx(cold.final_time, rel=1e-6)
    assert cold.final_time > rated.final_time          # the acceleration limit costs time
    _, r = warm.sample("rate of a", grid="control")
    assert np.max(np.abs(r)) <= 2.0 + 1e-6 and abs(r[0]) < 1e-9 and abs(r[-1]) < 1e-9


def test_spec_method_ipopt_table_sets_the_default_solver_options(load_edited):
    """``[method].ipopt``: Ipopt options of the spec's solve (solve(ipopt=...) overrides them);
    a value that is neither a number nor a string is refused with its field named."""
    ocp = load_edited("manoeuvres/navion_pullup", "[method]", "[method]\nipopt = { max_iter = 2 }")
    assert ocp.ipopt_options == {"max_iter": 2}
    sol = ocp.solve(raise_on_failure=False, verify=False)
    assert sol.status == "Maximum_Iterations_Exceeded" and sol.iterations <= 2 * 2
    with pytest.raises(InputError, match=r"\[method\].ipopt.max_iter"):
        load_edited("manoeuvres/navion_pullup", "[method]", "[method]\nipopt = { max_iter = [2] }")
