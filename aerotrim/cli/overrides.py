"""``--set NAME=VALUE``: override a problem-file field or a model parameter from the command line.

One option for every command that loads a problem. Each ``NAME`` is looked up, in this order,

1. among the **problem-file fields** of the problem's kind: a top-level key (``elements``,
   ``n_modes``, ``payload``, ``attitude``) or ``TABLE.KEY`` of a single table (``trim.speed``,
   ``flight.root_angle``, ``mass.mass``); the problem is rebuilt with it, exactly as
   ``at.load(problem, NAME=VALUE)`` (for ``TABLE.KEY`` the rest of the table is kept). The value
   is typed by the kind's schema (number, integer, string, true/false, or a comma-separated list
   of numbers);
2. among the **model parameters** of the built model (``payload``, ``stiffness_scale`` of a
   flexible aircraft; ``mass``, ``CL_alpha`` of a rigid one; ``speed``, ``root_angle`` of a
   flexible wing): the value (a number, SI units) is passed to the solve (``at.trim(...,
   parameters=...)``); the model is not rebuilt.

A name that is both (a flexible aircraft's ``payload``: the field is the parameter's default) is
set as the field, which gives the same solve. An unknown name is an error naming the name, the
value and the valid names, with the closest match; a value of the wrong type is an error naming
the expected type. A command that cannot honour a name refuses it with the reason: nothing given
with ``--set`` is ever ignored.
"""

from __future__ import annotations

import argparse
import difflib
import math
from pathlib import Path

from ..errors import InputError
from ..io import tables as T

__all__ = ["add_set", "set_pair", "Overrides", "SET_HELP", "refuse_set"]

SET_HELP = ("override a problem-file field (top-level key such as elements, or TABLE.KEY such as "
            "trim.speed: the problem is rebuilt with it) or a model parameter (e.g. payload, "
            "stiffness_scale: passed to the solve, SI units); repeatable; an unknown NAME is an "
            "error listing the valid ones")


def set_pair(text):
    """argparse type of ``--set``: ``"NAME=VALUE"`` -> ``(NAME, VALUE)`` (both stripped, non-empty)."""
    name, sep, value = str(text).partition("=")
    name, value = name.strip(), value.strip()
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=VALUE, e.g. payload=150 or "
                                         "elements=2")
    return name, value


def add_set(p, help_text=SET_HELP):
    """Add the repeatable ``--set NAME=VALUE`` option to the sub-command parser ``p``."""
    p.add_argument("--set", action="append", type=set_pair, default=[], metavar="NAME=VALUE",
                   dest="set", help=help_text)


def refuse_set(args, reason):
    """Refuse every ``--set`` given to a command that cannot honour it (``reason`` says why)."""
    pairs = getattr(args, "set", None) or []
    if pairs:
        name, value = pairs[0]
        command = getattr(args, "command", None)
        where = f"'aerotrim {command}'" if command else "this command"
        raise InputError(f"--set {name}", value, f"no --set for {where}: {reason}")


#: models kept between commands run in one process (see :meth:`Overrides.load`)
KEPT_MODELS = 2
_KEPT = {}


# ---------------------------------------------------------------------- typing by the schema
_SCALARS = (T.NUMBER, T.NUMBER_INF, T.INTEGER, T.STRING, T.BOOLEAN, T.BOOL_OR_NUMBER, T.ARRAY,
            T.ARRAY_INF)


def _number(text, field, allow_inf=False):
    try:
        v = float(text)
    except ValueError:
        raise InputError(field, text, "a number") from None
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise InputError(field, text, "a finite number")
    return v


def _typed(tag, text, field):
    """The ``--set`` text converted to the schema type ``tag`` (an :class:`InputError` if it is not)."""
    low = text.lower()
    if tag in (T.NUMBER, T.NUMBER_INF):
        return _number(text, field, allow_inf=tag == T.NUMBER_INF)
    if tag == T.INTEGER:
        v = _number(text, field)
        if not v.is_integer():
            raise InputError(field, text, "an integer")
        return int(v)
    if tag == T.BOOLEAN:
        if low not in ("true", "false"):
            raise InputError(field, text, "true or false")
        return low == "true"
    if tag == T.BOOL_OR_NUMBER:
        return low == "true" if low in ("true", "false") else _number(text, field)
    if tag in (T.ARRAY, T.ARRAY_INF):
        parts = [s for s in text.split(",") if s.strip()]
        if not parts:
            raise InputError(field, text, "comma-separated numbers, e.g. 5,45,161")
        return [_number(s.strip(), field, allow_inf=tag == T.ARRAY_INF) for s in parts]
    return text  # STRING


def _settable(schema):
    """``{NAME: tag}`` of the fields ``--set`` can reach: scalar top-level keys and the scalar keys
    of single tables (``TABLE.KEY``), including user-named keys of free scalar tables."""
    out, free = {}, {}
    for key, spec in (schema or {}).items():
        if key in ("kind", "name", "description"):
            continue
        if isinstance(spec, str) and spec in _SCALARS:
            out[key] = spec
        elif isinstance(spec, dict):
            for sub, s in spec.items():
                if isinstance(s, str) and s in _SCALARS:
                    out[f"{key}.{sub}"] = s
        elif isinstance(spec, T.Free) and spec.tag in _SCALARS:
            free[key] = spec.tag
    return out, free


class Overrides:
    """The ``--set`` pairs of one command run against one problem, split into problem-file fields
    (given to :func:`aerotrim.load`) and model parameters (given to the solve).

    Parameters
    ----------
    pairs : list of (str, str)
        ``(NAME, VALUE)`` as parsed by :func:`set_pair`.
    problem : str or path
        The problem (built-in name or ``.toml`` path) the command loads.

    Attributes
    ----------
    data : dict
        The parsed problem file with the field overrides applied (``read_problem`` + fields).
    fields : dict
        Top-level keyword arguments for ``at.load(problem, **fields)`` (tables merged whole).
    applied : dict
        ``NAME -> value`` of every override honoured so far (fields first), for reports.
    """

    option = "--set"

    def __init__(self, pairs, problem):
        from ..io.schemas import schema_for
        from ..problems import BUILDERS, read_problem
        self.problem = problem
        self.pairs = list(pairs or [])
        data = read_problem(problem)
        self.kind = data["kind"]
        module = BUILDERS.get(self.kind, "").split(":")[0] or None
        self.settable, self._free = _settable(schema_for(self.kind, module))
        self.fields, self.applied, self.pending = {}, {}, []
        seen = set()
        for name, text in self.pairs:
            if name in seen:
                raise InputError(f"{self.option} {name}", text, f"each NAME once ({name!r} is set twice)")
            seen.add(name)
            tag = self._field_tag(name)
            if tag is None:
                self.pending.append((name, text))
                continue
            value = _typed(tag, text, f"{self.option} {name}")
            self.applied[name] = value
            if "." in name:
                table, key = name.split(".", 1)
                merged = dict(self.fields.get(table, data.get(table) or {}))
                merged[key] = value
                self.fields[table] = merged
            else:
                self.fields[name] = value
        self.data = dict(data, **self.fields)

    def _field_tag(self, name):
        if name in self.settable:
            return self.settable[name]
        table, dot, key = name.partition(".")
        if dot and key and table in self._free:
            return self._free[table]
        return None

    def __bool__(self):
        return bool(self.pairs)

    def load(self, keep=False):
        """The problem's model built with the field overrides (``at.load(problem, **fields)``).

        ``keep``: reuse the model of an earlier command in this process with the same file (path
        and modification time) and fields, and keep this one for the next (the last
        :data:`KEPT_MODELS`). For models whose build and first trim/linearisation are slow (a
        flexible aircraft) when ``aerotrim.cli.main`` runs several commands in one process (a
        notebook, a test); the model is not changed by the commands, only its compiled caches grow.
        """
        from ..problems import load
        if not keep:
            return load(self.problem, **self.fields)
        import json
        path = Path(self.data["_path"]).resolve()
        key = (str(path), path.stat().st_mtime_ns, json.dumps(self.fields, sort_keys=True, default=str))
        model = _KEPT.pop(key, None)
        if model is None:
            model = load(self.problem, **self.fields)
        _KEPT[key] = model
        while len(_KEPT) > KEPT_MODELS:
            _KEPT.pop(next(iter(_KEPT)))
        return model

    def unknown(self, name, text, parameters=()):
        """The :class:`InputError` for a NAME that is neither a field nor a usable parameter."""
        params = list(parameters)
        fields = sorted(self.settable) + [f"{t}.NAME" for t in self._free]
        close = difflib.get_close_matches(name, params + fields, n=1, cutoff=0.5)
        hint = f"did you mean {close[0]!r}? " if close else ""
        shown = []
        if params:
            shown.append("model parameters " + ", ".join(params))
        shown.append(f"problem fields ({self.kind}) " + (", ".join(fields) if fields else "none"))
        text_names = "; ".join(shown)
        if len(text_names) > 600:
            text_names = text_names[:600].rsplit(",", 1)[0] + ", ..."
        return InputError(f"{self.option} {name}", text,
                          f"a known NAME for {self.problem} ({hint}{text_names})")

    def parameters(self, model=None, honoured=None, reason=None):
        """Values (float) of the pending names that are model parameters of ``model``.

        ``honoured`` (default: all of ``model.parameter_names``) are the parameters this command
        can pass to its solve; any other parameter of the model is refused with ``reason``. A name
        that is neither a field nor a parameter is an error listing both.
        """
        names = list(getattr(model, "parameter_names", []) or []) if model is not None else []
        ok = names if honoured is None else [n for n in names if n in honoured]
        out = {}
        for name, text in self.pending:
            if name in ok:
                unit = getattr(model.signal(name), "unit", "-")
                try:
                    out[name] = _number(text, f"{self.option} {name}")
                except InputError as exc:
                    raise InputError(exc.field, exc.value, f"{exc.expected} (model parameter, "
                                     f"{unit})") from None
                self.applied[name] = out[name]
            elif name in names:
                raise InputError(f"{self.option} {name}", text, reason or
                                 f"a parameter this command can use ({', '.join(ok) or 'none'})")
            else:
                raise self.unknown(name, text, ok)
        return out

    def no_parameters(self):
        """Check that every pending name is known (the command takes no model parameters)."""
        return self.parameters(None)
