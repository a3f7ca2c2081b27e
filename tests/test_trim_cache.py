"""Build once, solve many: the cached trim problem, Newton vs Ipopt, warm starts, sweeps, failures."""

import math

import numpy as np
import pytest

import aerotrim as at
from aerotrim.numerics import SquareNewton
from aerotrim.trim import trim_sweep

CONDITIONS = {
    "level": at.LevelFlight(speed=53.64, altitude=0.0),
    "climb": at.Climb(speed=50.0, altitude=1000.0, climb_angle=0.05),
    "turn_bank": at.Turn(speed=53.64, altitude=1000.0, bank_angle=0.5236),
    "turn_load": at.Turn(speed=53.64, altitude=0.0, load_factor=1.5),
    "pull_up": at.PullUp(speed=53.64, altitude=0.0, load_factor=2.5),
}


def _z(op):
    return np.concatenate([op.xdot, op.x, op.u, op.p])


@pytest.fixture()
def fresh_navion():
    return at.load("navion")


@pytest.mark.parametrize("name", sorted(CONDITIONS))
def test_newton_and_ipopt_agree_to_1e_10(navion, name):
    cond = CONDITIONS[name]
    a = at.trim(navion, cond)
    b = at.trim(navion, cond, method="ipopt")
    assert a.solver == "newton" and b.solver == "ipopt"
    assert a.status == b.status == "Solve_Succeeded"
    assert a.max_residual < 1e-10 and b.max_residual < 1e-10
    assert np.max(np.abs(_z(a) - _z(b))) < 1e-10
    assert a.residuals.keys() == b.residuals.keys()


def test_one_cached_problem_serves_every_speed_altitude_and_climb_angle(fresh_navion):
    ac = fresh_navion
    ops = [at.trim(ac, at.LevelFlight(speed=v, altitude=h)) for v, h in ((45.0, 0.0), (60.0, 2000.0))]
    ops.append(at.trim(ac, at.Climb(speed=50.0, altitude=500.0, climb_angle=0.04)))
    cache = ac._cache["trim_problems"]
    assert len(cache) == 1                   # level flight is a climb at gamma = 0: one structure
    comp = next(iter(cache.values()))
    ops.append(at.trim(ac, at.LevelFlight(speed=50.0), parameters={"CD0": 0.03}))
    assert next(iter(ac._cache["trim_problems"].values())) is comp and len(cache) == 1
    assert all(op.max_residual < 1e-10 and op.solver == "newton" for op in ops)
    assert ops[1]["airspeed"] == pytest.approx(60.0, abs=1e-10)
    assert ops[1]["altitude"] == 2000.0
    assert ops[2].outputs["gamma"] == pytest.approx(0.04, abs=1e-12)
    # a parameter change is a number of the cached problem, not a new structure
    assert ops[3].parameters["CD0"] == 0.03
    ref = at.trim(ac, at.LevelFlight(speed=50.0), parameters={"CD0": 0.03}, method="ipopt")
    assert np.max(np.abs(_z(ops[3]) - _z(ref))) < 1e-10
    # a different structure (turn at a bank angle) adds one entry
    at.trim(ac, CONDITIONS["turn_bank"])
    assert len(cache) == 2


def test_model_change_drops_the_cached_problems(fresh_navion):
    ac = fresh_navion
    at.trim(ac, at.LevelFlight(speed=50.0))
    assert "trim_problems" in ac._cache
    ac.output("dummy_output", ac.expr("airspeed") * 2.0)
    assert "trim_problems" not in ac._cache
    assert at.trim(ac, at.LevelFlight(speed=50.0)).max_residual < 1e-10


def test_warm_start_from_a_neighbouring_trim_needs_fewer_iterations(navion):
    cond = at.Turn(speed=40.0, bank_angle=0.9)
    cold = at.trim(navion, cond)
    base = at.trim(navion, at.Turn(speed=40.5, bank_angle=0.9))
    warm = at.trim(navion, cond, guess=base)
    assert warm.iterations < cold.iterations
    assert np.max(np.abs(_z(warm) - _z(cold))) < 1e-10
    # starting at the solution itself: no step needed
    assert at.trim(navion, cond, guess=warm).iterations == 0
    # named guesses still override the warm start
    tp = at.TrimProblem(navion, cond).warm_start(base).guess(u=40.0)
    assert tp._initial([])[navion.nx + navion.state_index("u")] == 40.0


def test_warm_start_from_another_model_is_refused(navion):
    m = at.Model("small")
    x = m.state("x")
    m.set_der(x, -x)
    eq = at.trim(m)
    with pytest.raises(at.InputError, match="guess"):
        at.trim(navion, at.LevelFlight(speed=50.0), guess=eq)


def test_sweep_matches_individual_trims_and_builds_once(fresh_navion):
    ac = fresh_navion
    speeds = np.linspace(40.0, 70.0, 7)
    ops = trim_sweep(ac, [at.LevelFlight(speed=float(v)) for v in speeds])
    assert len(ac._cache["trim_problems"]) == 1
    for v, op in zip(speeds, ops):
        ref = at.trim(ac, at.LevelFlight(speed=float(v)), method="ipopt")
        assert op.max_residual < 1e-10
        assert np.max(np.abs(_z(op) - _z(ref))) < 1e-10
        assert op["airspeed"] == pytest.approx(v, abs=1e-10)
    # continuation: after the first, every trim starts close and needs few steps
    assert max(op.iterations for op in ops[1:]) <= ops[0].iterations


def test_sweep_stops_at_the_first_condition_that_cannot_be_met(navion):
    with pytest.raises(at.TrimError, match="alpha at its upper limit"):
        trim_sweep(navion, [at.LevelFlight(speed=v) for v in (40.0, 30.0, 20.0)])


def test_root_beyond_the_stall_limit_falls_back_to_ipopt_diagnostics(navion):
    # Newton finds the 20 m/s root, but beyond alpha_max: the Ipopt diagnostics of before, and why
    # Newton's root was not taken
    with pytest.raises(at.TrimError) as err:
        at.trim(navion, at.LevelFlight(speed=20.0))
    msg = str(err.value)
    assert "alpha at its upper limit" in msg
    assert "Newton root (exact Jacobian) outside the bounds: alpha" in msg
    with pytest.raises(at.TrimError, match="Newton_Failed") as err:
        at.trim(navion, at.LevelFlight(speed=20.0), method="newton")
    assert "alpha = " in str(err.value) and "not in [-0.1745, 0.2618]" in str(err.value)


def test_non_square_trims_go_to_ipopt(navion):
    # an extra equation with nothing freed: over-determined, Ipopt names it
    with pytest.raises(at.TrimError, match="equations for"):
        at.trim(navion, at.LevelFlight(speed=50.0), constraints={"alpha": 0.05})
    with pytest.raises(at.TrimError, match="Newton not applicable"):
        at.trim(navion, at.LevelFlight(speed=50.0), constraints={"alpha": 0.05}, method="newton")
    # under-determined (speed equation dropped, nothing fixed): Ipopt's regularised answer
    op = at.trim(navion, at.LevelFlight(speed=50.0), free=["airspeed"], guess={"u": 50.0})
    assert op.solver == "ipopt" and op.max_residual < 1e-10


def test_user_equation_is_part_of_the_cached_structure(navion):
    thr = navion.control_index("throttle")
    fn = lambda xd, x, u, p: u[thr] - 0.5            # noqa: E731
    tp = at.TrimProblem(navion, at.LevelFlight(speed=50.0)).free("airspeed")
    tp.subject_to("throttle_half", expr=fn).guess(u=50.0)
    op = tp.solve()
    assert op["throttle"] == pytest.approx(0.5, abs=1e-12)
    assert abs(op.residuals["throttle_half"]) < 1e-10
    ref = tp.solve(method="ipopt")
    assert np.max(np.abs(_z(op) - _z(ref))) < 1e-10


def test_bad_start_is_recovered(navion):
    ref = at.trim(navion, CONDITIONS["climb"])
    op = at.trim(navion, CONDITIONS["climb"], guess={"u": 5.0})
    assert op.max_residual < 1e-10
    assert np.max(np.abs(_z(op) - _z(ref))) < 1e-10


def test_bad_method_and_fixed_values_out_of_bounds_are_named(navion):
    with pytest.raises(at.InputError, match="method"):
        at.trim(navion, at.LevelFlight(speed=50.0), method="broyden")
    with pytest.raises(at.InputError, match="elevator"):
        at.trim(navion, at.LevelFlight(speed=50.0), fix={"elevator": 1.0})
    with pytest.raises(at.InputError, match="nope"):
        at.trim(navion, at.LevelFlight(speed=50.0), guess={"nope": 1.0})


# ------------------------------------------------------------------ aerotrim.numerics
def _scalar_newton(expr):
    import casadi as ca
    z, th = ca.SX.sym("z"), ca.SX.sym("th")
    return SquareNewton(z, th, expr(z, th))


def test_damped_newton_converges_where_full_steps_diverge():
    # atan(z - th): full Newton steps from |z - th| > 1.39 overshoot and diverge
    import casadi as ca
    nw = _scalar_newton(lambda z, th: ca.atan(z - th))
    full = nw.solve([3.0], [1.0], 1e-10)
    assert not full.converged and full.message
    damped = nw.solve_damped([3.0], [1.0], tol=1e-12)
    assert damped.converged and damped.z[0] == pytest.approx(1.0, abs=1e-12)
    assert damped.jacobians <= damped.iterations + 1


def test_damped_newton_names_why_it_failed():
    nw = _scalar_newton(lambda z, th: z**2 + th)          # no real root for th > 0
    r = nw.solve_damped([1.0], [1.0])
    assert not r.converged
    assert "line search failed" in r.message or "singular Jacobian" in r.message
    assert math.isfinite(r.max_residual)


def test_chord_newton_reuses_the_jacobian_on_a_nearly_linear_system():
    import casadi as ca
    nw = _scalar_newton(lambda z, th: 3.0 * z + 1e-3 * ca.sin(z) - th)
    r = nw.solve_damped([0.0], [2.0], tol=1e-14)
    assert r.converged and r.jacobians < r.iterations


def test_sweep_across_structures_and_with_ipopt(navion):
    conds = [at.LevelFlight(speed=50.0), at.Turn(speed=50.0, bank_angle=0.3),
             at.Turn(speed=50.0, bank_angle=0.4), at.LevelFlight(speed=52.0)]
    ops = trim_sweep(navion, conds)
    refs = trim_sweep(navion, conds, method="ipopt")
    assert [o.solver for o in refs] == ["ipopt"] * 4
    for op, ref, cond in zip(ops, refs, conds):
        assert op.condition is cond and op.max_residual < 1e-10
        assert np.max(np.abs(_z(op) - _z(ref))) < 1e-10
    assert ops[2]["phi"] == pytest.approx(0.4, abs=1e-12)


def test_unhashable_user_equation_objects_are_cached_by_identity(navion):
    class Throttle:                          # eq=True without a hash: unhashable
        __hash__ = None

        def __init__(self, value):
            self.value = value

        def __call__(self, xd, x, u, p):
            return u[navion.control_index("throttle")] - self.value

    for value in (0.45, 0.5):
        tp = at.TrimProblem(navion, at.LevelFlight(speed=50.0)).free("airspeed")
        op = tp.subject_to("throttle_set", expr=Throttle(value)).guess(u=50.0).solve()
        assert op["throttle"] == pytest.approx(value, abs=1e-12)


def test_sweep_leaves_a_model_with_its_own_trim_solver_to_it():
    m = at.load("navion")
    calls = []

    def solve_trim(tp, tol, method):         # the hook TrimProblem.solve offers models
        calls.append(tp.condition.speed)
        return None                          # decline: the ordinary solve runs

    m.solve_trim = solve_trim
    ops = trim_sweep(m, [at.LevelFlight(speed=v) for v in (50.0, 51.0, 52.0)])
    assert calls == [50.0, 51.0, 52.0]
    assert all(op.max_residual < 1e-10 for op in ops)


def test_damped_newton_returns_the_bound_checks_at_its_root():
    """The line-search Newton (fallback when full steps fail) gives the same bound/limit check
    values as the full Newton, so at.trim can accept or reject its root (it returned None before)."""
    import numpy as np
    from aerotrim.trim import TrimProblem
    ac = at.load("navion")
    tp = TrimProblem(ac, at.LevelFlight(speed=53.64))
    comp, theta = tp._structure(), None
    theta = tp._theta(comp)
    z0 = np.minimum(np.maximum(tp._initial([])[comp.free_idx], comp.lbf), comp.ubf)
    full, damped = comp.newton.solve(z0, theta, 1e-10), comp.newton.solve_damped(z0, theta, 1e-10)
    assert full.converged and damped.converged
    assert len(damped.extra) == len(full.extra) == 2
    assert float(np.asarray(damped.extra[1]).ravel()[0]) <= 0.0
