"""``aerotrim optimise``: aeroservoelastic design optimisation of a ``kind = "design"`` spec.

The fixed-basis design model of seed 004 (modes, strip GAFs and minimum-state fit built once per
database cycle), exact sensitivities of every response, Ipopt inside move limits, the database rebuilt
at the new design while it still moves; then an independent analysis of the final design (new modes,
p-k flutter). See :mod:`aerotrim.design.study` for the spec.
"""

from __future__ import annotations

import sys

from .common import add_force, out_file
from .overrides import add_set, refuse_set

__all__ = ["register", "optimise_command"]

_EPILOG = """examples:
  aerotrim optimise designs/goland_min_mass                 minimum box mass, 10 gauges (built-in spec)
  aerotrim optimise designs/goland_flutter_gains --json     flap rate-feedback gain, max flutter speed
  aerotrim optimise my_design.toml --plot design.png --force

The per-iteration report (Ipopt iteration, objective, primal and dual infeasibility) goes to stderr
with --json, to stdout otherwise. JSON keys: status, objective, iterations, design (named values),
constraints (named values, bounds, kinds, units), solve_time (s, Ipopt), plus kkt, cycles and
verification (the independent analysis of the final design). Units: mass kg, speeds m/s, RMS
root bending N m, margins dB and deg; gauges are dimensionless wall-thickness scales."""


def register(subparsers):
    """Add the ``optimise`` sub-command."""
    p = subparsers.add_parser(
        "optimise", aliases=["optimize"],
        help="aeroservoelastic design optimisation of a design spec (gauges, control gains)",
        description="Minimise structural mass or maximise the flutter speed of a clamped wing over "
                    "spanwise gauges and control gains, subject to flutter, divergence, gust RMS and "
                    "loop-margin constraints, with exact sensitivities and Ipopt (Karpel's fixed-basis "
                    "modal design model).",
        epilog=_EPILOG)
    p.add_argument("spec", help="a design spec: built-in name (designs/goland_min_mass, see "
                                "'aerotrim problems') or a path to a kind = \"design\" .toml file")
    p.add_argument("--json", action="store_true",
                   help="print the result as one JSON object (the iteration report goes to stderr)")
    p.add_argument("--plot", default=None, metavar="FILE",
                   help="plot gauges per zone (start and optimum) and the objective per iteration "
                        "(.png, .pdf, .svg)")
    add_force(p)
    add_set(p, "refused for a design spec (its design variables are what the optimiser changes "
               "and its wing problem is rebuilt at every database cycle: edit a copy of the spec "
               "or of the wing problem)")
    p.set_defaults(func=optimise_command)


def _plot(result, spec, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    nz = spec["model"]["zones"]
    names = list(result["design"])
    t = [result["design"][n] for n in names[:nz]]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    a1.bar(range(1, nz + 1), t, label="optimum")
    a1.axhline(spec["gauges"]["start"], color="k", ls="--", lw=1, label="start")
    a1.set_xlabel("zone (root to tip)")
    a1.set_ylabel("gauge scale t (-)")
    a1.legend()
    h = result["history"]
    a2.plot(range(len(h)), [x["objective"] for x in h], "o-", ms=3)
    a2.set_xlabel("Ipopt iteration (all database cycles)")
    a2.set_ylabel(f"{result['objective_name']} ({result['objective_unit']})")
    fig.suptitle(f"{spec['name']}: {result['status']}")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def optimise_command(args):
    """Run ``aerotrim optimise``."""
    from ..design.study import read_spec, run
    from ..io.output import atomic_path
    from . import emit_json
    refuse_set(args, "a design spec fixes its wing problem and the optimiser changes its design "
                     "variables (edit a copy of the spec or of the wing problem file)")
    plot = out_file(args, "plot", "--plot", suffixes=(".png", ".pdf", ".svg"))
    spec = read_spec(args.spec)
    stream = sys.stderr if args.json else sys.stdout
    res = run(spec, report=lambda line: print(line, file=stream, flush=True))
    if plot is not None:
        with atomic_path(plot) as tmp:
            _plot(res, spec, tmp)
    if args.json:
        out = {k: res[k] for k in ("status", "objective", "iterations", "design", "constraints",
                                   "solve_time")}
        out.update({k: res[k] for k in ("objective_name", "objective_unit", "success", "kkt",
                                        "cycles", "verification", "build_time", "baseline_mass")})
        emit_json(out)
        return 0
    print(f"\n{spec['name']}: {res['status']} after {res['iterations']} Ipopt iterations "
          f"({len(res['cycles'])} database cycles), Ipopt {res['solve_time']:.2f} s, "
          f"database builds {res['build_time']:.2f} s")
    print(f"{res['objective_name']} = {res['objective']:.6g} {res['objective_unit']}"
          f" (baseline structural mass {res['baseline_mass']:.4g} kg)")
    print("design:")
    for k, v in res["design"].items():
        print(f"  {k:<10s} {v:12.6g}")
    print("constraints (value, bound):")
    for k, c in res["constraints"].items():
        b = "" if c["bound"] is None else f"{'>=' if c['kind'] == 'lower' else '<='} {c['bound']:.6g}"
        print(f"  {k:<22s} {c['value']:14.6g} {b:>14s} {c['unit']}")
    K = res["kkt"]
    print(f"KKT: stationarity {K['stationarity']:.2e}, primal infeasibility "
          f"{K['primal_infeasibility']:.2e}, complementarity {K['complementarity']:.2e}, "
          f"multiplier signs {'ok' if K['multiplier_sign_ok'] else 'WRONG'}")
    print("independent analysis of the final design:")
    for k, v in res["verification"].items():
        rel = "" if v["relative_difference"] is None else f"{100 * v['relative_difference']:+.3f} %"
        print(f"  {k:<18s} {v['value']:14.6g} {v['unit']:<4s} vs design model {rel:>10s}  "
              f"{'ok' if v['satisfied_within_1pct'] else 'VIOLATED'}  ({v['method']})")
    return 0
