"""Aeroservoelastic design optimisation (aerotrim.design, seed 004): fixed-basis model, exact
sensitivities against central differences, fixed-basis accuracy, the Goland studies, the CLI."""

import json

import numpy as np
import pytest

import aerotrim as at
from aerotrim.design import ASEDesign, DesignModel, read_spec, run

FLAP = {"start": 4.0, "end": 6.0, "hinge": 0.75}


@pytest.fixture(scope="module")
def wing():
    return at.load("goland_wing", flap=FLAP)


@pytest.fixture(scope="module")
def dm(wing):
    return DesignModel(wing, n_zones=10, n_modes=20)


@pytest.fixture(scope="module")
def design(dm):
    return ASEDesign(dm)


def _cd(f, z, h):
    g = np.zeros(z.size)
    for i in range(z.size):
        e = np.zeros(z.size)
        e[i] = h
        g[i] = (f(z + e) - f(z - e)) / (2 * h)
    return g


def _relerr(g, gc):
    return np.abs(g - gc).max() / np.abs(g).max()


def test_zone_matrices_rebuild_the_uniform_wing(wing, dm):
    M, K, _ = wing.fe_matrices
    t = np.ones(10)
    assert np.abs(dm.zm.M(t) - M).max() <= 1e-13 * np.abs(M).max()
    assert np.abs(dm.zm.K(t) - K).max() <= 1e-13 * np.abs(K).max()
    assert dm.mass(t) == pytest.approx(0.5 * 35.71 * 6.096, rel=1e-12)     # box half of m0
    # Eqs. 3-4 are exact for this gauge model: fixed-basis matrices = projected FE matrices
    z = 1 + 0.3 * np.sin(np.arange(10))
    Mg, Kg = dm.generalised(z)
    assert np.allclose(Mg, dm.phi.T @ dm.zm.M(z) @ dm.phi, rtol=0, atol=1e-12)
    assert np.allclose(Kg, dm.phi.T @ dm.zm.K(z) @ dm.phi, rtol=0, atol=1e-6 * np.abs(Kg).max())


def test_sensitivities_match_central_differences(design):
    """Flutter damping (KS), flutter speed, divergence speed, gust RMS, mass, flap effectiveness:
    10 gauges, relative error (max norm) <= 1e-6 (measured 1e-8)."""
    d = design
    z = 1 + 0.1 * np.sin(np.arange(10))
    sp = np.linspace(60.0, 115.0, 6)
    cases = {
        "flutter_ks": lambda z, g=True: d.flutter_ks(z, sp, 500.0, 300.0, gradient=g),
        "flutter_speed": lambda z, g=True: d.flutter_speed(z, np.linspace(100, 200, 11), 300.0, gradient=g),
        "divergence_speed": lambda z, g=True: d.divergence_speed(z, gradient=g),
        "gust_rms": lambda z, g=True: d.gust_rms(z, 100.0, gradient=g),
        "mass": lambda z, g=True: d.mass(z),
        "control_effectiveness": lambda z, g=True: d.control_effectiveness(z, 100.0, gradient=g),
    }
    for name, f in cases.items():
        v, g = f(z)
        gc = _cd(lambda x: f(x, False)[0], z, 1e-4)
        assert _relerr(g, gc) <= 1e-6, (name, _relerr(g, gc))
    assert 130 < d.flutter_speed(z, np.linspace(100, 200, 11), 300.0)[0] < 145


def test_margin_and_cleared_speed_gradients(wing):
    spec = read_spec("designs/goland_flutter_gains")
    from aerotrim.design.study import build
    _, d, resp, _ = build(spec)
    x = np.concatenate([np.ones(10), [-0.02], [141.0]])
    for r in resp:
        if r.name == "divergence":
            continue
        v, g = r.fun(x)
        for i in (10, 11):
            h = 1e-6 * max(1.0, abs(x[i]))
            e = np.zeros(x.size)
            e[i] = h
            fd = (r.fun(x + e)[0] - r.fun(x - e)[0]) / (2 * h)
            assert abs(g[i] - fd) <= 1e-5 * max(abs(g[i]), 1e-8) + 1e-9, (r.name, i, g[i], fd)


@pytest.fixture(scope="module")
def design_static(wing):
    return ASEDesign(DesignModel(wing, n_zones=10, n_modes=20, n_static=6))


@pytest.mark.parametrize("change,tol", [(0.10, 0.01), (0.30, 0.03)])
def test_fixed_basis_flutter_against_full_rebuild(dm, design, design_static, change, tol):
    """Gauges changed by +-change (alternating root to tip): fixed-basis design-model flutter speed
    against p-k on new modes of the FE model (tabulated strip GAF). Measured: 20 modes -0.16 % and
    -1.69 %; with 6 static modes added -0.07 % and -0.41 %."""
    z = 1 + change * np.where(np.arange(10) % 2, 1.0, -1.0)
    vf_fixed = design.flutter_speed(z, np.linspace(80, 200, 25), 300.0, gradient=False)[0]
    vf_static = design_static.flutter_speed(z, np.linspace(80, 200, 25), 300.0, gradient=False)[0]
    vf_rebuilt = dm.rebuilt_pk(z, (vf_fixed - 10, vf_fixed + 10, 6)).flutter_speed
    assert abs(vf_fixed - vf_rebuilt) <= tol * vf_rebuilt
    assert abs(vf_static - vf_rebuilt) <= abs(vf_fixed - vf_rebuilt)


def test_goland_min_mass_study():
    spec = read_spec("designs/goland_min_mass")
    assert spec["model"]["zones"] >= 10
    res = run(spec)
    assert res["success"]
    assert res["objective"] < 0.8 * res["baseline_mass"]             # measured 80.88 of 108.84 kg
    K = res["kkt"]
    assert K["stationarity"] < 1e-6 and K["primal_infeasibility"] < 1e-6
    assert K["complementarity"] < 1e-6 and K["multiplier_sign_ok"]
    c = res["constraints"]
    assert c["flutter_speed"]["value"] >= 0.999 * 115.0
    for key, v in res["verification"].items():
        assert v["satisfied_within_1pct"], key
        if v["relative_difference"] is not None:
            assert abs(v["relative_difference"]) <= 0.01, key


def test_cli_optimise_json_and_errors(tmp_path, capsys):
    from aerotrim.cli import main
    rc = main(["optimise", "designs/goland_flutter_gains", "--json", "--plot", str(tmp_path / "g.png")])
    out = capsys.readouterr().out
    assert rc == 0
    d = json.loads(out)
    for key in ("status", "objective", "iterations", "design", "constraints", "solve_time"):
        assert key in d
    assert d["status"] == "Solve_Succeeded"
    assert d["objective"] > 140.0                                    # open loop 137.3 m/s
    assert d["constraints"]["gain_margin"]["value"] >= 6.0 - 1e-6
    assert d["constraints"]["phase_margin"]["value"] >= 45.0 - 1e-6
    assert (tmp_path / "g.png").is_file()
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "design"\nname = "b"\nwing = "goland_wing"\n[constraints]\n'
                   'dive_speed = 100.0\nflutter_marign = 1.15\n')
    rc = main(["optimise", str(bad)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "flutter_marign" in err[0] and "flutter_margin" in err[0]
    bad.write_text('kind = "design"\nname = "b"\nwing = "goland_wing"\n[constraints]\n'
                   'dive_speed = -100.0\n')
    rc = main(["optimise", str(bad)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "dive_speed" in err[0]
