"""Problem files of ``kind = "flexible_aircraft"``: a free-flying flexible aircraft.

The reference point O (origin of the body frame B) is the start of the root members (for a flying
wing the wing centre on the beam reference axis); body axes x forward, y right, z down.
Lengths m, masses kg, angles rad (or ``*_deg``), forces N::

    kind = "flexible_aircraft"
    name = "helios"
    attitude = "quaternion"            # or "euler"
    payload = 0.0                      # default of the payload parameter (kg)
    elements = 4                       # optional: elements of every member
    inflow_states = 0                  # optional: Peters states of every lifting member
    damping_ratio = 0.01               # optional: structural damping C = damping_ratio * K of
                                       # every member (s), instead of the members' own
    tip_member = "right_outer"
    [trim]   speed = 12.192, altitude = 0.0
    [body]   mass, cg = [x, y, z], inertia = [Ixx, Iyy, Izz] or 3x3   (a rigid centre body at O)
    [[member]]      as kind = "flexible_wing" (name, length, elements, EA, GJ, EI_flap, EI_chord,
                    mass, inertia_chord, inertia_flap, cg, parent, side, sweep/dihedral/twist[_deg],
                    [member.aero] chord, ref_axis, cl_alpha, cd0, cm0, cl_delta, cm_delta, ...)
    [[lumped_mass]] member, node, mass, offset = [x, y, z] (local beam axes), inertia
    [[rigid_part]]  name, member, node, mass, mass_offset = [x, y, z] (body axes), inertia,
                    length, span_direction = [x, y, z] (body axes), payload = true|false,
                    [rigid_part.aero] chord, ref_axis, cl_alpha, cd0, cm0
    [[engine]]      name, member, node, thrust_max, groups = {throttle = 1.0, yaw = -1.0}
    [[control]]     name, gains = {member = gain}, min, max (rad)  (default: one "flap")
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..io.tables import ARRAY, BOOLEAN, INTEGER, NUMBER, NUMBER_INF, STRING, Free
from ..problems import number, section
from ..beam.members import Aerofoil, LumpedMass, Member, Section
from ..beam.structure import BeamStructure
from .flexible import ControlGroup, Engine, FlexibleAircraft, RigidPart

__all__ = ["from_problem", "PROBLEM_SCHEMA"]

_AERO = dict({k: NUMBER for k in ("chord", "ref_axis", "cl_alpha", "cl0", "cd0", "cm0",
                                  "cl_delta", "cm_delta", "tip_loss")},
             alpha_stall=NUMBER_INF, alpha_stall_deg=NUMBER_INF, inflow_states=INTEGER,
             speed_of_sound=NUMBER_INF)
_MEMBER = dict({k: NUMBER for k in ("length", "EA", "GJ", "EI_flap", "EI_chord", "mass",
                                    "inertia_flap", "inertia_chord", "damping_ratio", "sweep",
                                    "sweep_deg", "dihedral", "dihedral_deg", "twist", "twist_deg")},
               name=STRING, elements=INTEGER, stiffness=ARRAY, cg=ARRAY, parent=STRING,
               parent_node=INTEGER, side=STRING, initial_strain=ARRAY, aero=_AERO)

#: the whole schema of the kind (merged with kind, name, description by aerotrim.io.schemas)
PROBLEM_SCHEMA = {
    "attitude": STRING, "payload": NUMBER, "elements": INTEGER, "inflow_states": INTEGER,
    "damping_ratio": NUMBER,
    "quadrature": INTEGER, "tip_member": STRING, "gravity": NUMBER,
    "trim": {"speed": NUMBER, "altitude": NUMBER},
    "body": {"mass": NUMBER, "cg": ARRAY, "inertia": ARRAY},
    "member": [_MEMBER],
    "lumped_mass": [{"member": STRING, "node": INTEGER, "mass": NUMBER, "offset": ARRAY,
                     "inertia": ARRAY}],
    "rigid_part": [{"name": STRING, "member": STRING, "node": INTEGER, "mass": NUMBER,
                    "mass_offset": ARRAY, "inertia": ARRAY, "length": NUMBER,
                    "span_direction": ARRAY, "payload": BOOLEAN, "aero": _AERO}],
    "engine": [{"name": STRING, "member": STRING, "node": INTEGER, "thrust_max": NUMBER,
                "groups": Free(NUMBER)}],
    "control": [{"name": STRING, "gains": Free(NUMBER), "min": NUMBER, "max": NUMBER,
                 "min_deg": NUMBER, "max_deg": NUMBER}],
}


def _angle(t, key, where, default=0.0):
    if key + "_deg" in t:
        if key in t:
            raise InputError(f"{where}.{key}", t[key], f"either {key} or {key}_deg, not both")
        return float(np.radians(number(t, key + "_deg", where)))
    return number(t, key, where, default=default)


def _aerofoil(a, where, inflow=None):
    return Aerofoil(chord=number(a, "chord", where, positive=True),
                    ref_axis=number(a, "ref_axis", where, default=0.5),
                    cl_alpha=number(a, "cl_alpha", where, default=2 * np.pi),
                    cl0=number(a, "cl0", where, default=0.0), cd0=number(a, "cd0", where, default=0.0),
                    cm0=number(a, "cm0", where, default=0.0),
                    cl_delta=number(a, "cl_delta", where, default=0.0),
                    cm_delta=number(a, "cm_delta", where, default=0.0),
                    alpha_stall=_angle(a, "alpha_stall", where, default=np.inf),
                    inflow_states=int(inflow if inflow is not None else a.get("inflow_states", 0)),
                    tip_loss=number(a, "tip_loss", where, default=0.0, nonnegative=True),
                    speed_of_sound=number(a, "speed_of_sound", where, default=np.inf, positive=True))


def _member(t, i, elements, inflow, damping=None):
    if "name" not in t:
        raise InputError(f"member[{i}].name", None, "a member name")
    where = f"member {t['name']}"
    if "stiffness" in t:
        K = np.asarray(t["stiffness"], float)
    else:
        K = np.diag([number(t, "EA", where, default=1e9, positive=True)]
                    + [number(t, k, where, positive=True) for k in ("GJ", "EI_flap", "EI_chord")])
    inertia = (number(t, "inertia_chord", where, default=0.0, nonnegative=True),
               number(t, "inertia_flap", where, default=0.0, nonnegative=True), 0.0)
    if damping is None:
        damping = number(t, "damping_ratio", where, default=0.0, nonnegative=True)
    sec = Section(K, number(t, "mass", where, nonnegative=True), tuple(t.get("cg", (0.0, 0.0))),
                  inertia, damping * K)
    aero = _aerofoil(section(t, "aero"), where + ".aero", inflow) if "aero" in t else None
    mem = Member(t["name"], number(t, "length", where, positive=True),
                 elements if elements is not None else t.get("elements", 4), sec,
                 parent=t.get("parent"), parent_node=int(t.get("parent_node", -1)),
                 side=t.get("side", "right"), sweep=_angle(t, "sweep", where),
                 dihedral=_angle(t, "dihedral", where), twist=_angle(t, "twist", where),
                 initial_strain=np.asarray(t.get("initial_strain", np.zeros(4)), float))
    return mem, aero


def from_problem(data):
    """Build a :class:`~aerotrim.aircraft.flexible.FlexibleAircraft` from a parsed problem dict.

    Top-level overrides (``at.load("helios", elements=8, inflow_states=4)``): ``elements`` (every
    member), ``inflow_states`` (every lifting member), ``damping_ratio`` (s: stiffness-proportional
    structural damping ``C = damping_ratio * K`` of every member, which gives a mode of frequency
    omega the structural damping ratio ``damping_ratio * omega / 2``), ``quadrature``,
    ``payload``, ``attitude``.
    """
    members = data.get("member")
    if not isinstance(members, list) or not members:
        raise InputError("[[member]]", members, "at least one [[member]] table")
    elements = data.get("elements")
    inflow = data.get("inflow_states")
    top = str(data.get("name", "flexible_aircraft"))      # where a top-level key is reported
    damping = (number(data, "damping_ratio", top, nonnegative=True)
               if "damping_ratio" in data else None)
    built, aero = [], {}
    for i, t in enumerate(members):
        m, a = _member(dict(t), i, elements, inflow, damping)
        built.append(m)
        if a is not None:
            aero[m.name] = a
    names = [m.name for m in built]

    def member_ref(t, where):
        name = t.get("member")
        if name not in names:
            raise InputError(f"{where}.member", name, f"one of the members {names}")
        return name

    lumped = []
    for j, t in enumerate(data.get("lumped_mass", [])):
        where = f"lumped_mass[{j}]"
        J = np.asarray(t.get("inertia", (0.0, 0.0, 0.0)), float)
        lumped.append(LumpedMass(member_ref(t, where), int(t.get("node", -1)),
                                 number(t, "mass", where, nonnegative=True),
                                 np.asarray(t.get("offset", (0.0, 0.0, 0.0)), float),
                                 np.diag(J) if J.ndim == 1 else J))
    st = BeamStructure(built, lumped, quadrature=int(data.get("quadrature", 2)))
    parts = []
    for j, t in enumerate(data.get("rigid_part", [])):
        where = f"rigid_part {t.get('name', j)}"
        pa = _aerofoil(section(t, "aero"), where + ".aero", 0) if "aero" in t else None
        parts.append(RigidPart(str(t.get("name", f"part{j}")), member_ref(t, where),
                               int(t.get("node", -1)), number(t, "mass", where, default=0.0,
                                                              nonnegative=True),
                               tuple(t.get("mass_offset", (0.0, 0.0, 0.0))),
                               np.asarray(t.get("inertia", (0.0, 0.0, 0.0)), float),
                               number(t, "length", where, default=0.0, nonnegative=True), pa,
                               tuple(t.get("span_direction", (0.0, 0.0, 1.0))),
                               bool(t.get("payload", False))))
    engines = []
    for j, t in enumerate(data.get("engine", [])):
        where = f"engine {t.get('name', j)}"
        engines.append(Engine(str(t.get("name", f"engine{j}")), member_ref(t, where),
                              int(t.get("node", -1)),
                              number(t, "thrust_max", where, positive=True),
                              {k: float(v) for k, v in t.get("groups", {"throttle": 1.0}).items()}))
    groups = None
    if "control" in data:
        groups = []
        for j, t in enumerate(data["control"]):
            where = f"control {t.get('name', j)}"
            gains = {k: float(v) for k, v in t.get("gains", {}).items()}
            for k in gains:
                if k not in aero:
                    raise InputError(f"{where}.gains", k, f"a lifting member ({', '.join(aero)})")
            groups.append(ControlGroup(str(t.get("name", f"control{j}")), gains,
                                       _angle(t, "min", where, default=-np.inf),
                                       _angle(t, "max", where, default=np.inf)))
    body = None
    if "body" in data:
        b = section(data, "body")
        body = {"mass": number(b, "mass", "body", nonnegative=True),
                "cg": np.asarray(b.get("cg", (0.0, 0.0, 0.0)), float),
                "inertia": np.asarray(b.get("inertia", (0.0, 0.0, 0.0)), float)}
    tr = section(data, "trim", required=False)
    ac = FlexibleAircraft(st, aero, parts, engines, groups, body=body,
                          payload=number(data, "payload", top, default=0.0, nonnegative=True),
                          attitude=data.get("attitude", "quaternion"),
                          gravity=number(data, "gravity", top, default=9.80665, positive=True),
                          speed_scale=number(tr, "speed", "trim", default=10.0, positive=True),
                          tip_member=data.get("tip_member"), name=data.get("name", "flexible_aircraft"),
                          description=data.get("description", ""))
    ac.trim_speed = tr.get("speed")
    ac.trim_altitude = tr.get("altitude", 0.0)
    return ac
