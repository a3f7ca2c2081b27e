"""Composition by signal name: the Navion as rigid body + stability-derivative aerodynamics + engine.

The reference values in tests/data/navion_monolithic_reference.json were computed with the
monolithic rigid_aircraft() of aerotrim 0.1.0 (commit 28128f1, before the aircraft was composed from
parts): the composed model must give the same trims and eigenvalues to 1e-10.
"""

import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import aerotrim as at
from aerotrim.aircraft.rigid_body import FLIGHT, rigid_body
from aerotrim.compose import connect

REF = json.loads((Path(__file__).parent / "data" / "navion_monolithic_reference.json").read_text())
CONDITIONS = {
    "level": at.LevelFlight(speed=53.64, altitude=0.0),
    "climb": at.Climb(speed=50.0, altitude=1000.0, climb_angle=0.05),
    "turn": at.Turn(speed=53.64, altitude=1000.0, bank_angle=0.5236),
    "pullup": at.PullUp(speed=53.64, altitude=0.0, load_factor=2.5),
}


@pytest.mark.parametrize("attitude", ["euler", "quaternion"])
def test_composed_navion_reproduces_the_monolithic_trims_and_eigenvalues_to_1e_10(attitude):
    ac = at.load("navion", attitude=attitude)
    assert ac.unconnected == ("elevator", "aileron", "rudder", "throttle")
    for name, cond in CONDITIONS.items():
        ref = REF[f"{attitude}:{name}"]
        op = at.trim(ac, cond)
        for k, v in ref["states"].items():
            assert op.states[k] == pytest.approx(v, abs=1e-10 * max(1.0, abs(v))), (name, k)
        for k, v in ref["controls"].items():
            assert op.controls[k] == pytest.approx(v, abs=1e-10), (name, k)
        ev = np.sort_complex(at.linearize(ac, op).eigenvalues)
        ev_ref = np.array(ref["eig_re"]) + 1j * np.array(ref["eig_im"])
        assert np.max(np.abs(ev - ev_ref)) < 1e-10, name


def test_rigid_body_publishes_the_flight_signals_conditions_use():
    ac = at.load("navion")
    assert ac.flight == FLIGHT
    for n in FLIGHT.summary_outputs + (FLIGHT.climb_rate, FLIGHT.phi_dot, FLIGHT.theta_dot):
        assert n in ac.output_names
    assert ac.disturbance_names == ["wind_north", "wind_east", "wind_down"]
    assert [p.name for p in ac.wind_points] == ["reference_point"]


def _mass_spring(name, k):
    m = at.Model(name)
    x = m.state("x_" + name, "m")
    v = m.state("v_" + name, "m/s")
    F = m.control("F_" + name, "N")
    m.set_der(x, v)
    m.set_der(v, F - k * x)
    m.output("pos_" + name, x, "m")
    return m


def test_summed_and_negated_sources_and_unconnected_controls_are_reported():
    a, b = _mass_spring("a", 1.0), _mass_spring("b", 4.0)
    # a is pushed by b's position minus its own: a spring of stiffness 1 between them
    m = connect([a, b], connections={"F_a": ["pos_b", "-a.pos_a"]}, name="pair")
    assert m.unconnected == ("F_b",)
    xd = np.array(m.dynamics([0.3, 0.0, 0.5, 0.0], [0.0], [])).ravel()
    assert xd[1] == pytest.approx(-1.0 * 0.3 + (0.5 - 0.3))
    assert xd[3] == pytest.approx(-4.0 * 0.5)


def test_an_algebraic_loop_is_refused_with_the_signals_named():
    a = at.Model("a")
    a.state("s", "-")
    ua = a.control("ua")
    a.set_der("s", -a.expr("s"))
    a.output("ya", ua + 1.0)
    b = at.Model("b")
    b.state("t", "-")
    ub = b.control("ub")
    b.set_der("t", -b.expr("t"))
    b.output("yb", 2.0 * ub)
    with pytest.raises(at.InputError, match="algebraic loop"):
        connect([a, b], connections={"ua": "yb", "ub": "ya"})


def test_shared_parameters_must_agree_and_unknown_signals_are_named():
    a, b = _mass_spring("a", 1.0), _mass_spring("b", 1.0)
    a.parameter("g", 9.81)
    b.parameter("g", 9.80665)
    with pytest.raises(at.InputError, match="parameter g"):
        connect([a, b])
    with pytest.raises(at.InputError, match="pos_c"):
        connect([_mass_spring("a", 1.0), _mass_spring("b", 1.0)], connections={"F_a": "pos_c"})


def test_rigid_body_with_the_reference_point_off_the_cg_moves_the_cg_like_a_particle():
    """Newton: a force through the centre of mass accelerates it at F/m and turns nothing, wherever
    the body reference point is; here O is 1.5 m ahead of the CG and the force is applied at the CG
    (moment about O = c x F)."""
    c = np.array([-1.5, 0.0, 0.2])
    body = rigid_body(mass=100.0, Ixx=10.0, Iyy=40.0, Izz=45.0, cg=c, gravity=0.0)
    F = np.array([50.0, -20.0, 30.0])
    u = np.concatenate([F, np.cross(c, F)])
    x = body.state_vector({"u": 0.0})
    xd = np.array(body.dynamics(x, u, body.parameter_values)).ravel()
    assert np.allclose(xd[:3], F / 100.0, atol=1e-12)
    assert np.allclose(xd[3:6], 0.0, atol=1e-12)


def test_a_state_published_also_as_an_output_is_one_source():
    """The rigid body's Euler angles are states and outputs of the same name: connecting to
    ``theta`` takes the state, without asking to qualify it."""
    body = rigid_body("body", mass=100.0, Ixx=10.0, Iyy=40.0, Izz=45.0)
    probe = at.Model("probe")
    probe.state("s", "-")
    th = probe.control("theta_in", "rad")
    probe.set_der("s", th)
    m = connect([body, probe], connections={"theta_in": "theta"}, auto=True)
    x = m.state_vector({"theta": 0.25})
    u = np.zeros(m.nu)
    xd = np.array(m.dynamics(x, u, m.parameter_values)).ravel()
    assert xd[m.state_index("s")] == pytest.approx(0.25)
