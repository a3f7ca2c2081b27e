"""State-space flutter sweeps: stacked eigenvalue solves, eigenvalue continuation, build once.

The continuation tracker must follow the same branches as the all-pairs shape (MAC) tracker on the
reference problems (Goland 1945, Hodges & Pierce, Patil 2001), root for root.
"""

import numpy as np
import pytest
from scipy.linalg import eig

import aerotrim as at
from aerotrim.aeroelastic import statespace as ss
from aerotrim.aeroelastic.tracking import assign_branches, check_speeds


@pytest.fixture(scope="module")
def systems():
    return {name: at.load(name) for name in ("goland_wing", "typical_section_hp", "patil_hale_wing")}


@pytest.mark.parametrize("name,aero", [
    ("goland_wing", "peters"), ("goland_wing", "jones"), ("goland_wing", "steady"),
    ("typical_section_hp", "peters"), ("typical_section_hp", "quasi-steady"),
    ("typical_section_hp", "steady"), ("patil_hale_wing", "peters"), ("patil_hale_wing", "steady"),
])
def test_continuation_follows_the_same_branches_as_all_pairs_mac(systems, name, aero):
    system = systems[name]
    V = check_speeds(system.speeds)
    sw = ss.sweep_for(system, aero, 6)
    seeds = ss._seeds(system.modal)
    stats = {}
    cont = ss._track_continuation(sw, V, system.density, seeds, stats)
    ref = ss._track_mac(sw, V, system.density, seeds)
    assert np.allclose(cont, ref, rtol=0, atol=1e-9 * abs(ref).max())
    assert stats["fallback_speeds"] < V.size // 10      # shapes are the exception, not the rule
    r1 = at.flutter(system, method="state-space", aero=aero)
    r2 = at.flutter(system, method="state-space", aero=aero, tracking="mac")
    assert r1.flutter_mode == r2.flutter_mode
    if r1.flutter_speed is None:
        assert r2.flutter_speed is None
    else:
        assert r1.flutter_speed == pytest.approx(r2.flutter_speed, rel=1e-9)


def test_coalescence_of_undamped_modes_gives_one_unstable_and_one_stable_branch(systems):
    # steady aerodynamics, no damping: past the merging speed the pair is +-sigma + i omega; the two
    # branches must take one root each (not both the same), the first merging branch the unstable one
    hp = systems["typical_section_hp"]
    out = ss.statespace_sweep(hp, "steady", (1.9, 2.2, 4))
    r = out["roots"]
    assert np.allclose(r[:, 0].imag, r[:, 1].imag) and np.all(r[:, 0].real > 0)
    assert np.allclose(r[:, 0].real, -r[:, 1].real)


def test_assign_branches_gives_one_root_per_branch_and_ties_to_the_less_stable_root():
    eigs = np.array([-0.5 + 2j, 0.5 + 2j, 1 - 3j, 5j])
    vecs = np.array([[1, 1, 1, 0], [1j, -1j, 0, 1]], complex)
    refs = [(2j, np.array([1, 0], complex)), (2j, np.array([1, 0], complex)), (5j, np.array([0, 1.0]))]
    assert assign_branches(eigs, vecs, refs) == [1, 0, 3]


def test_mapped_matrices_and_stacked_eigenvalues_match_one_speed_at_a_time(systems):
    wing = systems["goland_wing"]
    sw = ss.sweep_for(wing, "peters", 6)
    V = np.array([60.0, 137.0, 240.0])
    E, A = sw.matrices_many(V, 0.9)
    p = sw.model.parameter_values
    for i, v in enumerate(V):
        p[sw._iv], p[sw._ir] = v, 0.9
        Ei, Ai = (np.array(X) for X in sw._jac(p))
        assert np.array_equal(E[i], Ei) and np.array_equal(A[i], Ai)
        # the oscillatory (structural) roots; the inflow roots sit in clusters of repeated
        # eigenvalues, sensitive to round-off in any algorithm
        osc = lambda s: np.sort_complex(s[(s.imag > 1.0) & (s.real > -0.1 * s.imag)])
        qz = osc(eig(Ai, Ei, right=False))
        assert qz.size >= wing.n_modes - 1
        assert np.allclose(osc(sw.eigenvalues(V, 0.9)[i]), qz, rtol=1e-10, atol=0)


def test_the_sweep_is_built_once_per_system_and_rebuilt_for_a_new_modal_model():
    wing = at.load("goland_wing")
    sw = ss.sweep_for(wing, "peters", 6)
    assert ss.sweep_for(wing, "peters", 6) is sw
    assert ss.sweep_for(wing, "peters", 4) is not sw
    del wing.__dict__["modal"]                # cached_property: the next access rebuilds it
    assert ss.sweep_for(wing, "peters", 6) is not sw


def test_a_system_stays_picklable_after_a_sweep_and_its_cache_goes_with_it():
    import gc
    import pickle
    wing = at.load("goland_wing")
    at.flutter(wing, method="state-space", aero="peters", speeds=(100.0, 150.0, 6))
    assert pickle.loads(pickle.dumps(wing)).n_modes == wing.n_modes
    key = id(wing)
    assert key in ss._SWEEPS
    del wing
    gc.collect()
    assert key not in ss._SWEEPS


def test_unknown_tracking_is_an_input_error(systems):
    with pytest.raises(at.InputError, match="tracking"):
        at.flutter(systems["typical_section_hp"], method="state-space", aero="peters", tracking="x")


def test_qz_path_for_a_singular_descriptor_matrix_gives_the_same_sweep(systems, monkeypatch):
    hp = systems["typical_section_hp"]
    ref = ss.statespace_sweep(hp, "peters", (0.5, 3.0, 26))
    monkeypatch.setattr(ss.StateSpaceSweep, "COND_MAX", 0.0)     # treat every E as singular
    assert ss.sweep_for(hp, "peters", 6).standard_form(*ss.sweep_for(hp, "peters", 6)
                                                       .matrices_many([1.0, 2.0], 1.0)) is None
    qz = ss.statespace_sweep(hp, "peters", (0.5, 3.0, 26))
    assert np.allclose(qz["roots"], ref["roots"], rtol=0, atol=1e-9 * abs(ref["roots"]).max())
    assert qz["flutter_speed"] == pytest.approx(ref["flutter_speed"], rel=1e-9)
