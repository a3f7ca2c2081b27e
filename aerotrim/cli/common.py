"""Shared pieces of the command line: argument types that refuse inf/NaN and absurd counts,
numerical-noise rounding of printed tables, and output destinations (checked first, written atomically,
never overwritten without ``--force``)."""

from __future__ import annotations

import argparse
import math
import re

from ..errors import InputError
from ..io.output import atomic_path, check_destination, check_directory

__all__ = ["clean_noise", "NOISE", "finite_float", "positive_float", "nonnegative_float", "count",
           "small_count", "speeds_triple", "add_force", "out_file", "atomic_path", "check_directory",
           "MAX_COUNT"]

#: printed trim values below this magnitude are numerical noise and print as 0
NOISE = 1e-12

_NEG_ZERO = re.compile(r"(?<![\w.])-(0(?:\.0+)?)(?![\w.\d])")
_TINY = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?e-(\d+)(?![\w.])")


def clean_noise(text, prefixes=("  state", "  control", "  output", "  parameter")):
    """Print numerical noise (``|v| < NOISE``, e.g. ``q 9.7e-29``) as 0 in table rows of ``text``.

    Only rows starting with ``prefixes`` change; a final line states the threshold when any value
    was rounded.
    """
    changed = False

    def zero(m):
        nonlocal changed
        if abs(float(m.group(0))) < NOISE:
            changed = True
            return "0".rjust(len(m.group(0)))
        return m.group(0)

    def clean(line):
        line = re.sub(r"\(-(0\.0+) ", r"(\1 ", _TINY.sub(zero, line))
        return _NEG_ZERO.sub(lambda m: " " + m.group(1), line)

    lines = [clean(line) if line.startswith(prefixes) else line for line in text.splitlines()]
    if changed:
        lines.append(f"  (|values| < {NOISE:g} are numerical noise, shown as 0)")
    return "\n".join(lines)


#: the largest sweep or grid count accepted on the command line (a typo such as 1e12 is refused
#: before anything is allocated)
MAX_COUNT = 100_000


def _float(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a finite number")
    return v


def finite_float(text):
    """argparse type: a finite float (``inf`` and ``nan`` refused)."""
    return _float(text)


def positive_float(text):
    """argparse type: a finite float > 0."""
    v = _float(text)
    if not v > 0:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a positive number")
    return v


def nonnegative_float(text):
    """argparse type: a finite float >= 0."""
    v = _float(text)
    if not v >= 0:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a non-negative number")
    return v


def count(text, largest=MAX_COUNT):
    """argparse type: an integer from 1 to ``largest`` (``4`` or ``4.0``)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if not (math.isfinite(v) and v.is_integer() and 1 <= v <= largest):
        raise argparse.ArgumentTypeError(f"{text!r}: expected an integer from 1 to {largest}")
    return int(v)


def small_count(text):
    """argparse type: an integer from 1 to 100 (lag terms, inflow states)."""
    return count(text, 100)


def speeds_triple(values, field="--speeds"):
    """Check ``START STOP COUNT`` (already finite floats): ``(start, stop, count)``."""
    start, stop, n = values
    if not float(n).is_integer() or not 2 <= n <= MAX_COUNT or not 0 < start < stop:
        raise InputError(field, [float(v) for v in values],
                         f"START STOP COUNT with 0 < START < STOP (m/s) and an integer "
                         f"2 <= COUNT <= {MAX_COUNT}")
    return (float(start), float(stop), int(n))


def add_force(p):
    """Add ``--force`` (replace existing output files)."""
    p.add_argument("--force", action="store_true",
                   help="overwrite existing output files (without it an existing file is an error)")


def out_file(args, attr, field, suffixes=None):
    """Check the destination in ``args.<attr>`` (if given) before computing; a Path or None."""
    value = getattr(args, attr, None)
    if value is None:
        return None
    return check_destination(value, field, force=getattr(args, "force", False), suffixes=suffixes)
