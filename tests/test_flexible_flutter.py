"""Flutter of a free-flying flexible aircraft with rigid-body degrees of freedom held (seed 001,
W. Su / UM NAST, "Comparison of flutter modes with rigid-body constraints": fully constrained,
+ plunge, + pitch and plunge, free flight; all cases trimmed).

References: the clamped Patil HALE wing, REFERENCES.md section 3 (Patil, Hodges & Cesnik,
J. Aircraft 38(1), 2001): linear (undeformed) flutter 32.21 m/s at 22.61 rad/s; aerotrim's own
clamped analysis of the same discretisation (:func:`aerotrim.nonlinear_flutter`)."""

import json
import tomllib

import numpy as np
import pytest

import aerotrim as at
from aerotrim.aircraft import flexible_problem
from aerotrim.aircraft.flexible_flutter import (SEED001_CASES, constrained_system, constraint_set,
                                                flutter_table, undeformed_state)
from aerotrim.atmosphere import density
from aerotrim.errors import InputError

#: the altitude where aerotrim's ISA density is Patil's 0.0889 kg/m^3 ("20 km")
ALTITUDE = 19938.0


def _flying_wing_data():
    data = tomllib.load(open(at.problems.problem_path("patil_flying_wing"), "rb"))
    data["elements"] = 4
    return data


def test_constraint_names_are_checked_and_named_in_the_error():
    assert constraint_set("all") == ("surge", "sway", "plunge", "roll", "pitch", "yaw")
    assert constraint_set(()) == () and constraint_set(None) == ()
    assert constraint_set(["pitch", "plunge"]) == ("plunge", "pitch")
    ac = at.load("patil_flying_wing", elements=2)
    for bad in ("heave", ("pitch", "twist"), 3):
        with pytest.raises(InputError) as e:
            at.flutter(ac, constrain=bad, speeds=(20.0, 30.0, 3))
        msg = str(e.value)
        assert "constrain" in msg and "plunge" in msg and "'all'" in msg
    with pytest.raises(InputError, match="aero"):
        at.flutter(ac, aero="theodorsen", speeds=(20.0, 30.0, 3))


def test_free_aircraft_with_1e6_body_reproduces_clamped_patil_wing_flutter_patil_2001():
    """Two Patil wings on a centre body whose mass and inertia are 1e6 times the problem file's
    (10 kg -> 1e7 kg): free in flight, the body is a clamp, so the flutter of the clamped wing
    (REFERENCES.md section 3: 32.21 m/s at 22.61 rad/s) is reproduced within 1 %. With that body
    the aircraft cannot be trimmed in level flight: the state is the gravity-free (g = 0),
    drag-free (cd0 = 0, as the clamped problem) undeformed straight and level flight at zero angle
    of attack, an exact equilibrium, the reference state of the clamped linear flutter. The same
    aircraft with all six rigid-body DOFs held gives the clamped wing too."""
    data = _flying_wing_data()
    data["body"]["mass"] *= 1e6
    data["body"]["inertia"] = [1e6 * J for J in data["body"]["inertia"]]
    for m in data["member"]:
        m["aero"]["cd0"] = 0.0
    ac = flexible_problem.from_problem(data)
    state = lambda v: undeformed_state(ac, v, ALTITUDE, {"g": 0.0})
    trims = {}
    free = at.flutter(ac, constrain=(), speeds=(28.0, 36.0, 5), condition=state, trims=trims)
    held = at.flutter(ac, constrain="all", speeds=(28.0, 36.0, 5), condition=state, trims=trims)
    # aerotrim's clamped wing, same discretisation (4 elements, Peters 6), same density
    wing = at.load("patil_hale_wing_nonlinear", elements=4)
    clamped = at.nonlinear_flutter(wing, speeds=(28.0, 36.0, 5), density=float(density(ALTITUDE)))
    assert clamped.flutter_speed == pytest.approx(32.21, rel=0.01)
    assert free.flutter_speed == pytest.approx(clamped.flutter_speed, rel=0.01)
    assert free.flutter_frequency == pytest.approx(clamped.flutter_frequency, rel=0.01)
    assert free.flutter_speed == pytest.approx(32.21, rel=0.01)
    assert free.flutter_frequency == pytest.approx(22.61, rel=0.02)
    assert held.flutter_speed == pytest.approx(clamped.flutter_speed, rel=2e-3)
    assert free.flutter_mode.startswith("wing torsion")
    assert free.constrain == () and held.constrain == constraint_set("all")
    # a gravity-loaded undeformed state is no equilibrium: a named error
    with pytest.raises(InputError, match="undeformed_state"):
        undeformed_state(ac, 30.0, ALTITUDE)


@pytest.fixture(scope="module")
def flying_wing_table():
    ac = at.load("patil_flying_wing", elements=4)
    trims = {}
    return ac, dict(flutter_table(ac, (24.0, 34.0, 6), trims=trims)), trims


def test_patil_flying_wing_flutter_with_rigid_body_constraints_seed_001_table(flying_wing_table):
    """The four cases of seed 001's table, each trimmed in level flight at 19.94 km. Found (not
    seed 001's ordering, which is for a blended wing body): the first flutter of the constrained
    aircraft is an antisymmetric wing torsion-bending mode (the two wings flutter in opposition),
    which the symmetric plunge and pitch freedoms do not touch: fully constrained = + plunge =
    + pitch and plunge (29.2 m/s, 2.21 Hz at 4 elements per wing; 25.8 m/s, 2.38 Hz at the
    problem's 8). Free flight frees roll and yaw, which couple with that mode: no elastic root
    crosses below 34 m/s; a roll-coupled mode near 3.4 Hz (more body than strain kinetic energy,
    so a rigid-body mode by the naming rule, but with strain energy about 60 % of its kinetic
    energy) crosses at about 31.8 m/s: a rigid-body crossing, or body-coupled flutter with
    ``coupled_share``."""
    ac, rows, trims = flying_wing_table
    r_all, r_pl, r_pp, r_free = (rows[name] for name, _ in SEED001_CASES)
    assert 26.0 < r_all.flutter_speed < 32.0
    assert r_all.flutter_mode.startswith("wing torsion")
    for r in (r_pl, r_pp):
        assert r.flutter_speed == pytest.approx(r_all.flutter_speed, rel=2e-3)
        assert r.flutter_frequency == pytest.approx(r_all.flutter_frequency, rel=2e-3)
    # the flutter mode of the + pitch and plunge case is antisymmetric: it leaves the free plunge
    # and pitch at rest (the strains of a symmetric mode would move them)
    sys = constrained_system(ac, trims[r_pp.flutter_speed], r_pp.constrain)
    m = min((q for q in sys.modes() if q.kind == "elastic"),
            key=lambda q: abs(q.eigenvalue.imag - r_pp.flutter_frequency) + abs(q.eigenvalue.real))
    v = dict(zip(sys.state_names, m.raw))
    big = max(abs(v["right_wing_e3_twist_dot"]), abs(v["right_wing_e3_flap_dot"]))
    assert max(abs(v[s]) for s in ("v_up", "q", "theta", "altitude")) < 1e-8 * big
    assert r_free.flutter_speed is None
    assert r_all.flutter_frequency_hz == pytest.approx(r_all.flutter_frequency / (2 * np.pi))
    assert json.loads(r_all.to_json())["constrain"] == list(constraint_set("all"))
    # counted as body-freedom flutter (strain energy >= 25 % of its kinetic energy), the
    # roll-coupled free-flight mode crosses above the constrained flutter speed, near 3.4 Hz
    coupled = [c for c in r_free.rigid_crossings if c["strain_energy_ratio"] > 0.25]
    assert coupled and min(c["speed"] for c in coupled) > r_all.flutter_speed
    bff = at.flutter(ac, constrain=(), speeds=(24.0, 34.0, 6), trims=trims, coupled_share=0.25)
    assert bff.flutter_kind == "body-coupled" and bff.flutter_speed > r_all.flutter_speed
    assert 2.5 < bff.flutter_frequency_hz < 4.0


@pytest.fixture(scope="module")
def helios():
    # 2 elements per panel keep the test short (as the other Helios tests)
    return at.load("helios", elements=2)


def test_helios_free_flight_constraint_is_the_plain_eigen_analysis_and_all_leaves_no_rigid_modes(
        helios):
    """Helios at 12.192 m/s, sea level (REFERENCES.md section 4): ``constrain=()`` has exactly the
    roots of ``at.linearize`` about the same trim (the quaternion norm eliminated the same way);
    ``"all"`` (held at the trim) leaves the strains, their rates and no rigid-body mode; holding
    the plunge and pitch keeps the state count of the other cases in between."""
    ac = helios
    op = at.trim(ac, at.LevelFlight(speed=12.192, altitude=0.0))
    lin = at.linearize(ac, op)
    free = constrained_system(ac, op, ())
    a, b = np.sort_complex(free.eigenvalues), np.sort_complex(lin.eigenvalues)
    assert free.state_names == lin.state_names
    assert np.max(np.abs(a - b) / np.maximum(np.abs(b), 1.0)) < 1e-8
    held = constrained_system(ac, op, "all")
    assert sorted(held.state_names) == sorted(ac.elastic_states)
    modes = held.modes()
    assert modes and all(m.kind == "elastic" for m in modes)
    counts = [len(constrained_system(ac, op, c).state_names) for _, c in SEED001_CASES]
    assert counts == [len(ac.elastic_states), len(ac.elastic_states) + 2,
                      len(ac.elastic_states) + 4, len(lin.state_names)]


def test_helios_has_no_flutter_up_to_60_m_s_in_any_constraint_case(helios):
    """Helios (payload 0, sea level, thrust_max raised to 1000 N per motor so that the throttle
    trims beyond 19 m/s): no elastic root crosses in any of seed 001's four cases up to 60 m/s
    (scanned); the constrained (not free) aircraft has a slow real wing-bending root crossing
    zero near 21 m/s (reported as divergence)."""
    ac = helios
    par = {f"{e.name}_thrust_max": 1000.0 for e in ac.engines}
    rows = dict(flutter_table(ac, (12.192, 60.0, 5), parameters=par))
    for name, r in rows.items():
        assert r.flutter_speed is None, name
        assert r.speeds[-1] == 60.0 and r.trim_limit is None
    assert rows["free flight"].divergence_speed is None


def test_repeated_real_roots_of_the_two_wings_are_divergence_not_flutter():
    """At 4 elements per panel the clamped Helios has a repeated real bending root (left and
    right wing) that crosses zero near 21 m/s. The eigensolver returns the pair with an imaginary
    part of 1e-10 |s|; counted as oscillatory its damping g is +-2, and the crossing was reported
    as a flutter of 0 Hz at 21.1 m/s on one speed grid and as a 0.39 Hz flutter at 24 m/s on
    another. It is a divergence, at the same speed on both grids."""
    ac = at.load("helios", elements=4)
    par = {f"{e.name}_thrust_max": 1000.0 for e in ac.engines}
    trims = {}
    results = [at.flutter(ac, constrain="all", speeds=(12.192, 60.0, n), parameters=par,
                          trims=trims) for n in (17, 9)]   # the 9-point speeds are among the 17
    for r in results:
        assert r.flutter_speed is None
        assert r.divergence_speed == pytest.approx(21.14, abs=0.05)
    assert results[0].divergence_speed == pytest.approx(results[1].divergence_speed, abs=0.02)


def test_held_attitude_is_exact_for_quaternion_and_euler_attitude_states():
    """Holding pitch (and roll, yaw) changes the quaternion perturbation to Euler perturbations by
    the exact Jacobian of the Euler outputs: the same aircraft with quaternion or 3-2-1 Euler
    attitude states has the same roots in every case of seed 001's table (1e-9)."""
    roots = {}
    for attitude in ("quaternion", "euler"):
        ac = at.load("patil_flying_wing", elements=2, inflow_states=1, attitude=attitude)
        op = at.trim(ac, at.LevelFlight(speed=25.0, altitude=ALTITUDE))
        assert op.outputs["theta"] > 0.01            # a trim pitch angle that couples the axes
        for name, held in SEED001_CASES:
            roots[attitude, name] = np.sort_complex(constrained_system(ac, op, held).eigenvalues)
    for name, _ in SEED001_CASES:
        a, b = roots["quaternion", name], roots["euler", name]
        assert np.max(np.abs(a - b) / np.maximum(np.abs(b), 1.0)) < 1e-9, name
