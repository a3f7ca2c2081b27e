"""Strict reading of TOML problem tables: every table and key is known to its loader.

A *schema* is a dict ``key -> spec`` where ``spec`` is

- a type tag: ``NUMBER`` (finite int or float), ``NUMBER_INF`` (a number, +-inf allowed, never
  NaN), ``INTEGER``, ``STRING``, ``BOOLEAN``, ``BOOL_OR_NUMBER``, ``ARRAY`` (a list, possibly
  nested, of finite numbers), ``ARRAY_INF`` (the same, +-inf allowed), ``STRINGS`` (a list of
  strings), ``ANY``;
- a dict: a sub-table with its own schema;
- a one-element list ``[dict]``: an array of tables (``[[member]]``), each with that schema;
- ``Free(tag)``: a table whose keys are names chosen by the user (signals, parameters), each
  value of type ``tag``.

:func:`check_table` walks a parsed table against a schema. An unknown key or table raises
:class:`~aerotrim.errors.UnknownNameError` naming the file, the table and the key, with the
closest valid name (difflib); a value of the wrong type, NaN or inf raises
:class:`~aerotrim.errors.InputError` naming the field.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from ..errors import InputError, UnknownNameError

__all__ = ["NUMBER", "NUMBER_INF", "INTEGER", "STRING", "BOOLEAN", "BOOL_OR_NUMBER", "ARRAY",
           "ARRAY_INF", "STRINGS", "ANY", "Free", "check_table", "read_table", "check_value",
           "join"]

NUMBER = "a finite number"
NUMBER_INF = "a number (inf allowed, not nan)"
INTEGER = "an integer"
STRING = "a string"
BOOLEAN = "true or false"
BOOL_OR_NUMBER = "true, false or a finite number"
ARRAY = "a list of finite numbers"
ARRAY_INF = "a list of numbers (inf allowed, not nan)"
STRINGS = "a list of strings"
ANY = "any value"


@dataclass(frozen=True)
class Free:
    """A table of user-chosen names (e.g. signal names in ``[bounds]``), values of type ``tag``."""

    tag: str = ANY


def join(where, key):
    """``"file.toml: [mass]"`` + ``"Ixx"`` -> ``"file.toml: [mass].Ixx"`` (top level: no dot)."""
    return f"{where}{key}" if where.endswith(": ") else f"{where}.{key}"


def _is_number(v):
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _is_list(v):
    return isinstance(v, (list, tuple)) or type(v).__name__ == "ndarray"


def _array_ok(v, allow_inf):
    if _is_list(v):
        if type(v).__name__ == "ndarray":
            v = v.tolist()
        return all(_array_ok(x, allow_inf) for x in v)
    if not _is_number(v) or math.isnan(v):
        return False
    return allow_inf or math.isfinite(v)


def check_value(value, tag, field):
    """Check one value against a type tag; raise :class:`InputError` naming ``field``."""
    ok = True
    if tag in (NUMBER, NUMBER_INF):
        ok = _is_number(value) and not math.isnan(value) and (tag == NUMBER_INF or math.isfinite(value))
    elif tag == INTEGER:
        ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    elif tag == STRING:
        ok = isinstance(value, str)
    elif tag == BOOLEAN:
        ok = isinstance(value, bool)
    elif tag == BOOL_OR_NUMBER:
        ok = isinstance(value, bool) or (_is_number(value) and math.isfinite(value))
    elif tag in (ARRAY, ARRAY_INF):
        ok = _is_list(value) and _array_ok(value, tag == ARRAY_INF)
    elif tag == STRINGS:
        ok = isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value)
    if not ok:
        raise InputError(field, value, tag)
    return value


def check_table(table, schema, where):
    """Check a parsed table (dict) against ``schema``; ``where`` names it (``"f.toml: [mass]"``).

    Keys starting with ``_`` (added by the loader, e.g. ``_path``) are skipped.
    """
    if not isinstance(table, dict):
        raise InputError(where, table, "a table")
    for key, value in table.items():
        if str(key).startswith("_"):
            continue
        field = join(where, key)
        if key not in schema:
            sub = isinstance(value, dict) or (isinstance(value, list) and value
                                               and all(isinstance(v, dict) for v in value))
            tables = [k for k, s in schema.items() if isinstance(s, (dict, list, Free))]
            keys = [k for k, s in schema.items() if not isinstance(s, (dict, list, Free))]
            if sub:
                raise UnknownNameError(where.rstrip(": ") or "problem", f"[{key}]",
                                       [f"[{k}]" for k in tables] or ["(no tables)"], "table")
            raise UnknownNameError(where.rstrip(": ") or "problem", key, keys + tables, "key")
        spec = schema[key]
        if isinstance(spec, Free):
            if not isinstance(value, dict):
                raise InputError(field, value, "a table of name = value")
            for name, v in value.items():
                check_value(v, spec.tag, f"{field}.{name}")
        elif isinstance(spec, dict):
            sub_where = f"{where}[{key}]" if where.endswith(": ") else f"{where}.{key}"
            check_table(value, spec, sub_where)
        elif isinstance(spec, list):
            if isinstance(value, dict):
                raise InputError(field, f"[{key}]", f"an array of tables: write [[{key}]] (double brackets)")
            if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
                raise InputError(field, value, f"an array of tables [[{key}]]")
            for i, item in enumerate(value):
                label = f" {item['name']!r}" if isinstance(item.get("name"), str) else f" {i}"
                base = where if where.endswith(": ") else where + "."
                check_table(item, spec[0], f"{base}[[{key}]]{label}")
        else:
            check_value(value, spec, field)
    return table


def read_table(table, known_keys, where):
    """A table whose keys must all be in ``known_keys`` (a schema dict, or names of numbers).

    Returns the table. The helper every loader uses for a flat table: ``read_table(data["mass"],
    ("mass", "Ixx", "Iyy", "Izz", "Ixz"), "navion.toml: [mass]")``.
    """
    schema = known_keys if isinstance(known_keys, dict) else {k: NUMBER for k in known_keys}
    return check_table(table, schema, where)
