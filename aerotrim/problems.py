"""Built-in problems (aircraft, wings, sections, manoeuvres) and the loader that builds them.

A problem is a TOML file with top-level ``kind`` and ``name``. Built-in problems ship inside the
package (``aerotrim/problems`` in an installed wheel, ``problems/`` in a source checkout) and are
found by name; any path to a ``.toml`` file works too.

Every file is checked strictly when it is read (:func:`aerotrim.io.validate_problem`): unknown
tables and keys are errors naming the file, table and key with the closest valid name; NaN and
inf are refused; physically impossible data (an inertia tensor that is not positive definite,
``e`` and ``x_theta`` both given) is refused before the builder runs.
"""

from __future__ import annotations

import importlib
import math
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from .errors import InputError

__all__ = ["load", "read_problem", "problem_path", "list_problems", "describe_problems", "BUILDERS"]

#: kind -> "module:function"; the function takes the parsed problem dict and returns the model.
BUILDERS = {
    "rigid_aircraft": "aerotrim.aircraft.rigid:from_problem",
    "typical_section": "aerotrim.structures.typical_section:from_problem",
    "clamped_wing": "aerotrim.structures.clamped_wing:from_problem",
    "flexible_wing": "aerotrim.beam.flexible_wing:from_problem",
    "flexible_aircraft": "aerotrim.aircraft.flexible_problem:from_problem",
    "manoeuvre": "aerotrim.ocp.spec:from_problem",
    "nastran_modal": "aerotrim.structures.nastran_modal:from_problem",
}


def _problem_dirs():
    here = Path(__file__).resolve().parent
    return [d for d in (here / "problems", here.parent / "problems") if d.is_dir()]


def list_problems():
    """Names of the built-in problems (file stems, sub-folders joined with '/')."""
    names = set()
    for d in _problem_dirs():
        for f in d.rglob("*.toml"):
            names.add(f.relative_to(d).with_suffix("").as_posix())
    return sorted(names)


def describe_problems():
    """``[(name, kind, description), ...]`` of the built-in problems (for ``aerotrim problems``)."""
    rows = []
    for name in list_problems():
        try:
            with open(problem_path(name), "rb") as fh:
                data = tomllib.load(fh)
        except (OSError, tomllib.TOMLDecodeError):
            continue
        desc = str(data.get("description") or "")
        if not desc:  # the leading comment of the file, up to its first full stop
            parts = []
            for line in problem_path(name).read_text().splitlines():
                if not line.startswith("#"):
                    break
                parts.append(line.lstrip("# ").strip())
                if parts[-1].endswith("."):
                    break
            desc = " ".join(parts)
        if len(desc) > 100:
            desc = desc[:97].rsplit(" ", 1)[0] + " ..."
        rows.append((name, str(data.get("kind", "?")), desc))
    return rows


def problem_path(name):
    """Path of a problem given by built-in name or by a file path."""
    import difflib
    if not isinstance(name, (str, Path)):
        raise InputError("problem", name, "a built-in problem name or a path to a .toml file")
    p = Path(str(name)).expanduser()
    if p.suffix == ".toml":
        if p.is_file():
            return p
        raise InputError("problem", str(name), "an existing .toml file (no such file)")
    if ".." not in Path(str(name)).parts:
        for d in _problem_dirs():
            f = d / f"{name}.toml"
            if f.is_file():
                return f
    names = list_problems()
    close = difflib.get_close_matches(str(name), names, n=1, cutoff=0.5)
    hint = f"did you mean {close[0]!r}? " if close else ""
    raise InputError("problem", str(name),
                     f"a path to a .toml file or a built-in problem ({hint}see 'aerotrim problems': "
                     f"{', '.join(names)})")


def read_problem(name):
    """Parse a problem file into a dict (with ``"_path"`` set to the file it came from)."""
    path = problem_path(name)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"problem file {path}", "unparsable TOML", f"valid TOML ({exc})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"problem file {path}", "unreadable", f"a readable TOML file ({exc})") from None
    for key in ("kind", "name"):
        if not isinstance(data.get(key), str):
            raise InputError(f"{path.name}: {key}", data.get(key), "a top-level string")
    from .io.schemas import validate_problem
    validate_problem(data, path.name, BUILDERS.get(data["kind"], "").split(":")[0] or None)
    data["_path"] = str(path)
    return data


def load(name, **overrides):
    """Build the model of a problem, by built-in name or file path.

    Parameters
    ----------
    name : str or path
        ``"navion"``, ``"goland_wing"``, ... or a path to a problem ``.toml`` file.
    **overrides
        Top-level keys replaced before building (e.g. ``n_modes=6`` for a wing).
    """
    data = read_problem(name)
    if overrides:
        data.update(overrides)
        from .io.schemas import validate_problem
        validate_problem({k: v for k, v in data.items() if not k.startswith("_")},
                         Path(data["_path"]).name, BUILDERS.get(data["kind"], "").split(":")[0] or None)
    kind = data["kind"]
    if kind not in BUILDERS:
        import difflib
        close = difflib.get_close_matches(str(kind), list(BUILDERS), n=1)
        raise InputError(f"{Path(data['_path']).name}: kind", kind,
                         (f"did you mean {close[0]!r}? " if close else "") + f"one of {sorted(BUILDERS)}")
    module, func = BUILDERS[kind].split(":")
    return getattr(importlib.import_module(module), func)(data)


def section(data, key, required=True):
    """A ``[key]`` table of a problem dict, with a clear error when it is missing."""
    if key not in data:
        if required:
            raise InputError(f"{Path(data.get('_path', '?')).name}: [{key}]", None, "a table")
        return {}
    if not isinstance(data[key], dict):
        raise InputError(f"{key}", data[key], "a table")
    return data[key]


def number(table, key, where, default=None, positive=False, nonnegative=False):
    """A float entry of a problem table, checked; ``default=None`` makes it required."""
    if key not in table:
        if default is None:
            raise InputError(f"{where}.{key}", None, "a number (missing)")
        return float(default)
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"{where}.{key}", v, "a number")
    v = float(v)
    if not math.isfinite(v) and not (math.isinf(v) and default is not None and math.isinf(default)):
        raise InputError(f"{where}.{key}", v, "a finite number")
    if positive and not v > 0:
        raise InputError(f"{where}.{key}", v, "a positive number")
    if nonnegative and not v >= 0:
        raise InputError(f"{where}.{key}", v, "a non-negative number")
    return v
