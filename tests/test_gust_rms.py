"""Stationary random gust response: covariance, RMS, PSD and Rice's N0 (issue 17).

References: the Dryden spectrum of MIL-F-8785C; the table of integrals of rational spectra in
D. E. Newland, An Introduction to Random Vibrations, Spectral and Wavelet Analysis (3rd ed.,
Longman 1993), Appendix 1 (after James, Nichols & Phillips 1947); S. O. Rice, Mathematical
analysis of random noise, Bell Syst. Tech. J. 24 (1945), for N0; quasi-steady strip lift
(Bisplinghoff, Ashley & Halfman, Aeroelasticity, 1955, section 5-6); Goland (1945) via the p-k
analysis of the tabulated strip GAFs (REFERENCES.md section 2).
"""

import json
import subprocess
import sys

import control
import numpy as np
import pytest

import aerotrim as at
import aerotrim.ase as ase
import aerotrim.rfa as rfa
from aerotrim.errors import InputError, InputWarning
from aerotrim.structures.modal import ModalModel


def _newland_i4(A, B):
    """int_-inf^inf |B(iw)/A(iw)|^2 dw for a 4th-order A and 3rd-order B (Newland, App. 1)."""
    A0, A1, A2, A3, A4 = A
    B0, B1, B2, B3 = B
    num = ((B0 ** 2 / A0) * (A2 * A3 - A1 * A4) + A3 * (B1 ** 2 - 2 * B0 * B2)
           + A1 * (B2 ** 2 - 2 * B1 * B3) + (B3 ** 2 / A4) * (A1 * A2 - A0 * A3))
    return np.pi * num / (A1 * (A2 * A3 - A1 * A4) - A0 * A3 ** 2)


def _plunging_section():
    """One plunge DoF h (m, up) with quasi-steady lift L = q S cla (w_g - h') / V as an Eq. 18 fit
    with no lag states: A1_hh = -S cla / b, A0_hg = S cla (per unit gust angle w_g / V)."""
    m, c, kh, S, cla, b = 12.0, 3.0, 4.0e3, 0.6, 2 * np.pi, 0.25
    fit = rfa.RationalFit([[0.0, S * cla]], [[-S * cla / b, 0.0]], [[0.0, 0.0]], np.zeros((1, 0)),
                          np.zeros((0, 2)), [], semichord=b,
                          partitions={"structural": [0], "gust": [1]})
    modal = ModalModel(np.array([[m]]), np.array([[c]]), np.array([[kh]]), ["plunge"])
    return modal, fit, (m, c, kh, S, cla)


def test_plunging_section_in_dryden_turbulence_equals_the_closed_form_integral():
    """sigma_h^2 = int_0^inf |H(iw)|^2 Phi_Dryden(w) dw with H = c_a / (m s^2 + (c + c_a) s + k),
    c_a = rho V S cla / 2: a 4th-order rational spectrum, Newland's I_4 (halved for one side)."""
    modal, fit, (m, c, kh, S, cla) = _plunging_section()
    V, rho, L, sigma = 30.0, 1.2, 150.0, 2.0
    model = ase.ASEModel(modal, fit, gust=ase.dryden(L, sigma), sensors=[ase.Sensor("h", [1.0])])
    res = at.rms(model, outputs=["h"], speed=V, density=rho)
    ca_ = 0.5 * rho * V * S * cla
    tau, g = L / V, sigma * np.sqrt(L / (np.pi * V))
    # A(s) = (m s^2 + (c + c_a) s + k)(1 + tau s)^2, B(s) = c_a g (1 + sqrt(3) tau s)
    A = np.polynomial.polynomial.polymul([kh, c + ca_, m], [1.0, 2 * tau, tau ** 2])
    B = [ca_ * g, ca_ * g * np.sqrt(3) * tau, 0.0, 0.0]
    var = 0.5 * _newland_i4(A, B)
    assert res["h"] == pytest.approx(np.sqrt(var), rel=1e-8)
    assert res.units["h"] == "m"
    # Rice's N0 = sigma_hdot / (2 pi sigma_h): sigma_hdot^2 from the same table with B(s) s
    Bd = [0.0, ca_ * g, ca_ * g * np.sqrt(3) * tau, 0.0]
    n0 = np.sqrt(0.5 * _newland_i4(A, Bd) / var) / (2 * np.pi)
    assert res.n0[0] == pytest.approx(n0, rel=1e-8)
    # the output PSD integrates to the variance (one-sided per rad/s)
    w = np.concatenate([[0.0], np.geomspace(1e-4, 1e4, 40001)])
    psd = at.lti.output_psd(model, w, outputs=["h"], speed=V, density=rho)["h"]
    assert np.trapezoid(psd, w) == pytest.approx(var, rel=1e-5)
    # the same plant as a plain StateSpace driven by a named two-sided PSD gives the same answer
    sys = model.statespace(V, rho)
    plain = control.ss(sys.A, sys.B, sys.C, sys.D, inputs=list(sys.input_labels),
                       outputs=list(sys.output_labels))
    with pytest.raises(InputError, match="psd of input gust_noise|convention"):
        at.rms(plain, inputs="gust_noise", psd="bogus")
    two = at.rms(plain, outputs="h", inputs="gust_noise", psd=("two-sided per rad/s", 0.5))
    assert two["h"] == pytest.approx(np.sqrt(var), rel=1e-10)


def test_dryden_filter_driven_as_rms_assumes_gives_the_gust_rms_sigma_exactly():
    """MIL-F-8785C Dryden: int_0^inf Phi_w dw = sigma^2; the filter alone, driven by the unit
    one-sided noise it states (sys.noise_psd), has RMS output sigma, at any speed and scale."""
    for V, L, sigma in ((20.0, 50.0, 1.7), (150.0, 762.0, 3.0), (250.0, 1750.0, 0.5)):
        sys = ase.dryden(L, sigma).statespace(V)
        assert sys.noise_psd == {"gust_noise": "one-sided per rad/s"}
        res = at.rms(sys)
        assert res["gust_velocity"] == pytest.approx(sigma, rel=1e-12)
        assert res.units["gust_velocity"] == "m/s"
        assert np.isinf(res.n0[0])                    # relative degree 1: the rate is white noise
        w = np.array([0.0, 0.3, 2.0, 40.0])
        assert np.allclose(at.lti.output_psd(sys, w)["gust_velocity"], ase.dryden(L, sigma).psd(w, V),
                           rtol=1e-12)
    # with a roll-off the rate has finite variance, so N0 is finite
    rolled = ase.GustFilter("dryden", 300.0, 1.0, rolloff=50.0).statespace(60.0)
    assert np.isfinite(at.rms(rolled).n0[0])
    # the ASE model's gust_velocity output is the same filter
    modal, fit, _ = _plunging_section()
    model = ase.ASEModel(modal, fit, gust=ase.dryden(300.0, 2.5), sensors=[ase.Sensor("h", [1.0])])
    assert at.rms(model, outputs="gust_velocity", speed=40.0, density=1.2)["gust_velocity"] == \
        pytest.approx(2.5, rel=1e-12)


def test_unstable_systems_feedthrough_and_missing_conventions_raise_input_error():
    unstable = control.ss([[0.1]], [[1.0]], [[1.0]], [[0.0]], inputs=["gust_noise"], outputs=["y"])
    with pytest.raises(InputError, match="stab"):
        at.covariance(unstable)
    white = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.5]], inputs=["w"], outputs=["y"])
    with pytest.raises(InputError, match="psd of input w"):
        at.rms(white, inputs="w")
    with pytest.raises(InputError, match="feedthrough"):
        at.rms(white, outputs="y", inputs="w", psd="one-sided per rad/s")
    assert at.rms(white, inputs="w", psd="one-sided").covariance.omitted == ["y"]
    with pytest.raises(InputError):
        at.rms(white, outputs="nope", inputs="w", psd="one-sided")


# ---------------------------------------------------------------------------- Goland wing
@pytest.fixture(scope="module")
def goland_case():
    from aerotrim.aero.strip import gaf as strip_gaf
    from aerotrim.aeroelastic.pk import pk_flutter
    from aerotrim.ase.flutter import DEFAULT_K
    wing = at.load("goland_wing")
    pk = pk_flutter(wing.modal, strip_gaf(wing, DEFAULT_K), wing.density, (100.0, 200.0, 51))
    assert pk.flutter_speed == pytest.approx(137.2, rel=0.01)                   # Goland 1945
    return wing, 0.65 * pk.flutter_speed


def _frequency_domain_rms(wing, V, rows, gust):
    """RMS of ``rows @ xi`` by direct integration over frequency of the Dryden response on strip
    GAFs evaluated at every frequency (no fit): xi = C_s(iw)^-1 q Q_hg(ik) / V w_g."""
    from aerotrim.aero.strip import gaf as strip_gaf
    rho, b = wing.density, wing.semichord
    q = 0.5 * rho * V ** 2
    M, B, K = wing.modal.mass, wing.modal.damping, wing.modal.stiffness
    w = np.concatenate([[0.0], np.geomspace(1e-4, 20 * wing.modal.frequencies.max(), 20001)])
    G = strip_gaf(wing, w * b / V, gust=True)
    h, g = G.columns("structural"), G.columns("gust")[0]
    T = np.array([rows @ np.linalg.solve(-wl ** 2 * M + 1j * wl * B + K - q * Ql[:, h], q * Ql[:, g] / V)
                  for wl, Ql in zip(w, G.Q)])
    f = np.abs(T) ** 2 * gust.psd(w, V)[:, None]
    return np.sqrt(np.trapezoid(f, w, axis=0)), np.sqrt(np.trapezoid(w[:, None] ** 2 * f, w, axis=0))


def test_goland_gust_rms_from_the_default_fit_within_one_percent_of_the_frequency_domain(goland_case):
    """Goland wing at 65 % of the p-k flutter speed in Dryden turbulence (L = 762 m): RMS tip
    deflection and root bending moment (mode displacement) of the ASE model built on the default
    4-lag minimum-state fit, against the frequency-domain response on the strip GAFs themselves."""
    from aerotrim.aero.strip import gaf as strip_gaf
    from aerotrim.ase.flutter import default_k
    wing, V = goland_case
    gust = ase.dryden(762.0, 1.0)
    tip = ase.Sensor.at("tip", wing, wing.semi_span)
    root = ase.SectionLoad.beam("root_bending", wing, 0.0, "bending")
    rows = np.vstack([tip.row, np.array(root.mass_row) @ np.linalg.solve(wing.modal.mass,
                                                                          wing.modal.stiffness)])
    exact, exact_rate = _frequency_domain_rms(wing, V, rows, gust)
    gaf = strip_gaf(wing, default_k(wing.modal, wing.semichord, V), gust=True)
    fit = rfa.minimum_state(gaf, lags=4)                                    # the default fit
    assert np.all(fit.static_errors < 1e-10)                                # Q~(0) = Q(0) kept
    assert set(fit.to_dict()["static_errors"]) == set(gaf.col_names)
    model = ase.ASEModel(wing, fit, gust=gust, sensors=[tip], loads=[root])
    res = at.rms(model, outputs=["tip", "root_bending"], speed=V, density=wing.density)
    assert res["tip"] == pytest.approx(exact[0], rel=0.01)
    assert res["root_bending"] == pytest.approx(exact[1], rel=0.01)
    assert res.units == {"tip": "m", "root_bending": "N m"}
    # Rice's N0 against the frequency-domain rate RMS: the rate weights the resonances, where the
    # 4-lag fit of the Sears column is least accurate (measured 8 % low), so only a loose check
    assert np.allclose(res.n0, exact_rate / exact / (2 * np.pi), rtol=0.12)
    # the earlier default (no constraint, roots spread quadratically to k_max) is far off
    old = rfa.minimum_state(gaf, roots=rfa.default_roots(gaf.k, 4), constraints=0)
    r_old = at.rms(ase.ASEModel(wing, old, gust=gust, sensors=[tip], loads=[root]),
                   outputs=["tip"], speed=V, density=wing.density)
    assert abs(r_old["tip"] / exact[0] - 1) > 0.1                          # measured 26 % low


def test_eq37_acceleration_gust_weights_warn_for_load_outputs_and_displacement_form(goland_case):
    """Karpel Eq. 37 weights carry k^2 (accelerations); the displacement/load form drops omega^2:
    W_hg = (q / V) |phi C_s^-1| sqrt(Phi_w)."""
    from aerotrim.rfa.weighting import physical
    rng = np.random.default_rng(9)
    k = np.array([0.0, 0.3, 0.9])
    Q = rng.normal(size=(3, 2, 3)) + 1j * rng.normal(size=(3, 2, 3))
    gaf = at.GAF(k, Q, 0.5, 0.0, {"structural": [0, 1], "gust": [2]})
    modal = ModalModel(np.diag([1.0, 2.0]), np.diag([0.1, 0.1]), np.diag([50.0, 400.0]))
    V, rho, L, phi = 20.0, 1.2, 100.0, np.array([1.0, -0.5])
    W = physical(gaf, modal, V, rho, damping=0.0, floor=0.0, gust_sensor=phi, gust_scale=L,
                 gust_output="displacement")
    qd, b = 0.5 * rho * V ** 2, 0.5
    for l in range(3):
        s = 1j * k[l] * V / b
        Ci = np.linalg.inv(modal.mass * s ** 2 + modal.damping * s + modal.stiffness - qd * Q[l][:, :2])
        x = k[l] * V / b * L / V
        psd = L / (np.pi * V) * (1 + 3 * x ** 2) / (1 + x ** 2) ** 2
        assert np.allclose(W[l, :, 2], qd / V * np.abs(phi @ Ci) * np.sqrt(psd))
    with pytest.raises(InputError):
        physical(gaf, modal, V, rho, gust_sensor=phi, gust_output="strain")
    fit = rfa.minimum_state(gaf, lags=1, weighting="physical", structure=modal, speed=V, density=rho,
                            gust_sensor=phi)
    assert fit.history["gust_weights"] == "acceleration"
    with pytest.warns(InputWarning, match="acceleration weights"):
        ase.ASEModel(modal, fit, gust=ase.dryden(L), sensors=[ase.Sensor("z", phi)])


def test_ase_command_prints_rms_and_n0_per_output(goland_case, capsys):
    from aerotrim.cli import main
    wing, V = goland_case
    rc = main(["ase", "goland_wing", "--speed", f"{V:.6f}", "--gust", "dryden", "--sigma", "2",
               "--scale", "762", "--outputs", "tip,root_bending", "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d["outputs"]) == {"tip", "root_bending"}
    assert d["outputs"]["root_bending"]["unit"] == "N m"
    assert d["inputs"] == {"gust_noise": "one-sided per rad/s"}
    # linear in sigma: twice the unit-sigma RMS of the same default model
    from aerotrim.cli.ase import build
    model, _ = build(wing, ["tip", "root_bending"], V, ase.dryden(762.0, 1.0))
    ref = at.rms(model, outputs=["tip", "root_bending"], speed=V, density=wing.density)
    assert d["outputs"]["tip"]["rms"] == pytest.approx(2 * ref["tip"], rel=1e-6)
    assert d["outputs"]["tip"]["n0"] == pytest.approx(ref.n0[0], rel=1e-6)
    r = subprocess.run([sys.executable, "-m", "aerotrim", "ase", "goland_wing", "--speed", "400"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "--speed" in r.stderr
