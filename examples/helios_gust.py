"""Helios at 227 kg through seed 001's non-symmetric gust (issue 11).

Trims the free-flying flexible Helios (seed 001; W. Su, UM/NAST) in level flight at 12.192 m/s with
the full 227 kg payload (its phugoid is unstable there), then flies it through the non-uniform
discrete gust of seed 001 (region fixed in space, radius 40 m, centre amplitude 10 m/s, mainly on the
right wing) for the gust durations 2, 4 and 8 s: 30 s nonlinear simulations (implicit mid-point
rule, 50 ms steps). Writes the trajectories and the deformed aircraft at 0, 5, 12, 18, 24 and 30 s
(``helios_gust.png``) and prints the peak roll, altitude changes and tip deflections.

No stall model is active, so the late, large-amplitude part of the unstable phugoid (a whip stall
near 27 s after the 2 s gust, a dive after the 8 s gust) is qualitative; the roll angle printed for
the whole run is the Euler angle, which jumps by 180 deg when the pitch passes 90 deg.

Run:  python examples/helios_gust.py --out out_folder [--elements 4] [--quick]
(``--quick``: 2 elements per member and 3 s, for the smoke test.)
"""

import argparse
import time
from pathlib import Path

import aerotrim as at
from aerotrim.aircraft import flexible_studies as fs
from aerotrim.aircraft.flexible import phugoid, trim_payload


def main(out, elements=4, t_final=30.0, durations=(2.0, 4.0, 8.0)):
    out.mkdir(parents=True, exist_ok=True)
    ac = at.load("helios", elements=elements)
    level = at.LevelFlight(speed=12.192, altitude=0.0)
    t0 = time.perf_counter()
    op = trim_payload(ac, level, [0.0, 50.0, 100.0, 150.0, 200.0, 227.0])[-1]
    print(f"Helios, {elements} elements per member, {ac.nx} states: trimmed at 227 kg "
          f"({time.perf_counter() - t0:.1f} s)")
    print(f"phugoid eigenvalue at 227 kg: {phugoid(ac, op).eigenvalue:.4f} 1/s")
    sims = {}
    for d in durations:
        t0 = time.perf_counter()
        sims.update(fs.gust_study(ac, op, durations=(d,), t_final=t_final))
        print(f"gust {d:g} s: simulated {sims[d].t[-1]:g} s in {time.perf_counter() - t0:.1f} s "
              f"({sims[d].notes[-1]})")
    for until, label in ((10.0, "first 10 s (the gust response)"), (None, "whole run")):
        print(f"{label}:")
        print("  gust (s)  peak roll (deg) at (s)  climb (m)  descent (m)  east drift (m)  "
              "tip deflection (m)")
        for d, s in fs.gust_summary(sims, until=until).items():
            print(f"  {d:8g}  {s['peak_roll'] * 57.29578:15.1f} {s['peak_roll_time']:7.1f}  "
                  f"{s['max_climb']:9.2f}  {s['max_descent']:11.2f}  {s['east_drift']:14.2f}  "
                  f"{s['tip_deflection_min']:.2f} to {s['tip_deflection_max']:.2f}")
    times = tuple(t for t in (0.0, 5.0, 12.0, 18.0, 24.0, 30.0) if t < t_final) + (t_final,)
    path = fs.plot_gust(ac, sims, out / "helios_gust.png", times=times)
    print(f"wrote {path}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("helios-gust-out"))
    ap.add_argument("--elements", type=int, default=4, help="elements per member")
    ap.add_argument("--t-final", type=float, default=30.0, help="simulated time (s)")
    ap.add_argument("--quick", action="store_true", help="2 elements per member, 3 s")
    a = ap.parse_args()
    if a.quick:
        main(a.out, elements=2, t_final=3.0)
    else:
        main(a.out, elements=a.elements, t_final=a.t_final)
