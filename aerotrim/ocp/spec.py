"""Manoeuvre problem files (``kind = "manoeuvre"``): TOML -> :class:`Manoeuvre`.

A spec names the model, the start (a trim condition or state values), the end (a trim
condition, with the states it leaves free), bounds, rate limits, waypoints, the objective and
the discretisation::

    kind = "manoeuvre"
    name = "navion_pullup"
    model = "navion"
    final_time = "free"          # or a time in s
    time_guess = 2.0             # s

    [start]                      # start in this trim
    condition = "LevelFlight"
    speed = 53.64                # m/s
    altitude = 200.0             # m

    [end]                        # end in this trim
    condition = "Climb"
    speed = 53.64
    altitude = 200.0
    climb_angle = 0.1745         # rad
    free = ["north", "east", "altitude"]

    [bounds]                     # states, controls or outputs: [lower, upper] (SI, rad)
    load_factor = [0.0, 3.5]
    [rate_bounds]                # controls: [lower, upper] in unit/s
    elevator = [-1.0, 1.0]
    [derivative_bounds]          # optional, smooth controls: unit/s^2 (acceleration), /s^3
    elevator = { jerk = [-5.0, 5.0] }   # (jerk), /s^4 (snap); the highest one is the decision
    [scales]                     # optional: typical magnitudes (NLP scaling, defect units)
    "*_ext" = 2e-7               # a state or control name, or a pattern over them
    [[waypoint]]                 # a constraint at t = fraction T
    fraction = 0.5
    signal = "phi"
    lower = 1.047

    [model_options]              # optional: top-level keys of the model's problem file
    elements = 2                 # replaced before building it (checked by the model's schema)

    [objective]
    minimise = "time"            # or "effort"
    effort = { elevator = 0.01 } # integral of weighted (u - u_trim)^2 added to the objective
    rate_effort = { elevator = 0.001 }

    [method]
    type = "collocation"         # or "multiple_shooting"
    intervals = 100
    degree = 3
    scheme = "radau"             # or "legendre"; multiple shooting: integrator = "rk4"|"cvodes"|"idas"

``from_problem`` returns the :class:`Manoeuvre` with ``.method`` set to the discretisation, so
``at.load("manoeuvres/navion_pullup").solve()`` runs the spec as written.

Every table and key is known (:data:`aerotrim.io.schemas.MANOEUVRE`): a misspelt one
(``[bound]``, ``minimize``, ``final_tme``) is an error with the closest valid name, never a
silently dropped bound or objective. The fields of ``[start]``/``[end]`` are checked against the
named condition (``bank_angle`` is refused for ``LevelFlight``).
"""

from __future__ import annotations

from pathlib import Path

from .. import conditions as _conditions
from ..errors import InputError, UnknownNameError
from ..io.tables import ANY, Free
from ..problems import number, section
from .manoeuvre import Manoeuvre
from .methods import Collocation, MultipleShooting

__all__ = ["from_problem", "condition_from_table", "method_from_table", "PROBLEM_SCHEMA"]

#: keys of a manoeuvre spec beyond :data:`aerotrim.io.schemas.MANOEUVRE`: ``[model_options]``
#: holds overrides of the model file's top-level keys (validated by the model's own schema)
PROBLEM_SCHEMA = {"model_options": Free(ANY)}

_CONDITIONS = {name: getattr(_conditions, name)
               for name in ("LevelFlight", "Climb", "Turn", "PullUp", "Equilibrium")}
_START_KEYS = ("condition", "free", "values")


def _where(data, key):
    return f"{Path(data.get('_path', 'manoeuvre')).name}: [{key}]"


def condition_from_table(table, where):
    """A flight condition object from a ``condition = "Name"`` table and its keyword fields."""
    from ..io.schemas import CONDITION_FIELDS
    name = table.get("condition")
    if name not in _CONDITIONS:
        import difflib
        close = difflib.get_close_matches(str(name), list(_CONDITIONS), n=1)
        raise InputError(f"{where}.condition", name,
                         (f"did you mean {close[0]!r}? " if close else "") + f"one of {sorted(_CONDITIONS)}")
    kwargs = {k: v for k, v in table.items() if k not in _START_KEYS}
    for k in kwargs:
        if k not in CONDITION_FIELDS[name]:
            raise UnknownNameError(where, k, list(CONDITION_FIELDS[name]) + list(_START_KEYS),
                                   f"field of {name}")
        number(kwargs, k, where)
    try:
        return _CONDITIONS[name](**{k: float(v) for k, v in kwargs.items()})
    except TypeError as exc:
        raise InputError(f"{where}", sorted(kwargs), f"the fields of {name} ({exc})") from None


def method_from_table(table, where="[method]"):
    """A :class:`Collocation` or :class:`MultipleShooting` from a ``[method]`` table."""
    kind = table.get("type", "collocation")
    intervals = table.get("intervals", 100)
    if isinstance(intervals, bool) or not isinstance(intervals, int) or not 1 <= intervals <= 100000:
        raise InputError(f"{where}.intervals", intervals, "an integer from 1 to 100000")
    own = {"collocation": ("degree", "scheme"), "multiple_shooting": ("integrator", "substeps")}
    table = {k: v for k, v in table.items() if k != "ipopt"}     # solver options: see ipopt_from_table
    if kind not in own:
        raise InputError(f"{where}.type", kind, "'collocation' or 'multiple_shooting'")
    for key in table:
        other = [k for k in own if k != kind][0]
        if key in own[other]:
            raise InputError(f"{where}.{key}", table[key],
                             f"no {key} with type = {kind!r} (it belongs to {other!r})")
    if kind == "collocation":
        return Collocation(intervals=intervals, degree=table.get("degree", 3),
                           scheme=table.get("scheme", "radau"))
    return MultipleShooting(intervals=intervals, integrator=table.get("integrator", "rk4"),
                            substeps=table.get("substeps", 1))


def ipopt_from_table(table, where="[method]"):
    """Ipopt options of a spec's ``[method].ipopt`` table (numbers and strings; Ipopt itself
    rejects an unknown option name, and the solve then fails with status Invalid_Option)."""
    opts = table.get("ipopt", {})
    if not isinstance(opts, dict):
        raise InputError(f"{where}.ipopt", opts, "a table of Ipopt options, e.g. { acceptable_tol = 1e-4 }")
    for key, value in opts.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise InputError(f"{where}.ipopt.{key}", value, "a number or a string")
    return dict(opts)


def _pair(value, field):
    if not (isinstance(value, list) and len(value) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        raise InputError(field, value, "[lower, upper] (numbers in SI units / rad)")
    return float(value[0]), float(value[1])


def _names(value, field):
    if not (isinstance(value, list) and all(isinstance(v, str) for v in value)):
        raise InputError(field, value, "a list of state names")
    return tuple(value)


def from_problem(data):
    """Build a :class:`Manoeuvre` (with ``.method``) from a parsed ``kind = "manoeuvre"`` spec."""
    from ..problems import load
    from ..trim import trim
    if not isinstance(data.get("model"), str):
        raise InputError(f"{_where(data, 'model')}", data.get("model"), "a model name or path")
    model_ref = data["model"]
    base = Path(data.get("_path", ".")).parent
    if model_ref.endswith(".toml") and not Path(model_ref).is_absolute():
        model_ref = str(base / model_ref)
    model = load(model_ref, **section(data, "model_options", required=False))
    final_time = data.get("final_time", "free")
    if isinstance(final_time, str) and final_time != "free":
        raise InputError(f"{Path(data.get('_path', 'manoeuvre')).name}: final_time", final_time, "'free' or a time in s")
    if final_time != "free":
        final_time = number(data, "final_time", "manoeuvre", positive=True)
    bounds = data.get("time_bounds", [1e-3, 1e4])
    params = section(data, "parameters", required=False)
    ocp = Manoeuvre(model, final_time=final_time, time_bounds=_pair(bounds, "time_bounds"),
                    parameters=params)
    ocp.name = data["name"]
    ocp.description = data.get("description", "")
    if "time_guess" in data:
        ocp.guess_final_time(number(data, "time_guess", "manoeuvre", positive=True))

    start = section(data, "start")
    if "condition" in start:
        # the start trim at the manoeuvre's own parameter values (as the OCP is solved)
        op = trim(model, condition_from_table(start, _where(data, "start")),
                  parameters=dict(params) if params else None)
        ocp.start(op, exclude=_names(start.get("free", []), "[start].free"))
        ocp.start_condition = op
    ocp.start(dict(section(start, "values", required=False)))

    end = section(data, "end", required=False)
    if "condition" in end:
        free = _names(end["free"], "[end].free") if "free" in end else None
        ocp.end(condition_from_table(end, _where(data, "end")), exclude=free)
    if end.get("values"):
        ocp.end(dict(section(end, "values")))

    for name, value in section(data, "scales", required=False).items():
        ocp.scale(name, value)
    for name, pair in section(data, "bounds", required=False).items():
        ocp.bound(name, *_pair(pair, f"[bounds].{name}"))
    for name, pair in section(data, "rate_bounds", required=False).items():
        ocp.rate_bound(name, *_pair(pair, f"[rate_bounds].{name}"))
    orders = {"acceleration": 2, "jerk": 3, "snap": 4}
    for name, table in section(data, "derivative_bounds", required=False).items():
        field = f"{_where(data, 'derivative_bounds')}.{name}"
        if not isinstance(table, dict) or not table:
            raise InputError(field, table, "a table of acceleration / jerk / snap = [lower, upper]")
        for key, pair in table.items():
            if key not in orders:
                raise UnknownNameError(field, key, list(orders), "derivative")
            ocp.derivative_bound(name, orders[key], *_pair(pair, f"{field}.{key}"))
    for i, wp in enumerate(data.get("waypoint", [])):
        where = f"[[waypoint]] {i}"
        if not isinstance(wp, dict) or not isinstance(wp.get("signal"), str):
            raise InputError(f"{where}.signal", wp, "a table with signal, fraction, lower/upper")
        ocp.waypoint(number(wp, "fraction", where), ocp.output(wp["signal"]),
                     lower=wp.get("lower"), upper=wp.get("upper"))

    obj = section(data, "objective", required=False)
    goal = obj.get("minimise", "time")
    if goal == "time":
        ocp.minimise_time()
    elif goal != "effort":
        raise InputError("[objective].minimise", goal, "'time' or 'effort'")
    effort = obj.get("effort")
    rate_effort = obj.get("rate_effort")
    if goal == "effort" or effort or rate_effort:
        if effort is not None and not isinstance(effort, dict):
            raise InputError("[objective].effort", effort, "a table control = weight")
        ocp.minimise_effort(weights=effort or ({} if rate_effort else None), rates=rate_effort)
    method = section(data, "method", required=False)
    ocp.method = method_from_table(method, _where(data, "method"))
    ocp.ipopt_options = ipopt_from_table(method, _where(data, "method"))
    return ocp
