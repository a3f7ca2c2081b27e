"""Structural damping of the free-flying flexible aircraft: the top-level ``damping_ratio`` of a
``flexible_aircraft`` problem (``at.load("helios", damping_ratio=0.01)``, or ``[model_options]`` of
a manoeuvre spec) gives every member the stiffness-proportional damping ``C = damping_ratio * K``.

Physics check (analytic): with proportional damping the undamped mode shapes of ``(M, K)``
diagonalise ``C``, so a mode of undamped frequency omega_i has the damping ratio
zeta_i = damping_ratio * omega_i / 2 (Rayleigh damping with no mass term; e.g. Craig & Kurdila,
"Fundamentals of Structural Dynamics", 2nd ed., section 10.5) and the roots
s = -zeta omega +- i omega sqrt(1 - zeta^2). The structure's roots computed from the damped
first-order system must be those.
"""

import numpy as np
import pytest

import aerotrim as at
from aerotrim.beam.linear import tangent_matrices
from aerotrim.errors import InputError

MU = 0.01          # s


def _roots(M, C, K):
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    return np.linalg.eigvals(A)


def test_damping_ratio_override_is_stiffness_proportional_with_zeta_mu_omega_over_two():
    ac = at.load("helios", elements=2, damping_ratio=MU)
    st = ac.structure
    n = st.stiffness.shape[0]
    M, C, K = tangent_matrices(st, np.zeros(n))
    np.testing.assert_allclose(C, MU * st.stiffness, rtol=0, atol=0)
    omega = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real))
    s = _roots(M, C, K)
    under = omega[MU * omega / 2 < 0.9]          # underdamped modes: a complex pair each
    assert under.size >= 8
    zeta = MU * under / 2
    expected = -zeta * under + 1j * under * np.sqrt(1 - zeta ** 2)
    upper = s[s.imag > 1e-9]
    for e in expected:
        assert np.min(np.abs(upper - e)) < 1e-6 * abs(e), e
    # the undamped model of the same problem file is unchanged (members' own damping_ratio, 0)
    C0 = at.load("helios", elements=2).structure.damping
    assert not np.any(C0)


def test_damping_ratio_override_damps_the_elastic_modes_of_the_trimmed_aircraft():
    """Linearised about the same trim (the damping does not change a steady state), the flight
    modes barely move while every fast elastic mode gains damping; the fastest become real."""
    level = at.LevelFlight(speed=12.192, altitude=0.0)
    lins = {}
    for mu in (0.0, MU):
        ac = at.load("helios", elements=1, damping_ratio=mu)
        op = at.trim(ac, level)
        lins[mu] = (op, at.linearize(ac, op))
    (op0, l0), (op1, l1) = lins[0.0], lins[MU]
    np.testing.assert_allclose(op1.x, op0.x, atol=1e-9)
    assert op0.outputs["alpha"] == pytest.approx(op1.outputs["alpha"], abs=1e-12)
    s0, s1 = l0.eigenvalues, l1.eigenvalues
    assert np.abs(s0).max() > 1000 and abs(s0[np.argmax(np.abs(s0))].real) < 1.0   # undamped
    fast = s1[np.abs(s1) > 1000]
    assert fast.size and np.all(np.abs(fast.imag) < 1e-6 * np.abs(fast))            # overdamped
    # the phugoid (slowest oscillatory root) within 1 %
    osc0 = s0[(s0.imag > 1e-6)]
    osc1 = s1[(s1.imag > 1e-6)]
    p0, p1 = osc0[np.argmin(np.abs(osc0))], osc1[np.argmin(np.abs(osc1))]
    assert abs(p1 - p0) < 0.01 * abs(p0)


def test_damping_ratio_override_must_be_nonnegative():
    with pytest.raises(InputError, match=r"helios.damping_ratio = -0.01"):
        at.load("helios", elements=1, damping_ratio=-0.01)
