"""patil_hale_wing_nonlinear through the composed strips (aerotrim.aero.strip_nonlinear +
aerotrim.aeroelastic.strips) and the generic trim / linearisation, against the values the code gave
before the strip aerodynamics were made one concept (commit fbe879b4c61d, computed with
``FlexibleWing.equilibrium`` and ``nonlinear_flutter`` of that commit): equilibria and flutter speeds
to 1e-8.
"""

import numpy as np
import pytest

import aerotrim as at
from aerotrim.beam.aeroelastic import nonlinear_flutter

#: commit fbe879b4c61d: {condition: (tip displacement (m, body axes), elastic tip twist (rad), first 8 strains)}
EQUILIBRIA = {
    "{'speed': 25.0, 'root_angle': 0.02}": ([-0.06481086907999849, -0.23099675204360892, -2.5262896007835685],
        0.01849737936265453,
        [-1.3254529180576653e-08, 0.0019127809222673191, -0.03638155785728521, 4.523546332617735e-06, -1.0388228864714742e-08, 0.0018771897485249762, -0.03220320463289445, 4.230938786662884e-06]),
    "{'speed': 25.0, 'root_angle': 0.03}": ([-0.13173740796268074, -0.4543832307201008, -3.5272177462725853],
        0.024908693637061195,
        [-2.614059605637172e-08, 0.0023715631310606325, -0.05110002356486493, 9.141274717747951e-06, -2.0499419674896558e-08, 0.002400011292897133, -0.04524375792760838, 8.490686388348147e-06]),
    "{'speed': 20.0, 'root_angle': 0.01, 'gravity': True}": ([0.026415959731350983, -0.19533189519558647, 2.3305316487430594],
        0.004551503383874273,
        [5.028339689220389e-09, 0.0004674211608875488, 0.034689209696129944, -1.9816806821750762e-06, 7.663801799050335e-09, 0.00046262300701264687, 0.030254186994289674, -1.7869182509885109e-06]),
    "{'speed': 25.0, 'tip_force': 30.0}": ([9.156086401756146e-29, -0.1527806937754157, -2.0126085330409498],
        -1.0454808758065666e-28,
        [3.4529768131167125e-10, -1.3870257922381385e-29, -0.02302086208099848, 3.191842149671304e-32, 1.0132332576844893e-09, -1.2847596297225707e-29, -0.0215213129566302, 2.663748272595911e-32]),
}
#: commit fbe879b4c61d: (flutter speed (m/s), frequency (rad/s), divergence speed (m/s) or None)
FLUTTER = {
    (0.0, 0.0, (20.0, 40.0, 11)): (32.13190625000006, 22.541333564787923, 37.183354097500015),
    (0.02, 0.0, (14.0, 40.0, 14)): (23.160182664972613, 15.79106227547364, None),
    (0.0, 30.0, (14.0, 40.0, 14)): (21.6556026341212, 15.205334048044351, 37.61990780090346),
}


@pytest.fixture(scope="module")
def wing():
    return at.load("patil_hale_wing_nonlinear")


@pytest.mark.parametrize("key", list(EQUILIBRIA))
def test_generic_trim_gives_the_reference_equilibria(wing, key):
    kw = eval(key)
    params = {k: (9.80665 if v is True else v) for k, v in kw.items()}
    op = at.trim(wing, at.Equilibrium(), fix={"flap_wing": 0.0}, parameters=params)
    tip, twist, eps8 = EQUILIBRIA[key]
    assert op.max_residual < 1e-10
    assert np.allclose(op.tip_displacement, tip, rtol=0, atol=1e-8)
    assert op.tip_twist == pytest.approx(twist, abs=1e-8)
    assert np.allclose(op.x[:8], eps8, rtol=0, atol=1e-8)
    eq = wing.equilibrium(**kw)                              # the thin wrapper: the same trim
    assert np.array_equal(eq.x, op.x)


@pytest.mark.parametrize("key", list(FLUTTER))
def test_flutter_speeds_unchanged(wing, key):
    root_angle, tip_force, speeds = key
    res = nonlinear_flutter(wing, root_angle=root_angle, tip_force=tip_force, speeds=speeds)
    vf, wf, vd = FLUTTER[key]
    assert res.flutter_speed == pytest.approx(vf, rel=1e-8)
    assert res.flutter_frequency == pytest.approx(wf, rel=1e-8)
    assert (res.divergence_speed is None) == (vd is None)
    if vd is not None:
        assert res.divergence_speed == pytest.approx(vd, rel=1e-8)


def small_wing():
    # through at.load: the built-in problem files ship inside the installed package
    return at.load("patil_hale_wing_nonlinear", elements=4, inflow_states=2)


def test_generic_linearisation_equals_the_assembled_descriptor_form():
    """``at.linearize`` (generic CasADi Jacobians of the implicit residual) and the beam's
    assembled ``E dx' = A dx`` give the same state matrix to 1e-8 (relative); 4 elements."""
    wing = small_wing()
    eq = wing.equilibrium(speed=25.0, root_angle=0.02)
    E, A = wing.linearize_equilibrium(eq)
    lin = at.linearize(wing, eq)
    A_ref = np.linalg.solve(E, A)
    assert np.abs(lin.A - A_ref).max() <= 1e-8 * np.abs(A_ref).max()
