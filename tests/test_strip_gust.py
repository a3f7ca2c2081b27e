"""Gusts in the nonlinear strips: the local air velocity (freestream + wind at each strip) with the
rate-free gust form of Peters' inflow (aerotrim.aero.strip_nonlinear)."""

import numpy as np

import aerotrim as at
from aerotrim.aero.peters import peters_matrices
from aerotrim.beam import BeamStructure, Member, Section
from aerotrim.beam.flexible_wing import FlexibleWing
from aerotrim.beam.members import Aerofoil

V, W = 20.0, 0.8          # m/s; W: an upward gust


def build(gusts, inflow=3):
    sec = Section.isotropic(1e8, 1.5e4, 2e4, 4e6, 0.75, inertia=0.1, cg=(0.02, 0.0))
    a = Aerofoil(chord=1.0, ref_axis=0.45, inflow_states=inflow, cd0=0.01, tip_loss=1.0)
    return FlexibleWing(BeamStructure([Member("wing", 8.0, 4, sec)]), {"wing": a}, speed=V,
                        density=0.5, gusts=gusts)


def test_without_wind_the_gust_model_is_the_model():
    a, b = build(True), build(False)
    assert a.state_names == b.state_names and a.nw == 3 * 4 and b.nw == 0
    rng = np.random.default_rng(1)
    x, xd = 1e-3 * rng.standard_normal(a.nx), 1e-3 * rng.standard_normal(a.nx)
    ra = np.asarray(a.residual_w(xd, x, a.control_vector(), np.zeros(a.nw), a.parameter_values))
    rb = np.asarray(b.residual(xd, x, b.control_vector(), b.parameter_values))
    assert np.abs(ra - rb).max() <= 1e-12 * np.abs(rb).max()
    assert [p.name for p in a.wind_points] == [f"wing_e{k}" for k in range(4)]


def test_a_steady_upward_gust_is_the_wing_pitched_into_the_tilted_wind():
    """Wind (-V, 0, -W) on the unrotated wing = freestream sqrt(V^2 + W^2) on the wing pitched
    nose up by atan(W / V): the same strains, with the shifted inflow states mu = -A^-1 c q."""
    g = build(True)
    ref = build(False).equilibrium(speed=np.hypot(V, W), root_angle=np.arctan2(W, V))
    assert ref.tip_vertical_displacement > 0.05
    n = g.n_strains
    x = np.zeros(g.nx)
    x[:n] = ref.eps
    # the pitched wing's shape seen in the unrotated frame
    h = g._static()["tangent"].chain.h(ref.eps, 0.0)
    A, _, c = peters_matrices(3)
    gust = np.array([0.0, 0.0, -W])
    for j, sp in enumerate(g.strips.strips):
        nrm = sp.side * h[12 * sp.point + 9:12 * sp.point + 12]
        x[2 * n + sp.inflow.start:2 * n + sp.inflow.stop] = -np.linalg.solve(A, c) * (nrm @ gust)
    w = np.tile(gust, 4)
    r = np.asarray(g.residual_w(np.zeros(g.nx), x, g.control_vector(), w,
                                g.parameter_vector({"speed": V}))).ravel()
    assert np.abs(r).max() < 1e-8
    # and the gust lifts the wing: the residual without it is not zero
    r0 = np.asarray(g.residual_w(np.zeros(g.nx), x, g.control_vector(), 0 * w,
                                 g.parameter_vector({"speed": V}))).ravel()
    assert np.abs(r0).max() > 1e-3


def test_one_minus_cosine_gust_response_of_the_clamped_wing():
    g = build(True, inflow=2)
    eq = g.equilibrium(speed=V)
    sim = at.simulate(g, eq, 0.6, disturbances=at.wind.OneMinusCosine(amplitude=1.0, duration=0.3),
                      method="midpoint", points=61, dt=0.005)
    tip = -sim["tip_z"]
    assert tip.max() > 1e-3                        # an upward gust bends the tip up
    assert abs(tip[0]) < 1e-12
