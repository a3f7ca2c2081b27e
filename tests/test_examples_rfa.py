"""Smoke test: the Goland RFA / ASE example runs and writes its outputs."""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_rfa_goland_example_runs(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "rfa_goland.py"), "--out", str(tmp_path)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    d = json.loads((tmp_path / "goland_rfa.json").read_text())
    assert abs(d["ss_flutter_speed"] / d["pk_flutter_speed"] - 1) < 5e-3
    # issue 17: the recipe's gust RMS of displacement and load outputs against the frequency-domain
    # response on the strip GAFs themselves (no fit), Dryden turbulence
    for name in ("tip", "root_bending"):
        assert abs(d["rms_full"][name] / d["rms_no_fit"][name] - 1) < 0.01
        assert d["n0"][name] > 0
    for f in ("goland_ms_fit.npz", "goland_fit_torsion.png", "goland_vg.png"):
        assert (tmp_path / f).stat().st_size > 0
