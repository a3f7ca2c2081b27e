"""Composition of models by signal name (one :class:`aerotrim.Model` from parts).

A part is an ordinary :class:`~aerotrim.Model`. Its controls are its inputs: connecting a control
to one or more *sources* (states or outputs of other parts, summed; a leading ``-`` negates)
replaces the control's symbol by the source expression everywhere in the part (equations, outputs,
invariants). Unconnected controls stay controls of the composed model; controls, parameters and
disturbances of the same name in several parts become one signal (parameters must then agree in
value). Sources may contain state derivatives (``der(x)``): an inertia-coupling force such as
``-M_be eps''`` is an output like any other, and the composed equations stay implicit and exact.

Like python-control's ``interconnect``, a control whose name equals exactly one state or output of
another part is connected automatically (``auto=True``); :attr:`Model.unconnected` lists the
controls that stayed open, and an algebraic loop (a source that depends on the control it feeds)
is an :class:`~aerotrim.InputError` naming the signals.

Example: the stability-derivative aircraft of :mod:`aerotrim.aircraft.rigid` is::

    ac = connect([body, aero, engine], name="navion",
                 connections={"force_x": ["aero_force_x", "thrust"], "force_z": "aero_force_z", ...})
"""

from __future__ import annotations

import casadi as ca

from .errors import InputError
from .model import Model

__all__ = ["connect"]


def _qualified(parts, text, what):
    """``(part index, signal name)`` of ``"part.signal"`` or an unqualified unique ``"signal"``."""
    if "." in text:
        pname, sname = text.split(".", 1)
        hits = [i for i, m in enumerate(parts) if m.name == pname]
        if not hits:
            raise InputError(f"connection {what}", text, f"a part name among {[m.name for m in parts]}")
        return hits[0], sname
    return None, text


def _find(parts, text, kinds, what, exclude=None):
    """All ``(part index, kind, name)`` that ``text`` names among the given signal kinds."""
    i, name = _qualified(parts, text, what)
    cand = range(len(parts)) if i is None else [i]
    hits = [(j, k, name) for j in cand if j != exclude for k in kinds
            if name in parts[j]._positions[k]]
    # a part that publishes a state also as an output (Euler angles) means one signal: the state
    hits = [h for h in hits if not (h[1] == "output" and (h[0], "state", name) in hits)]
    if not hits:
        raise InputError(f"connection {what}", text,
                         f"a {' or '.join(kinds)} of a part ({', '.join(m.name for m in parts)})")
    return hits


def connect(parts, connections=None, name="model", description="", auto=True):
    """Compose ``parts`` into one :class:`~aerotrim.Model` by signal name.

    Parameters
    ----------
    parts : sequence of Model
        The parts, each with a unique ``name``. Their states, outputs and invariants are all kept
        (state and output names must be unique across parts), in part order.
    connections : dict, optional
        ``{control: source}`` or ``{control: [source, ...]}`` (sources summed). Names are
        ``"signal"`` when unique or ``"part.signal"``; a source is a state or an output of a part,
        ``"-name"`` negates it.
    name, description : str
        Of the composed model.
    auto : bool
        Also connect every remaining control whose name is a state or output of exactly one other
        part.

    Returns
    -------
    Model
        With ``unconnected`` listing the controls left open (they are its controls), and the
        parts' ``mode_groups``, ``subsets`` (where their signals survive) and ``flight`` signals.
    """
    parts = list(parts)
    if len({m.name for m in parts}) != len(parts):
        raise InputError("part names", [m.name for m in parts], "unique part names")

    def source_expr(j, kind, sname):
        return parts[j]._outputs[parts[j].output_index(sname)] if kind == "output" \
            else parts[j].expr(sname)

    targets = {}   # (part index, control name) -> SX expression of the sum of its sources
    for tgt, srcs in (connections or {}).items():
        srcs = [srcs] if isinstance(srcs, str) else list(srcs)
        for j, _, cname in _find(parts, tgt, ("control",), "target"):
            total = 0
            for src in srcs:
                sign = -1.0 if src.startswith("-") else 1.0
                hits = _find(parts, src.lstrip("-"), ("state", "output"), "source")
                if len(hits) > 1:
                    raise InputError("connection source", src,
                                     f"a unique signal; qualify it as part.signal ({hits})")
                total = total + sign * source_expr(*hits[0])
            targets[(j, cname)] = ca.SX(total)
    if auto:
        for j, m in enumerate(parts):
            for cname in m.control_names:
                if (j, cname) in targets:
                    continue
                hits = [(i, k, cname) for i, o in enumerate(parts) if i != j
                        for k in ("state", "output") if cname in o._positions[k]]
                if len(hits) == 1:
                    targets[(j, cname)] = ca.SX(source_expr(*hits[0]))

    composed = Model(name, description)
    # shared controls / parameters / disturbances: one symbol per name (the first part's)
    shared = {}                                 # (kind, name) -> symbol
    old, new = [], []                           # substitution lists
    for j, m in enumerate(parts):
        for kind in ("control", "parameter", "disturbance"):
            for sig, sym in zip(m._signals[kind], m._sym[kind]):
                if kind == "control" and (j, sig.name) in targets:
                    continue
                key = (kind, sig.name)
                if key in shared:
                    first_sig, first_sym = shared[key]
                    if kind == "parameter" and first_sig.value != sig.value:
                        raise InputError(f"parameter {sig.name}", (first_sig.value, sig.value),
                                         "the same value in every part that declares it")
                    old.append(sym)
                    new.append(first_sym)
                else:
                    shared[key] = (sig, sym)
                    composed._adopt(kind, sig, sym)
    tgt_syms = [parts[j].expr(c) for (j, c) in targets]
    tgt_vals = list(targets.values())

    def resolve(exprs):
        exprs = list(exprs)
        for _ in range(len(tgt_syms) + 1):
            if not tgt_syms or not any(ca.depends_on(e, ca.vertcat(*tgt_syms)) for e in exprs):
                break
            exprs = ca.substitute(exprs, tgt_syms, tgt_vals)
        else:
            loop = [f"{parts[j].name}.{c}" for (j, c), e in zip(targets, tgt_vals)
                    if ca.depends_on(e, ca.vertcat(*tgt_syms))]
            raise InputError("connections", loop, "no algebraic loop (a source that depends on "
                             "the control it feeds)")
        return ca.substitute(exprs, old, new) if old else exprs

    if tgt_syms:   # resolve the connected values once, so chains of parts close
        tgt_vals = resolve(tgt_vals)
    for j, m in enumerate(parts):
        offset = composed.nx
        for sig, sym, der in zip(m._signals["state"], m._sym["state"], m._der_sym):
            composed._adopt("state", sig, sym, der)
        missing = [m.state_names[i] for i in range(m.nx) if i not in m._equations]
        if missing:
            raise InputError(f"part {m.name}: state equations", missing, "an equation for every state")
        rows = [m._equations[i] for i in range(m.nx)]
        exprs = resolve([e for _, e in rows]) if rows else []
        for i, ((kind, _), e) in enumerate(zip(rows, exprs)):
            composed._equations[offset + i] = (kind, e)
        for sig, e in zip(m._signals["output"], resolve(m._outputs) if m._outputs else []):
            composed._adopt("output", sig, None)
            composed._outputs.append(e)
        for (iname, e), r in zip(m._invariants, resolve([e for _, e in m._invariants])):
            composed._invariants.append((iname, r))
        composed.mode_groups.update(m.mode_groups)
        composed.subsets.update(m.subsets)
        composed.wind_points.extend(m.wind_points)
        if m.flight is not None:
            composed.flight = m.flight
    composed.unconnected = tuple(composed.control_names)
    composed._cache.clear()
    return composed
