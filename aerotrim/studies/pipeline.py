"""What runs on a worker: the per-worker context (models built once and cached) and the batch runner.

:func:`run_batch` is the one task function every executor calls, in-process or in a worker
process: it takes the study (a JSON string, a few kB) and one batch of the plan, and returns one
row per case. A worker keeps a :class:`Context` per study (module global :data:`_CONTEXTS`): the
problem's model is built on the worker's first batch, and the CasADi Functions that trim,
linearisation and flutter build on first use are cached on that model (``model._cache``), so
every later case on the worker only evaluates them. The expensive ones (the exact Jacobians of a
linearisation, the residual and outputs of a trim) are built once by the parent and shipped
serialised with CasADi's ``Function.serialize()`` (:func:`ship_functions`): a worker deserialises
them into its model instead of differentiating the model again. Inputs that are model parameters or flight
conditions never rebuild anything; problem-file fields (``EI``, ``mass.mass``) build the model
of that case (a different model), kept in a small LRU cache so that a chain along another input
reuses it.

A case's row: ``inputs``, ``outputs`` (named scalars, SI units), ``arrays`` (optional named
arrays), ``state`` (what the next case of the chain warm-starts from: the trim point or the
equilibrium strains), ``status`` (``"ok"`` or ``"failed"``), ``message`` (the failure reason, one
line), ``elapsed`` (s, wall time of the case on the worker), ``cpu`` (s, its CPU time; not
stored) and ``worker`` (host:pid).
"""

from __future__ import annotations

import collections
import copy
import json
import math
import os
import socket
import time
from pathlib import Path

import numpy as np

from ..errors import InputError, UnknownNameError, interrupt_requested
from .spec import (CONDITION_FIELDS, EQUILIBRIUM_FIELDS, _ALL_CONDITION_FIELDS, study_hash)

__all__ = ["Context", "run_batch", "context_for", "classify_inputs", "ship_functions",
           "MODEL_CACHE"]

#: models kept per worker and study (problem-file overrides: one model per distinct set)
MODEL_CACHE = 8
_CONTEXTS = collections.OrderedDict()     # study hash -> Context (this process)
_HOST = socket.gethostname()


def _worker():
    """``host:pid`` of this process (at call time: forked workers share the module)."""
    return f"{_HOST}:{os.getpid()}"

_THREADS_LIMITED = {"done": False}


def _in_worker_process():
    """True in a worker process (a child of a pool or a Dask nanny), False in the user's process."""
    import multiprocessing
    return multiprocessing.parent_process() is not None


def _limit_threads():
    """One BLAS thread in this (worker) process, for good: the cases are small dense problems, and N workers on N
    cores would otherwise oversubscribe them."""
    if _THREADS_LIMITED["done"]:
        return
    _THREADS_LIMITED["done"] = True
    try:
        import scipy.linalg  # noqa: F401 - load its BLAS first, so that the limit reaches it
        from threadpoolctl import threadpool_limits
        threadpool_limits(1)
    except Exception:  # pragma: no cover - threadpoolctl is a dependency
        pass


def _problem_ref(spec):
    ref = spec["problem"]
    if ref.endswith(".toml") and not Path(ref).is_absolute():
        cand = Path(spec.get("_dir", ".")) / ref
        if cand.is_file():
            return str(cand)
    return ref


def _file(spec):
    return Path(spec.get("_path", "study")).name


def classify_inputs(spec, model, problem_data, names):
    """How each input enters a case: ``{name: (way, target)}``.

    ``way`` is ``"condition"`` (a flight-condition or equilibrium argument), ``"parameter"`` (a
    model parameter), ``"field"`` (a problem-file field, ``"key"`` or ``"table.key"``) or
    ``"scale"`` (several problem-file fields set to ``coefficient * value``). See the
    :mod:`aerotrim.studies.spec` docstring for the default resolution order.
    """
    pipe = spec["pipeline"]
    explicit = spec.get("inputs", {})
    params = list(getattr(model, "parameter_names", []) or [])
    out = {}
    for name in names:
        table = explicit.get(name, {})
        if "condition" in table:
            out[name] = ("condition", table["condition"])
        elif "parameter" in table:
            if table["parameter"] not in params:
                raise UnknownNameError(f"{_file(spec)}: [inputs.{name}].parameter",
                                       table["parameter"], params, "model parameter")
            out[name] = ("parameter", table["parameter"])
        elif "field" in table:
            _check_field(spec, problem_data, table["field"], f"[inputs.{name}].field")
            out[name] = ("field", table["field"])
        elif "scale" in table:
            for f in table["scale"]:
                _check_field(spec, problem_data, f, f"[inputs.{name}].scale")
            out[name] = ("scale", dict(table["scale"]))
        elif "trim" in pipe and name in _ALL_CONDITION_FIELDS:
            cond = spec["trim"]["condition"]
            if name not in CONDITION_FIELDS[cond]:
                raise InputError(f"{_file(spec)}: [grid].{name}", name,
                                 f"a field of {cond} {CONDITION_FIELDS[cond]} (or set [trim].condition)")
            out[name] = ("condition", name)
        elif "equilibrium" in pipe and name in EQUILIBRIUM_FIELDS:
            out[name] = ("condition", name)
        elif name in params:
            out[name] = ("parameter", name)
        elif _has_field(problem_data, name):
            out[name] = ("field", name)
        else:
            known = (list(CONDITION_FIELDS.get(spec.get("trim", {}).get("condition"), ()))
                     + params + [k for k in problem_data if not k.startswith("_")])
            raise UnknownNameError(f"{_file(spec)}: [grid]", name, known,
                                   "input (a flight condition, model parameter or problem field; "
                                   "or map it in [inputs.NAME])")
    return out


def _has_field(data, field):
    parts = field.split(".")
    node = data
    for p in parts:
        if not isinstance(node, dict) or p not in node:
            return False
        node = node[p]
    return not isinstance(node, dict)


def _check_field(spec, data, field, where):
    if not _has_field(data, field):
        top = [k for k in data if not k.startswith("_")]
        raise UnknownNameError(f"{_file(spec)}: {where}", field, top, "problem-file field")


def _set_field(data, field, value):
    parts = field.split(".")
    node = data
    for p in parts[:-1]:
        node = node[p]
    old = node[parts[-1]]
    node[parts[-1]] = int(value) if isinstance(old, int) and float(value).is_integer() and \
        not isinstance(old, bool) else value


class Context:
    """A study on one worker: the spec, the problem data, the input mapping and cached models.

    Built once per worker and study (:func:`context_for`); :attr:`build_time` is what the first
    model build cost (s).
    """

    def __init__(self, spec):
        from ..problems import read_problem
        t0 = time.perf_counter()
        self.spec = spec
        self.ref = _problem_ref(spec)
        self.data = read_problem(self.ref)
        self.base_overrides = dict(spec.get("overrides", {}))
        self._models = collections.OrderedDict()
        names = list(_first_case(spec))
        base = self.model(self._field_overrides({}))
        self.ways = classify_inputs(spec, base, self.data, names)
        self.build_time = time.perf_counter() - t0
        self.shipped = 0          # Functions deserialised into this worker's model
        self.blobs = None         # this process's serialised Functions (ship_functions)

    def _field_overrides(self, field_values):
        """Top-level ``load`` overrides for the study's and a case's problem-file fields."""
        fields = dict(self.base_overrides)
        fields.update(field_values)
        if not fields:
            return {}
        data = copy.deepcopy({k: v for k, v in self.data.items() if not k.startswith("_")})
        for f, v in fields.items():
            if not _has_field(data, f):
                raise UnknownNameError(f"{_file(self.spec)}: [overrides]", f,
                                       [k for k in data if not k.startswith("_")],
                                       "problem-file field")
            _set_field(data, f, v)
        return {f.split(".")[0]: data[f.split(".")[0]] for f in fields}

    def model(self, overrides):
        """The model of these ``load`` overrides (built once, LRU-cached)."""
        from ..problems import load
        key = json.dumps(overrides, sort_keys=True, default=str)
        m = self._models.get(key)
        if m is None:
            m = load(self.ref, **overrides)
            self._models[key] = m
            if len(self._models) > MODEL_CACHE:
                self._models.popitem(last=False)
        else:
            self._models.move_to_end(key)
        return m

    def split(self, inputs):
        """A case's inputs by way: ``(conditions, parameters, problem-file fields)``."""
        cond, params, fields = {}, {}, {}
        for name, value in inputs.items():
            way, target = self.ways[name]
            if way == "condition":
                cond[target] = value
            elif way == "parameter":
                params[target] = value
            elif way == "field":
                fields[target] = value
            else:
                for f, c in target.items():
                    fields[f] = c * value
        return cond, params, fields


def _first_case(spec):
    from .spec import expand_cases
    return expand_cases(spec)[0]


def context_for(spec_json, functions=None):
    """The :class:`Context` of a study in this process (built on first use); ``(ctx, built)``.

    ``functions``: the serialised CasADi Functions of the study's base model from
    :func:`ship_functions` (a dict, or the path of a pickle of it); on the first use they are
    deserialised into the model's cache instead of being built here.
    """
    spec = json.loads(spec_json) if isinstance(spec_json, str) else spec_json
    key = study_hash(spec) + spec.get("_path", "")
    ctx = _CONTEXTS.get(key)
    if ctx is not None:
        return ctx, False
    ctx = Context(spec)
    if functions is not None:
        t0 = time.perf_counter()
        ctx.shipped = _install_functions(ctx, functions)
        ctx.build_time += time.perf_counter() - t0
    _CONTEXTS[key] = ctx
    while len(_CONTEXTS) > 4:
        _CONTEXTS.popitem(last=False)
    return ctx, True


def ship_functions(spec_json):
    """Build the CasADi Functions of the study's base model once, here, and serialise them.

    Returns ``{cache key: serialized Function}`` (CasADi's own ``Function.serialize()``) of every
    Function the pipeline uses from the model's cache -- the residual, outputs and invariants for
    a trim, the exact Jacobians for a linearisation -- or None when the model caches none (wing
    models of the flutter pipelines build numpy matrices). A worker deserialises them into its own
    model of the same problem (:func:`context_for`), so the symbolic differentiation runs once per
    study, not once per worker.
    """
    import casadi as ca
    ctx, _ = context_for(spec_json)
    if ctx.blobs is not None:                 # serialised once per study and process
        return ctx.blobs or None
    model = ctx.model(ctx._field_overrides({}))
    cache = getattr(model, "_cache", None)
    if not isinstance(cache, dict):
        ctx.blobs = {}
        return None
    pipe = ctx.spec["pipeline"]
    if "trim" in pipe or "linearize" in pipe:
        for name in ("residual", "outputs_implicit", "invariants"):
            try:
                getattr(model, name)
            except Exception:  # noqa: BLE001 - not every model has every Function
                pass
    if "linearize" in pipe:
        from ..linearize import jacobians
        jacobians(model)
    ctx.blobs = {k: f.serialize() for k, f in cache.items() if isinstance(f, ca.Function)}
    return ctx.blobs or None


def _install_functions(ctx, functions):
    """Deserialise shipped Functions into this worker's base model cache; their number."""
    import casadi as ca
    if isinstance(functions, str):
        import pickle
        with open(functions, "rb") as fh:
            functions = pickle.load(fh)
    model = ctx.model(ctx._field_overrides({}))
    cache = getattr(model, "_cache", None)
    if not isinstance(cache, dict) or not functions:
        return 0
    n = 0
    for key, blob in functions.items():
        if key not in cache:
            cache[key] = ca.Function.deserialize(blob)
            n += 1
    return n


# ---------------------------------------------------------------------- steps
def _num(v):
    """A JSON-safe scalar: float (None for NaN/inf), str, or None."""
    if v is None or isinstance(v, str):
        return v
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    v = float(v)
    return v if math.isfinite(v) else None


_TRIM_OUTPUTS = ("airspeed", "alpha", "beta", "gamma", "theta", "phi", "load_factor", "psi_dot",
                 "CL", "CD", "thrust", "dynamic_pressure", "tip_deflection", "total_mass")


class _Failed(Exception):
    """A case that ran but has no result (e.g. no flutter in the speed range): outputs are kept."""


def _condition(spec, cond):
    from .. import conditions
    t = spec["trim"]
    name = t["condition"]
    kw = {k: float(t[k]) for k in CONDITION_FIELDS[name] if k in t}
    kw.update({k: float(v) for k, v in cond.items()})
    return getattr(conditions, name)(**kw)


def _restore_trim(model, condition, state):
    from ..trim import TrimResult
    a = {k: np.asarray(state[k], float) for k in ("xdot", "x", "u", "p")}
    return TrimResult(model, condition, a["x"], a["u"], a["p"], a["xdot"], {}, "warm", 0, 0.0)


def _trim_function(model):
    """``aerotrim.trim``, or for a free-flying flexible aircraft its own trim (elastic and inflow
    states held steady as well: :func:`aerotrim.aircraft.flexible.trim`)."""
    if hasattr(model, "steady_equations"):
        from ..aircraft.flexible import trim
        return trim
    from ..trim import trim
    return trim


def _step_trim(ctx, model, cond, params, memo, warm, out, arrays):
    trim = _trim_function(model)
    spec = ctx.spec
    t = spec["trim"]
    condition = _condition(spec, cond)
    guess = None
    if warm is not None and "trim" in warm:
        guess = _restore_trim(model, condition, warm["trim"])
    op = trim(model, condition, fix=t.get("fix"), free=t.get("free"),
              constraints=t.get("constraints"), guess=guess, parameters=params or None,
              tol=t.get("tol", 1e-10), method=t.get("method", "auto"))
    memo["trim"] = op
    for k, v in op.controls.items():
        out[k] = _num(v)
    y = op.outputs
    for k in _TRIM_OUTPUTS:
        if k in y:
            out[k] = _num(y[k])
    for k in op.free_parameters:
        out[k] = _num(op.parameters[k])
    out["trim_iterations"] = int(op.iterations)
    arrays["trim_x"] = [float(v) for v in op.x]
    return {"trim": {k: [float(v) for v in getattr(op, k)] for k in ("xdot", "x", "u", "p")}}


def _step_linearize(ctx, model, cond, params, memo, warm, out, arrays):
    from ..linearize import linearize
    lin = linearize(model, memo["trim"])
    memo["linearize"] = lin
    arrays["A"] = np.asarray(lin.A, float).tolist()
    return None


def _key(name):
    return "".join(c if c.isalnum() else "_" for c in name).strip("_")


def _step_modes(ctx, model, cond, params, memo, warm, out, arrays):
    modes = memo["linearize"].modes
    if hasattr(model, "steady_equations"):           # flexible aircraft: rigid and elastic names
        from ..aircraft.flexible import aircraft_modes
        modes = aircraft_modes(model, memo["linearize"])
    keep = ctx.spec.get("modes", {}).get("names")
    seen = collections.Counter()
    # modes sharing a name: the oscillatory ones first, by frequency, then the real ones, so that
    # "phugoid" is the lowest-frequency oscillatory phugoid, "phugoid_2" the next
    order = sorted(range(len(modes)), key=lambda i: (modes[i].name, not modes[i].is_oscillatory,
                                                     modes[i].natural_frequency, i))
    for m in (modes[i] for i in order):
        if m.neutral or (keep is not None and m.name not in keep):
            continue
        seen[m.name] += 1
        base = _key(m.name) + ("" if seen[m.name] == 1 else f"_{seen[m.name]}")
        lam = complex(m.eigenvalue)
        out[f"{base}_real"] = _num(lam.real)
        out[f"{base}_imag"] = _num(abs(lam.imag))
        out[f"{base}_omega_n"] = _num(m.natural_frequency)
        out[f"{base}_zeta"] = _num(m.damping_ratio)
    if keep is not None:
        for name in keep:
            if name not in seen:
                raise _Failed(f"mode {name!r} not found (modes: "
                              f"{', '.join(m.name for m in modes if not m.neutral)})")
    lam = np.asarray(memo["linearize"].eigenvalues, complex)
    arrays["eigenvalues"] = [[float(v.real), float(v.imag)] for v in lam]     # every one, [re, im]
    return None


def _speeds(value):
    if value is None:
        return None
    if len(value) == 3 and float(value[2]).is_integer() and value[2] >= 2 and value[0] < value[1]:
        return (float(value[0]), float(value[1]), int(value[2]))
    return np.asarray(value, float)


def _speed_range(speeds):
    if isinstance(speeds, tuple):
        return f"{speeds[0]:g}-{speeds[1]:g} m/s"
    return f"{float(np.min(speeds)):g}-{float(np.max(speeds)):g} m/s"


def _step_flutter(ctx, model, cond, params, memo, warm, out, arrays):
    from ..aeroelastic import flutter
    f = ctx.spec.get("flutter", {})
    kw = {}
    if "density" in f:
        kw["density"] = float(f["density"])
    speeds = _speeds(f.get("speeds"))
    res = flutter(model, method=f.get("method", "pk"), aero=f.get("aero", "theodorsen"),
                  speeds=speeds, n_inflow=int(f.get("inflow", 6)), **kw)
    out["flutter_speed"] = _num(res.flutter_speed)
    out["flutter_frequency"] = _num(res.flutter_frequency)
    out["flutter_mode"] = res.flutter_mode
    out["divergence_speed"] = _num(res.divergence_speed)
    arrays["speeds"] = np.asarray(res.speeds, float).tolist()
    arrays["damping"] = np.asarray(res.damping, float).tolist()
    arrays["frequency"] = np.asarray(res.frequency, float).tolist()
    if res.flutter_speed is None and f.get("require", True):
        raise _Failed(f"no flutter in {_speed_range(res.speeds if speeds is None else speeds)}")
    return None


def _step_divergence(ctx, model, cond, params, memo, warm, out, arrays):
    from ..aeroelastic import divergence
    d = ctx.spec.get("divergence", {})
    out["divergence_speed"] = _num(divergence(model, d.get("density"), d.get("max_speed")))
    return None


def _step_equilibrium(ctx, model, cond, params, memo, warm, out, arrays):
    e = dict(ctx.spec.get("equilibrium", {}))
    kw = {k: e[k] for k in EQUILIBRIUM_FIELDS if k in e}
    kw.update(cond)
    if "gravity" in kw and isinstance(kw["gravity"], float) and kw["gravity"] in (0.0, 1.0):
        kw["gravity"] = bool(kw["gravity"])
    guess = None
    if warm is not None and "eps" in warm:
        guess = np.asarray(warm["eps"], float)
    eq = model.equilibrium(guess=guess, steps=int(e.get("steps", 1)), tol=e.get("tol", 1e-10), **kw)
    memo["trim"] = eq
    out["tip_vertical_displacement"] = _num(eq.tip_vertical_displacement)
    out["tip_twist"] = _num(eq.tip_twist)
    loads = eq.root_loads
    for k, v in loads.items():
        if np.ndim(v) == 0:
            out[f"root_{k}"] = _num(v)
        else:
            for axis, c in zip("xyz", np.ravel(v)):
                out[f"root_{k}_{axis}"] = _num(c)
    out["equilibrium_iterations"] = int(eq.iterations)
    return {"eps": [float(v) for v in eq.eps]}


def _step_rfa(ctx, model, cond, params, memo, warm, out, arrays):
    from ..aero.strip import gaf as strip_gaf
    from ..ase.flutter import default_k
    from ..rfa import minimum_state, roger
    from ..rfa.minimum_state import default_roots
    r = ctx.spec.get("rfa", {})
    fl = ctx.spec.get("ase_flutter", {})
    speeds = _speeds(fl.get("speeds")) or (50.0, 250.0, 201)
    vmin = speeds[0] if isinstance(speeds, tuple) else float(np.min(speeds))
    k = np.asarray(r["k"], float) if "k" in r else default_k(model.modal, model.semichord, vmin)
    g = strip_gaf(model, k)
    g = g.select(("structural",)) if g.columns("structural") else g
    lags = int(r.get("lags", 4))
    if r.get("method", "ms") == "roger":
        fit = roger(g, roots=default_roots(k, lags))
    else:
        fit = minimum_state(g, lags=lags, constraints=r.get("constraints"),
                            weighting=r.get("weighting", "none"),
                            optimise_roots=bool(r.get("optimise_roots", False)))
    memo["rfa"] = fit
    out["rfa_relative_error"] = _num(fit.relative_error)
    out["rfa_max_term_error"] = _num(fit.max_term_error)
    out["rfa_states"] = int(fit.n_states)
    return None


def _step_ase_flutter(ctx, model, cond, params, memo, warm, out, arrays):
    from ..ase.flutter import rfa_flutter
    f = ctx.spec.get("ase_flutter", {})
    speeds = _speeds(f.get("speeds")) or (50.0, 250.0, 201)
    kw = {"density": float(f["density"])} if "density" in f else {}
    res = rfa_flutter(model, rfa=memo["rfa"], speeds=speeds, **kw)
    out["ase_flutter_speed"] = _num(res.flutter_speed)
    out["ase_flutter_frequency"] = _num(res.flutter_frequency)
    out["ase_flutter_mode"] = res.flutter_mode
    out["ase_divergence_speed"] = _num(res.divergence_speed)
    if res.flutter_speed is None and f.get("require", True):
        raise _Failed(f"no flutter in {_speed_range(speeds)} (state space with the rational fit)")
    return None


def _step_manoeuvre(ctx, model, cond, params, memo, warm, out, arrays):
    ocp = model
    method = getattr(ocp, "method", None)
    n = ctx.spec.get("manoeuvre", {}).get("intervals")
    if n is not None and method is not None:
        method = copy.copy(method)
        method.intervals = int(n)
    sol = ocp.solve(method)
    out["final_time"] = _num(sol.final_time)
    out["objective"] = _num(sol.objective)
    out["iterations"] = int(sol.iterations)
    out["max_defect"] = _num(sol.max_defect)
    return None


STEP_FUNCTIONS = {"trim": _step_trim, "linearize": _step_linearize, "modes": _step_modes,
                  "flutter": _step_flutter, "divergence": _step_divergence,
                  "equilibrium": _step_equilibrium, "rfa": _step_rfa,
                  "ase_flutter": _step_ase_flutter, "manoeuvre": _step_manoeuvre}


def _one_line(exc):
    text = "; ".join(s.strip() for s in str(exc).splitlines() if s.strip())
    name = type(exc).__name__
    return text if isinstance(exc, _Failed) else f"{name}: {text}"


def run_case(ctx, inputs, warm):
    """Run the pipeline on one case; return ``(row fields, state)``.

    ``warm`` is the state of the previous case of the chain (or None). A failure of any step is
    caught and returned as ``status = "failed"`` with its one-line message; outputs computed
    before it are kept. ``KeyboardInterrupt`` and ``MemoryError`` propagate.
    """
    t0, c0 = time.perf_counter(), time.process_time()
    out, arrays, state, memo = {}, {}, None, {}
    status, message = "ok", None
    try:
        cond, params, fields = ctx.split(inputs)
        model = ctx.model(ctx._field_overrides(fields))
        if params and "trim" not in ctx.spec["pipeline"]:
            raise InputError(f"{_file(ctx.spec)}: [grid]", sorted(params),
                             "model parameters only with a trim pipeline (map the input to a "
                             "problem-file field with [inputs.NAME].field)")
        for step in ctx.spec["pipeline"]:
            s = STEP_FUNCTIONS[step](ctx, model, cond, params, memo, warm, out, arrays)
            if s is not None:
                state = dict(state or {}, **s)
    except (KeyboardInterrupt, MemoryError):
        raise
    except Exception as exc:  # noqa: BLE001 - a failed case is a result, recorded with its reason
        if interrupt_requested():
            raise KeyboardInterrupt from None
        status, message = "failed", _one_line(exc)
    keep = ctx.spec.get("results")
    if keep is not None:
        out = {k: v for k, v in out.items() if k in keep}
    want = ctx.spec.get("arrays")
    arrays = {k: v for k, v in arrays.items() if want is not None and k in want}
    return {"outputs": out, "arrays": arrays or None, "status": status, "message": message,
            "elapsed": time.perf_counter() - t0, "cpu": time.process_time() - c0,
            "worker": _worker()}, state


def _json(obj):
    """JSON text of a row field (None stays None); floats exact (repr), NaN/inf refused."""
    return None if obj is None else json.dumps(obj, separators=(",", ":"), allow_nan=False)


def run_batch(spec_json, batch, emit=None, functions=None):
    """Run one batch of the plan; return ``{"rows", "build_time", "worker", "batch_time"}``
    (times in s: the model build if this batch built it, the whole batch on the worker).

    Each row's ``inputs``, ``outputs``, ``arrays`` and ``state`` are JSON text (encoded here, so
    the parent that commits the rows does not spend its time encoding them).

    Parameters
    ----------
    spec_json : str
        The study (:func:`aerotrim.studies.spec.study_from_dict` output) as JSON.
    batch : tuple
        ``(batch index, entries, warm)``; each entry ``(case index, case id, inputs, todo,
        stored_state)``: cases already finished (``todo`` False) are not run, but their stored
        state warm-starts the next case of the chain, exactly as in an uninterrupted run.
    emit : callable, optional
        Called with each row as soon as its case finishes (the in-process executor writes it to
        the store at once).
    functions : dict or str, optional
        Serialised Functions of the base model (:func:`ship_functions`), used when this batch
        builds the worker's context.
    """
    t0 = time.perf_counter()
    if _in_worker_process():       # in-process runs limit the threads only while they run
        _limit_threads()
    ctx, built = context_for(spec_json, functions)
    index, entries, warm_chain = batch
    rows, warm = [], None
    for idx, cid, inputs, todo, stored in entries:
        if not todo:
            if warm_chain and stored is not None:
                warm = stored
            continue
        row, state = run_case(ctx, inputs, warm if warm_chain else None)
        if warm_chain and row["status"] == "ok" and state is not None:
            warm = state
        # JSON text made here, on the worker: the parent only commits it
        row.update(idx=idx, case_id=cid, batch=index, inputs=_json(inputs), state=_json(state),
                   outputs=_json(row["outputs"]), arrays=_json(row["arrays"]))
        rows.append(row)
        if emit is not None:
            emit(row)
    return {"rows": rows, "build_time": ctx.build_time if built else 0.0, "worker": _worker(),
            "batch_time": time.perf_counter() - t0, "installed": ctx.shipped if built else 0}
