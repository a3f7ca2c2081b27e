"""Optimal control on the free-flying very flexible Helios (issue 11): the built-in spec
``manoeuvres/helios_climb`` and the generic ``Manoeuvre`` path it goes through.

Checked here: the spec loads the flexible aircraft with its ``[model_options]`` (strictly
validated by the model's own schema) and ``[scales]``, starts in level-flight trim, ends in level
flight 20 m higher at the start speed, and its manoeuvre is transcribed through the same Stage as
the Navion's: SX user functions and an SX implicit-collocation interval (the aircraft's explicit
dynamics need an MX linear solve, its residual is SX), no aircraft-specific branch. The physics
that makes the tip-deflection bound the binding one is checked by trims: thrust bends the wing up,
so a steady full-throttle climb at the start speed exceeds the bound that the level-flight start
respects. Excess power gives the minimum time (20 m of potential energy, same speed at start and
end): 37.3 s. The collocation solve (the spec's N = 20, degree 9, smooth flap and throttle: about
12 minutes on one core) must respect it, fly at full throttle with the tip bound active, end level
at 20 m, and agree with the re-simulation of its controls to 1e-6 of the state scales.
"""

import numpy as np
import pytest

import aerotrim as at
from aerotrim.errors import InputError
from aerotrim.ocp.stage import Stage

SPEED = 12.192        # m/s
GAIN = 20.0           # m


@pytest.fixture(scope="module")
def climb():
    return at.load("manoeuvres/helios_climb")


def _tip_bound(ocp):
    (b,) = [b for b in ocp.paths if b.label == "bound on tip_deflection"]
    return b


def _steady_climb(ocp, **kwargs):
    """A steady straight climb at the start speed, its climb rate released (m/s)."""
    return at.trim(ocp.model, at.Climb(speed=SPEED, altitude=10.0, climb_angle=0.03),
                   free=["climb_rate"], guess=ocp.start_trim, **kwargs)


def test_helios_climb_spec_loads_the_flexible_aircraft_with_its_model_options(climb):
    ocp = climb
    m = ocp.model
    assert type(m).__name__ == "FlexibleAircraft"
    assert m.nx == 13 + 6 * 1 * 4 * 2                    # [model_options] elements = 1
    st = m.structure                                     # damping_ratio = 0.01 s: C = 0.01 K
    np.testing.assert_allclose(st.damping, 0.01 * st.stiffness, rtol=1e-12, atol=0)
    # [scales]: the strains' typical magnitudes, within a factor 10 of the start trim's largest
    for kind in ("ext", "twist", "flap", "chord"):
        names = [n for n in m.strain_names if n.endswith(kind)]
        largest = max(abs(ocp.start_trim.x[m.state_index(n)]) for n in names)
        assert {ocp.scales[n] for n in names} == {ocp.scales[names[0]]}
        assert 0.1 < ocp.scales[names[0]] / largest < 10.0, kind
        assert ocp.scales[names[0] + "_dot"] == pytest.approx(10 * ocp.scales[names[0]])
    op = ocp.start_trim
    assert op.max_residual < 1e-10
    assert op.outputs["airspeed"] == pytest.approx(SPEED, abs=1e-9)
    assert ocp.initial_values["altitude"] == 0.0
    assert not ocp.final_conditions                      # level flight, not a full trim
    assert ocp.final_values == {"altitude": GAIN, "q": 0.0}
    # at the end (fraction 1): climb angle 0 and the start speed
    assert sorted((f, b.lower, b.upper) for f, b in ocp.waypoints) == [(1.0, 0.0, 0.0),
                                                                      (1.0, SPEED, SPEED)]
    assert ocp.free_time and ocp.time_weight == 1.0
    assert ocp.method.kind == "collocation" and ocp.method.degree == 9
    # smooth flap and throttle (snap the decision), aileron and differential thrust held at 0
    assert ocp.control_order("flap") == ocp.control_order("throttle") == 4
    assert ocp.control_bounds["aileron"] == ocp.control_bounds["yaw"] == (0.0, 0.0)
    assert ocp.ipopt_options == {"mumps_pivtol": 1e-2}


def test_helios_climb_goes_through_the_generic_sx_stage(climb):
    """The flexible aircraft's xdot needs an MX linear solve (state-dependent mass matrix), its
    residual and outputs are SX: the stage works in SX and implicit collocation is SX, exactly
    as for an explicit SX model such as the Navion."""
    ocp = climb
    assert not ocp.model.dynamics.is_a("SXFunction") and ocp.model.residual.is_a("SXFunction")
    S = Stage(ocp)
    assert S.sym is __import__("casadi").SX and S.f_sym is __import__("casadi").MX
    assert S.path.is_a("SXFunction") and S.residual.is_a("SXFunction")
    F = ocp.method.interval_function(S, implicit=True)
    assert F.is_a("SXFunction")
    # the tip bound as a path constraint: at the start trim it holds with margin
    assert S.z_names[S.nx:S.nx + 2] == ["flap", "throttle"]
    z = np.concatenate([ocp.start_trim.x, ocp.start_trim.u[[0, 2]], np.zeros(S.nz - S.nx - 2)])
    g = np.array(S.path(0.0, z, np.zeros(S.nv), ocp.parameter_values, 40.0)).ravel()
    tip = g[ocp.paths.index(_tip_bound(ocp))]
    assert tip == pytest.approx(ocp.start_trim.outputs["tip_deflection"], abs=1e-12)
    assert tip < _tip_bound(ocp).upper - 0.05


def test_helios_model_options_are_checked_by_the_model_schema(load_edited):
    with pytest.raises(InputError, match="elementz"):
        load_edited("manoeuvres/helios_climb", "elements = 1", "elementz = 1")


def test_thrust_bends_the_wing_so_the_tip_bound_limits_the_steady_climb(climb):
    ocp = climb
    b = _tip_bound(ocp)
    level_tip = ocp.start_trim.outputs["tip_deflection"]
    full = _steady_climb(ocp, fix={"throttle": 1.0})
    bounded = _steady_climb(ocp, constraints={"tip_deflection": b.upper})
    assert level_tip < b.upper < full.outputs["tip_deflection"]     # the bound binds in a climb
    assert bounded.controls["throttle"] < 1.0
    rate_full, rate_bounded = full.outputs["climb_rate"], bounded.outputs["climb_rate"]
    assert 0.3 < rate_bounded < rate_full < 1.0                       # m/s
    # excess power: t >= 20 m / best climb rate at full throttle (same start and end speed);
    # the spec's guess lies between that and the steady climb within the bound
    t_min, t_bounded = GAIN / rate_full, GAIN / rate_bounded
    assert t_min < ocp.guess_time < t_bounded + 15.0
    assert ocp.time_bounds[0] < t_min


def test_excess_power_gives_the_minimum_time_a_solve_must_respect(climb):
    """Start and end are level trims at the same speed, so the climb must supply 20 m of potential
    energy from excess power: t >= 20 m / (best steady climb rate). Flying slower to keep the tip
    within its bound costs no net kinetic energy. At full throttle the steady climb rate peaks near
    11-12 m/s (0.536 m/s) and at 11 m/s the tip stays within the bound, so no solution of this spec
    may be faster than about 37.3 s (at N = 40 the NLP iterates reach 35 s: the discretisation
    error helps it, see the spec's header)."""
    ocp = climb
    b = _tip_bound(ocp)
    guess, rates = ocp.start_trim, {}
    for speed in (10.0, 11.0, 12.192, 13.0):
        op = at.trim(ocp.model, at.Climb(speed=speed, altitude=10.0, climb_angle=0.03),
                     free=["climb_rate"], fix={"throttle": 1.0}, guess=guess)
        rates[speed], guess = (op.outputs["climb_rate"], op.outputs["tip_deflection"]), op
    best = max(r for r, _ in rates.values())
    assert best == pytest.approx(0.536, abs=0.003)
    assert rates[11.0][1] < b.upper < rates[12.192][1]   # full throttle within the bound at 11 m/s
    assert GAIN / best == pytest.approx(37.3, abs=0.3)
    assert ocp.time_bounds[0] < GAIN / best


@pytest.fixture(scope="module")
def solved(climb):
    """The spec's collocation solve (N = 20, degree 9) and its CVODES re-simulation: about 3
    minutes of build, 6 of Ipopt and 1.5 of re-simulation on one core of the 2-core machine."""
    return climb.solve(verify=True)


def test_helios_climb_solves_above_the_excess_power_minimum_with_the_tip_bound_active(climb, solved):
    """The optimum flies the physics of the steady climbs: full throttle, slower than the start
    (about 11.1-11.6 m/s, where full throttle keeps the tip within its bound), the tip bound
    active, and it takes longer than the 37.3 s of a steady climb because it must first slow down
    and finally level off and speed up again (a zoom to 20.16 m at 10.1 m/s, then down to 20 m at
    the start speed), and because the snap-limited throttle needs 8 s from the trim setting to
    full throttle (T = 41.83 s measured, 34 Ipopt iterations)."""
    ocp, sol = climb, solved
    assert ocp.method.intervals == 20 and ocp.method.degree == 9
    assert sol.status == "Solve_Succeeded" and sol.stats["iterations"] < 60
    assert 37.3 < sol.final_time < 43.0                            # s (41.83 s)
    _, tip = sol.sample("tip_deflection", grid="control")
    assert tip.max() == pytest.approx(_tip_bound(ocp).upper, abs=0.01)    # m: the bound binds
    assert tip.max() <= _tip_bound(ocp).upper + 1e-6
    _, thr = sol.sample("throttle", grid="control")
    assert np.mean(thr > 0.999) > 0.6                               # full throttle most of the way
    _, speed = sol.sample("airspeed")
    assert 10.0 <= speed.min() < 11.7 and speed[-1] == pytest.approx(SPEED, abs=1e-6)
    _, t_speed = sol.sample("airspeed", grid="control")
    assert 11.0 < np.median(t_speed) < 11.7                         # m/s: the climb itself
    assert sol.value("altitude") == pytest.approx(GAIN, abs=1e-6)
    assert abs(sol.value("gamma")) < 1e-6 and abs(sol.value("q")) < 1e-6
    # smooth commands: they start at rest from the trim and the symmetric controls stay 0
    for name in ("flap", "throttle"):
        for word in ("rate", "acceleration", "jerk"):
            assert sol.value(f"{word} of {name}", at="start") == 0.0
    assert np.all(sol.sample("aileron")[1] == 0.0) and np.all(sol.sample("yaw")[1] == 0.0)


def test_helios_climb_resimulation_defect_is_below_1e_6_of_the_state_scales(climb, solved):
    """Issue 11: the optimal flap and throttle (C3, their snap piecewise constant) integrated by
    CVODES from the start trim through all 20 intervals without resets reproduce the collocation
    states at every node to 1e-6 of each state's scale ([scales]: 2e-6 1/s for the extension
    rates, 6e-4 1/(m s) for the twist rates, the model's own for the rigid body). With the
    piecewise-linear (rate-limited) commands of the same spec the defect was 0.5 at N = 20,
    degree 5, and the linearised model needs N = 640 for 5e-6 (benchmarks/helios_climb_mesh.py);
    the kinks of such commands excite every structural mode at every node."""
    sol = solved
    v = sol.verification
    assert sol.max_defect <= 1e-6, (sol.max_defect, v["worst_state"])    # 7.3e-7 measured
    # between the collocation points (10 samples per interval of the re-simulation) the tip
    # bound and the throttle's upper bound hold to 1 mm and 1e-3 of full throttle
    assert v["path_violation"] < 1e-3          # m
    assert v["bound_violation"] < 1e-3
