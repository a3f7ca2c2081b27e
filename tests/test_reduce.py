"""Model reduction (issue 12): balanced truncation with the unstable part kept exactly, modal
truncation with static residualisation, rational Krylov; error reports; export; ``aerotrim reduce``.

Physics case: seed 000 (Hesse & Palacios, balanced truncation of the Goland wing's aeroelastic
system at V = 180 m/s, above flutter, flap input, tip-deflection output). aerotrim's Goland model
(Goland 1945, strip theory) flutters at 137 m/s (REFERENCES.md section 2), so at 180 m/s the ASE
model (seed 004 state space: 6 modes, 4 minimum-state lags, third-order flap actuator) has one
unstable pair, which balanced truncation must keep exactly.
"""

import importlib.util
import json
from pathlib import Path

import control
import numpy as np
import pytest
import scipy.sparse

import aerotrim as at
from aerotrim.cli import main
from aerotrim.errors import InputError
from aerotrim.lti import export, reduce as red

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def goland_ase():
    # the ASE model of examples/goland_flutter_suppression.py (flap 4-6 m, 4 optimised MS lags,
    # flap actuator, tip sensor): one construction for the example and these tests
    spec = importlib.util.spec_from_file_location(
        "goland_flutter_suppression", ROOT / "examples" / "goland_flutter_suppression.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    wing, model = example.build()
    sys = model.statespace(180.0, wing.density)[["tip"], ["flap_cmd"]]
    return wing, model, sys


def _random_stable(n, m, p, seed, unstable=0):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    A = A - (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)
    if unstable:
        A = scipy.linalg.block_diag(A[: n - unstable, : n - unstable], np.diag(np.arange(1, unstable + 1) * 0.3))
        T = rng.normal(size=(n, n))
        A = T @ A @ np.linalg.inv(T)
    return A, rng.normal(size=(n, m)), rng.normal(size=(p, n)), rng.normal(size=(p, m))


import scipy.linalg  # noqa: E402


# ------------------------------------------------------------------------------ acceptance, seed 000
def test_goland_180_balanced_truncation_to_10_states_within_1_percent(goland_ase):
    """Seed 000: balanced truncation of the Goland aeroelastic system at 180 m/s (above flutter);
    acceptance: <= 10 states, H-inf error <= 1 % of the full stable part, unstable modes exact."""
    wing, model, sys = goland_ase
    ev = np.linalg.eigvals(np.asarray(sys.A))
    unstable = np.sort_complex(ev[ev.real > 0])
    assert len(unstable) == 2                                   # one fluttering pair at 180 m/s
    rom = red.balanced_truncation(sys, 10, reference={"speed": 180.0, "density": wing.density})
    assert rom.order == 10 and rom.n_unstable == 2
    assert rom.relative_error <= 0.01
    assert rom.hinf_error <= rom.error_bound * (1 + 1e-6)      # Glover's bound holds
    assert rom.hinf_error >= rom.hsv[8] * (1 - 1e-3)           # and the lower bound sigma_{r+1}
    kept = np.linalg.eigvals(rom.A)
    for lam in unstable:                                        # unstable pair kept exactly
        assert np.min(np.abs(kept - lam)) < 1e-8 * abs(lam)
    assert rom.input_names == ["flap_cmd"] and rom.output_names == ["tip"]
    assert rom.reference["speed"] == 180.0
    # the smallest order meeting 1 % is found by rtol and is <= 10
    auto = red.balanced_truncation(sys, rtol=0.01)
    assert auto.order <= 10 and auto.relative_error <= 0.01
    # the measured error is the peak over all frequencies: spot-check on a dense grid
    w = np.linspace(0.0, 1000.0, 4001)
    As, Bs, Cs = red.stable_unstable_split(sys.A, sys.B, sys.C)[:3]
    Gs = red.frequency_response((As, Bs, Cs, np.asarray(sys.D)), w)
    Grs = red.frequency_response((rom.A[:8, :8], rom.B[:8], rom.C[:, :8], rom.D), w)
    assert np.max(np.abs(Gs - Grs)) <= rom.hinf_error * (1 + 1e-6)


def test_goland_full_and_reduced_transfer_functions_agree_including_unstable_part(goland_ase):
    _, _, sys = goland_ase
    rom = red.balanced_truncation(sys, 10)
    w = np.array([1.0, 30.0, 65.0, 70.0, 100.0, 300.0])
    G = red.frequency_response(sys, w)[:, 0, 0]
    Gr = red.frequency_response(rom.sys, w)[:, 0, 0]
    assert np.max(np.abs(G - Gr)) <= rom.hinf_error * (1 + 1e-6)


def test_modal_truncation_keeps_unstable_modes_and_static_gain(goland_ase):
    _, _, sys = goland_ase
    rom = red.modal_truncation(sys, 10)
    assert rom.n_unstable == 2 and rom.order <= 10
    g0 = sys(0.0, squeeze=False)[0, 0]
    assert rom.sys(0.0, squeeze=False)[0, 0] == pytest.approx(g0, rel=1e-8)   # static residualisation
    trunc = red.modal_truncation(sys, 10, residualise=False)
    assert abs(trunc.sys(0.0, squeeze=False)[0, 0] - g0) > 1e-4 * abs(g0)
    assert rom.relative_error < 0.05


def test_krylov_two_sided_on_goland_reaches_1_percent(goland_ase):
    _, _, sys = goland_ase
    rom = red.krylov(sys, 10, shifts=[0, 65j, 200j], two_sided=True)
    assert rom.order == 10 and rom.relative_error < 0.01
    lam = np.linalg.eigvals(rom.A)
    full = np.linalg.eigvals(np.asarray(sys.A))
    flutter = full[full.real > 0]
    assert np.sum(lam.real > 0) == 2                            # flutter pair captured, no spurious one
    for f in flutter:
        assert np.min(np.abs(lam - f)) < 1e-3 * abs(f)


# ------------------------------------------------------------------------------ method checks
def test_hankel_singular_value_of_first_order_system():
    """G = b c / (s + a): one Hankel singular value |b c| / (2 a) (Gramians b^2/2a, c^2/2a)."""
    a, b, c = 3.0, 2.0, 5.0
    hsv = red.hankel_singular_values(control.ss([[-a]], [[b]], [[c]], [[0.0]]))
    assert hsv == pytest.approx([b * c / (2 * a)], rel=1e-12)


def test_hinf_norm_of_second_order_peak_matches_closed_form():
    """|G| peak of w^2 / (s^2 + 2 zeta w s + w^2) is 1 / (2 zeta sqrt(1 - zeta^2)) at
    w sqrt(1 - 2 zeta^2): the grid plus refinement finds it to 1e-8."""
    wn, z = 40.0, 0.02
    G = control.ss(control.tf([wn ** 2], [1, 2 * z * wn, wn ** 2]))
    peak, wp = red.hinf_norm(G)
    assert peak == pytest.approx(1 / (2 * z * np.sqrt(1 - z * z)), rel=1e-8)
    assert wp == pytest.approx(wn * np.sqrt(1 - 2 * z * z), rel=1e-5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_balanced_truncation_error_between_hankel_bounds_on_random_systems(seed):
    A, B, C, D = _random_stable(12, 2, 2, seed)
    for r in (3, 6):
        rom = red.balanced_truncation((A, B, C, D), r)
        assert rom.hsv[r] * (1 - 1e-6) <= rom.hinf_error <= rom.error_bound * (1 + 1e-6)
    full = red.balanced_truncation((A, B, C, D), 12)
    assert full.hinf_error < 1e-8 * full.hinf_full


def test_stable_unstable_split_is_additive():
    A, B, C, D = _random_stable(9, 2, 3, 4, unstable=3)
    As, Bs, Cs, Au, Bu, Cu, X = red.stable_unstable_split(A, B, C)
    assert As.shape == (6, 6) and Au.shape == (3, 3)
    assert np.all(np.linalg.eigvals(As).real < 0) and np.all(np.linalg.eigvals(Au).real > 0)
    for s in (0.3j, 2.0 + 1j, 10j):
        G = C @ np.linalg.solve(s * np.eye(9) - A, B)
        Gs = Cs @ np.linalg.solve(s * np.eye(6) - As, Bs)
        Gu = Cu @ np.linalg.solve(s * np.eye(3) - Au, Bu)
        assert np.allclose(G, Gs + Gu, rtol=1e-9, atol=1e-12)


def test_krylov_matches_moments_at_the_shifts_and_sparse_equals_dense():
    A, B, C, D = _random_stable(40, 1, 1, 5)
    shifts = [0.0, 2j, 7j]
    one = red.krylov((A, B, C, D), 6, shifts)        # 0: 1 real vector; 2j, 7j: 2 each (1 moment)
    two = red.krylov((A, B, C, D), 6, shifts, two_sided=True)
    for s in shifts:
        G = (C @ np.linalg.solve(s * np.eye(40) - A, B) + D)[0, 0]
        assert one.sys(s, squeeze=False)[0, 0] == pytest.approx(G, rel=1e-8)
        assert two.sys(s, squeeze=False)[0, 0] == pytest.approx(G, rel=1e-8)
        # two-sided also matches the first derivative dG/ds = -C (sI-A)^-2 B
        X = np.linalg.solve(s * np.eye(40) - A, B)
        dG = -(C @ np.linalg.solve(s * np.eye(40) - A, X))[0, 0]
        Ar, Br, Cr = two.A, two.B, two.C
        Xr = np.linalg.solve(s * np.eye(6) - Ar, Br)
        dGr = -(Cr @ np.linalg.solve(s * np.eye(6) - Ar, Xr))[0, 0]
        assert dGr == pytest.approx(dG, rel=1e-6)
    sp = red.krylov((scipy.sparse.csc_matrix(A), B, C, D), 6, shifts)
    assert np.allclose(sp.sys(3j, squeeze=False), one.sys(3j, squeeze=False), rtol=1e-9)


def test_navion_marginal_modes_kept_and_names_and_reference_survive(navion, navion_trim):
    """The rigid aircraft: the zero eigenvalues (heading, position, altitude) are kept exactly."""
    lin = at.linearize(navion, navion_trim)
    rom = red.balanced_truncation(lin, 8)
    assert rom.n_unstable >= 3
    assert rom.input_names == lin.input_names and rom.output_names == lin.output_names
    assert rom.reference["model"] == "navion" and rom.reference["x0"][0] == pytest.approx(53.64, rel=1e-4)
    assert rom.hinf_error <= rom.error_bound * (1 + 1e-6)
    lam = np.linalg.eigvals(rom.A)
    assert np.sum(np.abs(lam) < 1e-9) == np.sum(np.abs(lin.eigenvalues) < 1e-9)


def test_order_errors_name_the_field(goland_ase):
    _, _, sys = goland_ase
    with pytest.raises(InputError, match="order"):
        red.balanced_truncation(sys, 1)                           # below the 2 unstable states
    with pytest.raises(InputError, match="order"):
        red.krylov(sys, 50)
    with pytest.raises(InputError, match="method"):
        red.reduce(sys, 4, "hankel")


# ------------------------------------------------------------------------------ export
def test_linearization_save_mat_and_npz_round_trip(navion, navion_trim, tmp_path):
    from scipy.io import loadmat
    lin = at.linearize(navion, navion_trim)
    lin.save(tmp_path / "navion.mat")
    lin.save(tmp_path / "navion.npz")
    raw = loadmat(tmp_path / "navion.mat")
    assert np.allclose(raw["A"], lin.A) and np.allclose(raw["Bw"], lin.Bw)
    assert [str(s[0][0]) for s in raw["state_names"]] == lin.state_names
    for f in ("navion.mat", "navion.npz"):
        sys = export.load_statespace(tmp_path / f)
        assert np.allclose(sys.A, lin.A) and np.allclose(sys.D, lin.D)
        assert list(sys.input_labels) == lin.input_names
        assert list(sys.output_labels) == lin.output_names
    with np.load(tmp_path / "navion.npz") as d:        # the keys earlier readers use are unchanged
        assert {"A", "B", "C", "D", "state_names", "input_names", "output_names", "x0", "u0"} <= set(d.files)


@pytest.mark.parametrize("suffix", [".npz", ".mat"])
def test_reduced_model_save_load(goland_ase, tmp_path, suffix):
    _, _, sys = goland_ase
    rom = red.balanced_truncation(sys, 8, reference={"speed": 180.0})
    rom.save(tmp_path / f"rom{suffix}")
    back = export.load_statespace(tmp_path / f"rom{suffix}")
    assert np.allclose(back.A, rom.A) and list(back.state_labels) == rom.state_names
    assert back.reference["speed"] == 180.0
    assert np.allclose(np.ravel(back.extra["hsv"]), rom.hsv)


# ------------------------------------------------------------------------------ command line
def test_cli_reduce_json_and_output(goland_ase, tmp_path, capsys):
    _, _, sys = goland_ase
    export.save_statespace(sys, tmp_path / "ase.npz", reference={"speed": 180.0})
    rc = main(["reduce", str(tmp_path / "ase.npz"), "--order", "10", "--json",
               "--out", str(tmp_path / "rom.mat")])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["order"] == 10 and len(out["hsv"]) == 17
    assert out["hinf_error"] <= out["error_bound"] and out["relative_error"] <= 0.01
    assert export.load_statespace(tmp_path / "rom.mat").nstates == 10
    rc = main(["reduce", str(tmp_path / "ase.npz"), "--order", "10", "--method", "krylov",
               "--shifts", "0,50,70,100,300", "--two-sided", "--json"])
    assert rc == 0 and json.loads(capsys.readouterr().out)["relative_error"] < 0.01


@pytest.mark.parametrize("argv, field", [
    (["--order", "1"], "--order"),
    (["--order", "99"], "--order"),
    (["--order", "4", "--shifts", "1,2"], "--shifts"),
    (["--order", "4", "--method", "krylov", "--shifts", "a,b"], "--shifts"),
    (["--order", "4", "--outputs", "nope"], "--outputs"),
])
def test_cli_reduce_bad_input_one_line_exit_2(goland_ase, tmp_path, capsys, argv, field):
    _, _, sys = goland_ase
    export.save_statespace(sys, tmp_path / "ase.npz")
    rc = main(["reduce", str(tmp_path / "ase.npz")] + argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and field in err[0]


def test_cli_reduce_missing_model(tmp_path, capsys):
    rc = main(["reduce", str(tmp_path / "none.npz"), "--order", "3"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "MODEL" in err[0]


def test_krylov_shift_at_a_pole_is_an_input_error(navion, navion_trim):
    lin = at.linearize(navion, navion_trim)          # integrators: s = 0 is a pole
    with pytest.raises(InputError, match="shifts"):
        red.krylov(lin, 6, shifts=[0.0, 1j])
    rom = red.modal_truncation(lin, 8)               # defective zero eigenvalues split off first
    assert rom.n_unstable >= 3 and rom.relative_error < 0.5
