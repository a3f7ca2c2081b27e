"""Design specs (``kind = "design"``) and the optimisation driver with database updates.

A spec names a clamped-wing problem, the design model, the design variables (spanwise gauges and,
optionally, control gains), the objective and the constraints (SI units)::

    kind = "design"
    name = "goland_min_mass"
    wing = "goland_wing"            # a clamped_wing problem (built-in name or path)
    objective = "mass"              # "mass" (minimise, kg) or "flutter_speed" (maximise, m/s)
    [flap]                          # optional (needed for gains): start, end (m), hinge (chord fraction)
    [model]                         # zones, modes, static_modes, lags, fit_speed (m/s),
                                    # structural_mass_fraction, structural_inertia_fraction
    [gauges]                        # lower, upper, start (dimensionless wall-thickness scales)
    [[gain]]                        # name, sensor_y (m), sensor_x (m aft of EA), lower, upper, start
    [constraints]                   # dive_speed V_D (m/s), flutter_margin (V_F >= margin V_D),
                                    # flutter_damping (zeta_req), flutter_speeds (count), omega_max
                                    # (rad/s), ks_rho, divergence_margin, gust_speed (m/s),
                                    # gust_sigma (m/s), gust_scale (m), gust_rolloff (rad/s),
                                    # root_bending_rms_max (N m),
                                    # gain_margin_db, phase_margin_deg, margin_speed (m/s),
                                    # control_effectiveness_min (flap, root bending, static),
                                    # effectiveness_speed (m/s, default V_D)
    [solver]                        # max_iter, tol, move_limit (relative per database cycle),
                                    # cycles, cycle_tol

The driver (:func:`run`) follows seed 004: the fixed-basis database is built at the current design,
Ipopt solves the design problem with exact gradients inside move limits (``|t - t_ref| <= move_limit
t_ref``), and the database is rebuilt at the new design while the design still moves by more than
``cycle_tol``; when a cycle's move is inside its move limit but not below half the previous one,
the move limit is set to half that move (so cycles alternating between two databases' optima
contract). The final design is then analysed independently (:func:`verify`): new modes of the FE
model and p-k flutter on the tabulated strip GAFs (open loop) or the rebuilt ASE state space (closed
loop), divergence from the rebuilt Q(0), the gust RMS from a database rebuilt at the final design.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.tables import INTEGER, NUMBER, STRING, check_table

__all__ = ["SPEC_SCHEMA", "read_spec", "build", "run", "verify"]

SPEC_SCHEMA = {
    "kind": STRING, "name": STRING, "description": STRING, "wing": STRING, "objective": STRING,
    "flap": {"start": NUMBER, "end": NUMBER, "hinge": NUMBER},
    "model": {"zones": INTEGER, "modes": INTEGER, "static_modes": INTEGER, "lags": INTEGER,
              "fit_speed": NUMBER, "structural_mass_fraction": NUMBER,
              "structural_inertia_fraction": NUMBER},
    "gauges": {"lower": NUMBER, "upper": NUMBER, "start": NUMBER},
    "gain": [{"name": STRING, "sensor_y": NUMBER, "sensor_x": NUMBER, "lower": NUMBER,
              "upper": NUMBER, "start": NUMBER}],
    "constraints": {"dive_speed": NUMBER, "flutter_margin": NUMBER, "flutter_damping": NUMBER,
                    "flutter_speeds": INTEGER, "omega_max": NUMBER, "ks_rho": NUMBER,
                    "divergence_margin": NUMBER, "gust_speed": NUMBER, "gust_sigma": NUMBER,
                    "gust_scale": NUMBER, "gust_rolloff": NUMBER, "root_bending_rms_max": NUMBER, "gain_margin_db": NUMBER,
                    "phase_margin_deg": NUMBER, "margin_speed": NUMBER,
                    "control_effectiveness_min": NUMBER, "effectiveness_speed": NUMBER},
    "solver": {"max_iter": INTEGER, "tol": NUMBER, "move_limit": NUMBER, "cycles": INTEGER,
               "cycle_tol": NUMBER},
}

_DEFAULTS = {
    "model": {"zones": 10, "modes": 20, "static_modes": 0, "lags": 6, "fit_speed": 120.0,
              "structural_mass_fraction": 0.5, "structural_inertia_fraction": 0.3},
    "gauges": {"lower": 0.3, "upper": 3.0, "start": 1.0},
    "constraints": {"flutter_margin": 1.15, "flutter_damping": 0.0, "flutter_speeds": 8,
                    "omega_max": 300.0, "ks_rho": 500.0, "divergence_margin": 1.15,
                    "gust_sigma": 1.0, "gust_scale": 762.0, "gust_rolloff": 200.0},
    "solver": {"max_iter": 100, "tol": 1e-7, "move_limit": 0.25, "cycles": 12, "cycle_tol": 0.005},
}


def _positive(table, key, where):
    v = table.get(key)
    if v is not None and not v > 0:
        raise InputError(f"{where}.{key}", v, "a positive number")


def read_spec(name):
    """Read and check a design spec (built-in name such as ``designs/goland_min_mass`` or a path);
    returns the dict with defaults filled in."""
    from ..problems import read_problem
    data = read_problem(name)
    file = Path(data["_path"]).name
    if data["kind"] != "design":
        raise InputError(f"{file}: kind", data["kind"], "'design' (an optimisation spec)")
    check_table(data, SPEC_SCHEMA, f"{file}: ")
    spec = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
    for tab, defaults in _DEFAULTS.items():
        spec[tab] = dict(defaults, **spec.get(tab, {}))
    spec.setdefault("objective", "mass")
    if spec["objective"] not in ("mass", "flutter_speed"):
        raise InputError(f"{file}: objective", spec["objective"], "'mass' or 'flutter_speed'")
    if "wing" not in spec:
        raise InputError(f"{file}: wing", None, "a clamped_wing problem name or path (missing)")
    c = spec["constraints"]
    if "dive_speed" not in c:
        raise InputError(f"{file}: [constraints].dive_speed", None, "the dive speed V_D in m/s (missing)")
    for key in ("dive_speed", "flutter_margin", "omega_max", "ks_rho", "divergence_margin",
                "gust_speed", "gust_sigma", "gust_scale", "gust_rolloff", "root_bending_rms_max", "margin_speed", "effectiveness_speed"):
        _positive(c, key, f"{file}: [constraints]")
    if c["flutter_speeds"] < 2:
        raise InputError(f"{file}: [constraints].flutter_speeds", c["flutter_speeds"], "an integer >= 2")
    g = spec["gauges"]
    if not 0 < g["lower"] <= g["start"] <= g["upper"]:
        raise InputError(f"{file}: [gauges]", (g["lower"], g["start"], g["upper"]),
                         "0 < lower <= start <= upper (dimensionless gauge scales)")
    s = spec["solver"]
    if not 0 < s["move_limit"] <= 10:
        raise InputError(f"{file}: [solver].move_limit", s["move_limit"], "a relative move 0 < m <= 10")
    for key in ("max_iter", "cycles"):
        if s[key] < 1:
            raise InputError(f"{file}: [solver].{key}", s[key], "a positive integer")
    for i, gn in enumerate(spec.get("gain", [])):
        for key in ("name", "sensor_y"):
            if key not in gn:
                raise InputError(f"{file}: [[gain]] {i}.{key}", None, "required")
        gn.setdefault("sensor_x", 0.0)
        gn.setdefault("start", 0.0)
        gn.setdefault("lower", -1.0)
        gn.setdefault("upper", 1.0)
        if not gn["lower"] <= gn["start"] <= gn["upper"]:
            raise InputError(f"{file}: [[gain]] {gn['name']}", (gn["lower"], gn["start"], gn["upper"]),
                             "lower <= start <= upper")
    if "control_effectiveness_min" in c and "flap" not in spec:
        raise InputError(f"{file}: [flap]", None, "a flap table (control_effectiveness_min is the flap's)")
    if spec.get("gain") and "flap" not in spec:
        raise InputError(f"{file}: [flap]", None, "a flap table (the gains drive the flap)")
    if spec["objective"] == "flutter_speed" and "gain_margin_db" in c and not spec.get("gain"):
        raise InputError(f"{file}: [constraints].gain_margin_db", c["gain_margin_db"],
                         "[[gain]] entries (margins are of the control loop)")
    spec["_file"] = file
    return spec


def _wing(spec):
    from .. import load
    kw = {}
    if "flap" in spec:
        f = spec["flap"]
        kw["flap"] = {"start": f["start"], "end": f["end"], "hinge": f["hinge"]}
    file = spec["_file"]
    try:
        wing = load(spec["wing"], **kw)
    except InputError as exc:
        raise InputError(f"{file}: wing", spec["wing"], f"a clamped_wing problem that loads ({exc})") from None
    if not hasattr(wing, "fe_matrices"):
        raise InputError(f"{file}: wing", spec["wing"], "a clamped_wing problem (beam FE)")
    m = spec["model"]
    if not 1 <= m["zones"] <= wing.n_elements:
        raise InputError(f"{file}: [model].zones", m["zones"],
                         f"an integer from 1 to the wing's n_elements = {wing.n_elements}")
    if not 2 <= m["modes"] <= wing.n_dof - m["static_modes"]:
        raise InputError(f"{file}: [model].modes", m["modes"],
                         f"an integer from 2 to {wing.n_dof - m['static_modes']} (FE DOFs minus static modes)")
    return wing


def build(spec, reference=None, wing=None):
    """``(DesignModel, ASEDesign, responses, objective)`` of a spec with the database at
    ``reference`` gauges (default the start)."""
    from ..ase import Sensor
    from ..ase.gust import GustFilter
    from .constraints import ASEDesign
    from .model import DesignModel
    from .nlp import Response
    wing = wing or _wing(spec)
    m = spec["model"]
    nz = m["zones"]
    ref = np.full(nz, spec["gauges"]["start"]) if reference is None else np.asarray(reference, float)
    dm = DesignModel(wing, n_zones=nz, n_modes=m["modes"], n_static=m["static_modes"],
                     mass_fraction=m["structural_mass_fraction"],
                     inertia_fraction=m["structural_inertia_fraction"], lags=m["lags"],
                     fit_speed=m["fit_speed"], reference=ref)
    c = spec["constraints"]
    gains = spec.get("gain", [])
    sensors = [Sensor.at(f"{g['name']}_sensor", dm.modal, g["sensor_y"], g["sensor_x"], "velocity")
               for g in gains]
    gust = GustFilter("dryden", c["gust_scale"], c["gust_sigma"], rolloff=c["gust_rolloff"])
    d = ASEDesign(dm, gains=[(f"{g['name']}_sensor", g["name"]) for g in gains], sensors=sensors,
                  gust=gust)
    VD = c["dive_speed"]
    Vreq = c["flutter_margin"] * VD
    speeds = np.linspace(0.5 * Vreq, Vreq, c["flutter_speeds"])
    om, rho_ks, zreq = c["omega_max"], c["ks_rho"], c["flutter_damping"]
    resp = []
    if spec["objective"] == "mass":
        resp.append(Response("flutter_damping_ks", lambda z: d.flutter_ks(z, speeds, rho_ks, om),
                             0.0 - zreq, "upper", 0.01, "-zeta"))
    qd = 0.5 * d.density * (c["divergence_margin"] * VD) ** 2
    resp.append(Response("divergence", lambda z: tuple(np.asarray(x) * qd for x in d.divergence(z)),
                         1.0, "upper", 1.0, "q_req/q_D"))
    if "root_bending_rms_max" in c:
        Vg = c.get("gust_speed", VD)
        bound = c["root_bending_rms_max"]
        resp.append(Response("root_bending_rms", lambda z: d.gust_rms(z, Vg), bound, "upper", bound,
                             "N m"))
    if "control_effectiveness_min" in c:
        Ve = c.get("effectiveness_speed", VD)
        resp.append(Response("control_effectiveness", lambda z: d.control_effectiveness(z, Ve),
                             c["control_effectiveness_min"], "lower", 1.0, "-"))
    if gains and ("gain_margin_db" in c or "phase_margin_deg" in c):
        from .margins import LoopMargins
        lm = LoopMargins(d, c.get("margin_speed", VD))
        d.loop = lm
        if "gain_margin_db" in c:
            resp.append(Response("gain_margin", lm.gain_margin, c["gain_margin_db"], "lower", 6.0, "dB"))
        if "phase_margin_deg" in c:
            resp.append(Response("phase_margin", lm.phase_margin, c["phase_margin_deg"], "lower", 45.0,
                                 "deg"))
    if spec["objective"] == "mass":
        m0 = d.mass(d.z0)[0]
        obj = Response("mass", d.mass, None, scale=m0, unit="kg")
        return dm, d, resp, obj
    # maximise the cleared speed V_r (an extra variable, last in x): every aeroelastic root damped
    # (KS <= -zeta_req) at the speeds c_j V_r, c_j = 0.3 .. 1; dKS/dV_r = sum_j c_j dKS/dV_j
    n = d.n
    cj = np.linspace(0.3, 1.0, max(c["flutter_speeds"], 8))

    def pad(f):
        def g(x):
            v, gr = f(x[:n])
            return v, np.append(gr, 0.0)
        return g
    resp = [Response(r.name, pad(r.fun), r.bound, r.kind, r.scale, r.unit) for r in resp]

    def ks_v(x):
        v, gz, gV = d.flutter_ks(x[:n], cj * x[n], rho_ks, om, speed_gradient=True)
        return v, np.append(gz, gV @ cj)
    resp.insert(0, Response("flutter_damping_ks", ks_v, 0.0 - zreq, "upper", 0.01, "-zeta"))
    obj = Response("flutter_speed", lambda x: (float(x[n]), np.eye(n + 1)[n]), None, scale=Vreq,
                   unit="m/s")
    return dm, d, resp, obj


def _bounds(spec, n_z, ref_t, ref_g, ml):
    g = spec["gauges"]
    lo = np.maximum(g["lower"], ref_t * (1 - ml))
    hi = np.minimum(g["upper"], ref_t * (1 + ml))
    gl = np.array([x["lower"] for x in spec.get("gain", [])])
    gu = np.array([x["upper"] for x in spec.get("gain", [])])
    span = gu - gl
    glo = np.maximum(gl, ref_g - ml * span)
    ghi = np.minimum(gu, ref_g + ml * span)
    return np.concatenate([lo, glo]), np.concatenate([hi, ghi])


def run(spec, report=None, verify_final=True):
    """Optimise a spec (see the module docstring). ``report(line)`` gets the per-iteration report.

    Returns a dict with ``status``, ``objective`` (kg or m/s), ``iterations`` (Ipopt iterations
    over all database cycles), ``design`` (named values), ``constraints`` (named values, bounds,
    units), ``solve_time`` (s, Ipopt only), ``cycles``, ``kkt``, ``verification``, ``history``.
    """
    from .nlp import kkt, solve
    say = report or (lambda line: None)
    s = spec["solver"]
    wing = _wing(spec)
    nz = spec["model"]["zones"]
    z = np.concatenate([np.full(nz, spec["gauges"]["start"]),
                        np.array([x["start"] for x in spec.get("gain", [])])])
    vr = spec["objective"] == "flutter_speed"
    t_build = t_solve = 0.0
    total_it, cycles, history = 0, [], []
    res = None
    ml, prev = s["move_limit"], None
    for cycle in range(s["cycles"]):
        t0 = time.perf_counter()
        dm, d, resp, obj = build(spec, z[:nz], wing)
        t_build += time.perf_counter() - t0
        lo, hi = _bounds(spec, nz, z[:nz], z[nz:d.n], ml)
        if vr:
            VD = spec["constraints"]["dive_speed"]
            if z.size == d.n:                       # start: just below the start design's flutter
                v0 = d.flutter_speed(z, np.linspace(0.3 * VD, 4 * VD, 38),
                                     spec["constraints"]["omega_max"], gradient=False)[0]
                z = np.append(z, 0.98 * (v0 or 0.3 * VD))
            lo, hi = np.append(lo, 0.3 * VD), np.append(hi, 4.0 * VD)
        say(f"database cycle {cycle + 1}: basis {dm.n_basis} at the current design, "
            f"{len(resp)} constraints, move limit {ml:.3g}")
        res = solve(obj, resp, z, lo, hi, d.names, s["max_iter"], s["tol"], say,
                    "max" if spec["objective"] == "flutter_speed" else "min")
        t_solve += res["solve_time"]
        total_it += res["iterations"]
        history += [dict(h, cycle=cycle + 1) for h in res["history"]]
        change = float(np.max(np.abs(res["z"][:nz] - z[:nz]) / z[:nz]))
        if spec.get("gain"):
            span = np.array([x["upper"] - x["lower"] for x in spec["gain"]])
            change = max(change, float(np.max(np.abs(res["z"][nz:d.n] - z[nz:d.n]) / span)))
        cycles.append({"cycle": cycle + 1, "status": res["status"], "iterations": res["iterations"],
                       "objective": res["objective"], "max_relative_move": change,
                       "move_limit": ml})
        if prev is not None and change > 0.5 * prev and change < 0.95 * ml:
            ml = max(0.5 * change, 0.5 * s["cycle_tol"])    # free moves not contracting: tighten
        prev = change
        say(f"  cycle {cycle + 1}: {res['status']}, {obj.name} {res['objective']:.6g} {obj.unit}, "
            f"max relative move {change:.3g}")
        z = res["z"]
        if change < s["cycle_tol"]:
            break
    K = kkt(res, lo, hi)
    names = d.names
    raw = res["_gcb"].raw(z) if res["_gcb"] is not None else {}
    x_full, z = z, z[:d.n]
    cons = {}
    for r in resp:
        v = raw[r.name]
        cons[r.name] = {"value": v, "bound": r.bound, "kind": r.kind, "unit": r.unit}
    if vr:
        cons["cleared_speed"] = {"value": float(x_full[-1]), "bound": None, "kind": "objective",
                                 "unit": "m/s"}
    vf = d.flutter_speed(z, np.linspace(0.3 * spec["constraints"]["dive_speed"],
                                        4 * spec["constraints"]["dive_speed"], 38),
                         spec["constraints"]["omega_max"], gradient=False)[0]
    c = spec["constraints"]
    cons["flutter_speed"] = {"value": vf, "bound": c["flutter_margin"] * c["dive_speed"],
                             "kind": "lower", "unit": "m/s"}
    cons["divergence_speed"] = {"value": d.divergence_speed(z, False)[0],
                                "bound": c["divergence_margin"] * c["dive_speed"], "kind": "lower",
                                "unit": "m/s"}
    cons["structural_mass"] = {"value": d.mass(z)[0], "bound": None, "kind": "objective" if
                               spec["objective"] == "mass" else "report", "unit": "kg"}
    out = {"status": res["status"], "success": res["success"], "objective": res["objective"],
           "objective_name": obj.name, "objective_unit": obj.unit, "iterations": total_it,
           "design": dict(zip(names, map(float, z))), "constraints": cons,
           "solve_time": t_solve, "build_time": t_build, "cycles": cycles, "kkt": K,
           "history": history, "baseline_mass": d.mass(np.concatenate(
               [np.ones(nz), np.zeros(len(names) - nz)]))[0]}
    if verify_final:
        out["verification"] = verify(spec, z, wing, cons)
    return out


def verify(spec, z, wing=None, predicted=None):
    """Independent analysis of design ``z``: modes rebuilt from the FE model, p-k flutter on the
    tabulated strip GAFs of the new modes (open loop; closed loop: the ASE state space rebuilt at
    ``z``), divergence from the new ``Q(0)``, gust RMS from a database rebuilt at ``z``. Returns
    ``{name: {"value", "bound", "kind", "predicted", "relative_difference", "satisfied"}}``."""
    wing = wing or _wing(spec)
    c = spec["constraints"]
    nz = spec["model"]["zones"]
    dm, d, _, _ = build(spec, z[:nz], wing)
    VD = c["dive_speed"]
    out = {}
    if spec.get("gain"):
        vf = d.flutter_speed(z, np.linspace(0.3 * VD, 4 * VD, 38), c["omega_max"], gradient=False)[0]
        how = "ASE state space rebuilt at the final design (closed loop)"
    else:
        pk = dm.rebuilt_pk(z[:nz], (0.5 * VD, 3.0 * VD, 51))
        vf = pk.flutter_speed
        how = "p-k, new modes, tabulated strip GAF"
    pk_div = dm.rebuilt_pk(z[:nz], (0.5 * VD, 6.0 * VD, 3)).divergence_speed if not spec.get("gain") else None
    vd_div = pk_div if pk_div is not None else d.divergence_speed(z, False)[0]
    vals = {"flutter_speed": (vf, c["flutter_margin"] * VD, "lower", "m/s", how),
            "divergence_speed": (vd_div, c["divergence_margin"] * VD, "lower", "m/s",
                                 "Q(0) of the new modes")}
    if "root_bending_rms_max" in c:
        vals["root_bending_rms"] = (d.gust_rms(z, c.get("gust_speed", VD), False)[0],
                                    c["root_bending_rms_max"], "upper", "N m",
                                    "Lyapunov, database rebuilt at the final design")
    if "control_effectiveness_min" in c:
        vals["control_effectiveness"] = (d.control_effectiveness(z, c.get("effectiveness_speed", VD),
                                                                 False)[0],
                                         c["control_effectiveness_min"], "lower", "-",
                                         "static, database rebuilt at the final design")
    if getattr(d, "loop", None) is not None:
        if "gain_margin_db" in c:
            vals["gain_margin"] = (d.loop.gain_margin(z)[0], c["gain_margin_db"], "lower", "dB",
                                   "rebuilt database")
        if "phase_margin_deg" in c:
            vals["phase_margin"] = (d.loop.phase_margin(z)[0], c["phase_margin_deg"], "lower", "deg",
                                    "rebuilt database")
    vals["structural_mass"] = (dm.mass(z[:nz]), None, "report", "kg", "exact (linear in the gauges)")
    for key, (v, b, kind, unit, how) in vals.items():
        pred = (predicted or {}).get(key, {}).get("value")
        rel = None if (pred is None or v is None or not np.isfinite(v) or not np.isfinite(pred)) \
            else float((v - pred) / pred)
        if b is None or v is None:
            ok = True if b is None else False
        else:
            tol = 0.01 * abs(b)
            ok = bool(v >= b - tol) if kind == "lower" else bool(v <= b + tol)
        out[key] = {"value": v, "bound": b, "kind": kind, "unit": unit, "predicted": pred,
                    "relative_difference": rel, "satisfied_within_1pct": ok, "method": how}
    return out
