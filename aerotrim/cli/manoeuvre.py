"""``aerotrim manoeuvre SPEC.toml``: solve an optimal-control manoeuvre from a problem file."""

from __future__ import annotations

from .common import add_force, atomic_path, check_directory, count, out_file
from .overrides import Overrides, add_set

_EPILOG = """examples:
  aerotrim manoeuvre manoeuvres/navion_pullup
  aerotrim manoeuvre manoeuvres/navion_roll --intervals 50 --json
  aerotrim manoeuvre my_spec.toml --plot pullup.png --out pullup.npz --force
  aerotrim manoeuvre manoeuvres/navion_pullup --set time_guess=3 --set parameters.mass=1300

--set NAME=VALUE sets a field of the spec (time_guess, final_time, method.intervals,
objective.minimise, ...); the aircraft's model parameters are the spec's [parameters] table, so
a parameter is set as parameters.NAME (e.g. parameters.mass, kg).

Ctrl-C stops the solve (exit 130); the --plot/--out destinations are checked before solving."""


def register(sub):
    """Add the ``manoeuvre`` sub-command."""
    p = sub.add_parser("manoeuvre", aliases=["maneuver"],
                       help="solve an optimal-control manoeuvre (kind = 'manoeuvre' problem file)",
                       description="Solve a minimum-time / minimum-effort manoeuvre from a spec "
                                   "(kind = 'manoeuvre') by direct collocation or multiple "
                                   "shooting with Ipopt.", epilog=_EPILOG)
    p.add_argument("spec", help="built-in name (e.g. manoeuvres/navion_pullup, see 'aerotrim problems') "
                                "or path to a .toml file")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: status, final_time, objective, iterations, "
                        "solve_time, max_defect")
    p.add_argument("--plot", default=None, metavar="FILE", help="save the time histories to FILE (.png, .pdf, .svg)")
    p.add_argument("--out", default=None, metavar="FILE.npz", help="save the trajectories (.npz)")
    p.add_argument("--intervals", type=count, default=None, metavar="N",
                   help="override the spec's [method] intervals (1 to 100000)")
    add_force(p)
    add_set(p, "override a field of the spec (time_guess, method.intervals, ...) or a model "
               "parameter as parameters.NAME (the spec's [parameters] table); repeatable")
    p.set_defaults(func=cmd_manoeuvre)


def cmd_manoeuvre(args):
    """Run ``aerotrim manoeuvre`` (outputs checked before the solve, written atomically)."""
    from aerotrim.cli import emit_json
    from aerotrim.errors import InputError
    ov = Overrides(args.set, args.spec)
    kind = ov.kind
    if kind != "manoeuvre":
        raise InputError("problem kind", kind, "'manoeuvre' for 'aerotrim manoeuvre'")
    plot = out_file(args, "plot", "--plot", suffixes=(".png", ".pdf", ".svg", ".jpg"))
    out = out_file(args, "out", "--out", suffixes=(".npz",))
    if plot is not None and out is not None and plot.resolve() == out.resolve():
        raise InputError("--out", str(out), "a file different from --plot")
    if args.intervals is not None and "method.intervals" in ov.applied:
        raise InputError("--set method.intervals", ov.applied["method.intervals"],
                         "either --intervals or --set method.intervals, not both")
    ocp = _load(ov)
    method = ocp.method
    if args.intervals is not None:
        method.intervals = args.intervals
    sol = ocp.solve(method)
    if plot is not None:
        with atomic_path(plot) as tmp:
            sol.plot(tmp)
    if out is not None:
        with atomic_path(out) as tmp:
            sol.save(tmp)
    if args.json:
        emit_json(sol.to_dict())
    else:
        s = sol.stats
        print(f"{ocp.name}: {sol.status}, T = {sol.final_time:.4f} s, objective {sol.objective:.6g}, "
              f"{sol.iterations} iterations, solve {s['solve_time']:.2f} s (build {s['build_time']:.2f} s), "
              f"max defect {sol.max_defect:.2e} of the state scale")
    return 0


def _load(ov):
    """The manoeuvre of the spec with the ``--set`` fields; a bare model-parameter name is refused
    (a manoeuvre's parameters are its [parameters] table: ``--set parameters.NAME=VALUE``)."""
    ocp = ov.load()          # the [start] trim and the manoeuvre both use the [parameters] values
    ov.parameters(ocp.model, honoured=(),
                  reason="the same as --set parameters.NAME=VALUE: a manoeuvre's model parameters "
                         "are its spec's [parameters] table")
    return ocp


def analyse(args):
    """``aerotrim analyse <manoeuvre spec>``: solve, then write the plot and trajectories to --out."""
    ov = Overrides(getattr(args, "set", None), args.problem)
    name = ov.data["name"]
    files = (f"{name}.png", f"{name}.npz")
    out = check_directory(args.out or "aerotrim-out", "--out", files, getattr(args, "force", False))
    ocp = _load(ov)
    sol = ocp.solve()
    with atomic_path(out / files[0]) as tmp:
        sol.plot(tmp)
    with atomic_path(out / files[1]) as tmp:
        sol.save(tmp)
    print(sol)
    print(f"wrote {out / (ocp.name + '.png')} and {out / (ocp.name + '.npz')}")
    return 0
