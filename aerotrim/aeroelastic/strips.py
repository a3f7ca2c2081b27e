"""Coupling of nonlinear strips (:mod:`aerotrim.aero.strip_nonlinear`) to a strain-based beam.

Every element of a lifting member carries one strip at its mid-point (the ``"strip"`` points of
:class:`aerotrim.beam.BeamStructure`, weight = the element length). A member's aerofoil is one
:class:`aerotrim.aero.sections.Aerofoil` for the whole member, or a sequence of them, one per element
(spanwise-varying chord, reference axis, slopes, ...).

Tip loss is measured from the tip of the whole lifting surface: a lifting member continues into its
lifting child members attached at its tip (``parent_node = -1``, same side), and the distance of a
strip from the tip is its distance along the chain to the outermost tip (:func:`tip_distances`). A
wing built from chained one-element members therefore has the same loads as one member with
per-element tables.

The strips of one member that share an aerofoil are evaluated by one mapped CasADi Function
(:attr:`BeamStrips.groups`).
"""

from __future__ import annotations

from dataclasses import dataclass


from ..aero.sections import Aerofoil
from ..errors import InputError

__all__ = ["Strip", "BeamStrips", "member_aerofoils", "tip_distances"]


@dataclass(frozen=True)
class Strip:
    """One strip: point index ``point`` in the structure, member name, element, aerofoil, side sign,
    distance from the tip of the lifting surface ``d_tip`` (m), span ``weight`` (m), the key of its
    group of shared strip Functions and its inflow-state slice in the model."""

    point: int
    member: str
    element: int
    aerofoil: Aerofoil
    side: float
    d_tip: float
    weight: float
    group: tuple
    inflow: slice


def member_aerofoils(structure, aero):
    """Per-element aerofoils ``{member: [Aerofoil] * elements}`` from ``{member: Aerofoil or
    sequence of Aerofoil}`` (InputError on a wrong count or type)."""
    out = {}
    for name, a in (aero or {}).items():
        m = structure.members[structure.member_index(name)]
        lst = [a] * m.elements if isinstance(a, Aerofoil) else list(a)
        if len(lst) != m.elements or not all(isinstance(x, Aerofoil) for x in lst):
            raise InputError(f"aero of member {name}", a,
                             f"an aerotrim.aero.sections.Aerofoil or {m.elements} of them (one per element)")
        out[name] = lst
    return out


def tip_distances(structure, lifting):
    """Distance (m) from each member's end to the tip of its lifting surface, ``{member: extra}``.

    A lifting member whose tip carries exactly one lifting child (``parent_node = -1``) continues
    into it; the distance of a strip at arc ``s`` on member ``m`` is ``m.length - s + extra[m]``.
    """
    members = structure.members
    children = {}
    for m in members:
        if m.parent is not None and m.name in lifting and m.parent in lifting:
            if structure.node_index(m.parent, m.parent_node) == structure.node_index(m.parent, -1):
                children.setdefault(m.parent, []).append(m.name)
    extra = {}

    def beyond(name):
        if name not in extra:
            kids = children.get(name, [])
            if len(kids) == 1:
                k = members[structure.member_index(kids[0])]
                extra[name] = k.length + beyond(k.name)
            else:
                extra[name] = 0.0
        return extra[name]

    for name in lifting:
        beyond(name)
    return extra


class BeamStrips:
    """The strips of a beam structure's lifting members.

    Parameters
    ----------
    structure : BeamStructure
    aero : dict member name -> Aerofoil or sequence of Aerofoil (one per element)

    Attributes
    ----------
    strips : list of Strip
        In the order of the structure's strip points.
    groups : dict key -> (Aerofoil, side sign)
        Distinct (aerofoil, side) pairs; strips of one member with the same aerofoil share a key.
    n_inflow : int
        Total number of Peters inflow states.
    """

    def __init__(self, structure, aero):
        st = structure
        self.aerofoils = member_aerofoils(st, aero)
        extra = tip_distances(st, self.aerofoils)
        self.strips, self.groups = [], {}
        n = 0
        for k in st.strips:
            pt = st.points[k]
            i = pt.member
            m = st.members[i]
            if m.name not in self.aerofoils:
                continue
            a = self.aerofoils[m.name][pt.element]
            j = next(j for j, x in enumerate(self.aerofoils[m.name]) if x is a or x == a)
            key = (m.name, j)
            self.groups.setdefault(key, (a, float(st.side_sign[i])))
            ni = a.inflow_states
            self.strips.append(Strip(k, m.name, pt.element, a, float(st.side_sign[i]),
                                     m.length - pt.arc + extra[m.name], pt.weight, key,
                                     slice(n, n + ni)))
            n += ni
        self.n_inflow = n

    def of_group(self, key):
        """The strips of one group."""
        return [s for s in self.strips if s.group == key]
