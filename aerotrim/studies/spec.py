"""Study specifications (``kind = "study"`` TOML files): strict reading, the case list, the plan.

A study is a problem, a set of cases (a grid and/or a list) and a pipeline run on every case::

    kind = "study"
    name = "navion_envelope"
    problem = "navion"                      # built-in name or path (relative to this file)
    pipeline = ["trim", "linearize", "modes"]
    continuation = "speed"                  # optional: warm-start each case from its neighbour along this input
    batch = 20                              # cases per task (default 20)

    [grid]                                  # cartesian product; a list or {start, stop, count}
    speed = {start = 35.0, stop = 80.0, count = 10}     # m/s
    altitude = [0.0, 1000.0, 2000.0, 3000.0, 4000.0]    # m

    [[case]]                                # and/or explicit cases
    speed = 50.0
    altitude = 500.0

    [inputs.sigma]                          # how an input enters the problem (default: by its name)
    scale = {EI = 2.0e4, GJ = 1.0e4}        # problem fields set to coefficient * value
                                            # (or field = "mass.mass", parameter = "mass", condition = "speed")
    [overrides]                             # problem-file fields fixed for the whole study
    n_modes = 8

    results = ["alpha", "elevator"]         # keep only these scalars (default: all the steps give)
    arrays = ["eigenvalues"]                # and these arrays (default: none)

Step tables: ``[trim]`` (``condition`` LevelFlight / Climb / Turn / PullUp / Equilibrium, its fixed
fields, ``fix``, ``free``, ``constraints``, ``tol``, ``method``), ``[modes]`` (``names``),
``[flutter]`` (``method``, ``aero``, ``speeds`` [start, stop, count] m/s, ``inflow``, ``density``,
``require``: no flutter in range is a failure, default true), ``[divergence]``, ``[equilibrium]``
(``speed``, ``root_angle``, ``gravity``, ``density``, tip loads, ``steps``, ``tol``), ``[rfa]``
(``method`` ms / roger, ``lags``, ``weighting``, ``constraints``, ``optimise_roots``, ``k``),
``[ase_flutter]`` (``speeds``, ``density``, ``require``), ``[manoeuvre]`` (``intervals``), and
``[[plot]]`` (``y``, ``x``, optional ``by``, ``contour``, ``file``; or ``locus`` = a mode name
with an optional ``by``: its eigenvalue over the cases in the complex plane).

Every table and key is known (:data:`SCHEMA`); an unknown one is an error naming the file, the
table and the key with the closest valid name (:func:`aerotrim.io.check_table`).

An input named ``NAME`` enters, unless ``[inputs.NAME]`` says otherwise, as (first match):
the flight condition's field (``speed``, ``altitude``, ``climb_angle``, ``bank_angle``,
``load_factor``, ``heading``; trim pipelines), a flexible wing's flight value (``speed``,
``root_angle``, ``density``, ``gravity``; equilibrium), a model parameter (``model.parameter_names``),
or a problem-file field (a top-level key, or ``table.key`` such as ``mass.mass``). Model parameters
and flight conditions reuse the worker's built model (its cached CasADi Functions); problem-file
fields rebuild the model, since they change the model itself.

The *plan* (:func:`plan`) is a pure function of the study: cases in a fixed order, grouped into
chains along ``continuation`` and cut into batches of at most ``batch`` cases. Every executor runs
the same batches with the same warm starts, so sequential, process-pool and Dask runs give the
same numbers.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from ..errors import InputError, UnknownNameError
from ..io.tables import (ANY, ARRAY, BOOL_OR_NUMBER, INTEGER, NUMBER, STRING, STRINGS, Free,
                         check_table, check_value)

__all__ = ["SCHEMA", "STEPS", "read_study", "study_from_dict", "expand_cases", "plan", "case_id",
           "Batch", "CONDITION_FIELDS"]

#: pipeline steps and the steps each needs before it
STEPS = {"trim": (), "linearize": ("trim",), "modes": ("linearize",), "flutter": (),
         "divergence": (), "equilibrium": (), "rfa": (), "ase_flutter": ("rfa",),
         "manoeuvre": ()}

#: trim condition -> its fields (all SI: m/s, m, rad, -)
CONDITION_FIELDS = {
    "LevelFlight": ("speed", "altitude", "heading"),
    "Climb": ("speed", "altitude", "climb_angle", "heading"),
    "Turn": ("speed", "altitude", "climb_angle", "heading", "bank_angle", "load_factor"),
    "PullUp": ("speed", "altitude", "climb_angle", "heading", "load_factor"),
    "Equilibrium": (),
}
_ALL_CONDITION_FIELDS = ("speed", "altitude", "climb_angle", "heading", "bank_angle", "load_factor")
#: FlexibleWing.equilibrium arguments an input may set
EQUILIBRIUM_FIELDS = ("speed", "root_angle", "density", "gravity", "tip_force", "tip_moment",
                      "tip_follower_force")

_INPUT = {"field": STRING, "parameter": STRING, "condition": STRING, "scale": Free(NUMBER),
          "unit": STRING, "description": STRING}

SCHEMA = {
    "kind": STRING, "name": STRING, "description": STRING, "problem": STRING,
    "pipeline": STRINGS, "continuation": STRING, "batch": INTEGER,
    "results": STRINGS, "arrays": STRINGS,
    "grid": Free(ANY), "case": ANY, "inputs": Free(ANY), "overrides": Free(ANY),
    "trim": dict({k: NUMBER for k in _ALL_CONDITION_FIELDS}, condition=STRING,
                 fix=Free(NUMBER), free=STRINGS, constraints=Free(NUMBER), tol=NUMBER,
                 method=STRING),
    "linearize": {},
    "modes": {"names": STRINGS},
    "flutter": {"method": STRING, "aero": STRING, "speeds": ARRAY, "inflow": INTEGER,
                "density": NUMBER, "require": BOOL_OR_NUMBER},
    "divergence": {"density": NUMBER, "max_speed": NUMBER},
    "equilibrium": dict({k: NUMBER for k in EQUILIBRIUM_FIELDS if k != "gravity"},
                        gravity=BOOL_OR_NUMBER, steps=INTEGER, tol=NUMBER),
    "rfa": {"method": STRING, "lags": INTEGER, "weighting": STRING, "constraints": INTEGER,
            "optimise_roots": BOOL_OR_NUMBER, "k": ARRAY},
    "ase_flutter": {"speeds": ARRAY, "density": NUMBER, "require": BOOL_OR_NUMBER},
    "manoeuvre": {"intervals": INTEGER},
    "plot": [{"y": STRING, "x": STRING, "by": STRING, "file": STRING, "contour": BOOL_OR_NUMBER,
              "locus": STRING}],
}

#: keys whose change does not change what a case computes (a store may be resumed across them)
_NOT_HASHED = ("description", "grid", "case", "plot", "name", "_path", "_dir")

DEFAULT_BATCH = 20
MAX_CASES = 10_000_000


def _where(spec):
    return Path(spec.get("_path", "study")).name


def read_study(name):
    """Read a study spec by built-in name (``"studies/navion_envelope"``) or path; return the dict.

    Raises :class:`~aerotrim.errors.InputError` naming the file, the table and the key for
    unknown or mistyped entries.
    """
    import difflib
    from ..problems import list_problems, problem_path
    p = Path(str(name)).expanduser()
    candidates = [str(name)] if p.suffix == ".toml" or "/" in str(name) else \
        [f"studies/{name}", str(name)]
    path = None
    for cand in candidates:
        try:
            path = problem_path(cand)
            break
        except InputError:
            continue
    if path is None:
        if p.suffix == ".toml":
            raise InputError("study", str(name), "an existing .toml file (no such file)")
        studies = [n for n in list_problems() if n.startswith("studies/")]
        close = difflib.get_close_matches(str(name), studies + [s.split("/", 1)[1] for s in studies],
                                          n=1, cutoff=0.5)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise InputError("study", str(name), f"a study .toml file or a built-in study ({hint}"
                                             f"{', '.join(studies)})")
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"study file {path}", "unparsable TOML", f"valid TOML ({exc})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"study file {path}", "unreadable", f"a readable TOML file ({exc})") from None
    data["_path"] = str(path)
    return study_from_dict(data)


def study_from_dict(data):
    """Check a study dict (as parsed from TOML) strictly and fill defaults; return a new dict."""
    spec = {k: v for k, v in copy.deepcopy(dict(data)).items() if v is not None}  # None: unset
    file = _where(spec)
    spec.setdefault("kind", "study")
    if spec["kind"] != "study":
        raise InputError(f"{file}: kind", spec["kind"], '"study"')
    check_table(spec, SCHEMA, f"{file}: ")
    spec.setdefault("name", Path(file).stem if file != "study" else "study")
    for key in ("problem", "pipeline"):
        if key not in spec:
            raise InputError(f"{file}: {key}", None,
                             "a problem name or path" if key == "problem" else
                             f"a list of steps from {list(STEPS)}")
    pipe = spec["pipeline"]
    if not pipe:
        raise InputError(f"{file}: pipeline", pipe, f"at least one step of {list(STEPS)}")
    for i, step in enumerate(pipe):
        if step not in STEPS:
            raise UnknownNameError(f"{file}: pipeline", step, STEPS, "step")
        for need in STEPS[step]:
            if need not in pipe[:i]:
                raise InputError(f"{file}: pipeline", pipe, f"{need!r} before {step!r}")
    for step in STEPS:
        if step in spec and step not in pipe and step != "linearize":
            raise InputError(f"{file}: [{step}]", "a table",
                             f"only tables of pipeline steps ({', '.join(pipe)}); add {step!r} to "
                             "pipeline or remove the table")
    batch = spec.setdefault("batch", DEFAULT_BATCH)
    if not 1 <= batch <= 100_000:
        raise InputError(f"{file}: batch", batch, "an integer from 1 to 100000 (cases per task)")
    if "trim" in pipe:
        cond = spec.setdefault("trim", {}).setdefault("condition", "LevelFlight")
        if cond not in CONDITION_FIELDS:
            raise UnknownNameError(f"{file}: [trim]", cond, CONDITION_FIELDS, "condition")
        if spec["trim"].get("method", "auto") not in ("auto", "newton", "ipopt"):
            raise InputError(f"{file}: [trim].method", spec["trim"]["method"],
                             '"auto", "newton" or "ipopt"')
    if "flutter" in pipe:
        fl = spec.setdefault("flutter", {})
        if fl.get("method", "pk") not in ("pk", "k", "state-space"):
            raise InputError(f"{file}: [flutter].method", fl["method"], '"pk", "k" or "state-space"')
        _speeds_ok(fl.get("speeds"), f"{file}: [flutter].speeds")
    if "ase_flutter" in pipe:
        _speeds_ok(spec.get("ase_flutter", {}).get("speeds"), f"{file}: [ase_flutter].speeds")
    if "rfa" in pipe and spec.get("rfa", {}).get("method", "ms") not in ("ms", "roger"):
        raise InputError(f"{file}: [rfa].method", spec["rfa"]["method"], '"ms" or "roger"')
    for name, table in spec.get("inputs", {}).items():
        if not isinstance(table, dict):
            raise InputError(f"{file}: [inputs].{name}", table, "a table [inputs.NAME]")
        check_table(table, _INPUT, f"{file}: [inputs.{name}]")
        ways = [k for k in ("field", "parameter", "condition", "scale") if k in table]
        if len(ways) != 1:
            raise InputError(f"{file}: [inputs.{name}]", sorted(table),
                             "exactly one of field, parameter, condition or scale")
        if "condition" in table and table["condition"] not in _ALL_CONDITION_FIELDS + EQUILIBRIUM_FIELDS:
            raise UnknownNameError(f"{file}: [inputs.{name}].condition", table["condition"],
                                   _ALL_CONDITION_FIELDS + EQUILIBRIUM_FIELDS, "condition field")
    cases = expand_cases(spec)
    if not cases:
        raise InputError(f"{file}: [grid]", spec.get("grid"), "at least one case ([grid] or [[case]])")
    names = set(cases[0])
    cont = spec.get("continuation")
    if cont is not None and cont not in names:
        raise UnknownNameError(f"{file}: continuation", cont, names, "input")
    for name in spec.get("inputs", {}):
        if name not in names:
            raise UnknownNameError(f"{file}: [inputs]", name, names, "input (of [grid] / [[case]])")
    for i, pl in enumerate(spec.get("plot", [])):
        if "locus" in pl:
            if "y" in pl or "x" in pl:
                raise InputError(f"{file}: [[plot]] {i}", sorted(pl),
                                 "either locus (a mode) with an optional by, or y and x")
            if "modes" not in spec["pipeline"]:
                raise InputError(f"{file}: [[plot]] {i}.locus", pl["locus"],
                                 "a study whose pipeline has 'modes'")
        for key in ("y", "x"):
            if key not in pl and "locus" not in pl:
                raise InputError(f"{file}: [[plot]] {i}.{key}", None, "a result or input name")
        for key in ("x", "by"):
            if key in pl and pl[key] not in names:
                raise UnknownNameError(f"{file}: [[plot]] {i}.{key}", pl[key], names, "input")
    spec["_dir"] = str(Path(spec["_path"]).parent) if "_path" in spec else "."
    return spec


def _speeds_ok(speeds, field):
    if speeds is None:
        return
    if not (len(speeds) == 3 and 0 < speeds[0] < speeds[1] and float(speeds[2]).is_integer()
            and speeds[2] >= 2) and not (len(speeds) >= 2 and all(v > 0 for v in speeds)):
        raise InputError(field, speeds, "[start, stop, count] airspeeds (m/s) or a list of speeds")


def _values(value, field):
    """Grid values: a list of numbers or ``{start, stop, count}`` / ``{start, stop, step}``."""
    if isinstance(value, dict):
        check_table(value, {"start": NUMBER, "stop": NUMBER, "count": INTEGER, "step": NUMBER},
                    field + " ")
        if "start" not in value or "stop" not in value or ("count" in value) == ("step" in value):
            raise InputError(field, value, "{start, stop, count} or {start, stop, step}")
        a, b = float(value["start"]), float(value["stop"])
        if "count" in value:
            n = value["count"]
            if not 1 <= n <= MAX_CASES:
                raise InputError(f"{field}.count", n, f"an integer from 1 to {MAX_CASES}")
            return [a] if n == 1 else [a + (b - a) * i / (n - 1) for i in range(n)]
        step = float(value["step"])
        if not step > 0 or (b - a) / step > MAX_CASES:
            raise InputError(f"{field}.step", step, "a positive step giving at most "
                                                     f"{MAX_CASES} values")
        n = int(math.floor((b - a) / step + 1e-9)) + 1
        return [a + i * step for i in range(max(n, 0))]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not value:
        raise InputError(field, value, "a non-empty list of numbers or {start, stop, count}")
    for i, v in enumerate(value):
        if not isinstance(v, str):
            check_value(v, NUMBER, f"{field}[{i}]")
    return [v if isinstance(v, str) else float(v) for v in value]


def expand_cases(spec):
    """The cases of a study: ``[{input: value, ...}, ...]`` (grid product first, then ``[[case]]``).

    Grid axes vary in the order written, the last fastest. Values are floats (strings allowed for
    labels such as a control-surface name).
    """
    file = _where(spec)
    grid = spec.get("grid", {})
    axes = [(k, _values(v, f"{file}: [grid].{k}")) for k, v in grid.items()]
    total = math.prod(len(v) for _, v in axes) if axes else 0
    if total > MAX_CASES:
        raise InputError(f"{file}: [grid]", f"{total} cases", f"at most {MAX_CASES} cases")
    cases = [dict(zip([k for k, _ in axes], combo))
             for combo in itertools.product(*[v for _, v in axes])] if axes else []
    names = [k for k, _ in axes]
    listed = spec.get("case", [])
    if not isinstance(listed, list) or not all(isinstance(c, dict) for c in listed):
        raise InputError(f"{file}: case", listed, "an array of tables [[case]]")
    for i, c in enumerate(listed):
        row = {}
        for k, v in c.items():
            if not isinstance(v, str):
                check_value(v, NUMBER, f"{file}: [[case]] {i}.{k}")
            row[k] = v if isinstance(v, str) else float(v)
        if names and sorted(row) != sorted(names):
            raise InputError(f"{file}: [[case]] {i}", sorted(row),
                             f"the same inputs as the other cases {sorted(names)}")
        names = names or list(row)
        cases.append(row)
    return cases


def _canon(obj):
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def case_id(inputs):
    """A stable id of a case: a hash of its inputs (floats by their exact repr)."""
    return hashlib.sha1(_canon(inputs).encode()).hexdigest()[:16]


def study_hash(spec):
    """Hash of what the cases compute (problem, pipeline, step options, input mapping, batching).

    The grid, the case list, plots and descriptions are left out: a study can grow by new cases
    and resume into the same store.
    """
    core = {k: v for k, v in spec.items() if k not in _NOT_HASHED}
    return hashlib.sha1(_canon(core).encode()).hexdigest()[:16]


class Batch:
    """One task: consecutive cases of one chain (warm-started in turn when ``warm``).

    Attributes
    ----------
    index : int
        Position in the plan (tasks are submitted in this order).
    cases : list of (int, str, dict)
        ``(case index, case id, inputs)`` in run order.
    warm : bool
        Whether each case starts from the previous one of the batch.
    """

    __slots__ = ("index", "cases", "warm")

    def __init__(self, index, cases, warm):
        self.index, self.cases, self.warm = index, cases, warm

    def __len__(self):
        return len(self.cases)

    def __repr__(self):
        return f"Batch({self.index}, {len(self.cases)} cases, warm={self.warm})"

    def to_tuple(self):
        return (self.index, self.cases, self.warm)


def plan(spec, cases=None):
    """Cut the study's cases into :class:`Batch` es: chains along ``continuation`` kept together.

    Without continuation, consecutive cases form batches of ``batch``. With it, the cases sharing
    every other input form a chain sorted by the continuation input; a chain longer than ``batch``
    is cut into pieces, each starting from the problem's own guess. The plan depends on the study
    only, never on the executor.
    """
    cases = expand_cases(spec) if cases is None else cases
    size = int(spec.get("batch", DEFAULT_BATCH))
    cont = spec.get("continuation")
    indexed = [(i, case_id(c), c) for i, c in enumerate(cases)]
    chains = []
    if cont is None:
        chains = [indexed]
    else:
        groups = {}
        for item in indexed:
            key = _canon({k: v for k, v in item[2].items() if k != cont})
            groups.setdefault(key, []).append(item)
        for items in groups.values():
            chains.append(sorted(items, key=lambda it: (it[2][cont], it[0])))
    batches = []
    for chain in chains:
        for s in range(0, len(chain), size):
            batches.append(Batch(len(batches), chain[s:s + size], cont is not None))
    return batches
