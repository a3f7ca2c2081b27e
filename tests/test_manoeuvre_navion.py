"""Navion manoeuvre library (issue 5 acceptance): each problem file converges from its start trim,
respects every bound and path constraint at the solution and in a CVODES re-simulation, ends in
the requested trim, and plots.

Physics checks: the pull-up ends in a 10 deg steady climb at 53.64 m/s; the roll reaches 60 deg of
bank; the turn reversal ends in a coordinated (zero sideslip) 30 deg left turn at 200 m. Interval
counts are modest here (the benchmark runs the large ones); the defect tolerance 1e-4 of the state
scale is the issue's acceptance figure.
"""

import math

import numpy as np
import pytest

import aerotrim as at

N = 30
# Path constraints hold at the nodes and collocation points; between them the re-simulated
# trajectory may exceed a bound by an amount that vanishes with the interval length (about 4e-3
# in g or rad at N = 30, 1.4e-4 at N = 100 for the roll). 1 % of the bound scale is allowed here.
PATH_TOL = 1e-2


def solve(name):
    ocp = at.load(f"manoeuvres/{name}")
    return ocp, ocp.solve(at.Collocation(intervals=N, degree=3, scheme="radau"))


def check_common(ocp, sol, tmp_path):
    assert sol.success
    assert sol.max_defect < 1e-4
    assert sol.verification["bound_violation"] < 1e-6
    assert sol.verification["path_violation"] < PATH_TOL
    # bounds at the solution's grid points
    for b in ocp.paths:
        name = b.label.replace("bound on ", "")
        _, y = sol.sample(name, grid="control")
        assert np.all(y >= b.lower - 1e-6) and np.all(y <= b.upper + 1e-6), name
    for name, (lo, hi) in ocp.rate_bounds.items():
        _, r = sol.sample("rate of " + name)
        assert np.all(r >= lo - 1e-8) and np.all(r <= hi + 1e-8)
    # starts in the trim: the initial state is the trim state
    assert np.allclose(sol.Z[:ocp.model.nx, 0], ocp.start_trim.x, atol=1e-9)
    png = tmp_path / "plot.png"
    sol.plot(png)
    assert png.stat().st_size > 10_000


def test_navion_pullup_ends_in_a_10_deg_climb_within_the_load_limit(tmp_path):
    ocp, sol = solve("navion_pullup")
    check_common(ocp, sol, tmp_path)
    assert sol.value("gamma") == pytest.approx(math.radians(10), abs=1e-6)
    assert sol.value("airspeed") == pytest.approx(53.64, abs=1e-6)
    assert sol.value("q") == pytest.approx(0.0, abs=1e-6)         # steady at the end
    _, n = sol.sample("load_factor", grid="control")
    assert 2.49 < n.max() <= 2.5 + 1e-6                            # the load limit is active
    assert 0.5 < sol.final_time < 3.0


def test_navion_roll_reaches_60_deg_bank_and_returns_to_wings_level(tmp_path):
    ocp, sol = solve("navion_roll")
    check_common(ocp, sol, tmp_path)
    _, phi = sol.sample("phi")
    assert phi[N // 2] >= math.radians(60) - 1e-6
    assert sol.value("phi") == pytest.approx(0.0, abs=1e-6)
    assert sol.value("p") == pytest.approx(0.0, abs=1e-6)
    # rate-limited ailerons: 2 x 0.35 rad at 1 rad/s takes 0.7 s at least per reversal
    assert sol.final_time > 1.4


def test_navion_turn_reversal_ends_in_a_coordinated_left_turn_at_200_m(tmp_path):
    ocp, sol = solve("navion_turn_reversal")
    check_common(ocp, sol, tmp_path)
    assert ocp.start_trim.outputs["phi"] == pytest.approx(math.radians(30), abs=1e-6)
    assert sol.value("phi") == pytest.approx(math.radians(-30), abs=1e-6)
    assert sol.value("beta") == pytest.approx(0.0, abs=1e-6)
    assert sol.value("altitude") == pytest.approx(200.0, abs=1e-6)
    # it is the steady turn that trim finds independently for the end condition
    end = at.trim(ocp.model, at.Turn(speed=53.64, altitude=200.0, bank_angle=-0.523599))
    for name in ("psi_dot", "alpha", "load_factor", "airspeed"):
        assert sol.value(name) == pytest.approx(end.outputs[name], abs=1e-6), name
    for name in ("p", "q", "r", "u", "v", "w", "theta"):
        assert sol.value(name) == pytest.approx(end.states[name], abs=1e-5), name


def test_the_start_trim_uses_the_specs_parameters(load_edited):
    """A spec's [parameters] apply to its [start] trim as to the manoeuvre: a heavier Navion
    (1500 kg instead of 12224 N / g = 1246.5 kg) starts from the trim of that mass (a larger
    angle of attack at the same speed), not from the default aircraft's."""
    light = at.load("manoeuvres/navion_pullup")
    heavy = load_edited("manoeuvres/navion_pullup", "[start]", "[parameters]\nmass = 1500.0\n\n[start]")
    k = heavy.model.parameter_names.index("mass")
    assert heavy.start_condition.p[k] == pytest.approx(1500.0)
    assert heavy.start_condition.outputs["alpha"] > light.start_condition.outputs["alpha"] + 0.005
