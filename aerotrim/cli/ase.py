"""``aerotrim ase``: RMS gust response of a wing's aeroservoelastic model in continuous turbulence.

Strip-theory GAFs with the gust column (Sears) at reduced frequencies covering the wing's modes at
the chosen speed, the library's default minimum-state fit (``Q~(0) = Q(0)`` on every column: static
aeroelastic stiffness and static gust force exact), the ASE state space with a Dryden or von Karman
filter, and the stationary covariance (Lyapunov): RMS and Rice's zero up-crossing rate N0 per
output.
"""

from __future__ import annotations

from ..errors import InputError
from .common import count, positive_float
from .overrides import Overrides, add_set

__all__ = ["register", "ase_command", "OUTPUTS"]

#: output name -> (description, unit)
OUTPUTS = {
    "tip": ("tip deflection at the elastic axis (sign of the mode shapes' w)", "m"),
    "tip_twist": ("tip twist (nose up)", "rad"),
    "tip_accel": ("tip acceleration at the elastic axis (needs --rolloff)", "m/s^2"),
    "root_bending": ("root bending moment, mode displacement", "N m"),
    "root_shear": ("root shear force, mode displacement", "N"),
    "root_torsion": ("root torsion moment, mode displacement", "N m"),
}

_EPILOG = """examples:
  aerotrim ase goland_wing --speed 90 --outputs tip,root_bending
  aerotrim ase goland_wing --speed 90 --gust dryden --sigma 1 --scale 762 --outputs tip,root_bending --json
  aerotrim ase goland_wing --speed 120 --gust von_karman --rolloff 300 --outputs tip_accel
  aerotrim ase goland_wing --speed 90 --set n_modes=4 --set EI=1.2e7   problem-file fields

--set NAME=VALUE sets a problem-file field of the wing (n_modes, EI, GJ, density, ...; the wing
is rebuilt with it); the wing models have no other parameters.

RMS values are for the gust RMS --sigma (m/s); the filter is driven by unit white noise with a
one-sided PSD per rad/s. N0 is Rice's zero up-crossing rate (1/s). The speed must be below the
flutter speed (a stationary response exists only for a stable system).
outputs: """ + ", ".join(f"{k} ({u})" for k, (_, u) in OUTPUTS.items())


def register(subparsers):
    """Add the ``ase`` sub-command."""
    p = subparsers.add_parser(
        "ase", help="RMS gust response (RMS and N0 per output) of a wing's ASE model in turbulence",
        description="Stationary random response of a wing's aeroservoelastic state space (strip "
                    "theory, minimum-state fit) to Dryden or von Karman turbulence.",
        epilog=_EPILOG)
    p.add_argument("problem", help="a wing problem name (see 'aerotrim problems') or .toml path")
    p.add_argument("--speed", type=positive_float, required=True, metavar="V",
                   help="airspeed in m/s (below the flutter speed)")
    p.add_argument("--density", type=positive_float, default=None, metavar="RHO",
                   help="air density in kg/m^3 (default: the problem's)")
    p.add_argument("--gust", choices=["dryden", "von_karman"], default="dryden",
                   help="turbulence spectrum (default dryden)")
    p.add_argument("--sigma", type=positive_float, default=1.0, metavar="S",
                   help="RMS vertical gust velocity in m/s (default 1)")
    p.add_argument("--scale", type=positive_float, default=762.0, metavar="L",
                   help="turbulence scale length in m (default 762 = 2500 ft)")
    p.add_argument("--rolloff", type=positive_float, default=None, metavar="W",
                   help="extra first-order gust roll-off in rad/s (needed for accelerations)")
    p.add_argument("--outputs", default="tip,root_bending", metavar="A,B,...",
                   help="comma-separated outputs (default tip,root_bending): " + ", ".join(OUTPUTS))
    p.add_argument("--lags", type=count, default=4, metavar="N",
                   help="minimum-state lag states (default 4)")
    p.add_argument("--optimise-roots", "--optimize-roots", action="store_true",
                   help="optimise the lag roots of the fit (slower)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_set(p)
    p.set_defaults(func=ase_command)


def _outputs(text):
    names = [o.strip() for o in text.split(",") if o.strip()]
    if not names:
        raise InputError("--outputs", text, "at least one of " + ", ".join(OUTPUTS))
    for o in names:
        if o not in OUTPUTS:
            raise InputError("--outputs", o, "one of " + ", ".join(OUTPUTS))
    if len(set(names)) != len(names):
        raise InputError("--outputs", text, "each output once")
    return names


def build(wing, names, speed, gust, lags=4, optimise_roots=False):
    """``(ASEModel, fit)`` for outputs ``names`` of a beam-like wing at ``speed`` (m/s)."""
    from .. import ase, rfa
    from ..aero.strip import gaf as strip_gaf
    from ..ase.flutter import default_k
    modal = wing.modal
    gaf = strip_gaf(wing, default_k(modal, wing.semichord, speed), gust=True)
    fit = rfa.minimum_state(gaf, lags=lags, optimise_roots=optimise_roots)
    span = float(wing.semi_span)
    sensors, loads = [], []
    for n in names:
        if n == "tip":
            sensors.append(ase.Sensor.at(n, modal, span))
        elif n == "tip_accel":
            sensors.append(ase.Sensor.at(n, modal, span, kind="acceleration"))
        elif n == "tip_twist":
            sensors.append(ase.Sensor(n, _twist_row(modal, span), unit="rad"))
        else:
            loads.append(ase.SectionLoad.beam(n, wing, 0.0, n.split("_")[1]))
    return ase.ASEModel(wing, fit, gust=gust, sensors=sensors, loads=loads), fit


def _twist_row(modal, y):
    import numpy as np
    nodes = np.asarray(modal.nodes, float)
    return np.array([np.interp(y, nodes, c) for c in np.asarray(modal.shapes["theta"]).T])


def ase_command(args):
    """Run ``aerotrim ase``."""
    from ..ase.gust import GustFilter
    from ..lti.random import rms
    from . import emit_json
    names = _outputs(args.outputs)
    ov = Overrides(args.set, args.problem)
    wing = ov.load()
    ov.no_parameters()
    modal = getattr(wing, "modal", None)
    needed = ("semi_span", "semichord", "mass_per_length", "cg_offset", "inertia_per_length")
    if (modal is None or getattr(modal, "nodes", None) is None or "w" not in getattr(modal, "shapes", {})
            or not all(hasattr(wing, a) for a in needed)):
        raise InputError("PROBLEM", args.problem, "a beam-like wing problem with mode shapes (e.g. goland_wing)")
    density = args.density if args.density is not None else getattr(wing, "density", None)
    if density is None:
        raise InputError("--density", None, "an air density in kg/m^3 (the problem has none)")
    if "tip_accel" in names and args.rolloff is None:
        raise InputError("--outputs", "tip_accel", "--rolloff W with an acceleration output (without "
                                                   "it the gust rate is white noise: infinite variance)")
    gust = GustFilter(args.gust, args.scale, args.sigma, args.rolloff)
    model, fit = build(wing, names, args.speed, gust, args.lags, args.optimise_roots)
    try:
        res = rms(model, outputs=names, speed=args.speed, density=density)
    except InputError as exc:
        if exc.field == "system stability":
            raise InputError("--speed", args.speed, "a speed below the flutter speed (the aeroelastic "
                                                    f"system is unstable there: {exc.value})") from None
        raise
    d = {"problem": args.problem, "speed": args.speed, "density": density,
         "gust": {"kind": args.gust, "sigma": args.sigma, "scale": args.scale,
                  "rolloff": args.rolloff, "noise_psd": GustFilter.NOISE_PSD},
         "fit": {"lags": fit.n_states, "relative_error": fit.relative_error,
                 "static_errors": fit.to_dict().get("static_errors")},
         **res.to_dict()}
    if args.json:
        emit_json(d)
        return 0
    print(f"{args.problem} at {args.speed:g} m/s (rho {density:g} kg/m^3), {args.gust} turbulence "
          f"sigma {args.sigma:g} m/s, L {args.scale:g} m; {model.n_states} states "
          f"({fit.n_states} lag states, Q~(0) = Q(0) kept)")
    print(res)
    return 0
