"""Every pipeline step of a study runs the existing tool and records its named results; inputs
reach the model as parameters, problem-file fields or condition values."""

import pytest

import aerotrim as at
from aerotrim.studies import Sweep


def run(spec, tmp_path):
    spec = dict({"kind": "study"}, **spec)
    return Sweep(spec).run(store=tmp_path / f"{spec['name']}.sqlite")


def test_model_parameter_input_no_rebuild(tmp_path):
    res = run({"name": "mass", "problem": "navion", "pipeline": ["trim"],
               "grid": {"mass": [1000.0, 1400.0], "speed": [50.0]}}, tmp_path)
    ac = at.load("navion")
    op = at.trim(ac, at.LevelFlight(speed=50.0), parameters={"mass": 1400.0})
    assert res.value("throttle", mass=1400.0) == pytest.approx(op.controls["throttle"], abs=1e-9)
    assert res.value("throttle", mass=1000.0) < res.value("throttle", mass=1400.0)
    assert len(res.stats.build_times) == 1


def test_results_and_arrays_selection(tmp_path):
    res = run({"name": "sel", "problem": "navion", "pipeline": ["trim", "linearize", "modes"],
               "grid": {"speed": [50.0]}, "results": ["alpha", "phugoid_zeta"],
               "arrays": ["eigenvalues"]}, tmp_path)
    r = res.rows[0]
    assert set(r["outputs"]) == {"alpha", "phugoid_zeta"}
    assert set(r["arrays"]) == {"eigenvalues"} and len(r["arrays"]["eigenvalues"]) == 12


def test_problem_field_override_and_divergence(tmp_path):
    res = run({"name": "div", "problem": "goland_wing", "pipeline": ["divergence"],
               "grid": {"density": [1.0, 1.225]}}, tmp_path)
    ref = at.divergence(at.load("goland_wing", density=1.0))
    assert res.value("divergence_speed", density=1.0) == pytest.approx(ref, rel=1e-12)
    # q_D is fixed: V_D ~ 1/sqrt(rho)
    assert res.value("divergence_speed", density=1.225) == pytest.approx(
        ref * (1.0 / 1.225) ** 0.5, rel=1e-9)


def test_equilibrium_along_speed_with_continuation(tmp_path):
    res = run({"name": "eq", "problem": "patil_hale_wing_nonlinear", "pipeline": ["equilibrium"],
               "continuation": "speed", "grid": {"speed": [10.0, 15.0, 20.0]},
               "equilibrium": {"root_angle": 0.02}}, tmp_path)
    assert len(res.ok) == 3
    tips = [res.value("tip_vertical_displacement", speed=v) for v in (10.0, 15.0, 20.0)]
    assert tips[0] < tips[1] < tips[2]
    eq = at.load("patil_hale_wing_nonlinear").equilibrium(speed=15.0, root_angle=0.02)
    assert tips[1] == pytest.approx(eq.tip_vertical_displacement, rel=1e-8)
    assert res.rows[1]["state"] and "eps" in res.rows[1]["state"]


def test_rfa_and_ase_flutter(tmp_path):
    res = run({"name": "ase", "problem": "goland_wing", "pipeline": ["rfa", "ase_flutter"],
               "grid": {"density": [1.225]}, "rfa": {"lags": 4},
               "ase_flutter": {"speeds": [100.0, 200.0, 41]}}, tmp_path)
    r = res.rows[0]
    assert r["status"] == "ok", r["message"]
    assert r["outputs"]["rfa_states"] == 4 and r["outputs"]["rfa_relative_error"] < 0.1
    # Goland wing: flutter near 137 m/s (p-k with Theodorsen aerodynamics)
    assert 120.0 < r["outputs"]["ase_flutter_speed"] < 150.0


def test_manoeuvre_pipeline(tmp_path):
    res = run({"name": "man", "problem": "manoeuvres/navion_pullup", "pipeline": ["manoeuvre"],
               "grid": {"time_guess": [3.0]}, "manoeuvre": {"intervals": 20}}, tmp_path)
    r = res.rows[0]
    assert r["status"] == "ok", r["message"]
    assert r["outputs"]["final_time"] > 0 and r["outputs"]["max_defect"] < 1e-4
