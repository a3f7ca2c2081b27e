"""Analytic optimal-control optima reproduced by both transcriptions (issue 5 acceptance).

References
----------
* Minimum-time rest-to-rest double integrator with |a| <= a_max: bang-bang control switching at
  T/2, T = 2 sqrt(d / a_max) (Bryson & Ho, Applied Optimal Control, 1975, sec. 7.3).
* The same with a speed bound |v| <= v_max < sqrt(a_max d): accelerate, cruise at v_max,
  decelerate, T = d / v_max + v_max / a_max (bang-off-bang with a state constraint arc).
* Minimum-time rest-to-rest n-fold integrator x^(n) = w, |w| <= U (every derivative below n at
  rest at both ends): bang-bang, switching at t_k = T/2 (1 - cos(k pi / n)), k = 1 .. n - 1 (the
  zeros of the Chebyshev polynomial of the second kind U_{n-1}(1 - 2 t / T); n = 2 is the double
  integrator's T/2 above), covering d = U T^n / (4^(n-1) (n-1)!). Here the double integrator's
  acceleration is a smooth control whose 2nd or 3rd derivative is bounded (n = 4, 5).
* Brachistochrone (Johann Bernoulli 1696): the minimum-time curve under gravity g from rest is the
  cycloid x = R (phi - sin phi), y = R (1 - cos phi) (y down), with time T = phi_f sqrt(R / g).
"""

import math

import casadi as ca

import numpy as np
import pytest
from scipy.optimize import brentq

import aerotrim as at

METHODS = [
    pytest.param(lambda: at.Collocation(intervals=40, degree=3, scheme="radau"), id="radau"),
    pytest.param(lambda: at.Collocation(intervals=40, degree=3, scheme="legendre"), id="legendre"),
    pytest.param(lambda: at.MultipleShooting(intervals=40, integrator="rk4"), id="ms-rk4"),
]


def double_integrator(a_max):
    m = at.Model("double_integrator")
    x = m.state("x", unit="m")
    v = m.state("v", unit="m/s")
    a = m.control("a", unit="m/s^2", lower=-a_max, upper=a_max)
    m.set_der(x, v)
    m.set_der(v, a)
    return m


def brachistochrone(g=9.81):
    m = at.Model("brachistochrone")
    x = m.state("x", unit="m", scale=10.0)
    y = m.state("y", unit="m", description="depth below the start (down)", scale=10.0)
    v = m.state("v", unit="m/s", scale=10.0)
    th = m.control("theta", unit="rad", lower=0.0, upper=math.pi, value=1.0,
                   description="path angle from the vertical")
    m.set_der(x, v * ca.sin(th))
    m.set_der(y, v * ca.cos(th))
    m.set_der(v, g * ca.cos(th))
    return m


@pytest.mark.parametrize("make_method", METHODS)
def test_min_time_double_integrator_is_2_sqrt_d_over_a(make_method):
    d, a = 2.0, 1.5
    ocp = at.Manoeuvre(double_integrator(a), final_time="free")
    ocp.start({"x": 0.0, "v": 0.0})
    ocp.end({"x": d, "v": 0.0})
    ocp.minimise_time()
    ocp.guess_final_time(1.0)
    sol = ocp.solve(make_method())
    T_exact = 2 * math.sqrt(d / a)
    assert sol.final_time == pytest.approx(T_exact, rel=5e-3)
    # bang-bang: full acceleration in the first half, full braking in the second
    t, acc = sol.sample("a")
    assert np.all(acc[t < 0.45 * T_exact] > 0.99 * a)
    assert np.all(acc[(t > 0.55 * T_exact) & (t < T_exact)] < -0.99 * a)
    assert sol.max_defect < 1e-6


@pytest.mark.parametrize("make_method", METHODS)
def test_min_time_with_speed_bound_is_d_over_v_plus_v_over_a(make_method):
    d, a, vmax = 2.0, 1.0, 0.8        # vmax < sqrt(a d) = 1.41: a cruise arc exists
    ocp = at.Manoeuvre(double_integrator(a), final_time="free")
    ocp.start({"x": 0.0, "v": 0.0})
    ocp.end({"x": d, "v": 0.0})
    ocp.bound("v", -vmax, vmax)
    ocp.minimise_time()
    ocp.guess_final_time(2.0)
    sol = ocp.solve(make_method())
    assert sol.final_time == pytest.approx(d / vmax + vmax / a, rel=5e-3)
    assert sol.sample("v", grid="fine")[1].max() <= vmax + 1e-6
    assert sol.verification["bound_violation"] < 1e-4


def chebyshev_switches(n):
    """Switching instants (fractions of T) of the rest-to-rest time-optimal n-fold integrator."""
    return [0.5 * (1 - math.cos(k * math.pi / n)) for k in range(1, n)]


def chain_distance(n, U, T):
    """Distance covered in T by the bang-bang control (+U first) switching at the Chebyshev
    instants: the n-fold integral of the piecewise-constant input, exactly."""
    edges = [0.0] + [T * f for f in chebyshev_switches(n)] + [T]
    return sum((-1) ** k * U * ((T - a) ** n - (T - b) ** n) / math.factorial(n)
               for k, (a, b) in enumerate(zip(edges[:-1], edges[1:])))


@pytest.mark.parametrize("order", [2, 3])
def test_min_time_with_a_smooth_control_is_the_chebyshev_bang_bang(order):
    """derivative_bound: the control ``a`` of the double integrator with its ``order``-th
    derivative bounded is an n = order + 2 fold integrator; the optimum is the analytic
    bang-bang, and the lower derivatives (augmented states) come back to rest."""
    n, d, U = order + 2, 1.0, 2.0
    words = {1: "rate", 2: "acceleration", 3: "jerk"}
    rest = {"v": 0.0, "a": 0.0, **{f"{words[j]} of a": 0.0 for j in range(1, order)}}
    ocp = at.Manoeuvre(double_integrator(math.inf), final_time="free")
    ocp.derivative_bound("a", order, -U, U)
    ocp.start({"x": 0.0, **rest})
    ocp.end({"x": d, **rest})
    ocp.minimise_time()
    ocp.guess_final_time(3.0)
    sol = ocp.solve(at.Collocation(intervals=40, degree=3, scheme="radau"))
    T_exact = brentq(lambda T: chain_distance(n, U, T) - d, 0.1, 100.0)
    # the closed form d = U T^n / (4^(n-1) (n-1)!) (n = 2: T = 2 sqrt(d / U), n = 3: d = U T^3 / 32)
    assert chain_distance(n, U, 1.0) == pytest.approx(U / (4 ** (n - 1) * math.factorial(n - 1)))
    assert sol.final_time == pytest.approx(T_exact, rel=3e-3)       # 0.06 % / 0.15 % measured
    w_name = {2: "acceleration of a", 3: "jerk of a"}[order]
    assert sol.stage.v_names == [w_name]
    t, w = sol.sample(w_name)
    t, w = t[:-1], w[:-1]
    sign = np.where(w > 0.99 * U, 1, np.where(w < -0.99 * U, -1, 0))
    assert np.all(np.abs(w) <= U * (1 + 1e-8))
    # full input everywhere except in the one interval around each switch, which is where the
    # Chebyshev instants fall (h = T / 40)
    h = sol.final_time / 40
    switches = np.array(chebyshev_switches(n)) * sol.final_time
    near = np.min(np.abs(t[:, None] + h / 2 - switches[None, :]), axis=1) < h
    assert np.all(sign[~near] != 0)
    expected = np.array([(-1) ** int(np.sum(tk + h / 2 > switches)) for tk in t])
    assert np.all(sign[~near] == expected[~near])
    assert sol.max_defect < 1e-6


def cycloid_time(xf, yf, g):
    phi = brentq(lambda f: (f - math.sin(f)) / (1 - math.cos(f)) - xf / yf, 1e-6, 2 * math.pi - 1e-6)
    R = yf / (1 - math.cos(phi))
    return phi * math.sqrt(R / g)


@pytest.mark.parametrize("make_method", METHODS)
def test_brachistochrone_time_matches_the_cycloid(make_method):
    g, xf, yf = 9.81, 10.0, 5.0
    ocp = at.Manoeuvre(brachistochrone(g), final_time="free")
    ocp.start({"x": 0.0, "y": 0.0, "v": 0.0})
    ocp.end({"x": xf, "y": yf})
    ocp.minimise_time()
    ocp.guess_final_time(2.0)
    ocp.guess_linear({"x": (0.0, xf), "y": (0.0, yf), "v": (0.0, math.sqrt(2 * g * yf))})
    sol = ocp.solve(make_method())
    assert sol.final_time == pytest.approx(cycloid_time(xf, yf, g), rel=5e-3)
    # energy is conserved along the optimum: v = sqrt(2 g y)
    _, y = sol.sample("y")
    _, v = sol.sample("v")
    assert np.max(np.abs(v - np.sqrt(2 * g * np.maximum(y, 0)))) < 1e-3 * v.max()
