"""``aerotrim flutter`` and ``aerotrim analyse`` for typical sections and clamped wings."""

from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np

from ..errors import InputError
from .common import (add_force, atomic_path, check_directory, finite_float, out_file, small_count,
                     speeds_triple)
from .overrides import Overrides, add_set

__all__ = ["register", "flutter_command", "analyse"]


_EPILOG = """examples:
  aerotrim flutter typical_section_hp                          p-k, Theodorsen, the problem's speeds
  aerotrim flutter goland_wing --speeds 100 200 51 --json
  aerotrim flutter goland_wing --method state-space --aero peters --inflow 4
  aerotrim flutter goland_wing --method state-space --rfa ms --lags 4
  aerotrim flutter goland_wing --plot goland_vg.png --force
  aerotrim flutter patil_hale_wing_nonlinear --nonlinear --root-angle 0.02 --gravity
  aerotrim flutter patil_hale_wing --set n_modes=4 --set GJ=2e4 --speeds 20 40 21
  aerotrim flutter patil_hale_wing_nonlinear --nonlinear --set elements=4 --set tip_force=5

--set NAME=VALUE: a problem-file field (goland_wing: n_modes, n_elements, EI, GJ, density, ...;
flexible wings: elements, flight.density, ...) or, with --nonlinear, a parameter of the
equilibrium (root_angle, density, tip_force, tip_follower_force, tip_moment; the speed is swept).

Flags that do nothing in the chosen mode are refused: --root-angle/--gravity need --nonlinear,
--inflow needs Peters aerodynamics, --lags needs --rfa, --aero is not used with --rfa."""

#: problem kinds ``aerotrim flutter`` handles (flexible wings with --nonlinear)
FLUTTER_KINDS = ("typical_section", "clamped_wing", "flexible_wing", "nastran_modal")


def register(subparsers):
    """Add the ``flutter`` sub-command."""
    p = subparsers.add_parser(
        "flutter", help="flutter and divergence speed of a section or wing (V-g / V-f data)",
        description="Flutter and divergence speeds of a typical section or a clamped wing "
                    "(or a flexible wing about its nonlinear equilibrium with --nonlinear).",
        epilog=_EPILOG)
    p.add_argument("problem", help="built-in problem name (see 'aerotrim problems') or path to a .toml file")
    p.add_argument("--aero", choices=["theodorsen", "peters", "quasi-steady", "jones", "steady"],
                   default=None,
                   help="unsteady aerodynamics: Theodorsen C(k), Peters finite-state inflow, "
                        "quasi-steady, R.T. Jones two-lag, steady (default: theodorsen; peters for "
                        "state-space)")
    p.add_argument("--method", choices=["pk", "k", "state-space"], default=None,
                   help="pk: p-k iteration with mode tracking (default); k: V-g method; "
                        "state-space: eigenvalues of the time-domain model")
    p.add_argument("--speeds", nargs=3, type=finite_float, metavar=("START", "STOP", "COUNT"),
                   help="airspeed sweep in m/s, COUNT points (default: the problem's 'speeds')")
    p.add_argument("--inflow", type=small_count, default=None, metavar="N",
                   help="Peters inflow states (default 6; only with Peters aerodynamics)")
    p.add_argument("--rfa", choices=["roger", "ms"], default=None,
                   help="with --method state-space: rational-function (Roger / minimum-state) model")
    p.add_argument("--lags", type=small_count, default=None, metavar="N",
                   help="with --rfa: RFA lag terms (default 4)")
    p.add_argument("--nonlinear", action="store_true",
                   help="geometrically nonlinear beam flutter about the static equilibrium "
                        "(flexible_wing problems)")
    p.add_argument("--root-angle", type=finite_float, default=None, metavar="A",
                   help="with --nonlinear: root angle of attack (rad, default 0)")
    p.add_argument("--gravity", action="store_true", help="with --nonlinear: include gravity")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--plot", default=None, metavar="FILE", help="save the V-g / V-f plot (.png, .pdf, .svg)")
    add_force(p)
    add_set(p)
    p.set_defaults(func=flutter_command)


def _speeds(args, system=None):
    if args.speeds is not None:
        return speeds_triple(args.speeds)
    speeds = getattr(system, "speeds", None)
    if speeds is None:
        raise InputError("--speeds", None,
                         f"START STOP COUNT in m/s ({args.problem} gives no 'speeds'), "
                         "e.g. --speeds 50 250 101")
    return speeds


def _check_flags(args, kind):
    """Refuse flags that would do nothing in the chosen mode, saying why."""
    if kind not in FLUTTER_KINDS:
        raise InputError("problem kind", kind,
                         f"one of {', '.join(FLUTTER_KINDS)} for 'aerotrim flutter' ({args.problem} is "
                         f"a {kind}; 'aerotrim analyse {args.problem}' runs its analysis)")
    if kind == "flexible_wing" and not args.nonlinear:
        raise InputError("--nonlinear", False,
                         f"--nonlinear for the flexible_wing problem {args.problem} (its flutter is "
                         "computed about the nonlinear static equilibrium)")
    if args.nonlinear:
        if kind != "flexible_wing":
            raise InputError("--nonlinear", True, f"a flexible_wing problem ({args.problem} is a {kind})")
        for flag, value in (("--method", args.method), ("--aero", args.aero), ("--rfa", args.rfa),
                            ("--inflow", args.inflow), ("--lags", args.lags)):
            if value is not None:
                raise InputError(flag, value, "to be left out with --nonlinear (the nonlinear beam "
                                 "uses its own strip aerodynamics with Peters inflow)")
        return
    if args.root_angle is not None or args.gravity:
        flag = "--root-angle" if args.root_angle is not None else "--gravity"
        raise InputError(flag, args.root_angle if args.root_angle is not None else True,
                         "--nonlinear (a linear flutter analysis has no static deflection)")
    method = args.method or "pk"
    if args.rfa is not None:
        if method != "state-space":
            raise InputError("--rfa", args.rfa, "to be used with --method state-space")
        for flag, value in (("--aero", args.aero), ("--inflow", args.inflow)):
            if value is not None:
                raise InputError(flag, value, "to be left out with --rfa (the aerodynamics are the "
                                 "rational-function fit of the strip-theory GAFs)")
    elif args.lags is not None:
        raise InputError("--lags", args.lags, "--rfa roger|ms (lags are rational-function terms)")
    aero = args.aero or ("peters" if method == "state-space" else "theodorsen")
    if args.inflow is not None and args.rfa is None and aero != "peters":
        raise InputError("--inflow", args.inflow,
                         f"--aero peters (inflow states do nothing with {aero} aerodynamics)")


def _optional(module, what):
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name and module.startswith(exc.name):
            raise InputError(what, module, "an aerotrim build that includes it (module not found)") from None
        raise


#: parameters of a flexible wing that the nonlinear flutter sweep takes (``--set NAME=VALUE``)
NONLINEAR_PARAMETERS = ("root_angle", "density", "tip_force", "tip_follower_force", "tip_moment")


def wing_parameters(ov, wing, honoured, flags, why):
    """``--set`` model parameters of a flexible wing the command honours; a flag given too is an
    error (``flags``: parameter -> (option, value or None))."""
    params = ov.parameters(wing, honoured=honoured, reason=why)
    for name, (flag, value) in flags.items():
        if name in params and value is not None:
            raise InputError(f"--set {name}", params[name], f"either {flag} or --set {name}, not both")
    return params


def _run(args):
    from ..aeroelastic import flutter
    ov = Overrides(getattr(args, "set", None), args.problem)
    kind = ov.kind
    _check_flags(args, kind)
    if args.nonlinear:
        from ..errors import SolveError
        from .static import name_equations
        mod = _optional("aerotrim.beam.aeroelastic", "--nonlinear")
        wing = mod.as_wing(ov.load())
        p = wing_parameters(ov, wing, NONLINEAR_PARAMETERS, {"root_angle": ("--root-angle", args.root_angle)},
                            "one of " + ", ".join(NONLINEAR_PARAMETERS) + " (the flutter sweep sets the "
                            "speed: --speeds; gravity: --gravity or --set flight.gravity=true)")
        root_angle = p.pop("root_angle", args.root_angle or 0.0)
        try:
            return mod.nonlinear_flutter(wing, root_angle=root_angle, gravity=args.gravity,
                                         speeds=_speeds(args, None) if args.speeds is not None else None,
                                         **p)
        except SolveError as exc:
            raise name_equations(exc, wing) from None
    system = ov.load()
    ov.no_parameters()
    speeds = _speeds(args, system)
    method = args.method or "pk"
    if hasattr(system, "run_flutter"):   # nastran_modal: tabulated QHH of its own
        return system.run_flutter(method, speeds, args.rfa, args.lags, aero=args.aero, inflow=args.inflow)
    if args.rfa is not None:
        mod = _optional("aerotrim.ase.flutter", "--rfa")
        return mod.rfa_flutter(system, rfa=args.rfa, lags=args.lags or 4, speeds=speeds)
    aero = args.aero or ("peters" if method == "state-space" else "theodorsen")
    return flutter(system, method=method, aero=aero, speeds=speeds,
                   n_inflow=6 if args.inflow is None else args.inflow)


def flutter_command(args):
    """Run ``aerotrim flutter``: print (or emit as JSON) the flutter result, optionally plot it.

    The ``--plot`` destination is checked before the sweep and written atomically.
    """
    from . import emit_json
    plot = out_file(args, "plot", "--plot", suffixes=(".png", ".pdf", ".svg", ".jpg"))
    res = _run(args)
    if plot is not None:
        with atomic_path(plot) as tmp:
            res.plot(tmp)
    if args.json:
        emit_json(res.to_dict())
    else:
        print(res)
        if plot is not None:
            print(f"V-g / V-f plot written to {plot}")
    return 0


def analyse(args):
    """``aerotrim analyse`` for ``typical_section`` and ``clamped_wing`` problems."""
    from ..aeroelastic import flutter
    ov = Overrides(getattr(args, "set", None), args.problem)
    stem = Path(str(ov.data["name"])).name
    out = check_directory(args.out or "aerotrim-out", "--out", (f"{stem}_vg.png",),
                          getattr(args, "force", False))
    system = ov.load()
    ov.no_parameters()
    if getattr(system, "speeds", None) is None:
        raise InputError(f"{system.name}.speeds", None, "[start, stop, count] in the problem file")
    modal = system.modal
    print(f"{system.name}: natural modes (in vacuo)")
    print("  mode             rad/s        Hz")
    for name, w in zip(modal.mode_names, modal.frequencies):
        print(f"  {name:<14s} {w:9.4f} {w / (2 * np.pi):9.4f}")
    speeds = getattr(system, "speeds", None)
    if speeds is None:
        raise InputError(f"{system.name}.speeds", None, "[start, stop, count] in the problem file")
    res = flutter(system, method="pk", aero="theodorsen", speeds=speeds)
    print(res)
    path = out / f"{stem}_vg.png"
    with atomic_path(path) as tmp:
        res.plot(tmp)
    print(f"V-g / V-f plot written to {path}")
    return 0
