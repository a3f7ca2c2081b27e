"""at.simulate on the clamped very flexible wing (implicit, strains + Peters inflow states)."""

import numpy as np
import pytest
from scipy.signal import find_peaks

import aerotrim as at


def test_free_response_above_flutter_grows_at_the_flutter_eigenvalue_rate():
    """Patil HALE wing (Patil, Hodges & Cesnik 2001; linear flutter 32.2 m/s) at 34 m/s: a small
    perturbation along the unstable eigenvector grows like exp(sigma t), sigma the real part of the
    flutter eigenvalue of the exact linearisation. The implicit mid-point rule maps lambda to
    z = (1 + lambda h/2)/(1 - lambda h/2), so the simulated rate must equal ln|z|/h to 0.5 % and the
    continuous sigma to 1 % (step h = 7 ms, omega h = 0.15)."""
    wing = at.load("patil_hale_wing_nonlinear", elements=4)
    V, h = 34.0, 0.007
    eq = wing.equilibrium(speed=V)
    lin = at.linearize(wing, eq)
    ev, vec = np.linalg.eig(lin.A)
    osc = np.where(np.abs(ev.imag) > 1.0)[0]
    j = osc[np.argmax(ev.real[osc])]
    lam = ev[j]
    assert lam.real > 0                                  # above flutter
    dx = np.real(vec[:, j])
    x0 = np.asarray(eq.x, float) + 1e-4 * dx / np.max(np.abs(dx))
    r = at.simulate(wing, x0, 1.5, points=int(round(1.5 / h)) + 1, parameters={"speed": V},
                    method="midpoint", dt=h)
    tip0 = float(wing.outputs(eq.x, eq.u, eq.p)[wing.output_index("tip_z")])
    y = np.abs(r["tip_z"] - tip0)
    peaks = find_peaks(y)[0]
    tp, ap = r.t[peaks], y[peaks]
    keep = tp > 0.3                                      # let the other modes die out first
    rate = np.polyfit(tp[keep], np.log(ap[keep]), 1)[0]
    z = (1 + lam * h / 2) / (1 - lam * h / 2)
    assert rate == pytest.approx(np.log(abs(z)) / h, rel=0.005)
    assert rate == pytest.approx(lam.real, rel=0.01)
