"""The ``aerotrim`` command line.

Each capability registers its sub-commands from its own module (``flight``: trim, linearize;
``aeroelastic``: flutter; ``rfa``; ``manoeuvre``; ``static``). ``analyse`` dispatches on the
problem's ``kind``; ``problems`` lists the built-in problems.

Exit status: 0 success; 2 bad input or a solve that failed because of it (one line
``aerotrim: error: ...`` on stderr naming the field, never a traceback); 130 interrupted by
Ctrl-C (one line; what was finished is kept where meaningful); 1 an internal error (one line,
set ``AEROTRIM_DEBUG=1`` for the traceback). Legal but odd input prints one
``aerotrim: warning: ...`` line and continues.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import signal
import sys
import warnings

import numpy as np

from ..errors import (AerotrimError, InputError, SolveError, clear_interrupt, interrupt_requested,
                      note_interrupt)

#: sub-command modules, each with ``register(subparsers)``
COMMAND_MODULES = ["flight", "aeroelastic", "rfa", "manoeuvre", "static", "sweep", "ase", "reduce", "optimise"]

#: problem kind -> "module:function(problem_name, args)" run by ``aerotrim analyse``
ANALYSE = {
    "rigid_aircraft": "aerotrim.cli.flight:analyse",
    "flexible_aircraft": "aerotrim.cli.flexible_aircraft:analyse",
    "typical_section": "aerotrim.cli.aeroelastic:analyse",
    "clamped_wing": "aerotrim.cli.aeroelastic:analyse",
    "flexible_wing": "aerotrim.cli.static:analyse",
    "manoeuvre": "aerotrim.cli.manoeuvre:analyse",
    "nastran_modal": "aerotrim.structures.nastran_modal:analyse",
}


#: kinds whose ``analyse`` honours ``--set``
ANALYSE_SETS = ("rigid_aircraft", "flexible_aircraft", "typical_section", "clamped_wing",
                "flexible_wing", "manoeuvre")


def _jsonable(o):
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return _jsonable(o.tolist())
    if isinstance(o, (np.floating, float)):
        return None if not np.isfinite(o) else float(o)
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, complex):
        return [o.real, o.imag]
    return o


def emit_json(obj):
    """Print one JSON object on stdout (numpy types converted, NaN/inf as null)."""
    print(json.dumps(_jsonable(obj)))


def _analyse(args):
    from ..problems import read_problem
    kind = read_problem(args.problem)["kind"]
    if kind not in ANALYSE:
        import difflib
        close = difflib.get_close_matches(str(kind), list(ANALYSE), n=1)
        raise InputError("problem kind", kind, (f"did you mean {close[0]!r}? " if close else "")
                         + f"one of {sorted(ANALYSE)} for 'analyse'")
    if kind != "flexible_aircraft":
        for flag, value in (("--payloads", args.payloads), ("--max-frequency", args.max_frequency)):
            if value is not None:
                raise InputError(flag, value, f"a flexible_aircraft problem ({args.problem} is a {kind}; "
                                 "the option sets the phugoid locus and the mode list of helios-like "
                                 "aircraft)")
    if kind not in ANALYSE_SETS:
        from .overrides import refuse_set
        refuse_set(args, f"the {kind} analysis reads its own data files (put the value in a copy "
                         "of the problem file)")
    module, func = ANALYSE[kind].split(":")
    return getattr(importlib.import_module(module), func)(args)


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (``aerotrim trim: error: ...``), status 2."""

    def __init__(self, *args, **kwargs):
        import textwrap
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        if kwargs.get("description") and "\n" not in kwargs["description"]:
            kwargs["description"] = textwrap.fill(kwargs["description"], 90)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _positive(text):
    from .common import positive_float
    return positive_float(text)


def _version():
    from .. import __version__
    try:
        import casadi
        extra = f" (casadi {casadi.__version__}, python {sys.version.split()[0]})"
    except ImportError:  # pragma: no cover
        extra = ""
    return f"aerotrim {__version__}{extra}"


def _problems(args):
    from ..problems import describe_problems
    rows = describe_problems()
    if args.json:
        emit_json([{"name": n, "kind": k, "description": d} for n, k, d in rows])
        return 0
    w = max(len(n) for n, _, _ in rows)
    wk = max(len(k) for _, k, _ in rows)
    print(f"{'problem':<{w}s}  {'kind':<{wk}s}  description")
    for n, k, d in rows:
        print(f"{n:<{w}s}  {k:<{wk}s}  {d}")
    others = sorted({k for _, k, _ in rows} - set(ANALYSE))
    note = f" (not for {', '.join(others)}: see 'aerotrim --help')" if others else ""
    print(f"\n'aerotrim analyse PROBLEM' runs a problem's main analysis{note}; a path to your own "
          ".toml file works wherever a name does.")
    return 0


_EPILOG = """examples:
  aerotrim problems                               list the built-in problems
  aerotrim analyse navion                         trim, linearise, modes, pole plot -> ./aerotrim-out/
  aerotrim trim navion --speed 60 --bank-angle 0.5
  aerotrim trim helios --speed 12.192 --altitude 0 --set payload=150 --json
  aerotrim analyse helios --set elements=2         trim, named modes, deformed shape, phugoid locus
  aerotrim flutter goland_wing --speeds 100 200 51 --json
  aerotrim rfa goland_wing --method ms --lags 4 --out fit.npz
  aerotrim manoeuvre manoeuvres/navion_pullup --intervals 50

Bad input prints one line naming the field and exits with status 2; Ctrl-C exits with 130.
Outputs are never overwritten without --force. 'aerotrim COMMAND --help' describes a command.
'--set NAME=VALUE' (every command that loads a problem) overrides a problem-file field
(elements, trim.speed, ...) or a model parameter (payload, stiffness_scale, ...); an unknown
NAME is an error listing the valid ones."""


def build_parser():
    parser = Parser(
        prog="aerotrim",
        description="Flight dynamics and aeroservoelasticity of rigid and flexible aircraft.",
        epilog=_EPILOG)
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                parser_class=Parser)
    p = sub.add_parser("problems", help="list the built-in problems with their kind and a line each",
                       description="List the built-in problems (name, kind, description).",
                       epilog="example:\n  aerotrim problems --json")
    p.add_argument("--json", action="store_true", help="print one JSON list of {name, kind, description}")
    p.set_defaults(func=_problems)
    p = sub.add_parser("analyse", aliases=["analyze"],
                       help="the main job for a problem: trim + linearise + modes (aircraft), "
                            "modes + flutter + divergence (wings, sections)",
                       description="Run the main analysis of a problem, chosen by its kind, and "
                                   "write its plots and models to a folder.",
                       epilog="examples:\n  aerotrim analyse navion\n"
                              "  aerotrim analyse goland_wing --out results/ --force\n"
                              "  aerotrim analyse goland_wing --set n_modes=4 --set density=1.0\n"
                              "  aerotrim analyse helios --set elements=2       trim, modes, deformed "
                              "shape, phugoid locus\n"
                              "  aerotrim analyse helios --set payload=150 --payloads 0,100,227\n"
                              "  aerotrim analyse my_aircraft.toml\n\n"
                              "Flexible aircraft (helios): trims at the problem's [trim] condition, "
                              "prints the trim and the\nnamed modes (rigid-body by flight-mode name, "
                              "elastic by dominant strain), writes\nNAME_deformed.png (front and top "
                              "views of the trimmed shape, undeformed dashed),\n"
                              "NAME_phugoid_locus.png (phugoid against payload, flexible and rigid "
                              "side by side)\nand NAME_linear.npz. At the problem's 4 elements per "
                              "panel this takes 2-3 minutes;\n--set elements=2 under a minute.")
    p.add_argument("problem", help="built-in problem name (see 'aerotrim problems') or path to a .toml file")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="folder for plots and models (default: ./aerotrim-out, created if missing)")
    p.add_argument("--force", action="store_true",
                   help="overwrite files of an earlier run in the folder (without it they are an error)")
    from .overrides import add_set
    add_set(p)
    p.add_argument("--payloads", default=None, metavar="M1,M2,...",
                   help="flexible aircraft: payloads (kg) of the phugoid root locus (default "
                        "0,50,100,150,200,227)")
    p.add_argument("--max-frequency", type=_positive, default=None, metavar="W",
                   help="flexible aircraft: list modes up to W rad/s (default 100; faster ones "
                        "are counted)")
    p.set_defaults(func=_analyse)
    for name in COMMAND_MODULES:
        try:
            mod = importlib.import_module(f"aerotrim.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"aerotrim.cli.{name}":
                continue
            raise
        mod.register(sub)
    return parser


def _one_line(text):
    return "; ".join(s.strip() for s in str(text).splitlines() if s.strip())


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings as one line on stderr (``aerotrim: warning: ...``)."""
    kind = "" if category.__name__ in ("InputWarning", "UserWarning") else f"{category.__name__}: "
    print(f"aerotrim: warning: {kind}{_one_line(message)}", file=sys.stderr)


class _QuietStderr:
    """stderr without CasADi's C++ warning lines (NaN detected, KeyboardInterruptException): the
    command's own one-line error says what went wrong. ``AEROTRIM_DEBUG=1`` keeps them."""

    def __init__(self, stream):
        self.stream = stream
        self.pending = ""

    _PREFIX = "CasADi - "

    def write(self, text):
        self.pending += text
        *lines, self.pending = self.pending.split("\n")
        for line in lines:
            if not (line.startswith(self._PREFIX) and "WARNING" in line):
                self.stream.write(line + "\n")
        # a partial line that cannot be a CasADi warning (a progress line) is written at once
        if self.pending and not (self.pending.startswith(self._PREFIX)
                                 or self._PREFIX.startswith(self.pending)):
            self.stream.write(self.pending)
            self.pending = ""
        return len(text)

    def flush(self):
        if self.pending and not self.pending.startswith("CasADi - "):
            self.stream.write(self.pending)
            self.pending = ""
        self.stream.flush()

    def __getattr__(self, name):
        return getattr(self.stream, name)


def _run_command(args):
    """Run the command, showing each legal-but-odd-input warning once per run."""
    from ..errors import InputWarning
    with warnings.catch_warnings():
        warnings.simplefilter("default", InputWarning)
        return args.func(args)


def _interrupted():
    print("aerotrim: interrupted (Ctrl-C)", file=sys.stderr)
    return 130


def main(argv=None):
    """Run the command line; returns the exit status (0, 1, 2 or 130, see the module docstring)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a one-line usage error
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    clear_interrupt()
    previous = None
    try:
        previous = signal.signal(signal.SIGINT, note_interrupt)
    except (ValueError, OSError):  # not the main thread
        previous = None
    old_show = warnings.showwarning
    warnings.showwarning = _show_warning
    old_stderr = sys.stderr
    if not os.environ.get("AEROTRIM_DEBUG"):
        sys.stderr = _QuietStderr(old_stderr)
    try:
        rc = _run_command(args)
        if interrupt_requested():  # a solver swallowed the Ctrl-C
            return _interrupted()
    except KeyboardInterrupt:
        return _interrupted()
    except InputError as exc:
        print(f"aerotrim: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except SolveError as exc:
        if interrupt_requested():
            return _interrupted()
        print("aerotrim: error: " + _one_line(exc), file=sys.stderr)
        return 2
    except AerotrimError as exc:
        print(f"aerotrim: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print("aerotrim: error: out of memory (reduce the sweep count, the intervals or the "
              "number of modes)", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug: one line unless debugging
        if interrupt_requested():
            return _interrupted()
        if os.environ.get("AEROTRIM_DEBUG"):
            raise
        print(f"aerotrim: internal error: {type(exc).__name__}: {_one_line(exc)} (please report it; "
              "AEROTRIM_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1
    finally:
        if isinstance(sys.stderr, _QuietStderr):
            sys.stderr.flush()
        sys.stderr = old_stderr
        warnings.showwarning = old_show
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
