"""Beam modelling gaps of issue #10: spanwise tables in one member, cm_alpha, tip loss across chained
members, point loads with a chordwise offset, twist outputs and chord points, lumped-inertia modes."""

import numpy as np
import pytest

import aerotrim as at
from aerotrim.beam import BeamStructure, LumpedMass, Member, PointLoad, Section, structural_modes
from aerotrim.beam.flexible_wing import FlexibleWing
from aerotrim.beam.members import Aerofoil

N = 4
G0 = 9.80665


def tables():
    secs = [Section.isotropic(1e7, 1.2e4 - 2e3 * i, 2.5e4 - 4e3 * i, 4e5, 0.9 - 0.1 * i,
                              inertia=0.1 - 0.01 * i, cg=(0.02 * i, 0.0), damping_ratio=1e-4)
            for i in range(N)]
    aeros = [Aerofoil(chord=1.2 - 0.1 * i, ref_axis=0.45 + 0.02 * i, cl_alpha=6.0 - 0.2 * i,
                      cm0=-0.01 * i, inflow_states=2, tip_loss=1.5) for i in range(N)]
    return secs, aeros


def varying_wing():
    secs, aeros = tables()
    st = BeamStructure([Member("wing", 8.0, N, secs)])
    return FlexibleWing(st, {"wing": aeros}, speed=20.0, density=0.4)


def chained_wing():
    secs, aeros = tables()
    members = [Member(f"w{i}", 2.0, 1, secs[i], parent=None if i == 0 else f"w{i - 1}")
               for i in range(N)]
    return FlexibleWing(BeamStructure(members), {f"w{i}": aeros[i] for i in range(N)}, speed=20.0,
                        density=0.4)


def test_spanwise_tables_in_one_member_equal_the_chained_member_form():
    a, b = varying_wing(), chained_wing()
    assert [s.d_tip for s in a.strips.strips] == pytest.approx([s.d_tip for s in b.strips.strips],
                                                               abs=1e-14)
    assert a.strips.strips[0].d_tip == pytest.approx(7.0)      # from the tip of the whole surface
    ea = a.equilibrium(speed=20.0, root_angle=0.03, gravity=True)
    eb = b.equilibrium(speed=20.0, root_angle=0.03, gravity=True)
    assert abs(ea.tip_vertical_displacement) > 0.05
    assert np.abs(ea.eps - eb.eps).max() <= 1e-10 * np.abs(ea.eps).max()
    assert np.allclose(ea.tip_displacement, eb.tip_displacement, rtol=0, atol=1e-10)
    Ea, Aa = a.linearize_equilibrium(ea)
    Eb, Ab = b.linearize_equilibrium(eb)
    assert np.abs(Ea - Eb).max() <= 1e-10 * np.abs(Ea).max()
    assert np.abs(Aa - Ab).max() <= 1e-10 * np.abs(Aa).max()


@pytest.mark.parametrize("direction", ["normal", "wind"])
def test_cm_alpha_equals_a_shifted_reference_axis_in_statics(direction):
    """A quarter-chord moment slope cm_alpha moves the aerodynamic centre ahead by cm_alpha /
    cl_alpha chords: the same static loads as the reference axis that much further aft. Exact with
    the lift along the section normal; with the lift normal to the relative wind the shifted lift's
    lever acts on its normal part only (cos of the effective angle: a second-order difference)."""
    sec = Section.isotropic(1e8, 1e4, 2e4, 4e6, 0.75, inertia=0.1)
    cla, cma = 2 * np.pi, 0.4

    def build(ref_axis, cm_alpha):
        a = Aerofoil(chord=1.0, ref_axis=ref_axis, cl_alpha=cla, cm_alpha=cm_alpha, inflow_states=0,
                     tip_loss=2.0, force_direction=direction)
        return FlexibleWing(BeamStructure([Member("wing", 16.0, 8, sec)]), {"wing": a}, speed=25.0,
                            density=0.0889)

    e1 = build(0.5, cma).equilibrium(speed=25.0, root_angle=0.02)
    e2 = build(0.5 + cma / cla, 0.0).equilibrium(speed=25.0, root_angle=0.02)
    e0 = build(0.5, 0.0).equilibrium(speed=25.0, root_angle=0.02)
    assert abs(e1.tip_twist - e0.tip_twist) > 1e-3                # the slope does something
    tol = 1e-10 if direction == "normal" else 1e-3
    assert np.abs(e1.eps - e2.eps).max() <= tol * np.abs(e1.eps).max()


def test_point_load_with_chordwise_offset_equals_force_plus_moment():
    sec = Section.isotropic(1e8, 1e4, 2e4, 4e6, 0.75, inertia=0.1)
    st = BeamStructure([Member("wing", 10.0, 6, sec)])
    f, y = np.array([0.0, 0.0, -50.0]), -0.3                 # upward dead force 0.3 m aft of the axis
    for follower in (False, True):
        off = PointLoad("wing", -1, force=f, follower=follower, offset=(0.0, y, 0.0))
        a = FlexibleWing(st, loads=[off]).equilibrium(speed=1.0, density=0.0)
        # the equivalent: the force at the node plus the moment (C offset) x f, iterated to the
        # deformed frame C of the first solution (dead force) or in the local frame (follower)
        C = st.node_frame(a.h, "wing", -1)[1]
        if follower:
            eq = PointLoad("wing", -1, force=f, moment=np.cross([0.0, y, 0.0], f), follower=True)
        else:
            eq = PointLoad("wing", -1, force=f, moment=np.cross(C @ [0.0, y, 0.0], f))
        b = FlexibleWing(st, loads=[eq]).equilibrium(speed=1.0, density=0.0)
        assert abs(a.tip_twist) > 1e-3
        assert np.abs(a.eps - b.eps).max() <= 1e-9 * np.abs(a.eps).max()


def test_lumped_mass_with_chordwise_offset_twists_the_wing_by_its_weight_moment():
    sec = Section.isotropic(1e8, 1e4, 1e9, 1e9, 0.0)
    m, y = 3.0, 0.2                                           # 0.2 m ahead of the axis
    st = BeamStructure([Member("wing", 4.0, 2, sec)], [LumpedMass("wing", -1, m, offset=(0.0, y, 0.0))])
    eq = FlexibleWing(st).equilibrium(speed=1.0, density=0.0, gravity=True)
    assert eq.root_loads["torsion"] == pytest.approx(-m * G0 * y, rel=1e-4)   # nose down
    assert eq.tip_twist == pytest.approx(-m * G0 * y * 4.0 / 1e4, rel=1e-3)


def test_twist_outputs_and_chord_points():
    sec = Section.isotropic(1e8, 1e4, 2e4, 4e6, 0.75, inertia=0.1)
    a = Aerofoil(chord=1.0, ref_axis=0.4, inflow_states=0)
    st = BeamStructure([Member("wing", 10.0, 4, sec, twist=0.05)])
    w = FlexibleWing(st, {"wing": a})
    e0 = w.equilibrium(speed=1.0, density=0.0, root_angle=0.1)
    assert e0.tip_twist == pytest.approx(0.0, abs=1e-14)            # elastic
    assert e0.tip_chord_twist == pytest.approx(0.05, abs=1e-12)     # geometric, root frame
    op = at.trim(w, at.Equilibrium(), fix={"flap_wing": 0.0},
                 parameters={"speed": 1.0, "density": 0.0, "root_angle": 0.1, "tip_moment": 0.0})
    assert op.outputs["tip_chord_twist"] == pytest.approx(0.05, abs=1e-12)
    # a pure torque: chord twist = built-in + elastic twist; the trailing edge moves down
    T = 200.0
    w2 = FlexibleWing(st, {"wing": a}, loads=[PointLoad("wing", -1, moment=(T, 0.0, 0.0),
                                                        follower=True)])
    e = w2.equilibrium(speed=1.0, density=0.0)
    assert e.tip_twist == pytest.approx(T * 10.0 / 1e4, rel=1e-9)
    assert e.tip_chord_twist == pytest.approx(0.05 + T * 10.0 / 1e4, rel=1e-9)
    le = e.chord_point_displacement("wing", -1, 0.0)
    te = e.chord_point_displacement("wing", -1, 1.0)
    assert le[2] < 0 < te[2]                                       # nose up: LE up (-z), TE down
    assert np.allclose(e.chord_point_displacement("wing", -1, 0.4), 0.0, atol=1e-12)


def test_modes_with_inertia_lumped_at_nodes_match_the_consistent_mass_result():
    EI, GJ, m, L, n = 2e4, 1e4, 0.75, 16.0, 24
    consistent = BeamStructure([Member("wing", L, n, Section.isotropic(1e8, GJ, EI, 4e6, m))])
    le = L / n
    nodal = [LumpedMass("wing", k, m * le * (0.5 if k in (0, n) else 1.0)) for k in range(n + 1)]
    lumped = BeamStructure([Member("wing", L, n, Section.isotropic(1e8, GJ, EI, 4e6, 0.0))], nodal)
    M = at.beam.linear.mass_matrix(lumped, lumped.initial_strain)
    assert np.linalg.matrix_rank(M) < M.shape[0]                   # singular: torsion massless
    a = structural_modes(consistent, n=4)
    b = structural_modes(lumped, n=3)
    fa = [w for w, nm in zip(a.frequencies, a.names) if nm.startswith("flap")][:2]
    fb = [w for w, nm in zip(b.frequencies, b.names) if nm.startswith("flap")][:2]
    beta = np.array([1.8751040687, 4.6940911330])
    exact = beta ** 2 * np.sqrt(EI / (m * L ** 4))
    assert fa == pytest.approx(exact, rel=5e-3)
    assert fb == pytest.approx(fa, rel=5e-3)
    assert np.all(np.isfinite(b.frequencies))
