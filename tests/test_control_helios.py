"""An LQR that stabilises the free-flying Helios' unstable phugoid at 227 kg payload (seeds 001 and
002), checked on the full exact linear model and in nonlinear simulation."""

import control
import numpy as np
import pytest

import aerotrim as at
from aerotrim.aircraft.flexible import phugoid, trim_payload

LEVEL = at.LevelFlight(speed=12.192, altitude=0.0)
# states no other state depends on (position, altitude, heading): left out of the feedback
NEUTRAL = ("north", "east", "altitude", "q3")


def test_lqr_stabilises_the_heavy_helios_phugoid_on_the_full_and_the_nonlinear_model():
    helios = at.load("helios", elements=2)
    op = trim_payload(helios, LEVEL, [0.0, 100.0, 200.0, 227.0])[-1]
    assert phugoid(helios, op).eigenvalue.real > 0.05          # seed 001: unstable when heavy
    lin = at.linearize(helios, op)
    names, inputs = lin.state_names, lin.input_names            # flap, aileron, throttle, yaw
    keep = [i for i, n in enumerate(names) if n not in NEUTRAL]
    A, B = lin.A[np.ix_(keep, keep)], lin.B[keep]
    Q = 1e-6 * np.eye(len(keep))
    for n, wq in (("u", 1.0), ("w", 1.0), ("q", 10.0), ("q2", 100.0)):
        Q[keep.index(names.index(n)), keep.index(names.index(n))] += wq
    K, _, _ = control.lqr(A, B, Q, 10.0 * np.eye(len(inputs)))
    Kf = np.zeros((len(inputs), len(names)))
    Kf[:, keep] = K
    cl = np.linalg.eigvals(lin.A - lin.B @ Kf)
    assert cl.real.max() < 1e-6                                  # only the neutral modes remain at 0
    assert np.sum(np.abs(cl) < 1e-6) <= len(NEUTRAL)
    # nonlinear closed loop from a 0.3 m/s speed perturbation: the phugoid decays instead of growing
    law = at.state_feedback(K, op, states=[names[i] for i in keep], controls=inputs)
    start = dict(op.states)
    start["u"] += 0.3
    sim = at.simulate(helios, start, 20.0, points=41, controls=law, parameters=dict(op.parameters),
                      method="midpoint", dt=0.05)
    du = sim["u"] - op.states["u"]
    assert abs(du[-1]) < 0.1 * 0.3 and np.max(np.abs(du[sim.t > 10.0])) < 0.2 * 0.3
