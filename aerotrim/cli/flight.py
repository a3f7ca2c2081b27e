"""Flight-mechanics commands: ``trim``, ``linearize`` and ``analyse`` for rigid aircraft (and
``trim``/``linearize`` of flexible aircraft, whose ``analyse`` is in :mod:`.flexible_aircraft`)."""

from __future__ import annotations

from pathlib import Path

from .common import (add_force, atomic_path, check_directory, clean_noise, finite_float,
                     nonnegative_float, out_file, positive_float)
from .overrides import Overrides, add_set

#: problem kinds that ``trim`` and ``linearize`` take
AIRCRAFT_KINDS = ("rigid_aircraft", "flexible_aircraft")

_CONDITION_EPILOG = """examples:
  aerotrim {cmd} navion                                   level flight at the problem's [trim] speed
  aerotrim {cmd} navion --speed 60 --altitude 1000        level flight, 60 m/s, 1000 m
  aerotrim {cmd} navion --speed 50 --climb-angle 0.05     steady climb (rad)
  aerotrim {cmd} navion --speed 60 --bank-angle 0.5       coordinated turn (rad)
  aerotrim {cmd} navion --speed 60 --load-factor 2 --pull-up
  aerotrim {cmd} navion --set mass=1300 --set Cm_alpha=-0.5   model parameters (kg, 1/rad)
  aerotrim {cmd} navion --json{extra}
  aerotrim {cmd} helios --speed 12.192 --altitude 0 --set payload=150 --json
  aerotrim {cmd} helios --set elements=2 --set stiffness_scale=0.5   a problem field, a parameter

--set NAME=VALUE: NAME is a problem-file field (top-level key such as elements or attitude, or
TABLE.KEY such as trim.speed or mass.Iyy; the problem is rebuilt with it) or a model parameter
(payload in kg, stiffness_scale, g, mass, CL_alpha, ...: passed to the trim). A name that is
both (helios' payload) gives the same trim either way.{flexible}"""

_FLEXIBLE_NOTE = """

Flexible aircraft (kind flexible_aircraft, e.g. helios): --json adds tip_displacement (m, the
output tip_deflection: upward displacement of the tip node of tip_member from the undeformed
shape, body axes), tip_position [x, y, z] (m, body axes x forward, y right, z down),
root_bending (N m), total_mass (kg), the trimmed flap (rad), throttle (-), alpha_deg and the
model parameters used. The first trim of a model builds its equations (about 20 s at the
problem's 4 elements per panel; --set elements=2 halves that)."""



def _add_condition_flags(p):
    p.add_argument("problem", help="built-in aircraft name (navion, helios) or path to a .toml file")
    p.add_argument("--speed", type=positive_float, default=None, metavar="V",
                   help="true airspeed, m/s (default: the problem's [trim] speed)")
    p.add_argument("--altitude", type=nonnegative_float, default=0.0, metavar="H",
                   help="altitude, m (default 0; ISA 0-20000 m)")
    p.add_argument("--climb-angle", type=finite_float, default=0.0, metavar="G",
                   help="flight-path angle, rad (positive climbing; default 0)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--bank-angle", type=finite_float, default=None, metavar="PHI",
                   help="coordinated-turn bank angle, rad (positive right wing down)")
    g.add_argument("--load-factor", type=finite_float, default=None, metavar="N",
                   help="coordinated-turn load factor (>= 1), or the pull-up's with --pull-up")
    p.add_argument("--pull-up", action="store_true",
                   help="with --load-factor: symmetric pull-up instead of a turn")
    p.add_argument("--quaternion", action="store_true",
                   help="quaternion attitude states instead of Euler angles")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_set(p)


def register(sub):
    """Add the ``trim`` and ``linearize`` sub-commands."""
    p = sub.add_parser("trim", help="trim an aircraft at a flight condition",
                       description="Trim a rigid or flexible aircraft (exact derivatives) at a "
                                   "flight condition and print states, controls and outputs.",
                       epilog=_CONDITION_EPILOG.format(cmd="trim", extra="", flexible=_FLEXIBLE_NOTE))
    _add_condition_flags(p)
    p.set_defaults(func=cmd_trim)
    p = sub.add_parser("linearize", aliases=["linearise"],
                       help="trim, then linearise exactly; state-space matrices and modes",
                       description="Trim, linearise exactly and print the mode table.",
                       epilog=_CONDITION_EPILOG.format(
                           cmd="linearize", extra="\n  aerotrim linearize navion --out navion.npz --force",
                           flexible="\n\nFlexible aircraft: the modes are named rigid-body (phugoid, "
                                    "dutch roll, ...) or elastic by their\ndominant strain (wing "
                                    "bending 1, ...); --json adds the trim keys of 'aerotrim trim'."))
    _add_condition_flags(p)
    p.add_argument("--out", default=None, metavar="FILE.npz",
                   help="write A, B, C, D and the signal names to this .npz")
    add_force(p)
    p.set_defaults(func=cmd_linearize)


def condition_from_args(args, model=None, data=None):
    """The trim condition described by the command-line flags (``data``: the problem dict with
    the ``--set`` fields applied, for the default [trim] speed)."""
    import aerotrim as at
    from aerotrim.errors import InputError
    speed = args.speed
    if speed is None:
        speed = _default_speed(args.problem if data is None else data)
    if args.pull_up:
        if args.load_factor is None:
            raise InputError("--pull-up", True, "together with --load-factor N")
        if args.climb_angle != 0.0:
            raise InputError("--climb-angle", args.climb_angle,
                             "to be left out with --pull-up (a pull-up is instantaneously level)")
        return at.PullUp(speed=speed, altitude=args.altitude, load_factor=args.load_factor)
    if args.bank_angle is not None or args.load_factor is not None:
        return at.Turn(speed=speed, altitude=args.altitude, climb_angle=args.climb_angle,
                       bank_angle=args.bank_angle, load_factor=args.load_factor)
    if args.climb_angle == 0.0:
        return at.LevelFlight(speed=speed, altitude=args.altitude)
    return at.Climb(speed=speed, altitude=args.altitude, climb_angle=args.climb_angle)


def _default_speed(problem):
    """The [trim] speed (m/s) of a problem (name, path or parsed dict)."""
    from aerotrim.errors import InputError
    from aerotrim.problems import read_problem
    data = problem if isinstance(problem, dict) else read_problem(problem)
    v = data.get("trim", {}).get("speed") if isinstance(data.get("trim"), dict) else None
    if v is None:
        raise InputError("--speed", None, "an airspeed in m/s (the problem file gives no [trim] speed)")
    if not v > 0:
        raise InputError(f"{Path(data['_path']).name}: [trim].speed", v, "a positive airspeed in m/s")
    return float(v)


def aircraft_setup(args, attitude=None, command=None):
    """``(model, overrides, parameters)`` of an aircraft problem with the ``--set`` overrides:
    the model built with the field overrides, and the model-parameter values for the solve."""
    from aerotrim.errors import InputError
    ov = Overrides(getattr(args, "set", None), args.problem)
    command = command or args.command
    if ov.kind not in AIRCRAFT_KINDS:
        raise InputError("problem kind", ov.kind,
                         f"one of {', '.join(AIRCRAFT_KINDS)} for {command} ('aerotrim analyse "
                         f"{args.problem}' runs the analysis of any kind)")
    if attitude is None and getattr(args, "quaternion", False):
        attitude = "quaternion"
    if ov.kind == "rigid_aircraft":
        from aerotrim.aircraft.rigid import from_problem
        if ov.fields:
            ov.load()  # the strict check of the overridden problem (the model is built below)
        model = from_problem(ov.data, attitude=attitude or "euler")
    else:
        if attitude is not None and "attitude" not in ov.fields:
            ov.fields["attitude"] = attitude
        model = ov.load(keep=True)  # the slow build and compiled trim kept for the next command
    return model, ov, ov.parameters(model)


def _model(args, attitude=None):
    return aircraft_setup(args, attitude)[0]


def _is_flexible(model):
    return hasattr(model, "strain_names")


def trim_record(model, op, parameters, ov):
    """The ``aerotrim trim --json`` object: the trim record, alpha in deg too, the overrides, and
    for a flexible aircraft the tip displacement, the trimmed flap and throttle."""
    import math
    d = op.to_dict()
    if "alpha" in d:
        d["alpha_deg"] = math.degrees(d["alpha"])
    if ov.applied:
        d["overrides"] = dict(ov.applied)
    if _is_flexible(model):
        from .flexible_aircraft import flexible_record
        d.update(flexible_record(model, op))
    return d


def _rigid_text(op, ov):
    """The rigid trim table, with the ``--set`` overrides under its first line."""
    lines = clean_noise(str(op)).split("\n")
    if ov.applied:
        lines.insert(1, "  --set " + ", ".join(f"{k}={v}" for k, v in ov.applied.items()))
    return "\n".join(lines)


def cmd_trim(args):
    """Run ``aerotrim trim``."""
    import aerotrim as at
    from aerotrim.cli import emit_json
    model, ov, params = aircraft_setup(args)
    op = at.trim(model, condition_from_args(args, data=ov.data), parameters=params)
    if args.json:
        emit_json(trim_record(model, op, params, ov))
    elif _is_flexible(model):
        from .flexible_aircraft import trim_table
        print(trim_table(model, op, ov))
    else:
        print(_rigid_text(op, ov))
    return 0


def cmd_linearize(args):
    """Run ``aerotrim linearize`` (the ``--out`` file is checked before trimming)."""
    import aerotrim as at
    from aerotrim.cli import emit_json
    out = out_file(args, "out", "--out", suffixes=(".npz", ".mat"))
    model, ov, params = aircraft_setup(args)
    op = at.trim(model, condition_from_args(args, data=ov.data), parameters=params)
    lin = at.linearize(model, op)
    modes = lin.modes
    if _is_flexible(model):
        from aerotrim.aircraft.flexible import aircraft_modes
        modes = aircraft_modes(model, lin)
    if out is not None:
        with atomic_path(out) as tmp:
            lin.save(tmp)
    if args.json:
        d = trim_record(model, op, params, ov)
        d.update(lin.to_dict())
        d["modes"] = modes.to_list()
        emit_json(d)
    else:
        if _is_flexible(model):
            from .flexible_aircraft import mode_table, trim_table
            print(trim_table(model, op, ov))
            print()
            print(mode_table(modes))
        else:
            print(_rigid_text(op, ov))
            print()
            print(modes)
        if out is not None:
            print(f"\nwrote {out}")
    return 0


def pole_plot(modes, path, title):
    """Save a pole plot of ``modes`` to ``path``: all poles, and a second panel for the slow ones.

    Each non-neutral mode is one legend entry (marker and colour) and labelled next to its pole;
    neutral modes (lambda = 0) are drawn as one grey marker at the origin and left out of the
    labels. Modes slower than a tenth of the fastest are repeated, enlarged, in the right panel,
    so the labels near the origin do not overlap.
    """
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    is_neutral = [getattr(m, "neutral", abs(m.eigenvalue) < 1e-10) for m in modes]
    live = [m for m, n in zip(modes, is_neutral) if not n]
    neutral = [m for m, n in zip(modes, is_neutral) if n]
    fast = max((abs(m.eigenvalue) for m in live), default=1.0)
    slow = [m for m in live if abs(m.eigenvalue) < 0.1 * fast]
    slow_ids = {id(m) for m in slow}
    panels = 2 if slow and len(slow) < len(live) else 1
    fig, axes = plt.subplots(1, panels, figsize=(6 * panels, 5), squeeze=False)
    markers = "osD^v<>ph*"
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    style = {id(m): (markers[i % len(markers)], colours[i % len(colours)]) for i, m in enumerate(live)}
    for j, ax in enumerate(axes[0]):
        shown = live if j == 0 else slow
        for m in shown:
            ev = m.eigenvalue
            mk, col = style[id(m)]
            ax.plot([ev.real, ev.real], [ev.imag, -ev.imag] if abs(ev.imag) > 0 else [0.0, 0.0],
                    mk, color=col, ms=7, ls="none", label=m.name if j == 0 else None)
            if j == 1 or id(m) not in slow_ids or panels == 1:
                ax.annotate(m.name, (ev.real, abs(ev.imag)), textcoords="offset points",
                            xytext=(5, 5), fontsize=8)
        if neutral:
            ax.plot([0.0], [0.0], "+", color="0.5", ms=9,
                    label=f"neutral ({len(neutral)})" if j == 0 else None)
        ax.axvline(0, color="k", lw=0.6)
        ax.axhline(0, color="k", lw=0.3)
        ax.set_xlabel("real part (1/s)")
        ax.set_ylabel("imaginary part (rad/s)")
        ax.grid(True, alpha=0.3)
        if j == 1:
            r = max(abs(m.eigenvalue) for m in slow) * 1.3
            ax.set_xlim(-r, max(r * 0.2, 0.05 * r))
            ax.set_ylim(-r, r)
            ax.set_title("slow modes (enlarged)")
        else:
            ax.set_title(title)
    axes[0][0].legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def analyse(args):
    """``aerotrim analyse AIRCRAFT``: trim at the problem's [trim] condition, linearise, print the
    mode table and eigenvector tables, save a pole plot and the state-space model."""
    import aerotrim as at
    from aerotrim.problems import read_problem

    data = read_problem(args.problem)
    name = data["name"]
    files = (f"{name}_poles.png", f"{name}_linear.npz")
    out = check_directory(args.out or "aerotrim-out", "--out", files, getattr(args, "force", False))
    model, ov, params = aircraft_setup(args, attitude="euler")
    cond = ov.data.get("trim", {})
    speed = float(cond.get("speed", 0.0)) or _default_speed(ov.data)
    op = at.trim(model, at.LevelFlight(speed=speed, altitude=float(cond.get("altitude", 0.0))),
                 parameters=params)
    lin = at.linearize(model, op)
    print(_rigid_text(op, ov))
    print()
    print(lin.modes)
    print()
    first = True
    for m in lin.modes:
        if not m.neutral:
            print(m.table(threshold=0.01, legend=first))
            first = False
    with atomic_path(out / files[0]) as tmp:
        pole_plot(lin.modes, tmp, f"{model.name}: poles at {speed:g} m/s")
    with atomic_path(out / files[1]) as tmp:
        lin.save(tmp)
    print(f"\nwrote {out / files[0]} and {out / files[1]}")
    return 0
