"""The command line for trim, linearize and analyse, and its bad-input handling."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aerotrim.cli import main

ROOT = Path(__file__).resolve().parents[1]


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_trim_json_has_the_documented_keys(capsys):
    rc, out, _ = run(capsys, "trim", "navion", "--speed", "53.64", "--altitude", "0", "--json")
    assert rc == 0
    d = json.loads(out)
    for key in ("status", "alpha", "beta", "theta", "phi", "controls", "residual", "iterations"):
        assert key in d
    assert set(d["controls"]) == {"elevator", "aileron", "rudder", "throttle"}
    assert d["residual"] < 1e-10 and d["status"] == "Solve_Succeeded"


def test_turn_trim_by_load_factor_from_the_command_line(capsys):
    rc, out, _ = run(capsys, "trim", "navion", "--speed", "53.64", "--load-factor", "1.4", "--json")
    assert rc == 0
    d = json.loads(out)
    assert d["load_factor"] == pytest.approx(1.4, abs=1e-9) and d["phi"] > 0.7


def test_linearize_json_and_npz(capsys, tmp_path):
    npz = tmp_path / "navion.npz"
    rc, out, _ = run(capsys, "linearize", "navion", "--speed", "53.64", "--json", "--out", str(npz))
    assert rc == 0
    d = json.loads(out)
    assert len(d["state_names"]) == 12 and d["input_names"][0] == "elevator"
    assert np.array(d["A"]).shape == (12, 12) and np.array(d["B"]).shape == (12, 4)
    names = [m["name"] for m in d["modes"]]
    for mode in ("short period", "phugoid", "dutch roll", "roll subsidence", "spiral"):
        assert mode in names
    for m in d["modes"]:
        assert {"name", "eigenvalue", "natural_frequency", "damping_ratio"} <= set(m)
    saved = np.load(npz)
    np.testing.assert_allclose(saved["A"], d["A"])


def test_analyse_writes_the_pole_plot_and_model(capsys, tmp_path):
    rc, out, _ = run(capsys, "analyse", "navion", "--out", str(tmp_path))
    assert rc == 0
    assert "short period" in out and "dutch roll" in out
    assert (tmp_path / "navion_poles.png").stat().st_size > 1000
    assert (tmp_path / "navion_linear.npz").exists()


BAD = """kind = "rigid_aircraft"
name = "bad"
[mass]
{mass}Ixx = 1.0
Iyy = 1.0
Izz = 1.0
[geometry]
S = 1.0
cbar = 1.0
b = 1.0
[propulsion]
thrust_max = 10.0
[aero]
{aero}
"""


@pytest.mark.parametrize("mass,aero,field", [
    ("", "CL0 = 0.3", "mass.mass"),                    # missing mass
    ("mass = -5.0\n", "CL0 = 0.3", "mass.mass"),       # negative mass
    ("mass = 5.0\n", "CL_alfa = 4.0", "[aero]: unknown key 'CL_alfa': did you mean 'CL_alpha'"),
])
def test_bad_problem_files_give_one_line_and_exit_2(tmp_path, mass, aero, field):
    path = tmp_path / "bad.toml"
    path.write_text(BAD.format(mass=mass, aero=aero))
    r = subprocess.run([sys.executable, "-m", "aerotrim", "trim", str(path), "--speed", "10"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in r.stderr


@pytest.mark.parametrize("argv,field", [
    (["trim", "no_such_aircraft", "--speed", "50"], "problem"),
    (["trim", "navion", "--speed", "-5"], "speed"),
    (["trim", "navion", "--speed", "15"], "alpha at its upper limit"),   # below stall
])
def test_bad_arguments_and_impossible_conditions_exit_2(capsys, argv, field):
    rc, _, err = run(capsys, *argv)
    assert rc == 2
    assert field in err and len(err.strip().splitlines()) == 1


def test_example_trim_and_linearize_runs(tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "trim_and_linearize.py"),
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "dutch roll" in r.stdout and (tmp_path / "navion_linear.npz").exists()


def test_pole_plot_has_a_slow_mode_panel_a_legend_and_no_neutral_labels(tmp_path, monkeypatch):
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    import aerotrim as at
    from aerotrim.cli.flight import pole_plot
    ac = at.load("navion")
    lin = at.linearize(ac, at.trim(ac, at.LevelFlight(speed=53.64)))
    seen = {}
    original = Figure.savefig
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: (seen.setdefault("fig", self),
                                                                  original(self, *a, **k)))
    pole_plot(lin.modes, tmp_path / "p.png", "navion")
    fig = seen["fig"]
    assert len(fig.axes) == 2 and "slow" in fig.axes[1].get_title()
    labels = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert "phugoid" in [t.get_text() for t in fig.axes[1].texts]          # slow modes labelled apart
    assert "phugoid" not in [t.get_text() for t in fig.axes[0].texts]
    assert not any(n in labels for n in ("neutral north", "heading", "altitude"))
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "short period" in legend and "neutral (4)" in legend


def test_mode_table_prints_a_dash_for_neutral_damping_and_a_legend():
    import aerotrim as at
    ac = at.load("navion")
    lin = at.linearize(ac, at.trim(ac, at.LevelFlight(speed=53.64)))
    text = str(lin.modes)
    assert "nan" not in text and "zeta: damping ratio" in text
    row = next(line for line in text.splitlines() if line.startswith("neutral north"))
    assert row.split()[5] == "-"                      # name, name, re, im, omega_n, zeta
    assert "magnitudes:" in lin.modes.by_name("phugoid").table(legend=True)


def test_linearize_writes_a_mat_file_with_the_signal_names(tmp_path):
    """``aerotrim linearize ... --out model.mat``: A, B, C, D and the names, readable by MATLAB
    (scipy.io.loadmat here)."""
    import scipy.io
    from aerotrim.cli import main
    out = tmp_path / "navion.mat"
    assert main(["linearize", "navion", "--speed", "53.64", "--altitude", "0", "--out",
                 str(out)]) == 0
    d = scipy.io.loadmat(out)
    assert d["A"].shape == (12, 12) and d["B"].shape == (12, 4)
    names = [str(np.ravel(n)[0]).strip() for n in np.ravel(d["state_names"])]
    assert names[:3] == ["u", "v", "w"]
