"""Control-law synthesis (issue 12): LQR, LQR tracking with integral action, LQR model following,
H-infinity mixed sensitivity; laws closed by signal name around linear plants and around the
NONLINEAR model in time simulation.

Sources: seed 002 (Babcock: LQR tracking, model following, gust sensitivity on a small aircraft;
here on Nelson's Navion, REFERENCES.md section 5), seed 000 (Hesse & Palacios: H-infinity flutter
suppression of the Goland wing at 180 m/s, designed on a balanced-truncation ROM), seed 004
(Karpel: ASE state space with third-order actuators). Goland 1945 flutter 137.2 m/s (section 2).

Stated specifications (Navion, 53.64 m/s, sea level, throttle held at trim):
* pitch-attitude tracker, 5 deg step: overshoot <= 5 %, 2 % settling <= 3 s, error after 10 s
  <= 1 %, elevator within +-10 deg;
* model following, reference theta_m / theta_cmd = 3^2 / (s^2 + 2 0.8 3 s + 3^2) (short-period-like,
  MIL-F-8785C level 1 damping 0.35-1.3): |theta - theta_m| <= 5 % of the step at all times,
  overshoot <= 5 %, settling <= 2.5 s;
* gust: vertical Dryden turbulence sigma_w = 1.5 m/s, L_w = 100 m (low altitude).
"""

import importlib.util
from pathlib import Path

import control
import numpy as np
import pytest

import aerotrim as at
from aerotrim.ase.gust import GustFilter
from aerotrim.lti import load_statespace, rms, save_statespace
from aerotrim.lti.synthesis import (close_loop, lqr, lqr_tracking, model_following,
                                    second_order_reference, simulate_closed_loop, step_info)

DEG = np.pi / 180.0
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def navion_lin(navion, navion_trim):
    return at.linearize(navion, navion_trim)


def _tracker(P):
    return lqr_tracking(P, ["theta"], Q={"u": 1 / 2.0 ** 2, "w": 1 / 2.0 ** 2, "q": 1 / (5 * DEG) ** 2,
                                         "theta": 1 / (2 * DEG) ** 2},
                        R={"elevator": 1 / (5 * DEG) ** 2}, Qi={"theta": 1 / (1 * DEG) ** 2},
                        inputs=["elevator"])


# ------------------------------------------------------------------------------ LQR building blocks
def test_lqr_gain_equals_python_control_and_closes_by_name(navion_lin):
    P = navion_lin.statespace("longitudinal")
    Q = np.diag([0.25, 0.25, 1 / (5 * DEG) ** 2, 1 / (2 * DEG) ** 2])
    R = np.diag([1 / (5 * DEG) ** 2, 4.0])
    K = lqr(P, Q, R)
    K_ref, _, _ = control.lqr(P.A, P.B, Q, R)
    assert np.allclose(K.gain, K_ref, rtol=1e-8)
    assert list(K.input_labels) == ["u", "w", "q", "theta"]
    assert list(K.output_labels) == ["elevator", "throttle"]
    cl = close_loop(P, K)
    assert np.allclose(np.sort_complex(np.linalg.eigvals(cl.A)),
                       np.sort_complex(np.linalg.eigvals(P.A - P.B @ K_ref)), rtol=1e-8)


def test_tracker_closed_loop_equals_augmented_design_poles(navion_lin):
    P = navion_lin.statespace("longitudinal")
    K = _tracker(P)
    cl = close_loop(P, K)
    assert np.allclose(np.sort_complex(np.linalg.eigvals(cl.A)), np.sort_complex(K.design["poles"]),
                       rtol=1e-7)
    assert "theta_cmd" in cl.input_labels and K.commands == ["theta_cmd"]


# ------------------------------------------------------------------------------ Navion, nonlinear
def test_navion_pitch_tracker_with_integral_action_on_the_nonlinear_model(navion, navion_trim,
                                                                          navion_lin):
    """Seed 002 (LQR tracking): trim, linearise, design, simulate the NONLINEAR Navion."""
    P = navion_lin.statespace("longitudinal")
    K = _tracker(P)
    step = 5 * DEG
    res = simulate_closed_loop(navion, navion_trim, K, 15.0, commands={"theta_cmd": step},
                               points=301)
    theta = res["theta"] - navion_trim.x[navion.state_index("theta")]
    info = step_info(res.t, theta, final=step)
    assert info["overshoot"] <= 0.05
    assert info["settling_time"] <= 3.0
    assert np.all(np.abs(theta[res.t >= 10.0] - step) <= 0.01 * step)
    de = res["elevator"] - navion_trim.u[navion.control_index("elevator")]
    assert np.max(np.abs(de)) <= 10 * DEG
    # the linear closed loop predicts the nonlinear response (small step): within 2 % of the step
    cl = close_loop(P, K)
    lin = control.forced_response(cl[list(cl.output_labels).index("theta"),
                                     list(cl.input_labels).index("theta_cmd")],
                                  T=res.t, U=np.full(res.t.size, step))
    assert np.max(np.abs(np.ravel(lin.outputs) - theta)) <= 0.02 * step


def test_navion_model_following_short_period_reference(navion, navion_trim, navion_lin):
    """Seed 002 (model following): theta follows a 2nd-order reference (3 rad/s, zeta 0.8)."""
    P = navion_lin.statespace("longitudinal")
    ref = second_order_reference(3.0, 0.8, "theta")
    K = model_following(P, ref, ["theta"], Qe={"theta": 1 / (0.2 * DEG) ** 2},
                        R={"elevator": 1 / (5 * DEG) ** 2}, Q={"q": 1 / (20 * DEG) ** 2},
                        Qi={"theta": 1 / (0.2 * DEG) ** 2}, inputs=["elevator"])
    assert list(K.state_labels) == ["theta_ref", "theta_ref_rate", "int_theta"]
    step = 5 * DEG
    res = simulate_closed_loop(navion, navion_trim, K, 10.0, commands={"theta_cmd": step},
                               points=201)
    theta = res["theta"] - navion_trim.x[navion.state_index("theta")]
    theta_m = res["ctrl_theta_ref"]
    assert np.max(np.abs(theta - theta_m)) <= 0.05 * step
    info = step_info(res.t, theta, final=step)
    assert info["overshoot"] <= 0.05 and info["settling_time"] <= 2.5
    ref_info = step_info(res.t, theta_m, final=step)
    assert ref_info["overshoot"] == pytest.approx(np.exp(-np.pi * 0.8 / np.sqrt(1 - 0.64)), abs=2e-3)


def test_navion_bank_angle_and_altitude_trackers_on_the_nonlinear_model(navion, navion_trim,
                                                                       navion_lin):
    """LQR tracking with integral action in bank angle (lateral subset, aileron + rudder) and in
    altitude (u, w, q, theta, altitude with elevator + throttle). Stated specs: 10 deg bank step:
    overshoot <= 5 %, settling <= 3 s, |sideslip| <= 1 deg; 10 m altitude step: overshoot <= 5 %,
    settling <= 8 s, airspeed within 2 m/s of trim."""
    K = lqr_tracking(navion_lin.statespace("lateral"), ["phi"],
                     Q={"v": 0.25, "p": 1 / (10 * DEG) ** 2, "r": 1 / (5 * DEG) ** 2, "phi": 1 / (5 * DEG) ** 2},
                     R={"aileron": 1 / (5 * DEG) ** 2, "rudder": 1 / (5 * DEG) ** 2},
                     Qi={"phi": 1 / (2 * DEG) ** 2})
    res = simulate_closed_loop(navion, navion_trim, K, 10.0, commands={"phi_cmd": 10 * DEG}, points=201)
    info = step_info(res.t, res["phi"], final=10 * DEG)
    assert info["overshoot"] <= 0.05 and info["settling_time"] <= 3.0
    assert np.max(np.abs(res["beta"])) <= 1 * DEG
    K = lqr_tracking(navion_lin.statespace(), ["altitude"],
                     Q={"u": 1.0, "w": 1.0, "q": 1 / (5 * DEG) ** 2, "theta": 1 / (5 * DEG) ** 2,
                        "altitude": 0.25},
                     R={"elevator": 1 / (5 * DEG) ** 2, "throttle": 100.0}, Qi={"altitude": 0.25},
                     states=["u", "w", "q", "theta", "altitude"], inputs=["elevator", "throttle"])
    res = simulate_closed_loop(navion, navion_trim, K, 20.0, commands={"altitude_cmd": 10.0}, points=201)
    info = step_info(res.t, res["altitude"], final=10.0)
    assert info["overshoot"] <= 0.05 and info["settling_time"] <= 8.0
    assert np.max(np.abs(res["airspeed"] - 53.64)) <= 2.0


def _longitudinal_gust_plant(lin):
    """Longitudinal Navion with elevator and vertical-wind inputs, load factor and states as outputs."""
    L = ["u", "w", "q", "theta"]
    si = [lin.state_names.index(s) for s in L]
    n_i = lin.output_names.index("load_factor")
    e_i = lin.input_names.index("elevator")
    w_i = lin.disturbance_names.index("wind_down")
    A = lin.A[np.ix_(si, si)]
    B = np.column_stack([lin.B[si, e_i], lin.Bw[si, w_i]])
    C = np.vstack([lin.C[n_i, si], np.eye(4)])
    D = np.vstack([[lin.D[n_i, e_i], lin.Dw[n_i, w_i]], np.zeros((4, 2))])
    return control.ss(A, B, C, D, states=L, inputs=["elevator", "wind_down"],
                      outputs=["load_factor"] + L, name="navion_gust")


def test_navion_gust_rejection_rms_open_and_closed_loop(navion, navion_trim, navion_lin):
    """Seed 002 (gust sensitivity): Dryden vertical turbulence (sigma 1.5 m/s, L 100 m). Lyapunov
    RMS (aerotrim.lti.rms) of load factor and pitch attitude, open and closed loop (the pitch
    tracker as an attitude hold); the linear closed loop is checked against the NONLINEAR
    simulation through the same seeded gust series."""
    V = 53.64
    P = _longitudinal_gust_plant(navion_lin)
    K = _tracker(navion_lin.statespace("longitudinal"))
    filt = GustFilter("dryden", 100.0, 1.5)
    Ag, Bg, Cg = (np.array(m, float) for m in filt.matrices(V))
    F = control.ss(Ag, Bg.reshape(-1, 1), Cg.reshape(1, -1), [[0.0]], inputs=["gust_noise"],
                   outputs=["gust_up"], name="dryden")
    sign = control.ss([], [], [], [[-1.0]], inputs=["gust_up"], outputs=["wind_down"], name="sign")
    open_sys = control.interconnect([P, F, sign], inplist=["gust_noise"], outlist=["load_factor", "theta"],
                                    inputs=["gust_noise"], outputs=["load_factor", "theta"], check_unused=False)
    cl = close_loop(P, K)
    closed_sys = control.interconnect([cl, F, sign], inplist=["gust_noise"],
                                      outlist=["load_factor", "theta"], inputs=["gust_noise"],
                                      outputs=["load_factor", "theta"], check_unused=False)
    ro = rms(open_sys, outputs=["load_factor", "theta"], inputs="gust_noise")
    rc = rms(closed_sys, outputs=["load_factor", "theta"], inputs="gust_noise")
    # measured: open n 0.150, theta 1.3 deg; attitude hold: theta 0.09 deg, n 0.153
    assert ro["load_factor"] == pytest.approx(0.150, rel=0.03)
    assert rc["theta"] < 0.15 * ro["theta"]                  # attitude held
    assert rc["load_factor"] == pytest.approx(ro["load_factor"], rel=0.1)   # elevator: no load relief
    # nonlinear closed loop vs linear closed loop, same gust series
    field = at.wind.Turbulence("dryden", sigma=1.5, scale=100.0, speed=V, duration=20.0, dt=0.02,
                               seed=3)
    res = simulate_closed_loop(navion, navion_trim, K, 20.0, disturbances=field, points=201)
    wd = np.array([field.sample(t)[2] for t in res.t])
    assert np.allclose(res["wind_down"], wd, atol=1e-9)
    tf = np.linspace(0.0, 20.0, 1001)                       # the series' own 0.02 s samples
    lin = control.forced_response(cl[[list(cl.output_labels).index("load_factor")],
                                     [list(cl.input_labels).index("wind_down")]], T=tf,
                                  U=np.array([field.sample(t)[2] for t in tf]))
    dn = res["load_factor"] - 1.0
    dn_lin = np.ravel(lin.outputs)[::5]
    assert np.max(np.abs(dn - dn_lin)) <= 0.05 * np.max(np.abs(dn))


# ------------------------------------------------------------------------------ export
@pytest.mark.parametrize("suffix", [".mat", ".npz"])
def test_controller_export_round_trip(navion_lin, tmp_path, suffix):
    K = _tracker(navion_lin.statespace("longitudinal"))
    save_statespace(K, tmp_path / f"k{suffix}", reference={"speed": 53.64})
    back = load_statespace(tmp_path / f"k{suffix}")
    assert np.allclose(back.D, K.D) and np.allclose(back.B, K.B)
    assert list(back.input_labels) == list(K.input_labels)
    assert list(back.output_labels) == ["elevator"] and back.reference["speed"] == 53.64


def test_controller_read_from_mat_flies_like_the_original(navion, navion_trim, navion_lin, tmp_path):
    """A loaded controller has no roles stored: its command inputs are those that are not states."""
    K = _tracker(navion_lin.statespace("longitudinal"))
    save_statespace(K, tmp_path / "k.mat")
    back = load_statespace(tmp_path / "k.mat")
    a = simulate_closed_loop(navion, navion_trim, K, 5.0, commands={"theta_cmd": 2 * DEG}, points=51)
    b = simulate_closed_loop(navion, navion_trim, back, 5.0, commands={"theta_cmd": 2 * DEG}, points=51)
    assert np.allclose(a["theta"], b["theta"], atol=1e-10)
    with pytest.raises(at.InputError, match="command"):
        simulate_closed_loop(navion, navion_trim, back, 1.0, commands={"phi_cmd": 0.1})


# ------------------------------------------------------------------------------ Goland, H-infinity
def _example():
    spec = importlib.util.spec_from_file_location("goland_flutter_suppression",
                                                  ROOT / "examples" / "goland_flutter_suppression.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def goland_design():
    pytest.importorskip("slycot", reason="H-infinity synthesis needs the optional slycot (test extra)")
    ex = _example()
    wing, model = ex.build()
    full = ex.plant(wing, model, 180.0)
    rom = at.lti.balanced_truncation(full, 10)
    K = ex.design(rom)
    return ex, wing, model, full, rom, K


def test_goland_hinf_designed_on_rom_suppresses_flutter_on_the_full_model(goland_design):
    """Seed 000: H-infinity controller on the 10-state ROM; closed around the FULL 19-state ASE
    model (third-order actuator states included) it is stable at 180 m/s and at every speed of
    100-190 m/s (step 5 m/s), where the open loop flutters from 137 m/s."""
    ex, wing, model, full, rom, K = goland_design
    assert rom.order == 10 and rom.relative_error <= 0.01
    assert list(K.input_labels) == ["tip"] and list(K.output_labels) == ["flap_cmd"]
    assert {"flap_delta", "flap_rate", "flap_accel"} <= set(model.state_names) and full.nstates == 19
    res = ex.sweep(wing, model, K)
    speeds = [V for V, _, _ in res]
    assert speeds[0] == 100.0 and speeds[-1] == 190.0 and 180.0 in speeds
    open_unstable = [V for V, eo, _ in res if np.max(eo.real) > 0]
    assert min(open_unstable) == 140.0                           # flutter 137 m/s (Goland 1945)
    for V, _, ec in res:
        assert np.max(ec.real) < -0.5, V                         # every closed-loop pole stable


def test_goland_hinf_time_response_within_limits_and_decays(goland_design):
    """At 180 m/s from a 1 cm tip deflection (first bending shape): flap deflection <= 5 deg,
    rate <= 100 deg/s (the stated limits), and the tip motion decays (< 1e-4 of the start after 2.5 s)."""
    ex, wing, model, full, rom, K = goland_design
    t, tip, delta, rate = ex.initial_response(wing, model, K)
    assert tip[0] == pytest.approx(0.01, rel=1e-9)
    assert np.max(np.abs(delta)) <= ex.LIMITS["flap_delta"]
    assert np.max(np.abs(rate)) <= ex.LIMITS["flap_rate"]
    assert np.max(np.abs(tip[t > 2.5])) < 1e-4 * 0.01
    # open loop the same start grows (flutter)
    import control as ct
    P = model.statespace(180.0, wing.density)
    x0 = np.zeros(P.nstates)
    x0[list(P.state_labels).index("xi_bending1")] = 0.01 / model.sensors[0].row[0]
    r = ct.initial_response(P, T=t, X0=x0)
    y = np.atleast_2d(r.outputs)[list(P.output_labels).index("tip")]
    assert np.max(np.abs(y[t > 2.5])) > 10 * 0.01


def test_goland_flutter_suppression_example_runs(goland_design, tmp_path):
    ex, wing, model = goland_design[:3]
    summary = ex.run(tmp_path, built=(wing, model))          # the fit of the fixture is reused
    assert (tmp_path / "goland_vg_closed_loop.png").stat().st_size > 10_000
    assert load_statespace(tmp_path / "goland_hinf.mat").nstates == summary["controller_states"]
    assert max(summary["max_real_closed"].values()) < 0 < max(summary["max_real_open"].values())
    assert summary["rom"]["relative_error"] <= 0.01
