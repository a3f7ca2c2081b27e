"""A real MSC Nastran SOL 145 run end to end (BAH wing with tail, pyNastran's test model; see
tests/data/nastran/bah_plane_qhh/PROVENANCE.md): readers, p-k and the minimum-state state space
against the run's own PK flutter summary, the ``nastran_modal`` problem kind and its CLI."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyNastran")

from aerotrim.aero import nastran as nas  # noqa: E402
from aerotrim.errors import InputError  # noqa: E402

DATA = Path(__file__).parent / "data" / "nastran" / "bah_plane_qhh"
PROBLEM = DATA / "problem.toml"


@pytest.fixture(scope="module")
def deck():
    return nas.read_deck(DATA / "bah_plane_qhh.bdf")


@pytest.fixture(scope="module")
def wing():
    import aerotrim as at
    return at.load(str(PROBLEM))


@pytest.fixture(scope="module")
def pk(wing):
    return wing.run_flutter("pk")


@pytest.fixture(scope="module")
def statespace(wing):
    return wing.run_flutter("state-space")


def test_deck_cards_and_block_order(deck):
    assert deck.refc == 4.0 and deck.semichord == 2.0 and deck.rhoref == 1.225
    assert len(deck.mkaero) == 2 and deck.machs == [0.0, 0.2]
    # Nastran's write order: per MKAERO1 card, per Mach of the card, per k of the card
    k1 = [0.001, 0.05, 0.1, 0.2, 0.5, 1.0, 1.2, 1.5]
    k2 = [2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 10.0]
    expect = [(0.0, k) for k in k1] + [(0.2, k) for k in k1] + [(0.0, k) for k in k2] + [(0.2, k) for k in k2]
    assert deck.pairs == expect
    assert [(c.subcase, c.method, c.machs.tolist()) for c in deck.flutter] == [(1, "PK", [0.0]), (2, "PK", [0.2])]
    assert deck.lmodes == 10


def test_qhh_blocks_at_their_mach_and_k(deck):
    from pyNastran.op4.op4 import read_op4
    raw = np.array(read_op4(str(DATA / "bah_plane_qhh.op4"))["QHH"][1])      # 30 blocks in file order
    gafs = nas.read_qhh(DATA / "bah_plane_qhh.op4", deck)
    assert sorted(gafs) == [0.0, 0.2]
    for m, g in gafs.items():
        assert g.Q.shape == (15, 10, 10) and g.semichord == 2.0 and g.mach == m
        assert np.all(np.diff(g.k) > 0) and g.k[0] == 0.001 and g.k[-1] == 10.0
    for i, (m, k) in enumerate(deck.pairs):
        g = gafs[m]
        assert np.array_equal(g.Q[int(np.flatnonzero(g.k == k)[0])], raw[i])
    # physics of the order: Mach 0.2 slightly above Mach 0 (compressibility), smooth across the cards
    q0, q2 = gafs[0.0].Q[:, 3, 3].real, gafs[0.2].Q[:, 3, 3].real
    assert np.all(q2[:8] > q0[:8]) and np.all(q2[:8] < 1.05 * q0[:8])
    assert 1.0 < q0[8] / q0[7] < 2.5          # k = 1.5 (card 1) -> 2 (card 2)
    one = nas.read_qhh(DATA / "bah_plane_qhh.op4", deck, mach=0.2, modes=[3, 4])
    assert one.Q.shape == (15, 2, 2) and np.array_equal(one.Q, gafs[0.2].Q[:, 2:4, 2:4])
    with pytest.raises(InputError, match="mach"):
        nas.read_qhh(DATA / "bah_plane_qhh.op4", deck, mach=0.5)


def test_modes_and_summary_from_f06():
    t = nas.read_f06_modes(DATA / "bah_plane_qhh.f06")
    assert "ACTUAL MODES USED" in t["title"] and t["mode"].tolist() == list(range(1, 11))
    assert np.allclose(t["mass"], 1.0) and np.isclose(t["frequency"][3], 3.753996)
    assert np.allclose(np.sqrt(t["stiffness"][2:]), t["omega"][2:], rtol=1e-6)
    summ = nas.read_flutter_summary(DATA / "bah_plane_qhh.f06")
    assert [(s.subcase, s.mach) for s in summ] == [(1, 0.0), (2, 0.2)]
    s2 = summ[1]
    assert s2.damping.shape == (10, 30)
    cross = [c for c in s2.crossings() if c["speed"] is not None]
    assert [c["mode"] for c in cross] == [4] and 392.0 < cross[0]["speed"] < 406.6
    # Nastran's printed damping: 2 Re/Im for oscillatory roots, Re REFC/(V ln 2) for real roots
    p = s2.eigenvalue[3, 10]
    assert np.isclose(nas.nastran_damping_g(p), s2.damping[3, 10], rtol=1e-4)
    p1, v1 = s2.eigenvalue[0, 0], s2.velocity[0, 0]
    assert p1.imag == 0 and np.isclose(nas.nastran_damping_g(p1, v1, 4.0), s2.damping[0, 0], rtol=1e-4)


def test_problem_kind_builds_the_run(wing):
    assert wing.kind == "nastran_modal" and wing.mach == 0.2 and wing.density == 1.225
    assert wing.modal.n_modes == 10 and np.allclose(wing.modal.damping, 0.0)
    assert wing.speeds[0] == 30.0 and wing.speeds[-1] == 450.0 and wing.speeds.size == 30
    assert wing.summary is not None and wing.summary.subcase == 2


def _every_nastran_onset_matched(res, summary, tol):
    cross = [c for c in summary.crossings() if c["speed"] is not None]
    assert cross, "the run has a flutter onset in range"
    ours = {m["mode"]: m for m in res.comparison["modes"]}
    for c in cross:
        o = ours[c["mode"]]
        assert o["nastran_speed"] == c["speed"]
        assert o["aerotrim_speed"] is not None, f"mode {c['mode']} must go unstable"
        assert abs(o["aerotrim_speed"] / c["speed"] - 1) < tol
        assert abs(o["aerotrim_frequency_hz"] / c["frequency"] - 1) < tol
    fl = res.comparison["flutter"]
    assert abs(fl["speed_difference"]) < tol and abs(fl["frequency_difference"]) < tol
    return fl


def test_pk_reproduces_sol145_within_half_a_percent(wing, pk):
    fl = _every_nastran_onset_matched(pk, wing.summary, 0.005)
    assert pk.flutter_mode == "mode4" and abs(fl["speed_difference"]) < 1e-3
    d = pk.to_dict()
    assert d["damping_measure"] == "g = 2 Re(p)/Im(p) (Nastran)"
    assert pk.comparison["damping_measure"] == d["damping_measure"]
    # the elastic coupled modes follow Nastran's g and frequency closely at every velocity
    per = {m["mode"]: m for m in pk.comparison["modes"]}
    for mode in (3, 4, 6, 7, 8):
        assert per[mode]["max_abs_g_difference"] < 2e-3
        assert per[mode]["max_abs_frequency_difference_hz"] < 5e-3
    assert np.allclose(np.asarray(d["damping_2zeta"])[:, 3], -np.asarray(d["damping"])[:, 3]
                       / np.sqrt(1 + np.asarray(d["damping"])[:, 3] ** 2 / 4), atol=1e-12)


def test_pk_reproduces_every_root_of_the_mach0_subcase():
    # subcase 1 sits above flutter and divergence (4774-5542 m/s): every Nastran root, oscillatory or
    # real, is reached by aerotrim's p-k from it and has Nastran's damping and frequency
    import aerotrim as at
    w = at.load(str(PROBLEM), mach=0.0)
    assert w.summary.subcase == 1 and w.speeds[0] == 4774.3
    res = w.run_flutter("pk")
    for m in res.comparison["modes"]:
        assert m["max_abs_g_difference"] < 2e-3, m
        assert m["max_abs_frequency_difference_hz"] < 1e-2, m
        assert m["aerotrim_unstable_from_start"] == m["nastran_unstable_from_start"]
    assert [m["mode"] for m in res.comparison["modes"] if m["nastran_unstable_from_start"]] == [1, 2, 3, 4]


def test_k_method_names_its_damping(wing):
    res = wing.run_flutter("k")
    assert res.to_dict()["damping_measure"].startswith("g = structural damping")
    assert abs(res.flutter_speed / 394.03 - 1) < 0.01


def test_default_minimum_state_state_space_within_1p5_percent(wing, statespace):
    _every_nastran_onset_matched(statespace, wing.summary, 0.015)
    assert statespace.flutter_mode == "mode4"
    n = statespace.notes
    assert n["k_range"] == [0.0, 10.0] and "extrapolated" in n["k0"] and "physical" in n["weighting"]
    assert statespace.fit.n_states == 6


def test_table_preparation_says_what_it_did(wing):
    table, notes = __import__("aerotrim.structures.nastran_modal", fromlist=["x"]).prepare_table(wing.gaf, 1.0)
    assert table.k[0] == 0.0 and table.k[-1] == 1.0 and notes["k_range"] == [0.0, 1.0]
    assert np.all(table.Q[0].imag == 0) and np.allclose(table.Q[0].real, wing.gaf.Q[0].real, rtol=1e-2, atol=1e-8)


def test_bad_problem_input(tmp_path):
    import aerotrim as at
    base = PROBLEM.read_text()
    for line, field in (("mach = 0.5", "mach"), ('modes = [0, 3]', "modes"), ('colour = "red"', "keys")):
        text = base.replace("mach = 0.2", line) if line.startswith("mach") else (
            base.replace('modes = "all"', line) if line.startswith("modes") else base + line + "\n")
        p = tmp_path / "p.toml"
        p.write_text(text.replace('"bah_plane_qhh.', f'"{DATA}/bah_plane_qhh.'))
        with pytest.raises(InputError, match=field):
            at.load(str(p))


def _cli(*args):
    r = subprocess.run([sys.executable, "-m", "aerotrim", *args], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_cli_flutter_and_rfa_json():
    d = json.loads(_cli("flutter", str(PROBLEM), "--json"))
    assert d["method"] == "pk" and abs(d["flutter_speed"] / 394.03 - 1) < 0.005
    assert d["damping_measure"].startswith("g = 2 Re(p)/Im(p)") and "sol145_comparison" in d
    f = json.loads(_cli("rfa", str(PROBLEM), "--weighting", "physical", "--json"))
    assert f["method"] == "minimum-state" and f["k_range"] == [0.0, 10.0] and "weight_speed" in f
    assert f["mach"] == 0.2 and "k0" in f


def test_cli_analyse_prints_the_comparison(tmp_path):
    out = _cli("analyse", str(PROBLEM), "--out", str(tmp_path / "o"))
    assert out.count("SOL 145 comparison") == 2 and "g = 2 Re(p)/Im(p) (Nastran)" in out
    assert "speed +0.0" in out


def test_op2_reader_is_clear_about_what_it_can_do():
    # the run's OP2 holds only complex flutter eigenvalues; pyNastran 1.3.4's OP2 reader does not
    # import on numpy >= 2.4: either way the answer names what is missing
    try:
        out = nas.read_op2_modal(DATA / "bah_plane_qhh.op2")
    except InputError as exc:
        assert "pyNastran" in str(exc)
    else:
        assert "mass" not in out


def test_strip_theory_entry_points_refuse_the_nastran_model(wing):
    import aerotrim as at
    with pytest.raises(InputError, match="tabulated QHH"):
        at.flutter(wing)


@pytest.mark.parametrize("options", [{"lags": 4}, {"lags": 8}, {"lags": 6, "constraints": 0}])
def test_default_table_preparation_is_robust_to_the_fit_options(wing, options):
    fit, notes = wing.fit_table(**options)
    res = wing.state_space(fit=fit)
    assert res.flutter_mode == "mode4" and abs(res.flutter_speed / 394.0255 - 1) < 0.015
    assert abs(res.flutter_frequency / (2 * np.pi * 3.1784) - 1) < 0.005
