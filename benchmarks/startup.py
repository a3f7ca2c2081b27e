"""Start-up and the one-shot CLI: ``import aerotrim`` and ``aerotrim analyse goland_wing``.

    python benchmarks/startup.py

Prints, as medians of repeats in fresh interpreters:

* ``import aerotrim``: the cumulative time ``python -X importtime`` reports for the package, and
  the wall time of ``python -c "import aerotrim"`` less that of ``python -c "pass"``;
* ``aerotrim analyse goland_wing`` (``python -m aerotrim``): wall and CPU time of the process;
* where the analyse time goes (CPU, in one process): imports, loading the wing and its modes,
  the p-k sweep, divergence, the V-g plot (matplotlib import and drawing).

Wall times on a shared machine grow with its load (printed in the header); the CPU times do not.
"""

import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy  # noqa: F401  (loaded first, so the header reports its BLAS pools)
from _common import header

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", ""),
           MPLBACKEND="Agg")


def _run(args):
    """Wall and CPU (user + system, children) time of one subprocess."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    out = subprocess.run(args, env=ENV, cwd=REPO, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, out


def import_time(repeats=5):
    cum, wall, cpu = [], [], []
    for _ in range(repeats):
        _, _, out = _run([sys.executable, "-X", "importtime", "-c", "import aerotrim"])
        last = [ln for ln in out.stderr.splitlines() if re.search(r"\|\s*aerotrim\s*$", ln)][-1]
        cum.append(int(last.split("|")[1]) * 1e-6)
        w0, c0, _ = _run([sys.executable, "-c", "pass"])
        w1, c1, _ = _run([sys.executable, "-c", "import aerotrim"])
        wall.append(w1 - w0)
        cpu.append(c1 - c0)
    return statistics.median(cum), statistics.median(wall), statistics.median(cpu)


def analyse_time(repeats=3):
    wall, cpu = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as d:
            w, c, out = _run([sys.executable, "-m", "aerotrim", "analyse", "goland_wing", "--out",
                              os.path.join(d, "out")])
        wall.append(w)
        cpu.append(c)
    return statistics.median(wall), statistics.median(cpu), out.stdout


_BREAKDOWN = r'''
import time, tempfile, os
T = time.process_time
t = [T()]
import aerotrim as at
t.append(T())
from aerotrim.cli import aeroelastic as _cli
from aerotrim.aeroelastic import flutter, divergence
t.append(T())
w = at.load("goland_wing"); w.modal.frequencies; w.aero_matrices
t.append(T())
res = flutter(w, method="pk", aero="theodorsen", speeds=w.speeds)
t.append(T())
divergence(w, max_speed=w.speeds[1])
t.append(T())
from matplotlib.figure import Figure
t.append(T())
with tempfile.TemporaryDirectory() as d:
    res.plot(os.path.join(d, "vg.png"))
t.append(T())
names = ["import aerotrim", "import cli + aeroelastic", "load wing, modes, strips",
         "p-k sweep (201 speeds, unchanged)", "divergence", "import matplotlib", "draw + save V-g"]
for n, a, b in zip(names, t, t[1:]):
    print(f"    {n:36s} {b - a:6.3f} s")
print(f"    {'total (in process)':36s} {t[-1] - t[0]:6.3f} s")
'''


def main():
    header("Start-up: import aerotrim and aerotrim analyse goland_wing (fresh interpreters)")
    cum, wall, cpu = import_time()
    print(f"  import aerotrim: {cum:.3f} s (-X importtime, cumulative), wall {wall:.3f} s, "
          f"CPU {cpu:.3f} s over a bare interpreter   [target <= 0.5 s]")
    wall, cpu, out = analyse_time()
    print(f"  aerotrim analyse goland_wing: wall {wall:.2f} s, CPU {cpu:.2f} s   [target <= 4 s]")
    print("  where the analyse time goes (CPU, one process):")
    r = subprocess.run([sys.executable, "-c", _BREAKDOWN], env=ENV, cwd=REPO, capture_output=True,
                       text=True, check=True)
    print(r.stdout.rstrip())


if __name__ == "__main__":
    main()
