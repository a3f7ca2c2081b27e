"""``aerotrim static`` (nonlinear static aeroelastic equilibrium) and ``aerotrim analyse`` for
``flexible_wing`` problems."""

from __future__ import annotations

import re

import numpy as np

from ..errors import SolveError
from .common import atomic_path, check_directory, finite_float, positive_float
from .overrides import Overrides, add_set

__all__ = ["register", "static_command", "analyse", "name_equations"]


def register(subparsers):
    """Add the ``static`` sub-command."""
    p = subparsers.add_parser(
        "static", help="nonlinear static aeroelastic equilibrium of a flexible wing",
        description="Nonlinear static aeroelastic equilibrium of a flexible_wing problem: tip "
                    "displacement and twist, root loads.",
        epilog="examples:\n  aerotrim static patil_hale_wing_nonlinear --speed 25 --root-angle 0.02\n"
               "  aerotrim static patil_hale_wing_nonlinear --speed 25 --root-angle 0 --gravity --json\n"
               "  aerotrim static patil_hale_wing_nonlinear --set elements=4 --set tip_force=10\n\n"
               "--set NAME=VALUE: a problem-file field (elements, inflow_states, flight.speed, "
               "flight.density, ...)\nor a parameter of the equilibrium: " + ", ".join(
                   ("speed", "root_angle", "density", "tip_force", "tip_follower_force",
                    "tip_moment")) + "\n(SI units; speed and root_angle also as --speed, --root-angle; "
               "not both).")
    p.add_argument("problem", help="built-in problem name or path to a .toml file (kind flexible_wing)")
    p.add_argument("--speed", type=positive_float, default=None, metavar="V",
                   help="airspeed in m/s (default: the problem's [flight] speed)")
    p.add_argument("--root-angle", type=finite_float, default=None, metavar="A",
                   help="root angle of attack in rad, nose up (default: the problem's)")
    p.add_argument("--gravity", action="store_true", help="include the weight (9.80665 m/s^2)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: tip_displacement [x, y, z] (m, body axes x forward, "
                        "y right, z down), tip_twist (rad, nose up), root_loads")
    add_set(p)
    p.set_defaults(func=static_command)


#: parameters of a flexible wing that the static solve takes (``--set NAME=VALUE``)
STATIC_PARAMETERS = ("speed", "root_angle", "density", "tip_force", "tip_follower_force", "tip_moment")


def _wing(problem, pairs=()):
    """``(wing, overrides)``: the flexible wing of ``problem`` built with the ``--set`` fields."""
    from ..beam.aeroelastic import as_wing
    from ..errors import InputError
    ov = Overrides(pairs, problem)
    if ov.kind != "flexible_wing":
        raise InputError("problem kind", ov.kind, f"'flexible_wing' for a nonlinear static solve "
                         f"('aerotrim analyse {problem}' runs the analysis of a {ov.kind})")
    return as_wing(ov.load()), ov


def _equilibrium_inputs(args, wing, ov):
    """Speed, root angle, gravity, density and tip loads of the static solve: flags, ``--set``
    parameters, else the problem's values."""
    from .aeroelastic import wing_parameters
    p = wing_parameters(ov, wing, STATIC_PARAMETERS,
                        {"speed": ("--speed", getattr(args, "speed", None)),
                         "root_angle": ("--root-angle", getattr(args, "root_angle", None))},
                        "one of " + ", ".join(STATIC_PARAMETERS) + " (gravity: --gravity or --set "
                        "flight.gravity=true)")
    v = dict(zip(wing.parameter_names, wing.parameter_values))
    speed = p.pop("speed", v["speed"] if getattr(args, "speed", None) is None else args.speed)
    angle = p.pop("root_angle", v["root_angle"] if getattr(args, "root_angle", None) is None
                  else args.root_angle)
    gravity = True if getattr(args, "gravity", False) else v["gravity"] > 0
    return speed, angle, gravity, p


def _solve(wing, speed, angle, gravity, extra):
    """The static equilibrium: :func:`aerotrim.beam.aeroelastic.static_aeroelastic` (4 load steps),
    or the wing's own ``equilibrium`` with the same steps when tip loads are set (the function
    takes none)."""
    from ..beam import aeroelastic as ba
    tips = {k: v for k, v in extra.items() if k.startswith("tip_")}
    density = extra.get("density")
    if tips:
        return wing.equilibrium(speed=speed, root_angle=angle, gravity=gravity, density=density,
                                steps=4, **tips)
    return ba.static_aeroelastic(wing, speed=speed, root_angle=angle, gravity=gravity, density=density)


def name_equations(exc, wing, speed=None):
    """A :class:`SolveError` whose "equation k" lines name the strain equation by its signal.

    Equation ``k`` of the static residual is the equilibrium of strain ``k``
    (``wing_e3_twist``: twist of element 3 of member ``wing``). ``speed`` adds which parameter
    makes the equilibrium unreachable.
    """
    names = list(getattr(wing, "state_names", []))

    def label(m):
        k = int(m.group(1))
        return f"the equilibrium of strain {names[k]}" if 0 <= k < len(names) else m.group(0)

    lines = [d if any(n in d for n in names) else re.sub(r"equation (-?\d+)", label, d)
             for d in exc.diagnostics]
    if speed is not None:
        lines.append(f"speed = {speed:g} m/s: the loads at this speed may have no equilibrium "
                     "(past divergence or beyond the beam's range); try a lower --speed or --root-angle")
    return SolveError(exc.what, exc.status, lines)


def static_command(args):
    """Run ``aerotrim static``: solve and print (or emit as JSON) the equilibrium."""
    from . import emit_json
    wing, ov = _wing(args.problem, args.set)
    speed, angle, gravity, extra = _equilibrium_inputs(args, wing, ov)
    try:
        eq = _solve(wing, speed, angle, gravity, extra)
    except SolveError as exc:
        raise name_equations(exc, wing, speed) from None
    if args.json:
        d = eq.summary()
        d["iterations"] = eq.iterations
        emit_json(d)
        return 0
    print(eq)
    rl = eq.root_loads
    print("  root force  (N, body):   " + "  ".join(f"{v:11.4f}" for v in rl["force"]))
    print("  root moment (N m, body): " + "  ".join(f"{v:11.4f}" for v in rl["moment"]))
    print(f"  root element: axial {rl['axial']:.4g} N, torsion {rl['torsion']:.4g} N m, "
          f"flap {rl['flap_moment']:.4g} N m, chord {rl['chord_moment']:.4g} N m")
    print(f"  Newton iterations {eq.iterations} in {eq.steps} load step(s)")
    return 0


def plot_deformed(eq, path):
    """Side and front views of the deformed reference lines (m, body axes); saved to ``path``."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    st = eq.wing.structure
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for m in st.members:
        xyz = st.node_positions(eq.h, m.name)
        ax1.plot(xyz[:, 1], -xyz[:, 2], "o-", ms=3, label=m.name)
        ax2.plot(xyz[:, 1], xyz[:, 0], "o-", ms=3, label=m.name)
    ax1.set_xlabel("y (m)")
    ax1.set_ylabel("height -z (m)")
    ax1.set_aspect("equal")
    ax2.set_xlabel("y (m)")
    ax2.set_ylabel("x (m)")
    ax1.set_title(f"V = {eq.speed:.3g} m/s, root angle {eq.p[2]:.3g} rad")
    ax1.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def analyse(args):
    """``aerotrim analyse`` for ``flexible_wing``: modes, static equilibrium, nonlinear flutter."""
    from ..beam.aeroelastic import nonlinear_flutter
    wing, ov = _wing(args.problem, getattr(args, "set", None))
    name = ov.data["name"]
    files = (f"{name}_deformed.png", f"{name}_vg.png")
    out = check_directory(args.out or "aerotrim-out", "--out", files, getattr(args, "force", False))
    V, angle, g, extra = _equilibrium_inputs(args, wing, ov)
    modes = wing.modes(n=6)
    print(f"{wing.name}: natural modes of the undeformed wing (in vacuo)")
    print("  mode             rad/s        Hz")
    for mode, w in zip(modes.names, modes.frequencies):
        print(f"  {mode:<14s} {w:9.4f} {w / (2 * np.pi):9.4f}")
    try:
        eq = _solve(wing, V, angle, g, extra)
    except SolveError as exc:
        raise name_equations(exc, wing, V) from None
    print(eq)
    shape = out / files[0]
    with atomic_path(shape) as tmp:
        plot_deformed(eq, tmp)
    print(f"deformed shape written to {shape}")
    res = nonlinear_flutter(wing, root_angle=angle, gravity=g, **extra)
    print(res)
    path = out / files[1]
    with atomic_path(path) as tmp:
        res.plot(tmp)
    print(f"V-g / V-f plot written to {path}")
    return 0
