"""Free-flying Helios (seed 001, W. Su, UM/NAST; Patil & Hodges, J. Aircraft 43(6), 2006;
REFERENCES.md section 4): exact linearisation about the payload trims, named modes, the phugoid
against payload, and nonlinear simulation (trim holds, seed 001's non-uniform gust)."""

import numpy as np
import pytest

import aerotrim as at
from aerotrim.aircraft.flexible import aircraft_modes, phugoid, phugoid_onset, trim_payload

LEVEL = at.LevelFlight(speed=12.192, altitude=0.0)


@pytest.fixture(scope="module")
def helios():
    return at.load("helios", elements=2)


@pytest.fixture(scope="module")
def trims(helios):
    return trim_payload(helios, LEVEL, [0.0, 50.0, 100.0, 150.0, 200.0, 227.0])


def test_modes_are_named_rigid_and_elastic(helios, trims):
    """Rigid-body modes carry flight-mode names, elastic ones their dominant strain; the first
    flatwise bending mode of the free aircraft is the slowest elastic mode."""
    lin = at.linearize(helios, trims[2])
    assert lin.A.shape == (helios.nx - 1, helios.nx - 1)          # quaternion norm eliminated
    modes = aircraft_modes(helios, lin)
    names = modes.names()
    # the linearisation's own table is the same (the model names its modes: lin.modes, as for
    # any model, with no aircraft-specific branch in at.linearize)
    assert lin.modes.names() == names
    for name in ("phugoid", "wing bending 1", "wing torsion 1", "wing chordwise bending 1"):
        assert name in names
    elastic = [m for m in modes if m.name.startswith("wing")]
    assert min(elastic, key=lambda m: m.natural_frequency).name == "wing bending 1"
    assert all(m.stable for m in elastic)


def test_phugoid_against_payload_flexible_and_rigid(helios, trims):
    """Seed 001: the flexible aircraft's phugoid turns unstable with payload, the rigid
    aircraft's (stiffness x 1e4) stays stable over 0-227 kg.

    Seed 001 puts the onset at about 152 kg; this model with REFERENCES.md's geometry finds it at
    about 120 kg (bisection below; 2 or 4 elements per panel, quasi-steady or Peters inflow:
    117-122 kg). The onset is set by the payload's height below the spar, which Patil & Hodges'
    flap table pins at the stated 0.91 m; carried on the spar the same model puts it at 157 kg,
    inside issue 11's 130-175 kg window (evidence and decision:
    tests/test_helios_phugoid_onset.py). The test pins the measured onset so a change is noticed."""
    sig = [phugoid(helios, op).eigenvalue.real for op in trims]
    assert sig[0] < 0 and sig[1] < 0 and sig[2] < 0
    assert sig[3] > 0 and sig[4] > 0 and sig[5] > 0
    onset, hist = phugoid_onset(helios, LEVEL, bracket=(100.0, 150.0), tol=2.0, start=trims[2])
    assert 110.0 < onset < 130.0
    assert len(hist) <= 8
    rigid = trim_payload(helios, LEVEL, [0.0, 100.0, 227.0], parameters={"stiffness_scale": 1e4})
    for op in rigid:
        assert phugoid(helios, op).eigenvalue.real < 0


def test_trim_holds_in_simulation_and_quaternion_norm(helios, trims):
    """With no gust the trim holds (drift below 1e-6 of the speed over 10 s) and the quaternion
    keeps its unit norm to 1e-9 (implicit mid-point rule, 50 ms steps)."""
    sim = at.simulate(helios, trims[-1], 10.0, points=21, method="midpoint", dt=0.05)
    assert np.max(np.abs(sim["airspeed"] - 12.192)) < 1e-6 * 12.192
    assert np.max(np.abs(sim["tip_deflection"] - trims[-1].outputs["tip_deflection"])) < 1e-6
    norm = sim["q0"] ** 2 + sim["q1"] ** 2 + sim["q2"] ** 2 + sim["q3"] ** 2
    assert np.max(np.abs(norm - 1.0)) < 1e-9


def test_non_uniform_gust_on_the_right_wing(helios, trims):
    """Seed 001's non-uniform gust (radius 40 m, centre amplitude 10 m/s, 2 s) centred to the right
    of the flight path at 227 kg: sampled at every strip, it lifts the right wing first, so the
    aircraft rolls left (phi < 0) and climbs; the quaternion norm holds."""
    gust = at.wind.NonUniformGust(center=(20.0, 20.0), radius=40.0, amplitude=10.0, duration=2.0)
    sim = at.simulate(helios, trims[-1], 3.0, points=7, method="midpoint", dt=0.05,
                      disturbances=gust)
    assert sim["phi"][2] < -0.05
    assert sim["altitude"][-1] > 2.0
    norm = sim["q0"] ** 2 + sim["q1"] ** 2 + sim["q2"] ** 2 + sim["q3"] ** 2
    assert np.max(np.abs(norm - 1.0)) < 1e-9


def test_small_gust_nonlinear_equals_linearised(helios, trims):
    """Seed 001 / issue 11: with a 0.01 m/s gust (uniform vertical 1-cosine, 1 s) the nonlinear
    response at 227 kg equals the exact linearisation's (scipy lsim of A, Bw, C, Dw) within 1 % of
    its peak, for the angle of attack, pitch angle, tip deflection and load factor. Implicit
    mid-point steps of 5 ms: with 10 ms the load factor (an acceleration, which sees the fast
    elastic content) differs by 1.04 % of its 2.4e-3 peak (0.77 % at 5 ms; alpha, theta and the
    tip 0.1-0.2 % either way; measured 2026-12-22 with casadi 3.8.2)."""
    import casadi as ca
    from scipy.signal import StateSpace, lsim
    op = trims[-1]
    amp, tg = 0.01, 1.0
    gust = lambda t: ca.if_else(t < tg, -0.5 * amp * (1 - ca.cos(2 * np.pi * t / tg)), 0.0)
    sim = at.simulate(helios, op, 3.0, points=151, method="midpoint", dt=0.005,
                      disturbances={"wind_down": gust})
    lin = at.linearize(helios, op)
    t = sim.t
    w = np.where(t < tg, -0.5 * amp * (1 - np.cos(2 * np.pi * t / tg)), 0.0)
    j = lin.disturbance_names.index("wind_down")
    _, y, _ = lsim(StateSpace(lin.A, lin.Bw[:, [j]], lin.C, lin.Dw[:, [j]]), w, t)
    for name in ("alpha", "theta", "tip_deflection", "load_factor"):
        d_nl = sim[name] - op.outputs[name]
        d_lin = y[:, lin.output_names.index(name)]
        assert np.abs(d_nl).max() > 0
        assert np.abs(d_nl - d_lin).max() < 0.01 * np.abs(d_nl).max(), name


def test_phugoid_root_locus_plot(helios, trims, tmp_path):
    """Root locus of the phugoid against payload, flexible and rigid side by side (seed 001)."""
    from aerotrim.aircraft import flexible_studies as fs
    flex = fs.phugoid_locus(helios, LEVEL, [0.0, 100.0, 200.0])
    rigid = fs.phugoid_locus(helios, LEVEL, [0.0, 100.0, 200.0], rigid=True)
    assert flex.onset_interval() == (100.0, 200.0) and rigid.onset_interval() is None
    assert np.all(np.diff(flex.eigenvalues.imag) > 0)          # the phugoid speeds up with payload
    path = fs.plot_root_locus(flex, rigid, tmp_path / "locus.png")
    assert path.stat().st_size > 10000


def test_phugoid_grows_at_the_rate_of_its_eigenvalue_at_227_kg(helios, trims):
    """Seed 001 / issue 11: at 227 kg the phugoid is unstable, and a small speed perturbation
    (0.01 m/s) grows in the nonlinear simulation at the rate of its eigenvalue.

    The state deviation is projected on the phugoid's left eigenvector (exact linearisation, the
    eliminated quaternion component left out), which removes every other mode, and the growth rate
    and frequency are fitted to the log and phase of the projection over 2-20 s (1.6 periods, the
    amplitude grows ~12x to ~0.15 m/s). Measured: the rate within 0.02 % of Re(lambda) = 0.1369 1/s
    and within 0.004 % of the mid-point map's own rate ln|(1 + lambda h/2)/(1 - lambda h/2)|/h
    (h = 50 ms); asserted to 0.5 % (the map differs from the continuous rate by 0.02 %, and the
    quadratic terms at this amplitude by less than 0.1 %)."""
    from types import SimpleNamespace
    from scipy.linalg import eig
    op = trims[-1]
    lin = at.linearize(helios, op)
    ph = min((m for m in aircraft_modes(helios, lin) if m.name == "phugoid" and m.is_oscillatory),
             key=lambda m: m.natural_frequency)
    lam = ph.eigenvalue
    assert lam.real > 0.05
    ev, left = eig(lin.A, left=True, right=False)
    ell = left[:, np.argmin(np.abs(ev - lam))]
    x0 = np.array(op.x, float)
    x0[helios.state_index("u")] += 0.01
    h = 0.05
    sim = at.simulate(helios, SimpleNamespace(x=x0, u=op.u, p=op.p), 20.0, points=81,
                      method="midpoint", dt=h)
    keep = [helios.state_index(s) for s in lin.state_names]
    c = (sim.x[:, keep] - np.asarray(op.x)[keep]) @ ell.conj()
    sel = sim.t >= 2.0
    rate = np.polyfit(sim.t[sel], np.log(np.abs(c[sel])), 1)[0]
    omega = np.polyfit(sim.t[sel], np.unwrap(np.angle(c[sel])), 1)[0]
    rate_map = np.log(abs((1 + lam * h / 2) / (1 - lam * h / 2))) / h
    assert abs(rate / lam.real - 1) < 0.005
    assert abs(rate / rate_map - 1) < 0.005
    assert abs(omega / lam.imag - 1) < 0.005


def test_seed001_gust_study_rolls_left_climbs_and_runs_through(helios, trims, tmp_path):
    """Issue 11: the gust study's 2 s case (seed 001's gust, mainly on the right wing, 227 kg) at 2
    elements per member runs through the gust and after it (8 s here; the example runs the three
    durations for 30 s, through the whip stall of the unstable phugoid near 27 s that used to stop
    the mid-point Newton); the aircraft rolls left and climbs first, the quaternion norm holds to
    1e-9, and the summary and the figure are written."""
    from aerotrim.aircraft import flexible_studies as fs
    sims = fs.gust_study(helios, trims[-1], durations=(2.0,), t_final=8.0)
    sim = sims[2.0]
    assert sim.t[-1] == 8.0
    s = fs.gust_summary(sims)[2.0]
    assert s["peak_roll"] < -0.2 and s["peak_roll_time"] < 3.0        # left wing down, in the gust
    assert s["max_climb"] > 10.0
    k = np.searchsorted(sim.t, 1.0)
    assert sim["phi"][k] < 0 and sim["altitude"][k] > 0                # the first response
    norm = sim["q0"] ** 2 + sim["q1"] ** 2 + sim["q2"] ** 2 + sim["q3"] ** 2
    assert np.max(np.abs(norm - 1.0)) < 1e-9
    path = fs.plot_gust(helios, sims, tmp_path / "gust.png", times=(0.0, 4.0, 8.0))
    assert path.stat().st_size > 10000
