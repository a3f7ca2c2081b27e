"""Smoke test: the composition example builds the Navion from parts, trims it and flies a gust."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_compose_example_runs_and_plots(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, str(ROOT / "examples" / "compose_aircraft.py"), "--out",
                          str(tmp_path)], capture_output=True, text=True, env=env, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "controls left open by the composition: ('elevator', 'aileron', 'rudder', 'throttle')" \
        in res.stdout
    assert "short period" in res.stdout
    assert (tmp_path / "navion_gust.png").is_file()
