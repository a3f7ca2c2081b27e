"""The CVODES re-simulation behind ``ManoeuvreSolution.verify``: its tolerance is in units of each
state's scale, so a state of a nanometre is integrated as accurately as one of a kilometre."""

import casadi as ca
import numpy as np
import pytest

from aerotrim.errors import InputError
from aerotrim.simulate import PiecewiseSimulator

W, ZETA, A0 = 10.0, 0.01, 1e-9      # rad/s, -, m


def oscillator():
    z, v, p = ca.SX.sym("z", 2), ca.SX.sym("v", 1), ca.SX.sym("p", 0)
    return ca.Function("f", [z, v, p], [ca.vertcat(z[1], -W ** 2 * z[0] - 2 * ZETA * W * z[1] + v)])


def free_response(t):
    """Analytic free response of the damped oscillator released from rest at A0."""
    wd = W * np.sqrt(1 - ZETA ** 2)
    return A0 * np.exp(-ZETA * W * t) * (np.cos(wd * t) + ZETA * W / wd * np.sin(wd * t))


def test_scaled_integration_resolves_a_nanometre_oscillation():
    """16 cycles of a 1e-9 m, 1 % damped oscillation: with the scale the error is below 1e-6 of the
    amplitude; with the absolute tolerance 1e-10 in metres the same integration is 67 % wrong."""
    t = np.linspace(0.0, 10.0, 11)
    V = np.zeros((1, 10))
    _, Z = PiecewiseSimulator(oscillator(), tolerance=1e-10, scale=[A0, A0 * W]).run([A0, 0.0], V, [], t)
    assert np.abs(Z[0] - free_response(t)).max() / A0 < 1e-6
    _, Z = PiecewiseSimulator(oscillator(), tolerance=1e-10).run([A0, 0.0], V, [], t)
    assert np.abs(Z[0] - free_response(t)).max() / A0 > 1e-2


@pytest.mark.parametrize("scale", [[1.0], [1.0, 0.0], [1.0, -1.0], [1.0, np.nan]])
def test_a_scale_that_is_not_one_positive_magnitude_per_state_is_refused(scale):
    with pytest.raises(InputError, match="PiecewiseSimulator scale"):
        PiecewiseSimulator(oscillator(), scale=scale)
