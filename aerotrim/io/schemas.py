"""The known tables and keys of every problem kind, and the physical checks run before building.

:func:`validate_problem` is called by :func:`aerotrim.problems.read_problem` on every parsed
problem file, before the kind's builder sees it, so a typo (``[aeroo]``, ``minimize``,
``Ixy``) or impossible data (an inertia tensor that is not positive definite, ``inf`` stiffness,
``nan`` coefficients, both ``e`` and ``x_theta``) is refused with one line naming the file, the
table and the key. Legal but odd data warns (:func:`aerotrim.errors.warn_input`).

A builder module may extend its schema by defining ``PROBLEM_SCHEMA`` (a dict of extra top-level
keys in the format of :mod:`aerotrim.io.tables`); it is merged into the one here.
"""

from __future__ import annotations

import copy
import importlib

import numpy as np

from ..errors import InputError, warn_input
from .tables import (ANY, ARRAY, ARRAY_INF, BOOL_OR_NUMBER, BOOLEAN, INTEGER, NUMBER, NUMBER_INF,
                     STRING, STRINGS, Free, check_table, join)

__all__ = ["SCHEMAS", "validate_problem", "schema_for", "CONDITION_FIELDS"]

_COMMON = {"kind": STRING, "name": STRING, "description": STRING}

from ..aircraft.stability_derivatives import AERO_COEFFICIENTS as _AERO_COEFFICIENTS  # one list
_LIMITS = tuple(f"{c}_{s}" for c in ("elevator", "aileron", "rudder", "throttle", "alpha")
                for s in ("min", "max"))

RIGID_AIRCRAFT = dict(_COMMON, attitude=STRING,
                      mass={k: NUMBER for k in ("mass", "Ixx", "Iyy", "Izz", "Ixz")},
                      geometry={k: NUMBER for k in ("S", "cbar", "b")},
                      propulsion={"thrust_max": NUMBER},
                      aero={k: NUMBER for k in _AERO_COEFFICIENTS},
                      limits={k: NUMBER for k in _LIMITS},
                      trim={"speed": NUMBER, "altitude": NUMBER})

_SECTION_KEYS = {k: NUMBER for k in ("a", "e", "x_theta", "mu", "r2", "sigma", "semichord",
                                     "omega_theta", "density", "lift_slope", "mach")}
TYPICAL_SECTION = dict(_COMMON, **_SECTION_KEYS, speeds=ARRAY, section=_SECTION_KEYS,
                       flap={k: NUMBER for k in ("hinge", "x_beta", "r2_beta", "omega_ratio")})

CLAMPED_WING = dict(
    _COMMON, **{k: NUMBER for k in ("semi_span", "chord", "elastic_axis", "center_of_gravity",
                                    "mass_per_length", "inertia_per_length", "EI", "GJ",
                                    "EI_chord", "density", "lift_slope", "mach", "tip_loss",
                                    "damping_ratio")},
    n_elements=INTEGER, n_modes=INTEGER, speeds=ARRAY,
    flap={k: NUMBER for k in ("start", "end", "hinge")},
    point_mass=[{k: NUMBER for k in ("y", "mass", "offset", "inertia")}])

_MEMBER_AERO = dict({k: NUMBER for k in ("chord", "ref_axis", "cl_alpha", "cl0", "cd0", "cm0",
                                          "cl_delta", "cm_delta", "tip_loss", "cm_alpha")},
                    alpha_stall=NUMBER_INF, alpha_stall_deg=NUMBER_INF, inflow_states=INTEGER,
                    speed_of_sound=NUMBER_INF, force_direction=STRING)
_SECTION_TABLE = dict({k: NUMBER for k in ("EA", "GJ", "EI_flap", "EI_chord", "mass", "inertia",
                                            "inertia_flap", "inertia_chord", "damping_ratio")},
                      stiffness=ARRAY, cg=ARRAY)
#: [[member.element]]: one table per element overriding the member's section and aero keys
_ELEMENT = dict(_SECTION_TABLE, aero={k: v for k, v in _MEMBER_AERO.items() if k != "inflow_states"})
_MEMBER = dict(_SECTION_TABLE, **{k: NUMBER for k in ("length", "sweep", "sweep_deg", "dihedral",
                                                       "dihedral_deg", "twist", "twist_deg")},
               name=STRING, elements=INTEGER, parent=STRING, parent_node=INTEGER, side=STRING,
               initial_strain=ARRAY, aero=_MEMBER_AERO, element=[_ELEMENT])
FLEXIBLE_WING = dict(
    _COMMON, speeds=ARRAY, elements=INTEGER, inflow_states=INTEGER, quadrature=INTEGER,
    tip_member=STRING,
    flight={"speed": NUMBER, "density": NUMBER, "root_angle": NUMBER, "root_angle_deg": NUMBER,
            "gravity": BOOL_OR_NUMBER},
    member=[_MEMBER],
    lumped_mass=[{"member": STRING, "node": INTEGER, "mass": NUMBER, "offset": ARRAY,
                  "inertia": ARRAY}],
    point_load=[{"member": STRING, "node": INTEGER, "force": ARRAY, "moment": ARRAY,
                 "offset": ARRAY, "follower": BOOLEAN}])

#: the fields of each trim condition usable in a manoeuvre's [start] / [end]
CONDITION_FIELDS = {
    "LevelFlight": ("speed", "altitude", "heading"),
    "Climb": ("speed", "altitude", "climb_angle", "heading"),
    "Turn": ("speed", "altitude", "climb_angle", "heading", "bank_angle", "load_factor"),
    "PullUp": ("speed", "altitude", "climb_angle", "heading", "load_factor"),
    "Equilibrium": (),
}
_BOUNDARY = dict({k: NUMBER for k in ("speed", "altitude", "climb_angle", "heading", "bank_angle",
                                       "load_factor")},
                 condition=STRING, free=STRINGS, values=Free(NUMBER))
MANOEUVRE = dict(
    _COMMON, model=STRING, final_time=ANY, time_guess=NUMBER, time_bounds=ARRAY,
    parameters=Free(NUMBER), start=_BOUNDARY, end=_BOUNDARY,
    bounds=Free(ARRAY_INF), rate_bounds=Free(ARRAY), derivative_bounds=Free(ANY),
    scales=Free(NUMBER),
    waypoint=[{"fraction": NUMBER, "signal": STRING, "lower": NUMBER, "upper": NUMBER}],
    objective={"minimise": STRING, "effort": Free(NUMBER), "rate_effort": Free(NUMBER)},
    method={"type": STRING, "intervals": INTEGER, "degree": INTEGER, "scheme": STRING,
            "integrator": STRING, "substeps": INTEGER, "ipopt": Free(ANY)})

#: kind -> schema of its problem file
SCHEMAS = {"rigid_aircraft": RIGID_AIRCRAFT, "typical_section": TYPICAL_SECTION,
           "clamped_wing": CLAMPED_WING, "flexible_wing": FLEXIBLE_WING, "manoeuvre": MANOEUVRE}

#: kind -> module whose optional ``PROBLEM_SCHEMA`` extends the schema
_MODULES = {"rigid_aircraft": "aerotrim.aircraft.rigid",
            "typical_section": "aerotrim.structures.typical_section",
            "clamped_wing": "aerotrim.structures.clamped_wing",
            "flexible_wing": "aerotrim.beam.flexible_wing", "manoeuvre": "aerotrim.ocp.spec"}


def schema_for(kind, module=None):
    """The schema of a problem kind, or None when it has none.

    The builder module's ``PROBLEM_SCHEMA`` (``module`` or the known one of the kind) is merged
    into the schema here; for a kind without a schema here it is the whole schema (``kind``,
    ``name`` and ``description`` are added).
    """
    schema = SCHEMAS.get(kind)
    module = module or _MODULES.get(kind)
    extra = None
    if module:
        try:
            extra = getattr(importlib.import_module(module), "PROBLEM_SCHEMA", None)
        except ImportError:
            extra = None
    if schema is None:
        return dict(_COMMON, **extra) if extra else None
    if extra:
        schema = copy.deepcopy(schema)
        for key, spec in extra.items():
            if isinstance(spec, dict) and isinstance(schema.get(key), dict):
                schema[key].update(spec)
            else:
                schema[key] = spec
    return schema


# ---------------------------------------------------------------------- physical checks
def _rigid(data, file):
    mass = data.get("mass", {})
    if not isinstance(mass, dict) or not all(k in mass for k in ("Ixx", "Iyy", "Izz")):
        return
    ixx, iyy, izz = (float(mass[k]) for k in ("Ixx", "Iyy", "Izz"))
    ixz = float(mass.get("Ixz", 0.0))
    where = f"{file}: [mass]"
    for k, v in (("Ixx", ixx), ("Iyy", iyy), ("Izz", izz)):
        if not v > 0:
            raise InputError(join(where, k), v, "a positive moment of inertia in kg m^2")
    if not ixx * izz - ixz ** 2 > 0:
        raise InputError(join(where, "Ixz"), ixz,
                         f"|Ixz| < sqrt(Ixx Izz) = {np.sqrt(ixx * izz):.6g} kg m^2 (the inertia "
                         "tensor must be positive definite)")
    tensor = np.array([[ixx, 0.0, -ixz], [0.0, iyy, 0.0], [-ixz, 0.0, izz]])
    principal = np.linalg.eigvalsh(tensor)
    diagonal = {"Ixx": ixx, "Iyy": iyy, "Izz": izz}
    for name, value in diagonal.items():
        others = [v for n, v in diagonal.items() if n != name]
        if ixz == 0.0 and value > sum(others) * (1 + 1e-9):
            rest = [n for n in ("Ixx", "Iyy", "Izz") if n != name]
            raise InputError(join(where, name), value,
                             f"at most {rest[0]} + {rest[1]} = {sum(others):.6g} kg m^2 (triangle "
                             "inequality of the principal moments of inertia)")
    if principal.max() > (principal.sum() - principal.max()) * (1 + 1e-9):
        raise InputError(where, {k: mass[k] for k in ("Ixx", "Iyy", "Izz", "Ixz") if k in mass},
                         "principal moments of inertia satisfying the triangle inequality "
                         f"(principal moments {', '.join(f'{p:.6g}' for p in principal)} kg m^2)")
    thrust = data.get("propulsion", {}).get("thrust_max") if isinstance(data.get("propulsion"), dict) else None
    if thrust is not None and thrust == 0:
        warn_input(f"{file}: [propulsion].thrust_max = 0: the aircraft has no thrust, so level "
                   "flight and climbs cannot be trimmed (only descents)")
    aero = data.get("aero", {})
    if isinstance(aero, dict):
        if aero.get("CL0", 0.0) == 0 and aero.get("CL_alpha", 0.0) == 0:
            warn_input(f"{file}: [aero] CL0 and CL_alpha are both 0 (or missing): the aircraft makes "
                       "no lift and cannot be trimmed in flight")
        elif aero.get("Cm_alpha", 0.0) > 0:
            warn_input(f"{file}: [aero].Cm_alpha = {aero['Cm_alpha']:g} > 0: statically unstable "
                       "in pitch (legal, but check the sign)")


def _typical_section(data, file):
    t = dict(data.get("section", {}) if isinstance(data.get("section"), dict) else {})
    for k, v in data.items():
        if k in _SECTION_KEYS:
            if k in t:
                raise InputError(f"{file}: {k}", v, f"given once (it is also in [section]: {t[k]!r})")
            t[k] = v
    if "e" in t and "x_theta" in t:
        a = t.get("a")
        implied = f"; e - a = {t['e'] - a:g}" if isinstance(a, (int, float)) else ""
        raise InputError(f"{file}: e", t["e"],
                         f"either e or x_theta, not both (x_theta = e - a: x_theta = {t['x_theta']:g}"
                         f"{implied})")
    a = t.get("a")
    x = t.get("x_theta", t["e"] - a if "e" in t and isinstance(a, (int, float)) else None)
    r2 = t.get("r2")
    if isinstance(x, (int, float)) and isinstance(r2, (int, float)) and r2 > 0 and not r2 > x ** 2:
        raise InputError(f"{file}: r2", r2, f"r2 > x_theta^2 = {x ** 2:.6g} (the radius of gyration "
                         "about the elastic axis exceeds the CG offset: positive-definite mass)")
    mu = t.get("mu")
    if isinstance(mu, (int, float)) and 0 < mu < 1:
        warn_input(f"{file}: mu = {mu:g} < 1: the section is lighter than the air it displaces "
                   "(legal, but check mu = m / (pi rho b^2))")


def _clamped_wing(data, file):
    for key in ("elastic_axis", "center_of_gravity"):
        v = data.get(key)
        if isinstance(v, (int, float)) and not 0 < v < 1:
            raise InputError(f"{file}: {key}", v, "a fraction of the chord from the leading edge, 0 < x < 1")
    m, i = data.get("mass_per_length"), data.get("inertia_per_length")
    ea, cg, c = data.get("elastic_axis"), data.get("center_of_gravity"), data.get("chord")
    if all(isinstance(v, (int, float)) for v in (m, i, ea, cg, c)) and m > 0 and i > 0:
        need = m * ((cg - ea) * c) ** 2
        if not i > need:
            raise InputError(f"{file}: inertia_per_length", i,
                             f"more than mass_per_length ((cg - ea) chord)^2 = {need:.6g} kg m "
                             "(inertia about the elastic axis includes the CG offset)")


#: upper limits of counts in problem files (a typo such as 1e6 elements is refused, not allocated)
COUNT_LIMITS = {"n_elements": 5000, "elements": 5000, "n_modes": 1000, "inflow_states": 100,
                "quadrature": 10, "intervals": 100000, "degree": 20, "substeps": 1000}
MAX_SPEEDS = 100000


def _counts(table, where):
    """Check the counts of ``table`` and its sub-tables against :data:`COUNT_LIMITS`."""
    for key, value in table.items():
        field = join(where, key)
        if key in COUNT_LIMITS and isinstance(value, int) and not 1 <= value <= COUNT_LIMITS[key]:
            raise InputError(field, value, f"an integer from 1 to {COUNT_LIMITS[key]}")
        if key == "speeds" and isinstance(value, list) and len(value) == 3 \
                and isinstance(value[2], (int, float)) and not value[2] <= MAX_SPEEDS:
            raise InputError(field, value, f"[start, stop, count] with count <= {MAX_SPEEDS}")
        if isinstance(value, dict):
            _counts(value, f"{where}[{key}]" if where.endswith(": ") else f"{where}.{key}")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for i, item in enumerate(value):
                _counts(item, f"{where}[[{key}]] {i}")


def _finite(table, where):
    """No NaN anywhere, and no inf, in a table of a kind without a schema."""
    import math
    for key, value in table.items():
        field = join(where, key)
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError(field, value, "a finite number")
        if isinstance(value, dict):
            _finite(value, f"{where}[{key}]" if where.endswith(": ") else f"{where}.{key}")
        elif isinstance(value, list):
            for i, v in enumerate(value):
                if isinstance(v, dict):
                    _finite(v, f"{where}[[{key}]] {i}")
                elif isinstance(v, float) and not math.isfinite(v):
                    raise InputError(f"{field}[{i}]", v, "a finite number")


_PHYSICAL = {"rigid_aircraft": _rigid, "typical_section": _typical_section,
             "clamped_wing": _clamped_wing}


def validate_problem(data, file, module=None):
    """Check a parsed problem dict of a known kind: known tables and keys, types, physics.

    Parameters
    ----------
    data : dict
        The parsed TOML (``kind`` and ``name`` present).
    file : str
        The file name used in messages (``"navion.toml"``).
    module : str, optional
        The builder module of the kind (its ``PROBLEM_SCHEMA`` extends or gives the schema).

    A kind with no schema (here or in its builder module) is only checked for finite numbers.
    """
    kind = data.get("kind")
    schema = schema_for(kind, module)
    if schema is None:
        _finite(data, f"{file}: ")
        return data
    check_table(data, schema, f"{file}: ")
    _counts(data, f"{file}: ")
    name = data.get("name")
    if isinstance(name, str) and (not name.strip() or any(c in name for c in '/\\\0:*?"<>|')):
        raise InputError(f"{file}: name", name,
                         "a plain name (used in output file names: no slashes or special characters)")
    check = _PHYSICAL.get(kind)
    if check is not None:
        check(data, file)
    return data
