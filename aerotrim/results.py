"""One serialisable record for every result kind (trim, linearisation, equilibrium, flutter,
simulation, manoeuvre).

Every result class derives from :class:`Record` and defines ``to_dict()`` with its named fields
(SI units, radians). :meth:`Record.record` turns that into plain JSON types with a ``kind`` key, so
studies, files and the command line store any result the same way::

    rec = at.trim(ac, at.LevelFlight(speed=53.64)).record()   # {"kind": "trim", "status": ...}
    at.results.save_json(rec, "trim.json")
"""

from __future__ import annotations

import json
import math
import os
import tempfile

import numpy as np

__all__ = ["Record", "jsonable", "save_json"]


def jsonable(obj):
    """``obj`` with numpy arrays and scalars as lists and floats, complex numbers as
    ``[real, imag]``, NaN and inf as None, tuples as lists; dict keys as strings."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (complex, np.complexfloating)):
        return [jsonable(float(obj.real)), jsonable(float(obj.imag))]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    return obj


class Record:
    """Mixin for result classes: ``record()`` is ``{"kind": ..., **to_dict()}`` in JSON types."""

    record_kind = "result"

    def to_dict(self):  # pragma: no cover - every result class defines it
        raise NotImplementedError

    def record(self):
        """The result as one JSON-serialisable dict with a ``kind`` key."""
        return {"kind": self.record_kind, **jsonable(self.to_dict())}

    def to_json(self, indent=None):
        """:meth:`record` as a JSON string."""
        return json.dumps(self.record(), indent=indent)


def save_json(record, path):
    """Write a record (a :class:`Record` or a dict) to ``path`` atomically (temp file + rename)."""
    data = record.record() if isinstance(record, Record) else jsonable(record)
    path = os.fspath(path)
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(path)) or ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=1)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
