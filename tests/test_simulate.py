"""at.simulate on explicit and implicit models, with control laws and gust fields."""

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import expm

import aerotrim as at


def _mass_spring(implicit=False, k=4.0, mass=2.0):
    m = at.Model("mass_spring")
    x = m.state("x", "m")
    v = m.state("v", "m/s")
    F = m.control("F", "N")
    m.set_der(x, v)
    if implicit:
        m.set_implicit([v], [mass * m.der(v) + k * x - F])
    else:
        m.set_der(v, (F - k * x) / mass)
    m.output("energy", 0.5 * mass * v**2 + 0.5 * k * x**2, "J")
    return m


@pytest.mark.parametrize("implicit", [False, True])
@pytest.mark.parametrize("method", ["cvodes", "idas", "midpoint"])
def test_free_oscillator_follows_the_analytic_cosine(implicit, method):
    """x(t) = x0 cos(omega t), omega = sqrt(k/m): undamped oscillator, closed form."""
    m = _mass_spring(implicit)
    r = at.simulate(m, {"x": 0.1}, 5.0, points=101, method=method, dt=1e-3, tolerance=1e-10)
    omega = np.sqrt(4.0 / 2.0)
    tol = 1e-7 if method != "midpoint" else 2e-6   # mid-point: O((omega dt)^2) phase error
    assert np.max(np.abs(r["x"] - 0.1 * np.cos(omega * r.t))) < tol
    # the mid-point rule conserves the energy of a linear undamped system exactly
    assert np.ptp(r["energy"]) < (1e-10 if method == "midpoint" else 1e-6) * r["energy"][0]


def _piecewise_linear_response(A, B, x0, times, u_of_t):
    """Exact response of x' = A x + B u for u constant on each output interval (its midpoint value)."""
    n, nu = B.shape
    M = np.zeros((n + nu, n + nu))
    M[:n, :n], M[:n, n:] = A, B
    E = expm(M * (times[1] - times[0]))            # uniform output grid
    xs = [x0]
    for t0, t1 in zip(times[:-1], times[1:]):
        u = u_of_t(0.5 * (t0 + t1))
        xs.append(E[:n, :n] @ xs[-1] + E[:n, n:] @ u)
    return np.array(xs)


def test_navion_elevator_doublet_equals_the_linear_model_within_1_percent():
    ac = at.load("navion")
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=1000.0))
    lin = at.linearize(ac, op)
    amp = np.radians(0.1)

    def doublet(t):
        return ca.if_else(t < 1.0, 0.0, ca.if_else(t < 2.0, amp, ca.if_else(t < 3.0, -amp, 0.0)))

    de0 = op.controls["elevator"]
    r = at.simulate(ac, op, 20.0, points=401, controls={"elevator": lambda t: de0 + doublet(t)})
    ie = lin.input_names.index("elevator")
    xl = _piecewise_linear_response(lin.A, lin.B[:, [ie]], np.zeros(len(lin.state_names)), r.t,
                                    lambda t: np.array([float(doublet(t))]))
    for name in ("q", "w", "theta", "u"):
        i = lin.state_names.index(name)
        dev = r[name] - op.states[name]
        assert np.max(np.abs(dev - xl[:, i])) < 0.01 * np.max(np.abs(xl[:, i])), name


def test_a_number_only_control_function_is_held_piecewise_constant_and_noted():
    ac = at.load("navion")
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=1000.0))
    de0 = op.controls["elevator"]
    r = at.simulate(ac, op, 2.0, points=41,
                    controls={"elevator": lambda t: de0 + (0.005 if float(t) > 1.0 else 0.0)})
    assert r.notes and "elevator" in r.notes[0]
    assert r["elevator"][-1] == pytest.approx(de0 + 0.005)


def test_one_minus_cosine_gust_raises_alpha_and_pitches_the_navion_nose_down_then_decays():
    """A 1-cos up-gust adds atan(A/V) to the air-relative angle of attack over the inertial one
    (wings level, theta small); the statically stable Navion (Cm_alpha < 0) first pitches nose
    down (q < 0), and the response decays."""
    ac = at.load("navion")
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=1000.0))
    gust = at.wind.OneMinusCosine(amplitude=1.0, duration=1.0, start=0.5)
    r = at.simulate(ac, op, 30.0, points=601, disturbances=gust)
    i_peak = np.argmin(np.abs(r.t - 1.0))
    assert r["wind_down"][i_peak] == pytest.approx(-1.0)
    inertial_alpha = np.arctan2(r["w"], r["u"])
    u, w, th = r["u"][i_peak], r["w"][i_peak], r["theta"][i_peak]
    # air-relative body velocity v - R_EB (0, 0, -A): (u - A sin theta, w + A cos theta), wings level
    expected = np.arctan2(w + np.cos(th), u - np.sin(th)) - np.arctan2(w, u)
    assert r["alpha"][i_peak] - inertial_alpha[i_peak] == pytest.approx(expected, rel=1e-9)
    assert expected == pytest.approx(1.0 / 53.64, rel=0.02)
    assert np.min(r["q"][r.t < 1.5]) < -1e-3
    assert np.max(np.abs(r["q"][r.t > 25.0])) < 0.05 * np.max(np.abs(r["q"]))


def test_state_feedback_closed_loop_equals_the_linear_closed_loop():
    """u = u0 - K (x - x0) closed around the nonlinear Navion matches exp((A - B K) t) x0."""
    ac = at.load("navion")
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=1000.0))
    lin = at.linearize(ac, op)
    states = ["u", "w", "q", "theta"]
    si = [lin.state_names.index(s) for s in states]
    ie = lin.input_names.index("elevator")
    K = np.array([[0.0, -0.002, -0.3, -0.8]])      # pitch damper + attitude hold (Cm_de < 0: de > 0 pitches down)
    law = at.state_feedback(K, op, states=states, controls=["elevator"])
    x0 = dict(op.states)
    x0["q"] += 0.01
    r = at.simulate(ac, x0, 8.0, points=161, controls=law, parameters=None)
    Kf = np.zeros((1, len(lin.state_names)))
    Kf[0, si] = K[0]
    Acl = lin.A - lin.B[:, [ie]] @ Kf
    dx0 = np.zeros(len(lin.state_names))
    dx0[lin.state_names.index("q")] = 0.01
    ql = np.array([(expm(Acl * t) @ dx0)[lin.state_names.index("q")] for t in r.t])
    assert np.max(np.abs(r["q"] - ql)) < 0.01 * 0.01
    # the law really acted: the elevator moved against the pitch rate
    assert r["elevator"][0] == pytest.approx(op.controls["elevator"] + 0.3 * 0.01)


def test_quaternion_norm_holds_in_a_rolling_simulation():
    ac = at.load("navion", attitude="quaternion")
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=1000.0))
    da = op.controls["aileron"]
    r = at.simulate(ac, op, 5.0, points=51, controls={"aileron": lambda t: da + 0.02},
                    tolerance=1e-10)
    norm = r["q0"]**2 + r["q1"]**2 + r["q2"]**2 + r["q3"]**2
    assert np.max(np.abs(norm - 1.0)) < 1e-9
    assert abs(r["phi"][-1]) > 0.1


def test_bad_simulation_inputs_are_named():
    m = _mass_spring()
    with pytest.raises(at.InputError, match="t_final"):
        at.simulate(m, {"x": 0.1}, -1.0)
    with pytest.raises(at.InputError, match="method"):
        at.simulate(m, {"x": 0.1}, 1.0, method="euler")
    with pytest.raises(at.InputError, match="control name"):
        at.simulate(m, {"x": 0.1}, 1.0, controls={"G": 1.0})
    with pytest.raises(at.InputError, match="wind points"):
        at.simulate(m, {"x": 0.1}, 1.0, disturbances=at.wind.OneMinusCosine(1.0, 1.0))
    with pytest.raises(at.InputError, match="max_order"):
        at.simulate(m, {"x": 0.1}, 1.0, max_order=7)


def test_bdf_order_drops_to_2_only_for_fast_lightly_damped_modes():
    """``max_order="auto"``: BDF orders 3-5 are unstable near the imaginary axis, so a mode faster
    than the step bound and damped less than zeta = 0.7 limits CVODES to order 2; a slow or a
    well-damped system keeps order 5. An explicit order is kept, and the stiff undamped oscillator
    still follows its cosine at order 2."""
    from aerotrim.simulate import _bdf_order
    for k, order in ((4.0, 5), (2e8, 2)):          # omega = 1.4 and 1e4 rad/s, undamped
        m = _mass_spring(k=k)
        x0, u0, p = m.state_vector({"x": 0.1}), m.control_vector(), m.parameter_values
        assert _bdf_order(m, x0, u0, p, 0.01, "auto") == order
        assert _bdf_order(m, x0, u0, p, 0.01, 3) == 3
    m = _mass_spring(k=2e8)
    r = at.simulate(m, {"x": 1e-3}, 2e-3, points=41, tolerance=1e-10)
    assert np.max(np.abs(r["x"] - 1e-3 * np.cos(1e4 * r.t))) < 1e-3 * 1e-3


def test_small_gust_response_equals_the_linear_model_with_its_disturbance_matrix():
    """A 0.01 m/s 1-cos up-gust: the nonlinear response equals dx' = A dx + Bw dw within 1 %, with
    Bw from at.linearize (exact Jacobian with respect to the wind disturbances)."""
    ac = at.load("navion")
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=1000.0))
    lin = at.linearize(ac, op)
    assert lin.disturbance_names == ["wind_north", "wind_east", "wind_down"]
    gust = at.wind.OneMinusCosine(amplitude=0.01, duration=1.0, start=0.5)
    r = at.simulate(ac, op, 10.0, points=1001, disturbances=gust, tolerance=1e-10)
    iw = lin.disturbance_names.index("wind_down")
    xl = _piecewise_linear_response(lin.A, lin.Bw[:, [iw]], np.zeros(len(lin.state_names)), r.t,
                                    lambda t: gust.sample(t)[2:3])
    for name in ("q", "w", "theta"):
        i = lin.state_names.index(name)
        dev = r[name] - op.states[name]
        assert np.max(np.abs(dev - xl[:, i])) < 0.01 * np.max(np.abs(xl[:, i])), name
    sys = lin.statespace(disturbances=True)
    assert sys.input_labels[-3:] == ["wind_north", "wind_east", "wind_down"]
