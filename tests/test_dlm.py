"""Doublet-lattice GAFs through panelaero, and their rational fit flown through the state-space sweep."""

from types import SimpleNamespace

import numpy as np
import pytest

import aerotrim as at
from aerotrim.aero import dlm
from aerotrim.aero.theodorsen import theodorsen
from aerotrim.structures.modal import ModalModel

pytest.importorskip("panelaero")


def _rigid_wing(semi_span=10.0, chord=1.0):
    shapes = {"w": np.array([[1.0, 0.0], [1.0, 0.0]]), "theta": np.array([[0.0, 1.0], [0.0, 1.0]])}
    modal = ModalModel(np.eye(2), None, np.eye(2), ["plunge", "pitch"], shapes,
                       np.array([0.0, semi_span]))
    return SimpleNamespace(semi_span=semi_span, chord=chord, elastic_axis=0.5, modal=modal)


def test_high_aspect_ratio_dlm_approaches_strip_theodorsen():
    """Rectangular wing, aspect ratio 20 with its root image (wall): plunge GAF within 20 % of
    Theodorsen's 2-D ``Q_ww = (2 pi k^2 - 4 pi i k C(k)) s`` for k = 0.1-1 (3-D wake effects remain),
    and the steady pitch stiffness ratio to 2-D ``pi b c s`` near the lifting-line factor
    ``A / (A + 2) = 0.91``."""
    wing = _rigid_wing()
    k = np.array([0.0, 0.1, 0.3, 0.6, 1.0])
    g = dlm.gaf(wing, k, n_chord=6, n_span=20)
    s, b = wing.semi_span, 0.5 * wing.chord
    q2d = (2 * np.pi * k[1:] ** 2 - 4j * np.pi * k[1:] * theodorsen(k[1:])) * s
    assert np.all(np.abs(g.Q[1:, 0, 0] / q2d - 1) < 0.2)
    assert g.Q[0, 1, 1].real / (np.pi * b * wing.chord * s) == pytest.approx(0.91, abs=0.04)


def test_goland_dlm_fit_flown_through_state_space_matches_pk_on_same_gafs():
    """Goland planform with its beam modes, doublet-lattice GAFs (6 x 12 panels, root wall): the
    4-state minimum-state fit (physical weights at 100 m/s, optimised roots) in the state-space
    sweep reproduces p-k on the same tabulated GAFs (REFERENCES.md section 6: well under 1 %)."""
    from aerotrim.aeroelastic.pk import pk_flutter
    from aerotrim.ase.flutter import DEFAULT_K, rfa_flutter
    wing = at.load("goland_wing")
    gaf = dlm.gaf(wing, DEFAULT_K, n_chord=6, n_span=12)
    pk = pk_flutter(wing.modal, gaf, wing.density, (100.0, 250.0, 76))
    ss = rfa_flutter(wing, "ms", lags=4, gaf=gaf, speeds=(100.0, 250.0, 76), optimise_roots=True,
                     weighting="physical", weight_speed=100.0)
    assert pk.flutter_speed is not None and 130.0 < pk.flutter_speed < 175.0   # 3-D raises V_F
    assert ss.flutter_speed == pytest.approx(pk.flutter_speed, rel=5e-3)
    assert ss.flutter_frequency == pytest.approx(pk.flutter_frequency, rel=1e-2)


def test_dlm_rejects_a_wing_without_mode_shapes():
    from aerotrim.errors import InputError
    wing = _rigid_wing()
    wing.modal = ModalModel(np.eye(2), None, np.eye(2))
    with pytest.raises(InputError):
        dlm.gaf(wing, [0.0, 0.1])


def _panelaero_qjj(grid, k_red, b, mach, symmetric):
    import copy
    import logging
    from panelaero import DLM
    ag = {key: copy.deepcopy(grid[key]) for key in dlm._GRID_KEYS}
    level = logging.getLogger().level
    logging.getLogger().setLevel(logging.ERROR)
    try:
        with np.errstate(all="ignore"):
            return DLM.calc_Qjjs(ag, [mach], list(np.asarray(k_red) / b), xz_symmetry=symmetric)[0]
    finally:
        logging.getLogger().setLevel(level)


@pytest.mark.parametrize("mach,symmetric", [(0.0, True), (0.0, False), (0.5, True)])
def test_lattice_reproduces_panelaero_calc_qjjs_to_round_off(mach, symmetric):
    # geometry once, kernel on the distinct receiver-sender pairs, (P - R)^-1 for the mirror image:
    # the same Q_jj as panelaero's own per-k route
    b, k = 0.5, [0.0, 0.3, 1.2]
    grid = dlm.rectangular_grid(3.0, 1.0, 4, 6)
    ours = dlm.panel_aic(grid, k, b, mach, symmetric, progress=False)
    ref = _panelaero_qjj(grid, k, b, mach, symmetric)
    for q, r in zip(ours, ref):
        assert np.abs(q - r).max() <= 1e-12 * np.abs(r).max()
    lat = dlm.Lattice(grid, mach, symmetric)
    assert lat.planar and lat.n_distinct < lat.n_pairs / 5


def test_non_planar_grid_uses_panelaero_calc_ajj_and_agrees():
    b, k = 0.5, [0.0, 0.4]
    grid = dlm.rectangular_grid(3.0, 1.0, 3, 4)
    t = np.tan(np.radians(10.0))                        # 10 deg dihedral
    for key in ("offset_P1", "offset_P3", "offset_l", "offset_k", "offset_j"):
        grid[key][:, 2] = t * grid[key][:, 1]
    grid["N"] = np.tile([0.0, -np.sin(np.radians(10.0)), np.cos(np.radians(10.0))], (grid["n"], 1))
    lat = dlm.Lattice(grid, 0.0, True)
    assert not lat.planar
    ours = dlm.panel_aic(grid, k, b, 0.0, True, progress=False)
    ref = _panelaero_qjj(grid, k, b, 0.0, True)
    assert np.abs(ours - ref).max() <= 1e-12 * np.abs(ref).max()


def test_gaf_shows_one_progress_line_per_reduced_frequency():
    import io
    out = io.StringIO()
    bar = dlm.Progress("doublet lattice, k", 3, True, stream=out)
    for i in range(3):
        bar.update(i + 1, f"(k = {0.1 * i:.3g})")
    bar.close()
    text = out.getvalue()
    assert text.count("\r") == 3 and "3/3" in text and text.endswith("\n")
    assert dlm.Progress("x", 1, None, stream=io.StringIO()).enabled is False   # not a terminal


def test_pair_classes_group_equal_rows():
    rng = np.random.default_rng(1)
    Q = rng.integers(0, 4, size=(500, 5))
    Q[:, 2] = 7                                             # a constant column
    first, inverse = dlm._classes(Q)
    assert np.array_equal(Q[first][inverse], Q)
    assert first.size == np.unique(Q, axis=0).shape[0]
