"""Smoke test: the Helios gust example (issue 11) runs its short version and writes the figure."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_helios_gust_example_runs_and_plots(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "helios_gust.py"), "--quick",
                        "--out", str(tmp_path)], env=env, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    assert "phugoid eigenvalue at 227 kg" in r.stdout
    for d in ("2", "4", "8"):
        assert f"gust {d} s: simulated 3 s" in r.stdout
    assert (tmp_path / "helios_gust.png").stat().st_size > 10000
