"""Gust fields: closed-form values and turbulence statistics."""

import numpy as np
import pytest
from scipy.signal import welch

import aerotrim as at
from aerotrim.ase.gust import GustFilter


def test_one_minus_cosine_has_its_closed_form_shape():
    g = at.wind.OneMinusCosine(amplitude=3.0, duration=2.0, start=1.0)
    for t in (0.0, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0):
        s = (t - 1.0) / 2.0
        expect = 1.5 * (1 - np.cos(2 * np.pi * s)) if 0 <= s <= 1 else 0.0
        assert g.sample(t)[2] == pytest.approx(-expect, abs=1e-14)   # up-gust: wind_down < 0


def test_non_uniform_gust_matches_seed_001_formula_and_vanishes_outside_r0():
    """Seed 001 (Su, "Discrete Non-uniform Gust Model"): A = 1/2 A_c [1 - cos(2 pi t/t_g)]
    sqrt((A_E cos eta)^2 + (A_N sin eta)^2), A_E,N = sin(pi/2 [1 - (r/r0)^n_E,N])."""
    g = at.wind.NonUniformGust(center=(100.0, 20.0), radius=40.0, amplitude=10.0, duration=4.0,
                               n_east=2.0, n_north=4.0, start=1.0)
    t = 2.0                              # a quarter into the gust: 1 - cos(pi/2) = 1
    for dn, de in [(0.0, 10.0), (10.0, 0.0), (12.0, -25.0), (-30.0, 20.0)]:
        r, eta = np.hypot(dn, de), np.arctan2(dn, de)
        ae = np.sin(np.pi / 2 * (1 - (r / 40.0) ** 2))
        an = np.sin(np.pi / 2 * (1 - (r / 40.0) ** 4))
        expect = 0.5 * 10.0 * np.sqrt((ae * np.cos(eta)) ** 2 + (an * np.sin(eta)) ** 2)
        assert g.amplitude_at(t, 100.0 + dn, 20.0 + de) == pytest.approx(expect, rel=1e-12)
    assert float(g.amplitude_at(t, 100.0, 20.0)) == pytest.approx(5.0)        # centre
    assert float(g.amplitude_at(t, 100.0, 60.5)) == 0.0                       # outside r0
    assert float(g.amplitude_at(0.5, 100.0, 20.0)) == 0.0                     # before the start


@pytest.mark.parametrize("kind", ["dryden", "von_karman"])
def test_turbulence_series_has_the_filter_rms_and_spectrum(kind):
    """The exact discretisation keeps the filter's variance: sample RMS within 5 % of sigma over
    ~5000 correlation times; Welch PSD within 20 % of the analytic one-sided PSD (Dryden exact;
    von Karman through its rational approximation, itself within 5 %) over 0.05-2 rad/s."""
    sigma, L, V = 1.5, 200.0, 50.0
    turb = at.wind.Turbulence(kind, sigma=sigma, scale=L, speed=V, duration=20000.0, dt=0.1, seed=3)
    assert np.std(turb.values) == pytest.approx(sigma, rel=0.05)
    f, pxx = welch(turb.values, fs=1 / 0.1, nperseg=4096)
    omega = 2 * np.pi * f
    psd = pxx / (2 * np.pi)                      # one-sided per Hz -> one-sided per rad/s
    band = (omega > 0.05) & (omega < 2.0)
    exact = GustFilter(kind, L, sigma).psd(omega[band], V)
    ratio = psd[band] / exact
    assert np.median(ratio) == pytest.approx(1.0, rel=0.1)
    assert np.all(np.abs(np.convolve(ratio, np.ones(15) / 15, "valid") - 1) < 0.2)


def test_fields_add_and_bad_parameters_are_named():
    a = at.wind.OneMinusCosine(1.0, 1.0)
    b = at.wind.OneMinusCosine(2.0, 1.0)
    assert (a + b).sample(0.5)[2] == pytest.approx(-3.0)
    with pytest.raises(at.InputError, match="gust duration"):
        at.wind.OneMinusCosine(1.0, 0.0)
    with pytest.raises(at.InputError, match="gust radius"):
        at.wind.NonUniformGust((0, 0), -1.0, 1.0, 1.0)
