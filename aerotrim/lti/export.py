"""Export and import of named state-space models (linear models, reduced models, controllers).

Two formats, chosen by the file extension:

* ``.npz`` (numpy): arrays ``A, B, C, D`` and ``state_names``, ``input_names``, ``output_names``
  (string arrays), ``reference`` (a JSON string of the reference conditions) and any extra
  arrays (e.g. ``hsv``);
* ``.mat`` (MATLAB 5, ``scipy.io.savemat``): the same variables; names are cell arrays of char
  (``sys = ss(A, B, C, D, 'StateName', state_names, 'InputName', input_names, 'OutputName',
  output_names)`` rebuilds the model in MATLAB), ``reference`` the JSON string.

Matrices are in SI units (rad for angles), ``dx/dt = A x + B u``, ``y = C x + D u``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = ["save_statespace", "load_statespace", "write_matrices"]

SUFFIXES = (".npz", ".mat")


def _suffix(path):
    p = Path(path)
    suf = p.suffix.lower()
    if suf not in SUFFIXES:
        raise InputError("file", str(path), "a name ending in .npz or .mat")
    return suf


def _jsonable(o):
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in (o.tolist() if isinstance(o, np.ndarray) else o)]
    if isinstance(o, (np.floating, float)):
        return float(o) if np.isfinite(o) else None
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, complex):
        return [o.real, o.imag]
    return o


def write_matrices(path, arrays, names):
    """Write ``arrays`` (dict of numbers/arrays) and ``names`` (dict of string lists) to ``path``.

    ``.npz``: names as unicode arrays; ``.mat``: names as cell arrays of char (row vectors). The
    extension decides the format (anything but ``.mat`` is written by ``numpy.savez``, which adds
    ``.npz`` if missing). Returns the path.
    """
    path = str(path)
    if path.lower().endswith(".mat"):
        from scipy.io import savemat
        data = {k: np.asarray(v) for k, v in arrays.items()}
        for k, v in names.items():
            cell = np.empty((len(v), 1), dtype=object)
            for i, s in enumerate(v):
                cell[i, 0] = str(s)
            data[k] = cell
        savemat(path, data, do_compression=True, oned_as="column")
    else:
        data = {k: np.asarray(v) for k, v in arrays.items()}
        data.update({k: np.array([str(s) for s in v], dtype=str) for k, v in names.items()})
        np.savez(path, **data)
    return path


def save_statespace(sys, path, reference=None, extra=None):
    """Write a python-control ``StateSpace`` (or anything with A, B, C, D) to ``.npz`` / ``.mat``.

    Parameters
    ----------
    sys : control.StateSpace
        Its ``state_labels``, ``input_labels``, ``output_labels`` are written as the names.
    path : str or Path
        ``*.npz`` or ``*.mat``.
    reference : dict, optional
        Reference conditions (operating point, speed, density ...) stored as a JSON string.
    extra : dict, optional
        Further numeric arrays or strings (e.g. ``hsv``, ``method``).
    """
    _suffix(path)
    from .reduce import as_statespace
    A, B, C, D, s, i, o, ref = as_statespace(sys, reference)
    A = A.toarray() if hasattr(A, "toarray") else A
    arrays = {"A": A, "B": B, "C": C, "D": D, "reference": json.dumps(_jsonable(ref))}
    for k, v in (extra or {}).items():
        arrays[k] = v if isinstance(v, str) else np.asarray(v)
    return write_matrices(path, arrays, {"state_names": s, "input_names": i, "output_names": o})


def _strings(v):
    v = np.asarray(v, dtype=object).ravel()
    out = []
    for s in v:
        s = np.asarray(s).ravel()
        out.append(str(s[0]) if s.size else "")
    return out


def load_statespace(path):
    """Read a model written by :func:`save_statespace` or ``Linearization.save`` (``.npz`` / ``.mat``).

    Returns a python-control ``StateSpace`` with named signals; its ``reference`` attribute holds
    the stored reference conditions (dict) and ``extra`` any further stored arrays.
    """
    import control
    suf = _suffix(path)
    p = Path(path)
    if not p.is_file():
        raise InputError("model file", str(path), "an existing .npz or .mat file")
    if suf == ".mat":
        from scipy.io import loadmat
        raw = loadmat(str(p))
        data = {k: v for k, v in raw.items() if not k.startswith("__")}
        names = {k: _strings(data.pop(k)) for k in ("state_names", "input_names", "output_names")
                 if k in data}
        ref = data.pop("reference", None)
        ref = str(np.asarray(ref).ravel()[0]) if ref is not None and np.asarray(ref).size else None
    else:
        try:
            with np.load(p, allow_pickle=False) as f:
                data = {k: f[k] for k in f.files}
        except (ValueError, OSError) as exc:
            raise InputError("model file", str(path), f"a readable .npz file ({exc})") from None
        names = {k: [str(s) for s in data.pop(k)] for k in ("state_names", "input_names", "output_names")
                 if k in data}
        ref = data.pop("reference", None)
        ref = str(ref) if ref is not None else None
    for key in ("A", "B", "C", "D"):
        if key not in data:
            raise InputError(f"model file {p.name}", sorted(data), f"arrays A, B, C, D (missing {key})")
    A = np.atleast_2d(np.asarray(data.pop("A"), float))
    n = A.shape[0] if A.size else 0
    B = np.asarray(data.pop("B"), float).reshape(n, -1)
    C = np.asarray(data.pop("C"), float).reshape(-1, n)
    D = np.asarray(data.pop("D"), float).reshape(C.shape[0], B.shape[1])
    if not all(np.all(np.isfinite(m)) for m in (A, B, C, D)):
        raise InputError(f"model file {p.name}", "non-finite entries", "finite A, B, C, D")
    s = names.get("state_names") or [f"x[{k}]" for k in range(n)]
    i = names.get("input_names") or [f"u[{k}]" for k in range(B.shape[1])]
    o = names.get("output_names") or [f"y[{k}]" for k in range(C.shape[0])]
    if (len(s), len(i), len(o)) != (n, B.shape[1], C.shape[0]):
        raise InputError(f"model file {p.name} names", (len(s), len(i), len(o)),
                         f"{n} state, {B.shape[1]} input and {C.shape[0]} output names")
    sys = control.ss(A, B, C, D, states=s, inputs=i, outputs=o, name=p.stem)
    try:
        sys.reference = json.loads(ref) if ref else {}
    except json.JSONDecodeError:
        sys.reference = {}
    sys.extra = data
    return sys
