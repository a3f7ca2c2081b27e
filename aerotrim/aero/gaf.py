"""Tabulated generalised aerodynamic forces (GAF) Q(ik).

Convention (Karpel, seed 004, Eq. 17): the aerodynamic generalised forces are
``f(t) = q_dyn * Q(ik) * xi`` for harmonic motion ``xi = xi0 exp(i omega t)`` with reduced frequency
``k = omega b / V`` (``b`` the reference semichord, m) and dynamic pressure ``q_dyn = rho V^2 / 2``.
A positive entry is a force doing positive work along the generalised coordinate. The equations of
motion in modal coordinates read ``M xi'' + B xi' + K xi = q_dyn Q xi``.

Columns are partitioned into ``structural`` (the modes; rows are always the structural modes),
``control`` (control-surface deflections, rad) and ``gust`` (gust velocity over V, i.e. the gust angle
in rad, referred to the reference point).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

__all__ = ["GAF"]


@dataclass
class GAF:
    """Generalised aerodynamic forces tabulated on reduced frequencies.

    Parameters
    ----------
    k : array (n_k,)
        Reduced frequencies ``omega b / V`` (dimensionless, ascending, >= 0).
    Q : complex array (n_k, n_rows, n_cols)
        GAF matrices per unit dynamic pressure (units of generalised force per Pa per unit
        generalised coordinate).
    semichord : float or None
        Reference semichord b (m) that defines k; None when unknown (fits in k work; state-space
        assembly and physical weighting need it).
    mach : float
        Mach number of the data.
    partitions : dict of str -> list of int
        Column indices of ``"structural"``, ``"control"`` and ``"gust"`` columns.
    row_names, col_names : list of str
        Names of the rows (modes) and columns.
    """

    k: np.ndarray
    Q: np.ndarray
    semichord: float | None = None
    mach: float = 0.0
    partitions: dict = field(default_factory=dict)
    row_names: list = field(default_factory=list)
    col_names: list = field(default_factory=list)

    def __post_init__(self):
        try:
            k = np.asarray(self.k)
            Q = np.asarray(self.Q)
        except (TypeError, ValueError) as exc:
            raise InputError("GAF k/Q", type(self.k).__name__, f"numeric arrays ({exc})") from None
        if k.dtype.kind not in "iuf" or (k.dtype.kind == "c" and np.any(k.imag)):
            raise InputError("GAF k", f"dtype {k.dtype}", "real reduced frequencies (k = omega b / V)")
        if Q.dtype.kind not in "iufc":
            raise InputError("GAF Q", f"dtype {Q.dtype}", "a numeric (complex) array")
        self.k = k.astype(float).ravel()
        self.Q = Q.astype(complex)
        if self.Q.ndim != 3 or self.Q.shape[0] != self.k.size:
            raise InputError("GAF Q shape", self.Q.shape, f"(n_k={self.k.size}, n_rows, n_cols)")
        if self.k.size == 0 or 0 in self.Q.shape:
            raise InputError("GAF Q shape", self.Q.shape, "at least one k, one row and one column")
        if not np.all(np.isfinite(self.k)):
            raise InputError("GAF k", self.k.tolist(), "finite reduced frequencies (no nan/inf)")
        if np.any(self.k < 0) or np.any(np.diff(self.k) <= 0):
            raise InputError("GAF k", self.k.tolist(), "ascending non-negative reduced frequencies")
        bad = ~np.isfinite(self.Q)
        if bad.any():
            i, r, c = (int(v[0]) for v in np.nonzero(bad))
            raise InputError(f"GAF Q[{i}, {r}, {c}]", complex(self.Q[i, r, c]),
                             f"finite values (nan/inf at {int(bad.sum())} entries, first at k = {self.k[i]:g})")
        if self.semichord is not None:
            b = np.asarray(self.semichord)
            if b.ndim != 0 or b.dtype.kind not in "iuf":
                raise InputError("GAF semichord", self.semichord if b.size < 5 else f"array {b.shape}",
                                 "one positive length in m (a scalar)")
            self.semichord = float(b)
            if not (np.isfinite(self.semichord) and self.semichord > 0):
                raise InputError("GAF semichord", self.semichord, "a positive length in m")
        m = np.asarray(self.mach)
        if m.ndim != 0 or m.dtype.kind not in "iuf" or not 0 <= float(m) < 10:
            raise InputError("GAF mach", self.mach, "one Mach number >= 0 (a scalar)")
        self.mach = float(m)
        n_k, n_r, n_c = self.Q.shape
        if not self.partitions:
            self.partitions = {"structural": list(range(n_c))}
        for name, cols in self.partitions.items():
            if any(not isinstance(c, (int, np.integer)) or not 0 <= c < n_c for c in cols):
                raise InputError(f"GAF partition {name!r}", list(cols), f"column indices 0 to {n_c - 1}")
        used = [c for cols in self.partitions.values() for c in cols]
        if len(used) != len(set(used)):
            raise InputError("GAF partitions", dict(self.partitions), "each column in one partition")
        if not self.row_names:
            self.row_names = [f"mode{i + 1}" for i in range(n_r)]
        if not self.col_names:
            self.col_names = self.row_names[:n_c] + [f"col{i + 1}" for i in range(n_r, n_c)]
        if len(self.row_names) != n_r or len(self.col_names) != n_c:
            raise InputError("GAF row_names/col_names", (len(self.row_names), len(self.col_names)),
                             f"{n_r} row names and {n_c} column names")

    @property
    def shape(self):
        return self.Q.shape

    def columns(self, partition):
        """Column indices of a partition (empty list if it is absent)."""
        return list(self.partitions.get(partition, []))

    def select(self, partitions=("structural",)):
        """A GAF with only the columns of the given partitions."""
        cols = [c for p in partitions for c in self.columns(p)]
        parts, start = {}, 0
        for p in partitions:
            n = len(self.columns(p))
            if n:
                parts[p] = list(range(start, start + n))
            start += n
        return GAF(self.k, self.Q[:, :, cols], self.semichord, self.mach, parts,
                   list(self.row_names), [self.col_names[c] for c in cols])

    def save(self, path):
        """Write ``.npz`` with arrays ``k`` and ``Q`` plus metadata."""
        parts = np.array([f"{p}:{','.join(map(str, c))}" for p, c in self.partitions.items()])
        extra = {} if self.semichord is None else {"semichord": self.semichord}
        np.savez(path, k=self.k, Q=self.Q, mach=self.mach, partitions=parts,
                 row_names=np.array(self.row_names), col_names=np.array(self.col_names), **extra)

    @classmethod
    def load(cls, path, semichord=None):
        """Read a ``.npz`` with at least ``k`` and ``Q``.

        ``semichord`` (m) supplies or replaces the stored one; with neither, ``semichord`` is
        None: the reduced frequency is dimensionless, so fitting works, and only uses that need
        physical time (state-space assembly, physical weighting) must supply it. A file that is
        not an ``.npz`` archive, arrays of strings, NaN, complex ``k``, partitions out of range or
        a semichord that is not one number are refused with an :class:`InputError`; a real-valued
        ``Q`` warns (no imaginary part: no aerodynamic damping).
        """
        import zipfile

        from ..errors import warn_input
        try:
            d = np.load(path, allow_pickle=False)
        except FileNotFoundError:
            raise InputError("GAF file", str(path), "an existing .npz file") from None
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            raise InputError("GAF file", str(path),
                             f"an .npz archive written by numpy.savez ({type(exc).__name__}: {exc})") from None
        if not hasattr(d, "files"):
            raise InputError("GAF file", str(path), "an .npz archive (this is a single .npy array)")
        with d:
            try:
                files = set(d.files)
                if "k" not in files or "Q" not in files:
                    raise InputError(f"GAF file {path}", sorted(files), "arrays 'k' and 'Q'")
                k, Q = d["k"], d["Q"]
                stored = d["semichord"] if "semichord" in files else None
                mach = d["mach"] if "mach" in files else 0.0
                parts_raw = d["partitions"] if "partitions" in files else []
                rows = [str(s) for s in d["row_names"]] if "row_names" in files else []
                cols = [str(s) for s in d["col_names"]] if "col_names" in files else []
            except ValueError as exc:  # object arrays need pickle
                raise InputError(f"GAF file {path}", "object arrays",
                                 f"numeric arrays saved without pickling ({exc})") from None
        if stored is not None:
            b = np.asarray(stored)
            if b.ndim != 0 or b.dtype.kind not in "iuf":
                raise InputError(f"GAF file {path}: semichord", f"{b.dtype} array {b.shape}",
                                 "one positive length in m (a scalar)")
            stored = float(b)
        if semichord is not None and stored is not None and not np.isclose(semichord, stored):
            warn_input(f"GAF file {path}: semichord {semichord:g} m given replaces the stored {stored:g} m")
        b = semichord if semichord is not None else stored
        parts = {}
        for item in np.atleast_1d(parts_raw):
            name, _, text = str(item).partition(":")
            try:
                parts[name] = [int(c) for c in text.split(",") if c]
            except ValueError:
                raise InputError(f"GAF file {path}: partitions", str(item),
                                 "'name:0,1,2' column lists") from None
        Qa = np.asarray(Q)
        if Qa.dtype.kind in "iuf" and Qa.size and Qa.ndim == 3:
            warn_input(f"GAF file {path}: Q is real ({Qa.dtype}): it has no imaginary part, so no "
                       "aerodynamic damping (was the complex array saved?)")
        return cls(k, Q, b, mach, parts, rows, cols)
