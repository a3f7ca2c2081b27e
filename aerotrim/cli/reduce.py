"""``aerotrim reduce``: model reduction of a saved state-space model (balanced, Krylov, modal)."""

from __future__ import annotations

import math
from pathlib import Path

from ..errors import InputError
from .common import add_force, atomic_path, count, out_file
from .overrides import add_set, refuse_set

__all__ = ["register", "reduce_command"]

_EPILOG = """examples:
  aerotrim linearize navion --speed 53.64 --altitude 0 --out navion.npz
  aerotrim reduce navion.npz --order 8 --json                     balanced truncation (default)
  aerotrim reduce ase.npz --order 10 --method krylov --shifts 0,50,70,300 --two-sided
  aerotrim reduce ase.mat --order 12 --method modal --out rom.mat --force

MODEL is a .npz or .mat file with arrays A, B, C, D (and state_names, input_names, output_names),
as written by 'aerotrim linearize --out' or aerotrim.lti.save_statespace. Balanced truncation keeps
unstable and marginal modes exactly (they count in --order). JSON: order, method, hsv (Hankel
singular values of the stable part), error_bound (2 sum of the discarded ones), hinf_error (measured
peak of the error on the imaginary axis), relative_error, n_unstable."""


def register(subparsers):
    """Add the ``reduce`` sub-command."""
    p = subparsers.add_parser(
        "reduce", help="reduce a saved state-space model (balanced truncation, Krylov, modal)",
        description="Reduce a linear model by balanced truncation (unstable part kept exactly), "
                    "rational Krylov moment matching or modal truncation with static "
                    "residualisation, and report its error.",
        epilog=_EPILOG)
    p.add_argument("model", metavar="MODEL", help="a .npz or .mat file with A, B, C, D and names")
    p.add_argument("--order", type=count, required=True, metavar="N",
                   help="states of the reduced model (unstable ones included)")
    p.add_argument("--method", choices=["balanced", "krylov", "modal"], default="balanced",
                   help="balanced (square-root, default), krylov (rational Arnoldi) or modal")
    p.add_argument("--shifts", default=None, metavar="W1,W2,...",
                   help="krylov: expansion frequencies in rad/s (0 = steady state; default 0 and "
                        "5 log-spaced from 0.01 to 1000)")
    p.add_argument("--two-sided", action="store_true", help="krylov: two-sided (Petrov-Galerkin)")
    p.add_argument("--inputs", default=None, metavar="NAMES",
                   help="comma-separated input names to keep (default all)")
    p.add_argument("--outputs", default=None, metavar="NAMES",
                   help="comma-separated output names to keep (default all)")
    p.add_argument("--json", action="store_true", help="print the error report as one JSON object")
    p.add_argument("--out", default=None, metavar="ROM.npz",
                   help="write the reduced model (.npz or .mat: A, B, C, D, names, hsv, errors)")
    add_force(p)
    add_set(p, "refused: a saved state-space model has no problem fields or parameters (give "
               "--set to the 'aerotrim linearize' that writes it)")
    p.set_defaults(func=reduce_command)


def _names(text, available, field):
    names = [s.strip() for s in text.split(",") if s.strip()]
    if not names:
        raise InputError(field, text, "comma-separated signal names")
    for n in names:
        if n not in available:
            raise InputError(field, n, f"one of {list(available)}")
    return names


def _shifts(text):
    try:
        w = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise InputError("--shifts", text, "comma-separated frequencies in rad/s, e.g. 0,10,100") from None
    if not w or not all(math.isfinite(x) and x >= 0 for x in w) or len(w) > 200:
        raise InputError("--shifts", text, "1 to 200 finite frequencies >= 0 (rad/s)")
    return [1j * x for x in w]


def reduce_command(args):
    """Run ``aerotrim reduce``."""
    from ..lti.export import load_statespace
    from ..lti.reduce import reduce
    from . import emit_json
    refuse_set(args, "a saved state-space model has no problem fields or parameters (give --set "
                     "to the 'aerotrim linearize' that writes it)")
    if args.method != "krylov":
        if args.shifts is not None:
            raise InputError("--shifts", args.shifts, "--method krylov (only Krylov uses shifts)")
        if args.two_sided:
            raise InputError("--two-sided", True, "--method krylov (only Krylov is one- or two-sided)")
    path = Path(args.model)
    if path.suffix.lower() not in (".npz", ".mat"):
        raise InputError("MODEL", args.model, "a .npz or .mat file")
    if not path.is_file():
        raise InputError("MODEL", args.model, "an existing .npz or .mat file")
    out = out_file(args, "out", "--out", suffixes=(".npz", ".mat"))
    if out is not None and out.resolve() == path.resolve():
        raise InputError("--out", str(out), "a file different from MODEL")
    sys = load_statespace(path)
    ref = getattr(sys, "reference", {})
    if args.inputs is not None or args.outputs is not None:
        ins = list(sys.input_labels) if args.inputs is None else _names(args.inputs, sys.input_labels, "--inputs")
        outs = list(sys.output_labels) if args.outputs is None else \
            _names(args.outputs, sys.output_labels, "--outputs")
        sys = sys[[list(sys.output_labels).index(o) for o in outs],
                  [list(sys.input_labels).index(i) for i in ins]]
    if sys.ninputs == 0 or sys.noutputs == 0:
        raise InputError("MODEL", args.model, "a model with at least one input and one output")
    if args.order > sys.nstates:
        raise InputError("--order", args.order, f"at most {sys.nstates} (the model's states)")
    kw = {"reference": ref}
    if args.method == "krylov":
        if args.shifts is not None:
            kw["shifts"] = _shifts(args.shifts)
        kw["two_sided"] = args.two_sided
    try:
        rom = reduce(sys, args.order, args.method, **kw)
    except InputError as exc:
        if exc.field == "order":
            raise InputError("--order", args.order, exc.expected) from None
        if exc.field == "shifts":
            raise InputError("--shifts", args.shifts if args.shifts is not None else "default 0,...",
                             f"{exc.expected}: {exc.value} is one") from None
        raise
    if out is not None:
        with atomic_path(out) as tmp:
            rom.save(tmp)
    d = rom.to_dict()
    if args.json:
        emit_json({k: d[k] for k in ("order", "method", "hsv", "error_bound", "hinf_error",
                                     "relative_error", "omega_peak", "hinf_full", "n_unstable",
                                     "inputs", "outputs")})
    else:
        print(rom)
        if rom.hsv.size:
            print("Hankel singular values: " + ", ".join(f"{h:.4g}" for h in rom.hsv))
        if out is not None:
            print(f"wrote {out}")
    return 0
