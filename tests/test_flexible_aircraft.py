"""Free-flying very flexible aircraft: the Helios-like flying wing of seed 001 (W. Su, UM/NAST,
"Complete-aircraft dynamics model"; Patil & Hodges, J. Aircraft 43(6), 2006), REFERENCES.md
section 4: trim against the payload at 12.192 m/s, sea level, flexible and rigid."""

import numpy as np
import pytest

import aerotrim as at
from aerotrim.aircraft.flexible import FlexibleAircraft, trim, trim_payload
from aerotrim.errors import InputError

# REFERENCES.md section 4 (seed 001): payload (kg) -> (AoA, flap) of the flexible aircraft (deg)
FLEXIBLE = {1.6: (3.07, 5.96), 72.0: (3.53, 5.67), 129.0: (3.92, 4.90), 180.0: (4.41, 3.74),
            226.0: (4.92, 0.44)}
RIGID = {2.3: 3.12, 102.0: 3.74, 223.0: 4.56}
LEVEL = at.LevelFlight(speed=12.192, altitude=0.0)


@pytest.fixture(scope="module")
def helios():
    # 2 elements per 12.192 m panel keep the test short; 4 (the default) moves AoA by < 0.07 deg
    return at.load("helios", elements=2)


def test_helios_model_numbers(helios):
    """Every mass of REFERENCES.md section 4: wing 8.929 kg/m over 73.152 m plus the pods
    (27.22 + 2 x 22.68 kg) is seed 001's empty gross mass of 726 kg; payload is a parameter."""
    ac = helios
    assert isinstance(ac, FlexibleAircraft)
    x, u, p = ac.state_vector(), ac.control_vector(), ac.parameter_values
    y = dict(zip(ac.output_names, np.asarray(ac.outputs(x, u, p)).ravel()))
    assert y["total_mass"] == pytest.approx(8.929 * 73.152 + 27.22 + 2 * 22.68, rel=1e-9)
    assert y["total_mass"] == pytest.approx(726.0, abs=0.5)
    p2 = ac.parameter_vector({"payload": 100.0})
    y2 = dict(zip(ac.output_names, np.asarray(ac.outputs(x, u, p2)).ravel()))
    assert y2["total_mass"] - y["total_mass"] == pytest.approx(100.0)
    for name in ("airspeed", "alpha", "beta", "load_factor", "gamma", "climb_rate", "phi", "theta",
                 "psi", "phi_dot", "theta_dot", "psi_dot", "tip_deflection", "thrust"):
        assert name in ac.output_names
    assert ac.control_names == ["flap", "aileron", "throttle", "yaw"]
    assert ac.flight.attitude == "quaternion" and ac.invariant_names == ["quaternion_norm"]
    # one wind point per lifting strip (6 members x 2 elements) and per pod
    assert len(ac.wind_points) == 12 + 3
    assert ac.structure.members[2].dihedral == pytest.approx(np.radians(10.0))


def test_problem_file_is_strict(load_edited):
    with pytest.raises(InputError, match="thrust_max"):
        load_edited("helios", "thrust_max = 100.0", "thrust_maximum = 100.0")


def test_trim_against_payload_flexible_and_rigid(helios):
    """Seed 001 / REFERENCES.md section 4: continuation along the payload (each trim warm-started
    from the last); flexible AoA within 0.3 deg and flap within 1.0 deg of the table; the same
    aircraft made rigid (stiffness x 1e4) within 0.2 deg of 3.12 / 3.74 / 4.56 deg; thrust about
    37 N per motor (15 %)."""
    payloads = [0.0, 1.6, 25.0, 50.0, 72.0, 100.0, 129.0, 155.0, 180.0, 205.0, 226.0, 227.0]
    ops = trim_payload(helios, LEVEL, payloads)
    for m, op in zip(payloads, ops):
        assert op.max_residual < 1e-10
        assert op.outputs["airspeed"] == pytest.approx(12.192, abs=1e-9)
        assert op.outputs["thrust"] / 5 == pytest.approx(37.0, rel=0.15)
        assert abs(op.controls["aileron"]) < 1e-9 and abs(op.outputs["beta"]) < 1e-9
        if m in FLEXIBLE:
            aoa, flap = FLEXIBLE[m]
            assert np.degrees(op.outputs["alpha"]) == pytest.approx(aoa, abs=0.3)
            assert np.degrees(op.controls["flap"]) == pytest.approx(flap, abs=1.0)
    assert max(op.iterations for op in ops[1:]) <= 10          # warm-started from the neighbour
    tips = [op.outputs["tip_deflection"] for op in ops]
    assert np.all(np.diff(tips) > 0) and tips[-1] > 5.0           # the wing bends up with payload

    rigid = trim_payload(helios, LEVEL, [0.0] + list(RIGID), parameters={"stiffness_scale": 1e4})
    for m, op in zip([0.0] + list(RIGID), rigid):
        if m in RIGID:
            assert np.degrees(op.outputs["alpha"]) == pytest.approx(RIGID[m], abs=0.2)
        assert abs(op.outputs["tip_deflection"]) < 1e-3


def test_steady_trim_is_square_and_holds(helios):
    """The trim adds der = 0 of the strains, strain rates and inflow (the elastic part of
    'steady'); the result is an equilibrium of the full model: xdot = 0 except the position."""
    op = trim(helios, LEVEL, parameters={"payload": 50.0})
    assert op.solver.startswith("newton")
    xdot = np.asarray(helios.dynamics(op.x, op.u, op.p)).ravel()
    moving = {helios.state_index("north")}
    rest = [i for i in range(helios.nx) if i not in moving]
    assert np.max(np.abs(xdot[rest])) < 1e-8
    assert xdot[helios.state_index("north")] == pytest.approx(12.192, rel=1e-9)


def test_plain_at_trim_finds_the_same_steady_trim(helios):
    """``at.trim(model, at.LevelFlight(...))`` works unchanged: the flight condition holds every
    non-kinematic state steady (strains, strain rates, inflow too), so the plain trim is the square
    Newton problem, and it equals Ipopt's solution of the same equations (72 kg, REFERENCES.md)."""
    plain = at.trim(helios, LEVEL, parameters={"payload": 72.0})
    ipopt = trim(helios, LEVEL, parameters={"payload": 72.0}, method="ipopt")
    assert plain.solver.startswith("newton") and ipopt.solver == "ipopt"
    assert plain.outputs["alpha"] == pytest.approx(ipopt.outputs["alpha"], abs=1e-8)
    assert plain.controls["flap"] == pytest.approx(ipopt.controls["flap"], abs=1e-8)
    xdot = np.asarray(helios.dynamics(plain.x, plain.u, plain.p)).ravel()
    assert np.max(np.abs(xdot[[helios.state_index(s) for s in helios.elastic_states]])) < 1e-9
    assert np.degrees(plain.outputs["alpha"]) == pytest.approx(3.53, abs=0.3)
