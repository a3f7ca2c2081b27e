"""``aerotrim rfa``: rational function approximation of tabulated GAFs (Roger or minimum-state)."""

from __future__ import annotations

import math
from pathlib import Path

from ..errors import InputError
from .common import add_force, atomic_path, nonnegative_float, out_file, positive_float, small_count
from .overrides import Overrides, add_set, refuse_set

__all__ = ["register", "rfa_command"]


_EPILOG = """examples:
  aerotrim rfa goland_wing                                   minimum-state, 4 lags, strip-theory GAFs
  aerotrim rfa goland_wing --method roger --roots 0.2,0.6,1.2
  aerotrim rfa goland_wing --weighting physical --speed 120 --density 1.225 --optimise-roots
  aerotrim rfa gaf.npz --lags 4 --constraints 1 --out fit.npz --plot fit.png --force
  aerotrim rfa gaf.npz --semichord 0.9144 --json             a GAF file holding only k and Q
  aerotrim rfa goland_wing --set n_modes=4 --set density=1.0  problem-file fields of the wing

Flags that do nothing are refused: --lags with --roots, --speed/--density without
--weighting physical, --constraint-k without --constraints 2 or 3, --semichord for a problem, --set for a GAF file
(it has no problem fields: --set NAME=VALUE sets a problem-file field of a problem SOURCE)."""


def register(subparsers):
    """Add the ``rfa`` sub-command."""
    p = subparsers.add_parser(
        "rfa", help="fit tabulated GAFs with Roger or minimum-state rational functions",
        description="Rational function approximation Q~(p) = A0 + A1 p + A2 p^2 + D (pI - R)^-1 E p "
                    "of tabulated GAFs (Roger per-term lags or Karpel's minimum-state).",
        epilog=_EPILOG)
    p.add_argument("source", help="a problem name (strip-theory GAFs of that wing, see 'aerotrim "
                                  "problems') or a GAF .npz file with arrays k and Q")
    p.add_argument("--method", choices=["roger", "ms"], default="ms",
                   help="roger: one lag state per root and column; ms: minimum-state (Karpel), "
                        "states = lags (default ms)")
    p.add_argument("--lags", type=small_count, default=None, metavar="N",
                   help="number of lag roots (default 4; not with --roots)")
    p.add_argument("--roots", default=None, metavar="R1,R2,...",
                   help="lag roots in reduced-frequency units (comma separated; sign made negative)")
    p.add_argument("--constraints", type=int, choices=[0, 1, 2, 3], default=None,
                   help="exact constraints: 1 Q~(0)=Q(0), 2 + Im at k_f, 3 + Re at k_f (default: "
                        "Q~(0)=Q(0) on control and gust columns, none otherwise)")
    p.add_argument("--constraint-k", type=nonnegative_float, default=None, metavar="K",
                   help="k_f of constraints 2 and 3 (a tabulated k)")
    p.add_argument("--weighting", choices=["none", "normalised", "physical"], default="none",
                   help="least-squares weights: none; normalised (each term by its largest "
                        "|Q|); physical (by the term's effect on the flutter determinant at "
                        "--speed/--density; needs a problem SOURCE). Default none")
    p.add_argument("--speed", type=positive_float, default=None, metavar="V",
                   help="physical weighting: design airspeed in m/s (default: the problem's lowest speed)")
    p.add_argument("--density", type=positive_float, default=None, metavar="RHO",
                   help="physical weighting: air density in kg/m^3 (default: the problem's)")
    p.add_argument("--semichord", type=positive_float, default=None, metavar="B",
                   help="GAF file: reference semichord in m (default: the stored one, if any; "
                        "only needed to use the fit in physical time)")
    p.add_argument("--optimise-roots", "--optimize-roots", action="store_true",
                   help="minimum-state: optimise the lag roots (exact CasADi gradients)")
    p.add_argument("--json", action="store_true", help="print the fit summary as one JSON object")
    p.add_argument("--out", default=None, metavar="FIT.npz", help="write A0, A1, A2, D, E, R")
    p.add_argument("--plot", default=None, metavar="FILE", help="plot the worst-fitted term")
    add_force(p)
    add_set(p, "with a problem SOURCE: override a problem-file field of the wing (n_modes, EI, "
               "density, ...; the wing is rebuilt with it); repeatable")
    p.set_defaults(func=rfa_command)


def _roots(text):
    try:
        roots = [float(r) for r in text.split(",") if r.strip()]
    except ValueError:
        raise InputError("--roots", text, "comma-separated numbers, e.g. 0.1,0.4,1.2") from None
    if not roots:
        raise InputError("--roots", text, "at least one lag root")
    if not all(math.isfinite(r) and r != 0 for r in roots) or len(roots) > 100:
        raise InputError("--roots", text, "1 to 100 finite, non-zero lag roots")
    return roots


def _source(args):
    """``(gaf, wing or None)`` for a GAF file or a problem name."""
    from ..aero.gaf import GAF
    path = Path(args.source)
    if path.suffix == ".npz":
        if not path.is_file():
            raise InputError("SOURCE", args.source, "an existing GAF .npz file or a problem name")
        refuse_set(args, "a GAF file has no problem fields or model parameters (--set needs a "
                         "problem SOURCE)")
        return GAF.load(path, semichord=args.semichord), None
    if args.semichord is not None:
        raise InputError("--semichord", args.semichord,
                         "to be left out for a problem SOURCE (the problem defines its semichord)")
    from ..aero.strip import gaf as strip_gaf
    from ..ase.flutter import default_k
    ov = Overrides(args.set, args.source)
    wing = ov.load()
    ov.no_parameters()
    if hasattr(wing, "rfa_command"):     # nastran_modal: fits its own tabulated QHH
        return None, wing
    if not hasattr(wing, "modal"):
        raise InputError("SOURCE", args.source, "a wing or section problem (with modes and strips)")
    vmin = (wing.speeds[0] if getattr(wing, "speeds", None) else 50.0)
    k = default_k(wing.modal, wing.semichord, vmin)
    has_controls = bool(getattr(wing, "control_names", None))
    return strip_gaf(wing, k, control=has_controls, gust=True), wing


def rfa_command(args):
    """Run ``aerotrim rfa``."""
    from .. import rfa
    from . import emit_json
    if args.roots is not None and args.lags is not None:
        raise InputError("--lags", args.lags, "to be left out with --roots (the roots give the lags)")
    if args.weighting != "physical":
        for flag, value in (("--speed", args.speed), ("--density", args.density)):
            if value is not None:
                raise InputError(flag, value, "--weighting physical (it only sets the physical weights)")
    if args.constraint_k is not None and (args.constraints or 0) < 2:
        raise InputError("--constraint-k", args.constraint_k,
                         "--constraints 2 or 3 (k_f is where constraints 2 and 3 hold)")
    if args.method == "roger" and args.optimise_roots:
        raise InputError("--optimise-roots", True, "--method ms (Roger keeps the given roots)")
    roots = _roots(args.roots) if args.roots else None
    out = out_file(args, "out", "--out", suffixes=(".npz",))
    plot = out_file(args, "plot", "--plot", suffixes=(".png", ".pdf", ".svg", ".jpg"))
    if out is not None and plot is not None and out.resolve() == plot.resolve():
        raise InputError("--plot", str(plot), "a file different from --out")
    gaf, wing = _source(args)
    if gaf is None:
        return wing.rfa_command(args, roots, out, plot)
    opts = dict(lags=args.lags or 4, roots=roots, constraints=args.constraints,
                constraint_k=args.constraint_k, weighting=args.weighting)
    if args.weighting == "physical":
        if wing is None:
            raise InputError("--weighting physical", args.source,
                             "a problem SOURCE (the structure is needed for physical weights)")
        speed = args.speed if args.speed is not None else (wing.speeds[0] if getattr(wing, "speeds", None) else None)
        density = args.density if args.density is not None else getattr(wing, "density", None)
        if speed is None or density is None:
            raise InputError("--speed/--density", (speed, density), "the design airspeed (m/s) and density")
        opts.update(structure=wing.modal, speed=speed, density=density)
    if args.method == "roger":
        fit = rfa.roger(gaf, **opts)
    else:
        fit = rfa.minimum_state(gaf, optimise_roots=args.optimise_roots, **opts)
    if out is not None:
        with atomic_path(out) as tmp:
            fit.save(tmp)
    if plot is not None:
        with atomic_path(plot) as tmp:
            fit.plot(path=tmp)
    if args.json:
        emit_json(fit.to_dict())
    else:
        print(fit)
    return 0
