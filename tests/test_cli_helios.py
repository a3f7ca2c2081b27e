"""The command line of the flexible aircraft (helios) and ``--set NAME=VALUE`` on every command.

Commands run in-process through ``aerotrim.cli.main`` (2 elements per panel keep the Helios builds
short; the CLI keeps the built model between the commands of one process).
"""

import json

import numpy as np
import pytest

import aerotrim as at
from aerotrim.cli import main

LEVEL = at.LevelFlight(speed=12.192, altitude=0.0)


def run(capsys, *argv):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def test_trim_json_at_150_kg_matches_the_library_trim(capsys):
    rc, out, err = run(capsys, "trim", "helios", "--speed", "12.192", "--altitude", "0",
                       "--set", "payload=150", "--set", "elements=2", "--json")
    assert rc == 0, err
    d = json.loads(out)
    op = at.trim(at.load("helios", elements=2), LEVEL, parameters={"payload": 150.0})
    assert d["tip_displacement"] == pytest.approx(op.outputs["tip_deflection"], abs=1e-8)
    assert d["flap"] == pytest.approx(op.controls["flap"], abs=1e-8)
    assert d["throttle"] == pytest.approx(op.controls["throttle"], abs=1e-8)
    assert d["alpha"] == pytest.approx(op.outputs["alpha"], abs=1e-8)
    assert d["alpha_deg"] == pytest.approx(np.degrees(op.outputs["alpha"]), abs=1e-6)
    assert d["status"] == "Solve_Succeeded" and d["residual"] < 1e-9
    assert d["model_parameters"]["payload"] == 150.0
    assert d["overrides"] == {"payload": 150.0, "elements": 2}
    # a heavy payload bends the wing up by metres (seed 001: strongly nonlinear)
    assert d["tip_displacement"] > 1.0


def test_plain_trim_of_helios_is_a_short_table(capsys):
    rc, out, _ = run(capsys, "trim", "helios", "--set", "elements=2", "--set", "stiffness_scale=2")
    assert rc == 0
    assert "control   flap" in out and "output    tip_deflection" in out
    assert "parameter stiffness_scale" in out and "--set elements=2, stiffness_scale=2.0" in out
    assert len(out.splitlines()) < 45          # the 96 elastic states are summarised in one line


@pytest.mark.parametrize("pair, words", [
    ("paylod=150", ["--set paylod", "did you mean 'payload'", "stiffness_scale", "elements"]),
    ("payload=heavy", ["--set payload", "'heavy'", "a number"]),
    ("stiffness_scale=stiff", ["--set stiffness_scale", "a number (model parameter, -)"]),
    ("elements=2.5", ["--set elements", "an integer"]),
    ("trim.sped=12", ["--set trim.sped", "did you mean 'trim.speed'"]),
])
def test_bad_set_is_one_line_naming_the_name_and_value(capsys, pair, words):
    base = [] if pair.startswith("elements") else ["--set", "elements=2"]
    rc, out, err = run(capsys, "trim", "helios", *base, "--set", pair)
    assert rc == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("aerotrim: error: ")
    for w in words:
        assert w in err, err


def test_malformed_or_repeated_set_is_refused(capsys):
    rc, _, err = run(capsys, "trim", "navion", "--set", "mass")
    assert rc == 2 and "expected NAME=VALUE" in err
    rc, _, err = run(capsys, "trim", "navion", "--set", "mass=1200", "--set", "mass=1300")
    assert rc == 2 and "set twice" in err


def test_set_on_a_rigid_aircraft_parameter_and_field_agree(capsys):
    rc, out, _ = run(capsys, "trim", "navion", "--set", "mass=1300", "--json")
    as_parameter = json.loads(out)
    rc2, out, _ = run(capsys, "trim", "navion", "--set", "mass.mass=1300", "--json")
    as_field = json.loads(out)
    assert rc == rc2 == 0
    op = at.trim(at.load("navion"), at.LevelFlight(speed=53.64, altitude=0.0),
                 parameters={"mass": 1300.0})
    for d in (as_parameter, as_field):
        assert d["alpha"] == pytest.approx(op.outputs["alpha"], abs=1e-10)
        assert d["controls"]["elevator"] == pytest.approx(op.controls["elevator"], abs=1e-10)


def test_set_rebuilds_a_wing_for_flutter_and_passes_tip_loads_to_static(capsys):
    rc, out, _ = run(capsys, "flutter", "patil_hale_wing", "--set", "n_modes=4",
                     "--speeds", "20", "40", "21", "--json")
    assert rc == 0
    ref = at.flutter(at.load("patil_hale_wing", n_modes=4), method="pk", aero="theodorsen",
                     speeds=(20.0, 40.0, 21))
    d = json.loads(out)
    assert len(d["mode_names"]) == 4
    assert d["flutter_speed"] == pytest.approx(ref.flutter_speed, rel=1e-10)
    rc, out, _ = run(capsys, "static", "patil_hale_wing_nonlinear", "--set", "elements=4",
                     "--set", "tip_force=10", "--json")
    assert rc == 0
    wing = at.load("patil_hale_wing_nonlinear", elements=4)
    eq = wing.equilibrium(speed=25.0, root_angle=0.0, gravity=False, steps=4, tip_force=10.0)
    assert json.loads(out)["tip_displacement"] == pytest.approx(eq.summary()["tip_displacement"],
                                                                abs=1e-10)


@pytest.mark.parametrize("argv, words", [
    (["flutter", "patil_hale_wing", "--set", "payload=1"], ["--set payload", "n_modes"]),
    (["static", "patil_hale_wing_nonlinear", "--speed", "20", "--set", "speed=25"], ["not both"]),
    (["static", "patil_hale_wing_nonlinear", "--set", "gravity=1"], ["--gravity"]),
    (["flutter", "patil_hale_wing_nonlinear", "--nonlinear", "--set", "speed=20"], ["--speeds"]),
    (["sweep", "studies/navion_envelope", "--set", "elements=2"], ["[overrides]"]),
    (["optimise", "designs/goland_min_mass", "--set", "n_modes=4"], ["no --set"]),
    (["manoeuvre", "manoeuvres/navion_pullup", "--set", "mass=1300"], ["parameters.NAME"]),
    (["analyse", "navion", "--payloads", "0,100"], ["flexible_aircraft"]),
    (["analyse", "navion", "--max-frequency", "50"], ["--max-frequency", "flexible_aircraft"]),
])
def test_set_a_command_cannot_honour_is_refused_saying_why(capsys, argv, words):
    rc, _, err = run(capsys, *argv)
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    for w in words:
        assert w in err, err


def test_analyse_helios_prints_trim_and_modes_and_draws_shape_and_locus(capsys, tmp_path):
    rc, out, err = run(capsys, "analyse", "helios", "--set", "elements=2", "--payloads", "0,227",
                       "--out", tmp_path)
    assert rc == 0, err
    assert "control   flap" in out and "tip_deflection" in out
    assert "phugoid" in out and "wing bending 1" in out and "wing torsion 1" in out
    assert "flexible: phugoid unstable between 0 and 227 kg" in out
    for name in ("helios_deformed.png", "helios_phugoid_locus.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    assert (tmp_path / "helios_linear.npz").exists()
    # a second run refuses to overwrite before computing anything
    rc, _, err = run(capsys, "analyse", "helios", "--set", "elements=2", "--out", tmp_path)
    assert rc == 2 and "--force" in err


def test_linearize_helios_names_its_modes(capsys):
    rc, out, err = run(capsys, "linearize", "helios", "--set", "elements=2", "--speed", "14", "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert d["airspeed"] == pytest.approx(14.0, abs=1e-9)
    names = [m["name"] for m in d["modes"]]
    assert "phugoid" in names and "wing bending 1" in names and "wing torsion 1" in names
    assert "tip_displacement" in d and np.array(d["A"]).shape[0] == len(d["state_names"])


def test_set_of_a_table_field_moves_the_default_trim_speed(capsys):
    rc, out, _ = run(capsys, "trim", "navion", "--set", "trim.speed=60", "--json")
    assert rc == 0
    d = json.loads(out)
    assert d["airspeed"] == pytest.approx(60.0, abs=1e-9) and d["overrides"] == {"trim.speed": 60.0}


@pytest.fixture(autouse=True, scope="module")
def _forget_kept_models():
    """The CLI keeps built models between in-process commands; drop them after this module."""
    yield
    from aerotrim.cli import overrides
    overrides._KEPT.clear()


@pytest.mark.parametrize("old, new, words", [
    ("[model_options]", "[model_option]", ["[model_option]", "did you mean '[model_options]'"]),
    ("elements = 1", "elementz = 1", ["elementz", "did you mean 'elements'"]),
    ("damping_ratio = 0.01", "damping_ration = 0.01", ["damping_ration",
                                                        "did you mean 'damping_ratio'"]),
    ("\n[scales]", "\n[scale]", ["[scale]", "did you mean '[scales]'"]),   # the table, not the header
    ('"*_flap" = 3e-4', '"*_flapp" = 3e-4', ["*_flapp", "a pattern matching some"]),
    # an output has no NLP variable: its scale would do nothing
    ('"*_flap" = 3e-4', "tip_deflection = 0.1", ["tip_deflection", "state or control"]),
    ("\n[derivative_bounds]", "\n[derivative_bound]", ["[derivative_bound]",
                                                       "did you mean '[derivative_bounds]'"]),
    ("flap = { snap", "flap = { snapp", ["snapp", "derivative"]),
    ("ipopt = { mumps_pivtol = 1e-2 }", "ipopt = { mumps_pivtol = [1e-2] }",
     ["[method].ipopt.mumps_pivtol", "a number or a string"]),
])
def test_a_misspelt_model_options_table_or_key_of_a_manoeuvre_is_refused(capsys, edited_problem,
                                                                          old, new, words):
    """The manoeuvre spec's [model_options] table (load options of its model) and its keys, and
    its [scales] table and names, are checked: a misspelling, or a scale that would do nothing,
    is a one-line error with exit 2."""
    rc, _, err = run(capsys, "manoeuvre", str(edited_problem("manoeuvres/helios_climb", old, new)))
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    for w in words:
        assert w in err, err


def test_a_misspelt_damping_ratio_override_is_refused(capsys):
    rc, _, err = run(capsys, "trim", "helios", "--set", "damping_ration=0.01")
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "damping_ration" in err and "damping_ratio" in err.split("damping_ration", 1)[1], err
