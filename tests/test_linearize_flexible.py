"""at.linearize on the clamped very flexible wing: the generic linearisation uses the beam's exact
state blocks (E, A) through the model's state_jacobians hook, so trim -> linearise -> eigenvalues
run through the generic tools at full size."""

import numpy as np
import pytest
from scipy.optimize import brentq

import aerotrim as at


@pytest.fixture(scope="module")
def wing():
    return at.load("patil_hale_wing_nonlinear")          # 16 elements, Peters N = 6: 224 states


def _growth(wing, V):
    eq = wing.equilibrium(speed=V)
    ev = np.linalg.eigvals(at.linearize(wing, eq).A)
    # aeroelastic roots below 200 rad/s (the stiff extension modes, 3.6e3 rad/s and up, are
    # undamped to round-off and not part of the flutter problem); the in-plane (chordwise) mode has
    # no aerodynamic damping, Re = 0 to round-off: a 1e-8 |s| margin keeps it from counting
    osc = ev[(np.abs(ev.imag) > 1.0) & (np.abs(ev.imag) < 200.0)]
    return float((osc.real - 1e-8 * np.abs(osc)).max())


def test_generic_linearisation_equals_the_beam_assembly(wing):
    eq = wing.equilibrium(speed=25.0, root_angle=0.02)
    lin = at.linearize(wing, eq)
    E, A = wing.linearize_equilibrium(eq)
    M = np.linalg.solve(E, A)
    assert np.max(np.abs(lin.A - M)) <= 1e-12 * np.max(np.abs(M))
    assert lin.B.shape == (wing.nx, wing.nu) and lin.C.shape == (wing.ny, wing.nx)
    # away from rest the hook declines and the generic symbolic path is used
    x = np.asarray(eq.x, float).copy()
    x[wing.structure.n_strains] = 1e-3
    assert wing.state_jacobians(np.zeros(wing.nx), x, eq.u, eq.p) is None


def test_undeformed_flutter_through_trim_and_linearize_matches_patil_2001(wing):
    """Patil, Hodges & Cesnik 2001: linear flutter 32.21 m/s of the undeformed HALE wing. Found here
    with nothing but at.trim (Equilibrium) and at.linearize; agrees with at.nonlinear_flutter's
    speed to its bracketing tolerance and with Patil within 0.5 %."""
    V_f = brentq(lambda V: _growth(wing, V), 31.5, 33.0, xtol=1e-3)
    assert V_f == pytest.approx(32.21, rel=0.005)
    ref = at.nonlinear_flutter(wing)
    assert V_f == pytest.approx(ref.flutter_speed, rel=2e-4)
