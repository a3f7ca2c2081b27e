"""Bad input never passes silently (issue 15).

Every case runs the command line in-process (``aerotrim.cli.main``) and asserts exit status 2,
exactly one line on stderr naming the field, and no traceback. Legal but odd input warns in one
line and continues. A subprocess that receives SIGINT mid-solve exits 130 with one line.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from aerotrim.cli import main
from aerotrim.problems import problem_path

ROOT = Path(__file__).resolve().parents[1]


def run(capsys, *argv):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def one_line_error(rc, err, field):
    """Status 2, one stderr line that names ``field``, no traceback."""
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert "Traceback" not in err
    assert len(lines) == 1, err
    assert lines[0].startswith("aerotrim") and "error" in lines[0], err
    assert field in lines[0], f"{field!r} not in {lines[0]!r}"
    return lines[0]


def variant(tmp_path, problem, old, new, name=None):
    """A copy of a built-in problem file with ``old`` replaced by ``new`` (``old`` must occur)."""
    text = problem_path(problem).read_text()
    assert old in text, old
    path = tmp_path / (name or f"{Path(problem).name}_bad.toml")
    path.write_text(text.replace(old, new, 1))
    return path


# ---------------------------------------------------------------------- problem files
# (problem, text replaced, replacement, command, field named in the error)
PROBLEM_CASES = {
    # unknown tables and keys (a typo must never drop a bound, an objective or a coefficient)
    "manoeuvre [bound] for [bounds]": ("manoeuvres/navion_pullup", "[bounds]", "[bound]", "manoeuvre",
                                       "did you mean '[bounds]'"),
    "manoeuvre minimize": ("manoeuvres/navion_pullup", 'minimise = "time"', 'minimize = "time"',
                           "manoeuvre", "did you mean 'minimise'"),
    "manoeuvre final_tme": ("manoeuvres/navion_pullup", 'final_time = "free"', 'final_tme = "free"',
                            "manoeuvre", "did you mean 'final_time'"),
    "manoeuvre LevelFlight with bank_angle": ("manoeuvres/navion_pullup",
                                             "altitude = 200.0            # m\n",
                                             "altitude = 200.0\nbank_angle = 0.3\n", "manoeuvre",
                                             "bank_angle"),
    "manoeuvre collocation with integrator": ("manoeuvres/navion_pullup", 'scheme = "radau"',
                                              'scheme = "radau"\nintegrator = "rk4"', "manoeuvre",
                                              "integrator"),
    "clamped wing dampng_ratio": ("goland_wing", "n_modes = 6", "n_modes = 6\ndampng_ratio = 0.01",
                                  "flutter", "did you mean 'damping_ratio'"),
    "rigid Ixy in [mass]": ("navion", "Ixz = 0.0", "Ixy = 0.0", "trim", "unknown key 'Ixy'"),
    "flexible cd_0 in [member.aero]": ("patil_hale_wing_nonlinear", "cd0 = 0.0", "cd_0 = 0.0", "static",
                                       "did you mean 'cd0'"),
    "rigid [trimm]": ("navion", "[trim]", "[trimm]", "trim", "did you mean '[trim]'"),
    "rigid [aeroo]": ("navion", "[aero]", "[aeroo]", "trim", "did you mean '[aero]'"),
    # physically impossible data
    "inertia tensor not positive definite": ("navion", "Ixz = 0.0", "Ixz = 5000.0", "trim", "Ixz"),
    "triangle inequality Ixx > Iyy + Izz": ("navion", "Ixx = 1420.9", "Ixx = 9000.0", "trim", "Ixx"),
    "inf mass": ("navion", "mass = 1246.5", "mass = inf", "trim", "[mass].mass"),
    "inf stiffness": ("goland_wing", "EI = 9.77e6", "EI = inf", "flutter", "EI"),
    "mass_per_length inf is named": ("goland_wing", "mass_per_length = 35.71", "mass_per_length = inf",
                                     "flutter", "mass_per_length"),
    "NaN aerodynamic coefficient": ("navion", "CL_q = 3.8", "CL_q = nan", "trim", "CL_q"),
    "both e and x_theta": ("typical_section_hp", "x_theta = 0.1", "x_theta = 0.1\ne = -0.1", "flutter",
                           "e = -0.1"),
    "r2 below x_theta^2": ("typical_section_hp", "r2 = 0.24", "r2 = 0.005", "flutter", "r2"),
    "beam inf stiffness": ("patil_hale_wing_nonlinear", "GJ = 1.0e4", "GJ = inf", "static", "GJ"),
    "[member] for [[member]]": ("patil_hale_wing_nonlinear", "[[member]]", "[member]", "static",
                                "write [[member]]"),
    # counts that would exhaust memory
    "huge n_elements": ("goland_wing", "n_elements = 20", "n_elements = 10000000", "flutter", "n_elements"),
    "huge speeds count in the file": ("goland_wing", "speeds = [50.0, 250.0, 201]",
                                      "speeds = [50.0, 250.0, 1e12]", "flutter", "speeds"),
    # wrong types and names
    "[trim] speed = 'fast'": ("navion", "speed = 53.64       #", 'speed = "fast"  #', "analyse",
                              "[trim].speed"),
    "name with a slash": ("navion", 'name = "navion"', 'name = "../navion"', "analyse", "name"),
    "unknown kind": ("navion", 'kind = "rigid_aircraft"', 'kind = "rigid_aircarft"', "analyse",
                     "did you mean 'rigid_aircraft'"),
}


@pytest.mark.parametrize("case", list(PROBLEM_CASES))
def test_bad_problem_file_is_refused_in_one_line(capsys, tmp_path, case):
    problem, old, new, command, field = PROBLEM_CASES[case]
    path = variant(tmp_path, problem, old, new)
    extra = {"trim": ["--speed", "50"], "static": ["--speed", "20"], "analyse": ["--out", tmp_path / "o"],
             "flutter": [], "manoeuvre": []}[command]
    rc, _, err = run(capsys, command, path, *extra)
    one_line_error(rc, err, field)


# ---------------------------------------------------------------------- strict loaders, per kind
# (problem, key typo (old, new, suggestion), table typo (old, new, suggestion))
KIND_TYPOS = {
    "rigid_aircraft": ("navion", ("thrust_max", "thrust_mx", "thrust_max"), ("[aero]", "[aeroo]", "[aero]")),
    "typical_section": ("typical_section_hp", ("sigma = 0.4", "sigam = 0.4", "sigma"),
                        ("speeds = ", "[flapp]\nhinge = 0.6\n[section]\nspeeds = ", "[flap]")),
    "clamped_wing": ("goland_wing", ("lift_slope", "lift_slop", "lift_slope"),
                     ("speeds = [50.0, 250.0, 201]  # m/s",
                      "speeds = [50.0, 250.0, 201]\n[flapp]\nstart = 4.0", "[flap]")),
    "flexible_wing": ("patil_hale_wing_nonlinear", ("EI_flap", "EI_flpa", "EI_flap"),
                      ("[flight]", "[flihgt]", "[flight]")),
    "manoeuvre": ("manoeuvres/navion_roll", ("time_guess", "time_gues", "time_guess"),
                  ("[rate_bounds]", "[rate_bound]", "[rate_bounds]")),
}


@pytest.mark.parametrize("kind", list(KIND_TYPOS))
@pytest.mark.parametrize("which", ["key", "table"])
def test_misspelt_key_and_table_are_refused_with_a_suggestion(tmp_path, kind, which):
    import aerotrim as at
    from aerotrim.errors import UnknownNameError
    problem, key, table = KIND_TYPOS[kind]
    old, new, suggestion = key if which == "key" else table
    path = variant(tmp_path, problem, old, new)
    with pytest.raises(UnknownNameError) as info:
        at.load(str(path))
    msg = str(info.value)
    assert path.name in msg and f"did you mean {suggestion!r}" in msg, msg
    assert at.problems.read_problem(problem)["kind"] == kind


# ---------------------------------------------------------------------- GAF files
def _gaf_file(tmp_path, name="gaf.npz", **arrays):
    k = np.linspace(0.0, 1.0, 6)
    data = {"k": k, "Q": (1.0 + 0.5j * k)[:, None, None] * np.ones((6, 2, 2))}
    data.update(arrays)
    path = tmp_path / name
    np.savez(path, **data)
    return path


GAF_CASES = {
    "NaN in Q": (lambda t: _gaf_file(t, Q=np.full((6, 2, 2), np.nan + 0j)), "GAF Q[0, 0, 0]"),
    "complex k": (lambda t: _gaf_file(t, k=np.linspace(0, 1, 6) * (1 + 1j)), "GAF k"),
    "partition out of range": (lambda t: _gaf_file(t, partitions=np.array(["structural:0,5"])),
                               "partition 'structural'"),
    "text file named .npz": (lambda t: (t / "text.npz").write_text("k Q\n1 2\n") and t / "text.npz",
                             "GAF file"),
    "empty file named .npz": (lambda t: (t / "empty.npz").write_bytes(b"") or t / "empty.npz", "GAF file"),
    "string arrays": (lambda t: _gaf_file(t, Q=np.array([[["a"]]] * 6)), "GAF Q"),
    "semichord stored as an array": (lambda t: _gaf_file(t, semichord=np.array([1.0, 2.0])), "semichord"),
    "no Q array": (lambda t: (np.savez(t / "k.npz", k=np.arange(3.0)), t / "k.npz")[1], "'Q'"),
}


@pytest.mark.parametrize("case", list(GAF_CASES))
def test_bad_gaf_file_is_refused_in_one_line(capsys, tmp_path, case):
    make, field = GAF_CASES[case]
    rc, _, err = run(capsys, "rfa", make(tmp_path), "--lags", "2")
    one_line_error(rc, err, field)


def test_rfa_works_on_a_gaf_file_with_only_k_and_Q(capsys, tmp_path):
    import json
    rc, out, err = run(capsys, "rfa", _gaf_file(tmp_path), "--lags", "2", "--json")
    assert rc == 0 and err == "", err
    assert json.loads(out)["n_states"] == 2
    from aerotrim.aero.gaf import GAF
    assert GAF.load(_gaf_file(tmp_path)).semichord is None
    assert GAF.load(_gaf_file(tmp_path), semichord=0.9).semichord == 0.9


# ---------------------------------------------------------------------- flags that do nothing
FLAG_CASES = {
    "--root-angle without --nonlinear": (["flutter", "goland_wing", "--root-angle", "0.1"], "--root-angle"),
    "--gravity without --nonlinear": (["flutter", "goland_wing", "--gravity"], "--gravity"),
    "--aero with --rfa": (["flutter", "goland_wing", "--method", "state-space", "--rfa", "ms", "--aero",
                           "peters"], "--aero"),
    "--inflow with p-k": (["flutter", "goland_wing", "--inflow", "4"], "--inflow"),
    "--lags without --rfa": (["flutter", "goland_wing", "--lags", "3"], "--lags"),
    "--lags with --roots": (["rfa", "goland_wing", "--roots", "0.1,0.5", "--lags", "2"], "--lags"),
    "--speed without physical weighting": (["rfa", "goland_wing", "--speed", "100"], "--speed"),
    "--density without physical weighting": (["rfa", "goland_wing", "--density", "1.2"], "--density"),
    "--constraint-k without constraints 2/3": (["rfa", "goland_wing", "--constraint-k", "0.5"],
                                               "--constraint-k"),
    "--semichord for a problem source": (["rfa", "goland_wing", "--semichord", "1.0"], "--semichord"),
    "--climb-angle with --pull-up": (["trim", "navion", "--load-factor", "2", "--pull-up", "--climb-angle",
                                      "0.1"], "--climb-angle"),
    "--method with --nonlinear": (["flutter", "patil_hale_wing_nonlinear", "--nonlinear", "--method", "k"],
                                  "--method"),
}


@pytest.mark.parametrize("case", list(FLAG_CASES))
def test_flag_that_does_nothing_is_refused_saying_why(capsys, case):
    argv, field = FLAG_CASES[case]
    line = one_line_error(*run(capsys, *argv)[::2], field)
    assert "expected" in line


# ---------------------------------------------------------------------- no tracebacks
ARG_CASES = {
    "inf --speed": (["trim", "navion", "--speed", "inf"], "--speed"),
    "nan --speed": (["trim", "navion", "--speed", "nan"], "--speed"),
    "inf --load-factor": (["trim", "navion", "--load-factor", "inf"], "--load-factor"),
    "inf in --speeds": (["flutter", "goland_wing", "--speeds", "50", "inf", "10"], "--speeds"),
    "huge --speeds count": (["flutter", "goland_wing", "--speeds", "50", "250", "1e12"], "--speeds"),
    "fractional --speeds count": (["flutter", "goland_wing", "--speeds", "50", "250", "10.5"], "--speeds"),
    "flutter navion": (["flutter", "navion"], "problem kind"),
    "flutter of a flexible wing without --nonlinear": (["flutter", "patil_hale_wing_nonlinear"], "--nonlinear"),
    "static of a rigid aircraft": (["static", "navion"], "problem kind"),
    "huge --intervals": (["manoeuvre", "manoeuvres/navion_pullup", "--intervals", "1e12"], "--intervals"),
    "wrong type --lags": (["rfa", "goland_wing", "--lags", "two"], "--lags"),
    "inf --roots": (["rfa", "goland_wing", "--roots", "0.1,inf"], "--roots"),
    "misspelt problem": (["trim", "navoin"], "did you mean 'navion'"),
    "missing .toml": (["analyse", "no/such/file.toml"], "problem"),
    "unknown option": (["trim", "navion", "--sped", "50"], "--sped"),
    "negative altitude": (["trim", "navion", "--altitude", "-10"], "--altitude"),
}


@pytest.mark.parametrize("case", list(ARG_CASES))
def test_bad_argument_is_one_line_not_a_traceback(capsys, case):
    argv, field = ARG_CASES[case]
    rc, _, err = run(capsys, *argv)
    one_line_error(rc, err, field)


# ---------------------------------------------------------------------- solve failures
def test_solve_failure_caused_by_a_parameter_names_it(capsys, tmp_path):
    path = variant(tmp_path, "navion", "thrust_max = 4000.0", "thrust_max = 0.0")
    rc, _, err = run(capsys, "trim", path, "--speed", "50")
    lines = err.strip().splitlines()
    assert rc == 2 and "Traceback" not in err and len(lines) == 2, err
    assert lines[0].startswith("aerotrim: warning:") and "thrust_max = 0" in lines[0]
    assert lines[1].startswith("aerotrim: error:") and "eq_u" in lines[1]   # the equation by signal


def test_all_zero_aerodynamics_warns_before_the_solve(capsys, tmp_path):
    text = problem_path("navion").read_text()
    a, b = text.index("[aero]"), text.index("[limits]")
    path = tmp_path / "noaero.toml"
    path.write_text(text[:a] + "[aero]\n" + text[b:])
    rc, _, err = run(capsys, "trim", path, "--speed", "50")
    assert rc == 2 and "makes no lift" in err and "Traceback" not in err


def test_strain_equation_is_named_by_its_signal():
    from aerotrim.cli.static import name_equations
    from aerotrim.errors import SolveError
    wing = type("W", (), {"state_names": ["wing_e0_ext", "wing_e0_twist"]})()
    exc = name_equations(SolveError("static", "not converged", ["largest residual 1 at equation 1"]),
                         wing, speed=1000.0)
    assert "strain wing_e0_twist" in str(exc) and "speed = 1000 m/s" in str(exc)


def test_trim_print_rounds_numerical_noise():
    from aerotrim.cli.common import clean_noise
    text = "Trim: max residual 3e-14\n  state     q           9.7e-29 rad/s\n  output    gamma            -0 rad  (-0.000 deg)"
    lines = clean_noise(text).splitlines()
    assert lines[0].endswith("3e-14")                       # not a table row: unchanged
    assert "e-29" not in lines[1] and lines[1].split()[2] == "0"
    assert "-0" not in lines[2] and "(0.000 deg)" in lines[2]
    assert "1e-12" in lines[-1]


# ---------------------------------------------------------------------- valid but odd: one warning
def test_real_valued_gaf_warns_in_one_line_and_fits(capsys, tmp_path):
    path = _gaf_file(tmp_path, Q=np.ones((6, 2, 2)))
    rc, out, err = run(capsys, "rfa", path, "--lags", "2")
    assert rc == 0
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("aerotrim: warning:") and "real" in lines[0]


def test_semichord_replacing_the_stored_one_warns(capsys, tmp_path):
    path = _gaf_file(tmp_path, semichord=1.0)
    rc, _, err = run(capsys, "rfa", path, "--lags", "2", "--semichord", "2.0")
    assert rc == 0 and len(err.strip().splitlines()) == 1 and "replaces the stored" in err


def test_statically_unstable_aircraft_and_light_section_warn(tmp_path):
    import aerotrim as at
    from aerotrim.errors import InputWarning
    with pytest.warns(InputWarning, match="statically unstable"):
        at.problems.read_problem(str(variant(tmp_path, "navion", "Cm_alpha = -0.683", "Cm_alpha = 0.1")))
    with pytest.warns(InputWarning, match="mu = 0.5"):
        at.problems.read_problem(str(variant(tmp_path, "typical_section_hp", "mu = 20.0", "mu = 0.5")))


def test_valid_problem_files_load_without_warnings():
    import warnings

    import aerotrim as at
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in at.list_problems():
            at.problems.read_problem(name)


# ---------------------------------------------------------------------- outputs
def test_out_in_a_missing_folder_fails_before_computing(capsys, tmp_path, monkeypatch):
    import aerotrim.ocp.manoeuvre as mm
    monkeypatch.setattr(mm.Manoeuvre, "solve", lambda *a, **k: pytest.fail("solved before checking"))
    rc, _, err = run(capsys, "manoeuvre", "manoeuvres/navion_pullup", "--out", tmp_path / "no" / "x.npz")
    one_line_error(rc, err, "does not exist")
    rc, _, err = run(capsys, "manoeuvre", "manoeuvres/navion_pullup", "--plot", tmp_path)
    one_line_error(rc, err, "--plot")


def test_existing_file_is_not_overwritten_without_force(capsys, tmp_path):
    target = tmp_path / "model.npz"
    target.write_bytes(b"keep me")
    rc, _, err = run(capsys, "linearize", "navion", "--out", target)
    one_line_error(rc, err, "--force")
    assert target.read_bytes() == b"keep me"
    rc, out, err = run(capsys, "linearize", "navion", "--out", target, "--force")
    assert rc == 0 and target.read_bytes() != b"keep me"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]     # no temporary left


def test_analyse_checks_its_folder_and_refuses_to_overwrite(capsys, tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    one_line_error(*run(capsys, "analyse", "navion", "--out", f)[::2], "existing file")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "navion_poles.png").write_text("old")
    rc, _, err = run(capsys, "analyse", "navion", "--out", tmp_path / "out")
    one_line_error(rc, err, "navion_poles.png")


def test_wrong_suffix_is_refused(capsys, tmp_path):
    one_line_error(*run(capsys, "rfa", "goland_wing", "--out", tmp_path / "fit.txt")[::2], ".npz")


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root can write anywhere")
def test_read_only_folder_is_refused(capsys, tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        one_line_error(*run(capsys, "linearize", "navion", "--out", ro / "m.npz")[::2], "read-only")
    finally:
        ro.chmod(0o700)


def test_unwritable_folder_is_refused_before_computing(capsys, tmp_path, monkeypatch):
    import aerotrim.io.output as output
    monkeypatch.setattr(output, "_can_create", lambda d: False)     # as a read-only mount would
    one_line_error(*run(capsys, "linearize", "navion", "--out", tmp_path / "m.npz")[::2], "read-only")
    one_line_error(*run(capsys, "analyse", "navion", "--out", tmp_path / "new")[::2], "read-only")


def test_interrupted_write_leaves_no_partial_file(tmp_path):
    from aerotrim.io.output import atomic_path
    target = tmp_path / "result.npz"
    target.write_bytes(b"previous")
    with pytest.raises(KeyboardInterrupt):
        with atomic_path(target) as tmp:
            Path(tmp).write_bytes(b"half")
            raise KeyboardInterrupt
    assert target.read_bytes() == b"previous" and sorted(p.name for p in tmp_path.iterdir()) == ["result.npz"]
    with atomic_path(target) as tmp:
        np.savez(tmp, a=np.arange(3))
    with np.load(target) as d:
        assert d["a"].tolist() == [0, 1, 2]


# ---------------------------------------------------------------------- interrupts
_MARKED = """
import sys
import {module} as _m
_orig = _m.{attr}
def _marked(*a, **k):
    print("SOLVING", flush=True)
    return _orig(*a, **k)
_m.{attr} = _marked
from aerotrim.cli import main
sys.exit(main({argv!r}))
"""


def _interrupt_mid_solve(module, attr, argv, delay=0.5):
    code = _MARKED.format(module=module, attr=attr, argv=argv)
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=env, cwd=ROOT)
    try:
        deadline = time.monotonic() + 120
        line = ""
        while "SOLVING" not in line and time.monotonic() < deadline:
            line = p.stdout.readline()
            if not line and p.poll() is not None:
                break
        assert "SOLVING" in line, p.stderr.read()
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    return p.returncode, err


def test_sigint_mid_manoeuvre_solve_exits_130_with_one_line():
    """The monotone fallback must not restart an interrupted solve (it used to exit 0)."""
    rc, err = _interrupt_mid_solve("aerotrim.ocp.transcription", "Transcription.run",
                                   ["manoeuvre", "manoeuvres/navion_pullup", "--intervals", "150"], 0.3)
    assert rc == 130, err
    assert err.strip().splitlines() == ["aerotrim: interrupted (Ctrl-C)"], err


def test_sigint_mid_flutter_sweep_exits_130_with_one_line():
    rc, err = _interrupt_mid_solve("aerotrim.aeroelastic", "flutter",
                                   ["flutter", "goland_wing", "--speeds", "50", "250", "2000"], 0.5)
    assert rc == 130, err
    assert err.strip().splitlines() == ["aerotrim: interrupted (Ctrl-C)"], err


def test_sigint_mid_static_solve_exits_130_with_one_line():
    rc, err = _interrupt_mid_solve("aerotrim.beam.aeroelastic", "static_aeroelastic",
                                   ["static", "patil_hale_wing_nonlinear", "--speed", "1000",
                                    "--root-angle", "0.05"], 1.0)
    assert rc == 130, err
    assert err.strip().splitlines() == ["aerotrim: interrupted (Ctrl-C)"], err


# ---------------------------------------------------------------------- a CLI a newcomer can read
def test_version_and_problems(capsys):
    import aerotrim as at
    rc, out, _ = run(capsys, "--version")
    assert rc == 0 and at.__version__ in out
    rc, out, _ = run(capsys, "problems")
    assert rc == 0
    row = next(line for line in out.splitlines() if line.startswith("navion "))
    assert "rigid_aircraft" in row and "Navion" in row
    assert all(name in out for name in at.list_problems())


def test_every_option_has_help_text_and_every_command_examples():
    import argparse

    from aerotrim.cli import build_parser
    parser = build_parser()
    assert "examples:" in (parser.epilog or "")
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub in subs.choices.items():
        assert "example" in (sub.epilog or ""), name
        for action in sub._actions:
            if action.dest != "help":
                assert action.help and action.help.strip(), f"{name} {action.option_strings or action.dest}"
        text = sub.format_help()
        assert "seed 004" not in text, name
