"""Exact linearisation: agreement with central finite differences, Navion modes vs Nelson."""

import numpy as np
import pytest

import aerotrim as at
from aerotrim.aircraft.rigid import from_problem

# Nelson, Flight Stability and Automatic Control (2nd ed.), Navion at 53.64 m/s, sea level
# (../shared/REFERENCES.md section 5): natural frequency (rad/s), damping ratio
NELSON = {"short period": (3.61, 0.695), "phugoid": (0.214, 0.080), "dutch roll": (2.40, 0.20)}
NELSON_ROLL = -8.4      # 1/s
NELSON_SPIRAL = -0.008  # 1/s


def _fd_jacobian(f, z0, h):
    cols = []
    for i in range(len(z0)):
        dz = np.zeros_like(z0)
        dz[i] = h[i]
        cols.append((f(z0 + dz) - f(z0 - dz)) / (2 * h[i]))
    return np.array(cols).T


@pytest.mark.parametrize("condition", [at.LevelFlight(speed=53.64),
                                       at.Turn(speed=53.64, altitude=500.0, bank_angle=0.5)])
def test_linearisation_matches_central_finite_differences(navion, condition):
    op = at.trim(navion, condition)
    lin = at.linearize(navion, op)
    f = lambda x, u: np.array(navion.dynamics(x, u, op.p)).ravel()
    hx = np.array([max(1e-4 * abs(v), 1e-6) for v in op.x])
    hu = np.full(navion.nu, 1e-6)
    A_fd = _fd_jacobian(lambda x: f(x, op.u), op.x, hx)
    B_fd = _fd_jacobian(lambda u: f(op.x, u), op.u, hu)
    scale = np.max(np.abs(lin.A))
    assert np.max(np.abs(lin.A - A_fd)) / scale < 1e-6
    assert np.max(np.abs(lin.B - B_fd)) / np.max(np.abs(lin.B)) < 1e-6
    h = lambda x: np.array(navion.outputs(x, op.u, op.p)).ravel()
    C_fd = _fd_jacobian(h, op.x, hx)
    assert np.max(np.abs(lin.C - C_fd)) / np.max(np.abs(lin.C)) < 1e-6


@pytest.mark.parametrize("mode", sorted(NELSON))
def test_navion_oscillatory_modes_within_3_percent_of_nelson(navion, navion_trim, mode):
    m = at.linearize(navion, navion_trim).modes.by_name(mode)
    wn, zeta = NELSON[mode]
    assert m.natural_frequency == pytest.approx(wn, rel=0.03)
    assert m.damping_ratio == pytest.approx(zeta, rel=0.03)


def test_navion_roll_and_spiral_match_nelson(navion, navion_trim):
    modes = at.linearize(navion, navion_trim).modes
    assert modes.by_name("roll subsidence").eigenvalue.real == pytest.approx(NELSON_ROLL, rel=0.03)
    spiral = modes.by_name("spiral").eigenvalue.real
    assert spiral < 0 and 0.1 < spiral / NELSON_SPIRAL < 10.0   # sign and order of magnitude


def test_euler_and_quaternion_models_give_the_same_modes(navion, navion_trim):
    acq = from_problem(at.problems.read_problem("navion"), attitude="quaternion")
    linq = at.linearize(acq, at.trim(acq, at.LevelFlight(speed=53.64)))
    assert linq.A.shape == (12, 12) and linq.eliminated == ["q0"]
    lin = at.linearize(navion, navion_trim)
    for name in ("short period", "phugoid", "dutch roll", "roll subsidence", "spiral"):
        assert linq.modes.by_name(name).eigenvalue == pytest.approx(
            lin.modes.by_name(name).eigenvalue, rel=1e-9, abs=1e-12)


def test_mode_names_survive_a_real_short_period(navion, navion_trim):
    # a strongly damped pitch (large Cm_q) splits the short period into two real roots;
    # they must still be called short period, and the phugoid must keep its name
    lin = at.linearize(navion, at.trim(navion, at.LevelFlight(speed=53.64),
                                       parameters={"Cm_q": -60.0}))
    names = lin.modes.names()
    sp = [m for m in lin.modes if m.name == "short period"]
    assert len(sp) == 2 and all(not m.is_oscillatory for m in sp)
    assert "phugoid" in names and "dutch roll" in names


def test_statespace_subsets_are_python_control_systems(navion, navion_trim):
    lin = at.linearize(navion, navion_trim)
    lon = lin.statespace("longitudinal")
    assert lon.state_labels == ["u", "w", "q", "theta"]
    assert lon.input_labels == ["elevator", "throttle"]
    ev_sub = np.sort_complex(np.linalg.eigvals(lon.A))
    sp, ph = lin.modes.by_name("short period").eigenvalue, lin.modes.by_name("phugoid").eigenvalue
    # the 4-state longitudinal block reproduces the full model's modes closely (altitude coupling only)
    for ev in (sp, ph):
        assert np.min(np.abs(ev_sub - ev)) < 0.01 * abs(ev)
    full = lin.statespace()
    assert "alpha" in full.output_labels and full.nstates == 12


def test_eigenvector_table_is_normalised_to_the_largest_component(navion, navion_trim):
    m = at.linearize(navion, navion_trim).modes.by_name("dutch roll")
    comps = m.components()
    assert comps[0][1] == pytest.approx(1.0) and comps[0][2] == pytest.approx(0.0, abs=1e-9)
    assert comps[0][0] == "v"   # the dutch roll is sideslip-dominated
    assert m.period == pytest.approx(2 * np.pi / m.eigenvalue.imag)
    assert m.time_to_half == pytest.approx(np.log(2) / -m.eigenvalue.real)


def test_descriptor_form_eliminates_a_massless_node_exactly():
    """Two springs in series with a massless node between them (its derivative appears in no
    equation: a singular dF/dxdot). The linearisation eliminates the node and gives the series
    stiffness k1 k2 / (k1 + k2): omega^2 = k1 k2 / ((k1 + k2) m), node at k1 / (k1 + k2) x1."""
    k1, k2, mass = 3.0, 6.0, 2.0
    m = at.Model("series_springs")
    x1, v1 = m.state("x1", "m"), m.state("v1", "m/s")
    x2 = m.state("x2", "m", "massless node")
    F = m.control("F", "N")
    m.set_der(x1, v1)
    m.set_der(v1, (F - k1 * (x1 - x2)) / mass)
    m.set_implicit([x2], [k1 * (x1 - x2) - k2 * x2])
    m.output("node", x2, "m")
    z = np.zeros(3)
    lin = at.linearize(m, None, x=z, u=[0.0], p=[], xdot=z)
    assert lin.state_names == ["x1", "v1"] and lin.eliminated == ["x2"]
    omega2 = k1 * k2 / ((k1 + k2) * mass)
    assert np.sort(np.abs(lin.eigenvalues.imag)) == pytest.approx([omega2 ** 0.5] * 2, rel=1e-12)
    assert lin.C[0] == pytest.approx([k1 / (k1 + k2), 0.0], abs=1e-14)
    assert lin.B[:, 0] == pytest.approx([0.0, 1 / mass], abs=1e-14)
