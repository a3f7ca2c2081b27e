"""One strip aerodynamics: the nonlinear time-domain strips linearised about the undeformed wing equal
the linear frequency-domain strip GAFs of the same wing (quasi-steady and Peters inflow, 1e-8), with
Prandtl-Glauert and tip loss from the shared corrections; both force-direction options."""

import numpy as np
import pytest

from aerotrim.aero.sections import Aerofoil, force_directions, tip_loss_factor
from aerotrim.aero.strip import StripSet, strip_aero
from aerotrim.aero.strip_nonlinear import strip_loads
from aerotrim.beam import BeamStructure, Member, Section
from aerotrim.beam.flexible_wing import FlexibleWing
from aerotrim.beam.linear import mass_matrix

V, RHO, A_SOUND = 30.0, 0.5, 120.0


def wing(inflow, direction="wind", tip_loss=2.0):
    sec = Section.isotropic(1e7, 2e4, 3e4, 5e5, 0.8, inertia=0.12, cg=(0.03, 0.0))
    aero = Aerofoil(chord=1.2, ref_axis=0.4, cl_alpha=5.9, inflow_states=inflow, tip_loss=tip_loss,
                    speed_of_sound=A_SOUND, force_direction=direction)
    st = BeamStructure([Member("wing", 10.0, 4, sec)])
    return FlexibleWing(st, {"wing": aero}, speed=V, density=RHO)


def gaf_of(w, k, aero_kind, n_inflow):
    """Linear strip GAFs of the same wing: generalised coordinates = the strains, each strip's
    plunge (down) and pitch (nose up) from the beam's exact point Jacobian at rest."""
    st = w.structure
    T_ = w._static()["tangent"]
    eq = w.equilibrium(speed=V)
    fr = T_.chain.frames(eq.eps, 0.0, twists=True)
    pts = [s.point for s in w.strips.strips]
    J = T_.chain.point_jacobian(fr, pts)
    a = w.strips.strips[0].aerofoil
    b = a.semichord
    T = np.zeros((len(pts), 3, st.n_strains))
    for i, (sp, Jk) in enumerate(zip(w.strips.strips, J)):
        h = eq.h[12 * sp.point:12 * sp.point + 12]
        nrm = sp.side * h[9:12]
        T[i, 0] = -(nrm @ Jk[0:3]) / b
        T[i, 1] = sp.side * (h[9:12] @ Jk[6:9])
    d_tip = np.array([s.d_tip for s in w.strips.strips])
    mach = V / A_SOUND
    ss = StripSet(np.zeros(len(pts)), np.array([s.weight for s in w.strips.strips]), b,
                  np.full(len(pts), a.elastic_axis), T, st.n_strains,
                  np.full(len(pts), a.cl_alpha / np.sqrt(1 - mach ** 2)),
                  tip_loss_factor(d_tip, b, a.tip_loss), np.ones(len(pts)),
                  list(w.state_names[:st.n_strains]))
    return strip_aero(ss).Q(k, aero_kind, n_inflow)


def nonlinear_gaf(w, k):
    """``Q(ik)`` of the linearised nonlinear strips: aerodynamic generalised force over
    ``rho V^2 / 2`` per unit strain amplitude, the inflow states eliminated at each frequency."""
    st = w.structure
    n = st.n_strains
    eq = w.equilibrium(speed=V)
    E, A = w.linearize_equilibrium(eq)
    iv, il = slice(n, 2 * n), slice(2 * n, None)
    F_hdd = mass_matrix(st, eq.eps) - E[iv, iv]
    F_hd = st.damping + A[iv, iv]
    F_h = st.stiffness + A[iv, :n]
    q = 0.5 * RHO * V ** 2
    b = w.strips.strips[0].aerofoil.semichord
    out = []
    for kk in np.atleast_1d(k):
        om = kk * V / b
        F = -om ** 2 * F_hdd + 1j * om * F_hd + F_h
        if w.n_inflow:
            Ein, Ain = E[il], A[il]
            lhs = 1j * om * Ein[:, il] - Ain[:, il]
            rhs = Ain[:, :n] + 1j * om * Ain[:, iv] + om ** 2 * Ein[:, iv]
            F = F + A[iv, il] @ np.linalg.solve(lhs, rhs)
        out.append(F / q)
    return np.array(out)


K = [0.0, 0.05, 0.2, 0.6, 1.5]


@pytest.mark.parametrize("direction", ["wind", "normal"])
@pytest.mark.parametrize("inflow, kind", [(0, "quasi-steady"), (4, "peters")])
def test_linearised_nonlinear_strips_equal_linear_strip_gafs(inflow, kind, direction):
    w = wing(inflow, direction)
    Q_nl = nonlinear_gaf(w, K)
    Q_lin = gaf_of(w, K, kind, inflow)
    scale = np.abs(Q_lin).max()
    assert scale > 1.0
    assert np.abs(Q_nl - Q_lin).max() <= 1e-8 * scale


def test_force_direction_options_at_a_lifting_strip():
    """'wind': lift normal to the effective relative wind (its chordwise part is the leading-edge
    suction); 'normal': lift along the section normal, drag along the chord."""
    alpha, b = 0.1, 0.6
    h = np.concatenate([np.zeros(3), [0, 1, 0], [np.cos(alpha), 0, -np.sin(alpha)],
                        [np.sin(alpha), 0, np.cos(alpha)]])       # right-wing strip pitched nose up
    res = {}
    for opt in ("wind", "normal"):
        a = Aerofoil(chord=2 * b, ref_axis=0.25, cl_alpha=2 * np.pi, inflow_states=0, cd0=0.01,
                     force_direction=opt)
        F = np.asarray(strip_loads(a, 1.0)(h, np.zeros(12), np.zeros(12), [], [], [-V, 0, 0],
                                           np.zeros(3), RHO, 0.0, 100.0)[0]).ravel()
        res[opt] = F[:3]
    wy, nrm = h[6:9], h[9:12]
    yd, zd = V * np.cos(alpha), V * np.sin(alpha)          # section moving through the air
    w_eff = -zd
    L = RHO * b * yd ** 2 * 2 * np.pi * w_eff / yd
    D = RHO * b * V ** 2 * 0.01
    lift_dir, drag_dir = force_directions("wind", wy, nrm, yd, zd, w_eff)
    assert np.allclose(res["wind"], L * lift_dir + D * drag_dir, rtol=1e-12, atol=1e-9)
    # chordwise: the leading-edge suction (forward, w_eff < 0 here gives L < 0 ... and L w_eff > 0)
    suction = L * w_eff / np.hypot(yd, w_eff)
    assert suction > 0
    assert res["wind"] @ wy == pytest.approx(suction + D * (drag_dir @ wy), rel=1e-12)
    assert np.allclose(res["normal"], L * nrm - D * wy, rtol=1e-12, atol=1e-9)
    # the same normal force to first order; the chordwise force differs by the suction
    assert res["normal"] @ nrm == pytest.approx(L, rel=1e-12)


def test_force_direction_changes_only_in_plane_equilibrium_of_a_lifting_wing():
    a = wing(0, "wind", tip_loss=0.0).equilibrium(speed=V, root_angle=0.005)
    b = wing(0, "normal", tip_loss=0.0).equilibrium(speed=V, root_angle=0.005)
    assert a.tip_vertical_displacement == pytest.approx(b.tip_vertical_displacement, rel=0.02)
    assert abs(a.tip_displacement[0] - b.tip_displacement[0]) > 1e-6
