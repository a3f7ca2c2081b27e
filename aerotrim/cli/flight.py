"""Flight-mechanics commands: ``trim``, ``linearize`` and ``analyse`` for rigid aircraft."""

from __future__ import annotations

from pathlib import Path

from .common import (add_force, atomic_path, check_directory, clean_noise, finite_float,
                     nonnegative_float, out_file, positive_float)

_CONDITION_EPILOG = """examples:
  aerotrim {cmd} navion                                   level flight at the problem's [trim] speed
  aerotrim {cmd} navion --speed 60 --altitude 1000        level flight, 60 m/s, 1000 m
  aerotrim {cmd} navion --speed 50 --climb-angle 0.05     steady climb (rad)
  aerotrim {cmd} navion --speed 60 --bank-angle 0.5       coordinated turn (rad)
  aerotrim {cmd} navion --speed 60 --load-factor 2 --pull-up
  aerotrim {cmd} navion --json{extra}"""


def _add_condition_flags(p):
    p.add_argument("problem", help="built-in aircraft name (e.g. navion) or path to a .toml file")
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


def register(sub):
    """Add the ``trim`` and ``linearize`` sub-commands."""
    p = sub.add_parser("trim", help="trim an aircraft at a flight condition",
                       description="Trim a rigid aircraft (exact-derivative Ipopt) at a flight "
                                   "condition and print states, controls and outputs.",
                       epilog=_CONDITION_EPILOG.format(cmd="trim", extra=""))
    _add_condition_flags(p)
    p.set_defaults(func=cmd_trim)
    p = sub.add_parser("linearize", aliases=["linearise"],
                       help="trim, then linearise exactly; state-space matrices and modes",
                       description="Trim, linearise exactly and print the mode table.",
                       epilog=_CONDITION_EPILOG.format(
                           cmd="linearize", extra="\n  aerotrim linearize navion --out navion.npz --force"))
    _add_condition_flags(p)
    p.add_argument("--out", default=None, metavar="FILE.npz",
                   help="write A, B, C, D and the signal names to this .npz")
    add_force(p)
    p.set_defaults(func=cmd_linearize)


def condition_from_args(args, model=None):
    """The trim condition described by the command-line flags."""
    import aerotrim as at
    from aerotrim.errors import InputError
    speed = args.speed
    if speed is None:
        speed = _default_speed(args.problem)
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
    from aerotrim.errors import InputError
    from aerotrim.problems import read_problem
    data = read_problem(problem)
    v = data.get("trim", {}).get("speed") if isinstance(data.get("trim"), dict) else None
    if v is None:
        raise InputError("--speed", None, "an airspeed in m/s (the problem file gives no [trim] speed)")
    if not v > 0:
        raise InputError(f"{Path(data['_path']).name}: [trim].speed", v, "a positive airspeed in m/s")
    return float(v)


def _model(args, attitude=None):
    from aerotrim.aircraft.rigid import from_problem
    from aerotrim.errors import InputError
    from aerotrim.problems import read_problem
    data = read_problem(args.problem)
    if data["kind"] != "rigid_aircraft":
        raise InputError("problem kind", data["kind"],
                         f"'rigid_aircraft' for {args.command} ('aerotrim analyse {args.problem}' "
                         "runs the analysis of any kind)")
    if attitude is None:
        attitude = "quaternion" if getattr(args, "quaternion", False) else "euler"
    return from_problem(data, attitude=attitude)


def cmd_trim(args):
    """Run ``aerotrim trim``."""
    import aerotrim as at
    from aerotrim.cli import emit_json
    model = _model(args)
    op = at.trim(model, condition_from_args(args))
    if args.json:
        emit_json(op.to_dict())
    else:
        print(clean_noise(str(op)))
    return 0


def cmd_linearize(args):
    """Run ``aerotrim linearize`` (the ``--out`` file is checked before trimming)."""
    import aerotrim as at
    from aerotrim.cli import emit_json
    out = out_file(args, "out", "--out", suffixes=(".npz", ".mat"))
    model = _model(args)
    op = at.trim(model, condition_from_args(args))
    lin = at.linearize(model, op)
    if out is not None:
        with atomic_path(out) as tmp:
            lin.save(tmp)
    if args.json:
        d = op.to_dict()
        d.update(lin.to_dict())
        emit_json(d)
    else:
        print(clean_noise(str(op)))
        print()
        print(lin.modes)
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
    model = _model(args, attitude="euler")
    cond = data.get("trim", {})
    speed = float(cond.get("speed", 0.0)) or _default_speed(args.problem)
    op = at.trim(model, at.LevelFlight(speed=speed, altitude=float(cond.get("altitude", 0.0))))
    lin = at.linearize(model, op)
    print(clean_noise(str(op)))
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
