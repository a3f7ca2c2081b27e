"""Doublet-lattice generalised aerodynamic forces of a planform with given mode shapes (``panelaero``).

The ``panelaero`` package (Voss, DLR; BSD-3, optional dependency ``aerotrim[dlm]``) gives the panel
aerodynamic influence matrix ``Q_jj(k)`` relating the pressure jump ``dcp_j`` (positive lift, along
the +z normal of an x-aft / y-right / z-up aerodynamic grid) to the normalwash ``w_j / U`` at the
three-quarter-chord points (VLM steady part plus the DLM oscillatory increment; panelaero's k is
``omega / U`` in 1/m). For a structural motion ``h(x, y)`` (m, positive UP) with time dependence
``exp(i omega t)`` the normalwash (incidence) is ``w_j / U = -(dh/dx + i (k/b) h)`` at the 3/4-chord
points, and the generalised forces per unit dynamic pressure (convention of :mod:`aerotrim.aero.gaf`)::

    Q(ik) = H_k^T diag(A) Q_jj(k) W_j,   W_j = -(dH/dx + i k/b H_j)

with ``H`` the modal heave at the 1/4-chord (force) and 3/4-chord points. aerotrim's beam models
have bending ``w`` positive DOWN and twist ``theta`` nose up about the elastic axis at ``x_ea``,
so ``h = -(w(y) + (x - x_ea) theta(y))`` and ``dh/dx = -theta(y)``.
"""

from __future__ import annotations

import copy
import logging
import sys
import time
from contextlib import contextmanager

import numpy as np

from ..errors import InputError
from .gaf import GAF

__all__ = ["rectangular_grid", "Lattice", "panel_aic", "gaf", "Progress"]


def _panelaero(with_vlm=False):
    try:
        from panelaero import DLM, VLM
    except ModuleNotFoundError:
        raise InputError("panelaero", "not installed",
                         "the optional doublet-lattice package: pip install 'aerotrim[dlm]'") from None
    return (DLM, VLM) if with_vlm else DLM


@contextmanager
def _quiet():
    # panelaero warns about the mirrored (left-hand) panels it creates itself for xz symmetry
    log = logging.getLogger()
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)


def rectangular_grid(semi_span, chord, n_chord=8, n_span=16):
    """Aerodynamic panel grid of a rectangular half wing (root at y = 0, leading edge at x = 0).

    Returns the ``panelaero`` aerogrid dict (x aft, y right, z up; 1/4-chord doublet line and
    3/4-chord collocation points) with extra keys ``"y"`` (panel mid-span stations, m) and
    ``"x_k"``, ``"x_j"`` (chordwise positions of the force and collocation points, m).
    """
    for name, v in (("semi_span", semi_span), ("chord", chord)):
        if not v > 0:
            raise InputError(name, v, "a positive length in m")
    for name, v in (("n_chord", n_chord), ("n_span", n_span)):
        if not (isinstance(v, (int, np.integer)) and v >= 1):
            raise InputError(name, v, "a positive integer")
    xe = np.linspace(0.0, chord, n_chord + 1)
    ye = np.linspace(0.0, semi_span, n_span + 1)
    x0, y0 = np.meshgrid(xe[:-1], ye[:-1])
    x1, y1 = np.meshgrid(xe[1:], ye[1:])
    x0, x1, y0, y1 = (a.ravel() for a in (x0, x1, y0, y1))
    dx = x1 - x0
    ym = 0.5 * (y0 + y1)
    z = np.zeros_like(x0)
    n = x0.size
    return {
        "offset_P1": np.column_stack([x0 + 0.25 * dx, y0, z]),
        "offset_P3": np.column_stack([x0 + 0.25 * dx, y1, z]),
        "offset_l": np.column_stack([x0 + 0.25 * dx, ym, z]),
        "offset_k": np.column_stack([x0 + 0.25 * dx, ym, z]),
        "offset_j": np.column_stack([x0 + 0.75 * dx, ym, z]),
        "N": np.tile([0.0, 0.0, 1.0], (n, 1)),
        "A": dx * (y1 - y0),
        "l": dx,
        "n": n,
        "y": ym,
        "x_k": x0 + 0.25 * dx,
        "x_j": x0 + 0.75 * dx,
    }


_GRID_KEYS = ("offset_P1", "offset_P3", "offset_l", "offset_k", "offset_j", "N", "A", "l", "n")


class Progress:
    """A one-line progress display on stderr (``\r``-updated), e.g. ``doublet lattice: k 3/20``.

    ``enabled=None`` shows it only when stderr is a terminal.
    """

    def __init__(self, label, total, enabled=None, stream=None):
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.label, self.total, self.enabled = label, total, enabled
        self.t0 = time.perf_counter()

    def update(self, i, detail=""):
        """Report ``i`` of ``total`` steps done (``detail``: e.g. the current k)."""
        if self.enabled:
            self.stream.write(f"\r{self.label}: {i}/{self.total} {detail} "
                              f"{time.perf_counter() - self.t0:6.1f} s ")
            self.stream.flush()

    def close(self):
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


def _classes(Q):
    """Rows of the integer array ``Q`` (m, c) grouped when equal: ``(first, inverse)`` with
    ``Q[first][inverse] == Q``. Columns are coded one at a time into one integer per row (one 1-D
    sort each, constant columns skipped), far cheaper than ``numpy.unique(axis=0)``."""
    code, radix = np.zeros(Q.shape[0], np.int64), 1
    for col in Q.T:
        if col.min() == col.max():
            continue
        u, inv = np.unique(col, return_inverse=True)
        if radix * u.size >= 2 ** 62:           # too many distinct values to code: the slow way
            _, first, inverse = np.unique(Q, axis=0, return_index=True, return_inverse=True)
            return first, inverse.ravel()
        code += inv.ravel() * radix
        radix *= u.size
    _, first, inverse = np.unique(code, return_index=True, return_inverse=True)
    return first, inverse.ravel()


def _one_blas_thread():
    """Limit BLAS to one thread: the n x n complex solves per k are 10x slower oversubscribed."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:   # a core dependency; stay usable without it
        from contextlib import nullcontext
        return nullcontext()
    return threadpool_limits(1, user_api="blas")


class Lattice:
    """The doublet-lattice influence of a panel grid with everything independent of k built once.

    ``aic(k)`` is the AIC ``A_jj`` (normalwash per unit pressure jump; ``Q_jj = -A_jj^-1``) at
    panelaero's ``k = omega / U`` (1/m): the steady vortex-lattice part (panelaero's VLM, computed
    once) plus the oscillatory doublet-lattice increment of Rodden et al. (1971, parabolic
    approximation) with panelaero's kernel function (Laschka's integral approximation).

    Our share, the assembly around the kernel, differs from ``panelaero.DLM.calc_Qjjs`` in three
    ways, none changing the result beyond round-off:

    * the geometry (receiver-sender coordinates, panel semiwidths, the VLM part) is computed once
      for all k instead of once per k;
    * the kernel is evaluated once per distinct receiver-sender geometry (a regular grid repeats
      the same relative positions many times: 16 x 26 panels have about 1 % distinct pairs);
    * with ``symmetric=True`` only the receivers of the given half are needed: the mirrored AIC of
      a planar grid is ``[[P, R], [R, P]]``, so the symmetric-motion ``Q_jj = -(P - R)^-1``, an
      n x n solve in place of panelaero's 2n x 2n inverse; and the modal pressures come from a
      solve with the normalwash columns, not from ``Q_jj`` itself.

    Non-planar grids (any ``|z_bar| / e > 0.001``) use panelaero's own ``calc_Ajj`` per k on the
    full (mirrored) system.
    """

    #: receiver-sender geometries closer than this (relative to the largest panel chord) share a kernel value
    KEY_TOL = 1e-12

    def __init__(self, grid, mach=0.0, symmetric=True):
        DLM, VLM = _panelaero(with_vlm=True)
        if not 0.0 <= mach < 1.0:
            raise InputError("mach", mach, "a subsonic Mach number 0 <= M < 1")
        ag = {key: (grid[key].copy() if isinstance(grid[key], np.ndarray) else grid[key])
              for key in _GRID_KEYS}
        self.n, self.mach, self.symmetric = int(ag["n"]), float(mach), bool(symmetric)
        n = self.n
        with _quiet(), np.errstate(all="ignore"):
            full = VLM.mirror_aerogrid_xz(ag) if symmetric else ag
            self._full = full
            vlm = VLM.calc_Ajj(aerogrid=copy.deepcopy(full), Ma=self.mach)[0]
            self._geometry(full)
        # the mirrored AIC is [[P, R], [R, P]] for planar grids (checked on the steady part);
        # panelaero's mirror flips the normals, which breaks it for dihedral (non-planar) grids
        self.reduced = symmetric and self.planar and all(
            np.abs(X - Y).max() <= 1e-12 * np.abs(vlm).max()
            for X, Y in ((vlm[n:, n:], vlm[:n, :n]), (vlm[n:, :n], vlm[:n, n:])))
        self._vlm = vlm[:n] if (self.reduced or not symmetric) else vlm
        if not (self.reduced or not symmetric):
            self._pairs = None

    def _geometry(self, full):
        n = self.n
        Pr = full["offset_j"][:n]                      # receivers: the given half
        Pm, Pp, Ps = full["offset_P1"], full["offset_P3"], full["offset_l"]
        e = np.abs(0.5 * ((Pp[:, 2] - Pm[:, 2]) ** 2 + (Pp[:, 1] - Pm[:, 1]) ** 2) ** 0.5)
        sin_g = (Pp[:, 2] - Pm[:, 2]) / (2.0 * e)
        cos_g = (Pp[:, 1] - Pm[:, 1]) / (2.0 * e)
        tan_l = (Pp[:, 0] - Pm[:, 0]) / (2.0 * e)
        gamma = np.arcsin(sin_g)
        xsr = Pr[:, 0][:, None] - Ps[:, 0][None, :]
        ysr = Pr[:, 1][:, None] - Ps[:, 1][None, :]
        zsr = Pr[:, 2][:, None] - Ps[:, 2][None, :]
        ybar = ysr * cos_g + zsr * sin_g
        zbar = zsr * cos_g - ysr * sin_g
        gamma_sr = gamma[None, :] - gamma[:n, None]
        shape = xsr.shape
        self.planar = bool(np.all(np.abs(zbar) / e[None, :] <= 0.001))
        DLM = _panelaero()
        if not self.planar or not hasattr(DLM, "kernelfunction"):
            self._pairs = None
            return
        cols = [xsr, ybar, zbar, gamma_sr, np.broadcast_to(tan_l, shape), np.broadcast_to(e, shape),
                np.broadcast_to(np.asarray(full["l"], float), shape)]
        K = np.stack([np.ravel(c) for c in cols], axis=1)
        tol = self.KEY_TOL * max(float(np.max(full["l"])), 1e-300)
        first, inverse = _classes(np.round(K / tol).astype(np.int64))
        self._pairs = K[first].T.copy()                # representative geometry of each class
        self._inverse = inverse.reshape(shape)
        self.n_pairs, self.n_distinct = K.shape[0], first.size

    def _dlm_planar(self, k):
        """Oscillatory increment, planar parabolic DLM (Rodden 1971 eqs 28-34), on the distinct pairs."""
        DLM = _panelaero()
        x, y, z, g, tl, e, c = self._pairs
        kern = lambda eb: DLM.kernelfunction(x, y, z, g, tl, eb, k, self.mach, method="Laschka")[0]
        P1m, P1p, P1s = kern(-e), kern(e), kern(0)
        e2 = e * e
        A1 = (P1m - 2.0 * P1s + P1p) / (2.0 * e2)
        B1 = (P1p - P1m) / (2.0 * e)
        y2, z2 = y * y, z * z
        F = 2.0 * e / (y2 - e2)
        D1 = c / (np.pi * 8.0) * (((y2 - z2) * A1 + y * B1 + P1s) * F
                                  + (0.5 * B1 + y * A1) * np.log(((y - e) ** 2 + z2) / ((y + e) ** 2 + z2))
                                  + 2.0 * e * A1)
        return D1[self._inverse]

    def aic(self, k):
        """The AIC solved at panelaero's ``k = omega / U`` (1/m).

        (n, n): the grid's own, or for a mirrored planar grid the symmetric-motion ``P - R``;
        (2n, 2n) for a mirrored non-planar grid (panelaero's full system).
        """
        rows = self._vlm.shape[0]
        with _quiet(), np.errstate(all="ignore"):
            if k == 0.0:
                A = self._vlm.astype(complex)
            elif self._pairs is not None:
                A = self._vlm + self._dlm_planar(float(k))
            else:
                DLM = _panelaero()
                A = self._vlm + DLM.calc_Ajj(aerogrid=copy.deepcopy(self._full), Ma=self.mach,
                                             k=float(k), method="parabolic")[:rows]
        n = self.n
        return A[:, :n] - A[:, n:] if self.reduced else A

    def solve(self, k, W):
        """Pressure jumps ``dcp = Q_jj W`` (n, m) for normalwash columns ``W`` (n, m): one LU solve."""
        A = self.aic(k)
        if A.shape[0] == self.n:
            return -np.linalg.solve(A, W)
        X = np.linalg.solve(A, np.vstack([W, np.zeros_like(W)]))     # (A^-1)[:, :n] W
        return -(X[: self.n] - X[self.n:])

    def qjj(self, k):
        """``Q_jj`` (n, n) at panelaero's k (1/m), as ``panelaero.DLM.calc_Qjjs`` defines it."""
        return self.solve(k, np.eye(self.n, dtype=complex))


def panel_aic(grid, k_red, semichord, mach=0.0, symmetric=True, progress=None):
    """``Q_jj`` (complex ``(n_k, n, n)``) at reduced frequencies ``k_red = omega b / U``.

    ``symmetric=True`` mirrors the half wing about the root plane (a wall or a symmetric aircraft).
    The k-independent geometry is built once (:class:`Lattice`); ``progress`` (None: when stderr
    is a terminal) shows one line per reduced frequency.
    """
    lat = Lattice(grid, mach, symmetric)
    kk = np.atleast_1d(np.asarray(k_red, float)) / semichord
    bar = Progress("doublet lattice, k", kk.size, progress)
    out = np.empty((kk.size, lat.n, lat.n), complex)
    with _one_blas_thread():
        for i, ki in enumerate(kk):
            out[i] = lat.qjj(ki)
            bar.update(i + 1, f"(k = {ki * semichord:.3g})")
    bar.close()
    return out


def gaf(wing, k, modal=None, n_chord=8, n_span=16, mach=None, symmetric=True, progress=None):
    """Doublet-lattice GAFs of a straight rectangular wing in its structural modes.

    Parameters
    ----------
    wing : object
        With ``semi_span`` (m), ``chord`` (m), ``elastic_axis`` (fraction of chord from the leading
        edge) and ``modal`` (unless ``modal`` is given), e.g. ``aerotrim.load("goland_wing")``.
    k : array_like
        Reduced frequencies ``omega b / V`` (ascending, >= 0), ``b = chord / 2``.
    modal : ModalModel, optional
        Mode shapes ``shapes["w"]`` (bending, m, positive down) and ``shapes["theta"]`` (twist, rad,
        nose up) on ``nodes`` (m from the root).
    n_chord, n_span : int
        Panels along the chord and the semi-span.
    mach : float, optional
        Mach number (default the wing's ``mach`` or 0).
    symmetric : bool
        Mirror image about the root (clamped wing at a wall / symmetric half model).
    progress : bool or None
        One stderr line per reduced frequency; None (default) shows it when stderr is a terminal.

    Returns
    -------
    GAF
        Structural rows and columns, ``semichord = chord / 2``.

    Notes
    -----
    The panel geometry and the steady (VLM) part are built once (:class:`Lattice`); per k the
    pressures of all modes come from one LU solve ``A_jj(k) dcp = -W_j`` (no inverse).
    """
    k = np.atleast_1d(np.asarray(k, float))
    modal = getattr(wing, "modal", None) if modal is None else modal
    try:
        s, c, xea = float(wing.semi_span), float(wing.chord), float(wing.elastic_axis) * float(wing.chord)
    except AttributeError:
        raise InputError("wing", type(wing).__name__,
                         "an object with semi_span, chord and elastic_axis (fraction of chord)") from None
    if modal is None or modal.nodes is None or not {"w", "theta"} <= set(modal.shapes):
        raise InputError("modal shapes", None if modal is None else sorted(modal.shapes),
                         "'w' and 'theta' on nodes")
    b = 0.5 * c
    mach = float(getattr(wing, "mach", 0.0) or 0.0) if mach is None else float(mach)
    grid = rectangular_grid(s, c, n_chord, n_span)
    nodes = np.asarray(modal.nodes, float)
    interp = lambda shape: np.column_stack([np.interp(grid["y"], nodes, col)
                                            for col in np.asarray(shape, float).T])
    w, th = interp(modal.shapes["w"]), interp(modal.shapes["theta"])
    Hk = -(w + (grid["x_k"] - xea)[:, None] * th)
    Hj = -(w + (grid["x_j"] - xea)[:, None] * th)
    dHdx = -th
    lat = Lattice(grid, mach, symmetric)
    bar = Progress("doublet lattice, k", k.size, progress)
    Q = np.empty((k.size, Hk.shape[1], Hj.shape[1]), complex)
    with _one_blas_thread():
        for l, kl in enumerate(k):
            W = -(dHdx + 1j * (kl / b) * Hj)                    # normalwash per unit modal amplitude
            dcp = lat.solve(kl / b, W)                          # Q_jj W, Q_jj = -A_jj^-1
            Q[l] = Hk.T @ (grid["A"][:, None] * dcp)
            bar.update(l + 1, f"(k = {kl:.3g})")
    bar.close()
    names = list(modal.mode_names)
    return GAF(k, Q, b, mach, {"structural": list(range(Q.shape[2]))}, names, names)
