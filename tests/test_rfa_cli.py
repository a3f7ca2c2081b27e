"""``aerotrim rfa`` command line and GAF sources (GAF .npz files, Nastran QHH blocks)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from aerotrim.aero.gaf import GAF
from aerotrim.aero.nastran import qhh_blocks, read_qhh
from aerotrim.aero.theodorsen import theodorsen
from aerotrim.cli import main
from aerotrim.errors import InputError


def _theodorsen_file(tmp_path):
    k = np.concatenate([[0.0], np.geomspace(0.01, 2.0, 30)])
    path = tmp_path / "ck.npz"
    GAF(k, theodorsen(k)[:, None, None], 1.0).save(path)
    return path


def test_rfa_command_json_and_fit_file(tmp_path, capsys):
    src = _theodorsen_file(tmp_path)
    out, plot = tmp_path / "fit.npz", tmp_path / "fit.png"
    rc = main(["rfa", str(src), "--method", "ms", "--lags", "2", "--constraints", "1",
               "--optimise-roots", "--json", "--out", str(out), "--plot", str(plot)])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["method"] == "minimum-state" and d["n_states"] == 2 and len(d["lag_roots"]) == 2
    assert d["max_term_error"] < 0.0145                     # beats R.T. Jones (REFERENCES.md section 1)
    with np.load(out) as f:
        assert sorted(f.files) == ["A0", "A1", "A2", "D", "E", "R"]
        assert f["A0"][0, 0] == pytest.approx(1.0, abs=1e-12)
    assert plot.stat().st_size > 0


def test_rfa_command_roger_roots_on_a_problem(capsys):
    rc = main(["rfa", "typical_section_hp", "--method", "roger", "--roots", "0.1,0.5", "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["method"] == "roger" and d["lag_roots"][0] == pytest.approx(-0.1)
    assert d["relative_error"] < 0.2


def test_rfa_command_bad_input_prints_one_line_and_exits_2(tmp_path):
    src = _theodorsen_file(tmp_path)
    r = subprocess.run([sys.executable, "-m", "aerotrim", "rfa", str(src), "--weighting", "physical"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "physical" in r.stderr
    r = subprocess.run([sys.executable, "-m", "aerotrim", "rfa", str(src), "--roots", "a,b"],
                       capture_output=True, text=True)
    assert r.returncode == 2


def test_nastran_qhh_blocks_side_by_side_and_stacked():
    rng = np.random.default_rng(0)
    blocks = rng.normal(size=(6, 3, 3)) + 1j * rng.normal(size=(6, 3, 3))   # 2 Mach x 3 k
    wide = np.hstack(list(blocks))
    tall = np.vstack(list(blocks))
    assert np.array_equal(qhh_blocks(wide, 3, n_mach=2, mach_index=1), blocks[3:])
    assert np.array_equal(qhh_blocks(tall, 3, n_mach=2, mach_index=0), blocks[:3])
    with pytest.raises(InputError):
        qhh_blocks(wide, 4)


def test_nastran_reader_names_the_missing_optional_dependency(tmp_path, monkeypatch):
    # pyNastran is optional; without it the reader must say so clearly (simulated by hiding it,
    # so the test runs whether or not the extra is installed)
    import sys
    for mod in [m for m in sys.modules if m == "pyNastran" or m.startswith("pyNastran.")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, "pyNastran", None)
    with pytest.raises(InputError, match="pyNastran"):
        read_qhh(tmp_path / "qhh.op4", [0.0, 0.1], 1.0)
