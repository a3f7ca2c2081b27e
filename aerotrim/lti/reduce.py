"""Model reduction of linear time-invariant state-space models.

Three methods, each returning a :class:`ReducedModel` that keeps the full model's input and output
names and reference conditions (operating point, speed, density, ...) and reports its error:

* :func:`balanced_truncation`: square-root balanced truncation (Laub/Tombs-Sorensen form) of the
  asymptotically stable part; the unstable and marginal part (``Re(lambda) >= -tol``, e.g. a fluttering
  mode or the rigid-body integrators of an aircraft) is split off by an ordered real Schur form and a
  Sylvester decoupling and kept exactly. With ``P``, ``Q`` the controllability and observability
  Gramians of the stable part ``(A_s, B_s, C_s)``::

      A_s P + P A_s^T + B_s B_s^T = 0,   A_s^T Q + Q A_s + C_s^T C_s = 0,
      P = L_c L_c^T,  Q = L_o L_o^T,  L_o^T L_c = U S V^T,
      T = L_c V_1 S_1^-1/2,  W = L_o U_1 S_1^-1/2,  (A_r, B_r, C_r) = (W^T A_s T, W^T B_s, C_s T)

  The Hankel singular values are ``diag(S)``; the error of the stable part obeys
  ``||G_s - G_r||_inf <= 2 sum_{i > r} sigma_i`` (Glover 1984; Enns 1984).
* :func:`modal_truncation`: keep the modes of lowest ``|lambda|`` (or most dominant) in real modal
  form; the discarded ones are statically residualised (``D_r = D - C_2 A_2^-1 B_2``, the
  zero-frequency gain is exact) unless ``residualise=False``.
* :func:`krylov`: rational Krylov moment matching (rational Arnoldi) about chosen complex
  frequencies ``s_j`` (1/s): one-sided (Galerkin, ``V`` spans ``(s_j I - A)^-k B``, matches
  ``k`` moments per shift) or two-sided (Petrov-Galerkin with ``W`` from ``(s_j I - A)^-T C^T``,
  matches ``2 k``). It needs one sparse LU per shift and no dense decomposition of ``A``, so it
  is the method for large sparse systems. Complex shifts are made real by splitting each basis
  vector into real and imaginary parts (the conjugate shift is matched as well).

The error reported is the measured peak ``max_omega sigma_max(G(i omega) - G_r(i omega))`` on a
frequency grid built from the poles of both models, refined around the largest grid values by a
bounded scalar search (:func:`hinf_norm`). For balanced truncation it is the error of the stable
part (the unstable part cancels exactly); ``relative_error`` divides by the peak of the full
model's stable part (the full model if it has no unstable part; for Krylov, by the peak of the full
model's response on the imaginary axis).

Units are those of the model (time in s, frequencies in rad/s). Inputs: a python-control
``StateSpace``, an :class:`aerotrim.Linearization`, an ``(A, B, C, D)`` tuple, or a file written by
:func:`aerotrim.lti.export.save_statespace` / ``Linearization.save``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from ..errors import InputError

__all__ = ["ReducedModel", "balanced_truncation", "BalancedTruncation", "modal_truncation", "krylov", "reduce",
           "stable_unstable_split", "hankel_singular_values", "hinf_norm", "hinf_error",
           "frequency_response", "as_statespace", "METHODS"]

METHODS = ("balanced", "modal", "krylov")


# ---------------------------------------------------------------------------------- conversion
def _names(sys, attr, n, prefix):
    labels = getattr(sys, attr, None)
    return list(labels) if labels is not None and len(labels) == n else [f"{prefix}[{i}]" for i in range(n)]


def as_statespace(obj, reference=None):
    """``(A, B, C, D, state_names, input_names, output_names, reference)`` of a linear model.

    ``obj`` is a python-control ``StateSpace`` (its ``reference`` attribute, if any, is kept), a
    :class:`~aerotrim.Linearization` (reference: model name, operating-point states and controls,
    airspeed/altitude when known), a ``(A, B, C, D)`` tuple or a path to a saved model.
    """
    from ..linearize import Linearization
    ref = {}
    if isinstance(obj, (str, bytes)) or hasattr(obj, "__fspath__"):
        from .export import load_statespace
        obj = load_statespace(obj)
    if isinstance(obj, Linearization):
        ref = {"model": obj.model.name, "x0": np.asarray(obj.op.x, float).tolist(),
               "u0": np.asarray(obj.op.u, float).tolist()}
        outs = getattr(obj.op, "outputs", None) or {}
        for key in ("airspeed", "altitude", "density"):
            if key in outs:
                ref[key] = float(outs[key])
        A, B, C, D = obj.A, obj.B, obj.C, obj.D
        s, i, o = list(obj.state_names), list(obj.input_names), list(obj.output_names)
    elif isinstance(obj, tuple) and len(obj) == 4:
        A, B, C, D = (m if scipy.sparse.issparse(m) else np.atleast_2d(np.asarray(m, float))
                      for m in obj)
        s = [f"x[{k}]" for k in range(A.shape[0])]
        i = [f"u[{k}]" for k in range(B.shape[1])]
        o = [f"y[{k}]" for k in range(C.shape[0])]
    elif hasattr(obj, "A") and hasattr(obj, "B") and hasattr(obj, "C") and hasattr(obj, "D"):
        A, B, C, D = obj.A, obj.B, obj.C, obj.D
        n, m, p = np.shape(A)[0], np.shape(B)[1], np.shape(C)[0]
        s = _names(obj, "state_labels", n, "x")
        i = _names(obj, "input_labels", m, "u")
        o = _names(obj, "output_labels", p, "y")
        ref = dict(getattr(obj, "reference", None) or {})
    else:
        raise InputError("model", type(obj).__name__,
                         "a StateSpace, a Linearization, an (A, B, C, D) tuple or a saved model file")
    if scipy.sparse.issparse(A):
        A = A.tocsc()
    else:
        A = np.asarray(A, float)
    B, C, D = (np.asarray(m.toarray() if scipy.sparse.issparse(m) else m, float) for m in (B, C, D))
    n = A.shape[0]
    if A.shape != (n, n) or B.shape[0] != n or C.shape[1] != n or D.shape != (C.shape[0], B.shape[1]):
        raise InputError("model shapes", (A.shape, B.shape, C.shape, D.shape),
                         "A (n, n), B (n, m), C (p, n), D (p, m)")
    ref.update(reference or {})
    return A, B, C, D, s, i, o, ref


def _dense(A):
    return A.toarray() if scipy.sparse.issparse(A) else np.asarray(A, float)


def _ss(A, B, C, D, states, inputs, outputs, name):
    import control
    return control.ss(A, B, C, D, states=states, inputs=inputs, outputs=outputs, name=name)


# ---------------------------------------------------------------------------------- frequency response
class _Resolvent:
    """``G(s) = C (s I - A)^-1 B + D`` at many complex ``s``.

    Small dense systems: batched dense solves; sparse (or large and sparse-enough) systems: one
    sparse LU per frequency; large dense systems: an upper Hessenberg form once, then O(n^2)
    eliminations per frequency.
    """

    def __init__(self, A, B, C, D):
        self.B, self.C, self.D = B, C, D
        n = A.shape[0]
        self.n = n
        if scipy.sparse.issparse(A):
            self.mode, self.A = "sparse", A.tocsc()
        elif n <= 400:
            self.mode, self.A = "dense", np.asarray(A, float)
        elif np.count_nonzero(A) < 0.15 * n * n:
            self.mode, self.A = "sparse", scipy.sparse.csc_matrix(A)
        else:
            self.mode = "hessenberg"
            H, Q = scipy.linalg.hessenberg(np.asarray(A, float), calc_q=True)
            self.H, self.QB, self.CQ = H, Q.T @ B, C @ Q

    def __call__(self, s):
        s = np.atleast_1d(np.asarray(s, complex))
        n, m, p = self.n, self.B.shape[1], self.C.shape[0]
        out = np.empty((len(s), p, m), complex)
        if n == 0:
            out[:] = self.D
            return out
        if self.mode == "dense":
            I = np.eye(n)
            for k0 in range(0, len(s), 64):
                sk = s[k0:k0 + 64]
                M = sk[:, None, None] * I[None] - self.A[None]
                try:
                    X = np.linalg.solve(M, np.broadcast_to(self.B, (len(sk), n, m)))
                except np.linalg.LinAlgError:         # a pole on the grid: NaN there
                    X = np.array([_solve_or_nan(Mi, self.B) for Mi in M])
                out[k0:k0 + 64] = self.C @ X + self.D
            return out
        if self.mode == "sparse":
            I = scipy.sparse.identity(n, format="csc")
            for k, sk in enumerate(s):
                try:
                    lu = scipy.sparse.linalg.splu((sk * I - self.A).tocsc().astype(complex))
                    out[k] = self.C @ lu.solve(self.B.astype(complex)) + self.D
                except RuntimeError:                  # exactly singular: a pole on the grid
                    out[k] = np.nan
            return out
        for k, sk in enumerate(s):
            out[k] = self.CQ @ _hessenberg_solve(self.H, sk, self.QB) + self.D
        return out


def _solve_or_nan(M, B):
    try:
        return np.linalg.solve(M, B)
    except np.linalg.LinAlgError:
        return np.full(B.shape, np.nan, complex)


def _hessenberg_solve(H, s, B):
    """Solve ``(s I - H) X = B`` for upper Hessenberg ``H`` by Gaussian elimination with partial
    pivoting between adjacent rows (O(n^2) per right-hand side)."""
    n = H.shape[0]
    M = -H.astype(complex)
    M[np.diag_indices(n)] += s
    X = B.astype(complex).copy()
    for k in range(n - 1):
        if abs(M[k + 1, k]) > abs(M[k, k]):
            M[[k, k + 1], k:] = M[[k + 1, k], k:]
            X[[k, k + 1]] = X[[k + 1, k]]
        if M[k + 1, k] != 0:
            f = M[k + 1, k] / M[k, k]
            M[k + 1, k:] -= f * M[k, k:]
            X[k + 1] -= f * X[k]
    return scipy.linalg.solve_triangular(np.triu(M), X)


def frequency_response(model, omega):
    """``G(i omega)`` (n_omega, p, m) of a model (see :func:`as_statespace`) at ``omega`` (rad/s)."""
    A, B, C, D = as_statespace(model)[:4]
    return _Resolvent(A, B, C, D)(1j * np.asarray(omega, float))


def _poles(A):
    if scipy.sparse.issparse(A) or A.shape[0] > 2000:
        return np.zeros(0, complex)
    return np.linalg.eigvals(_dense(A)) if A.shape[0] else np.zeros(0, complex)


def _grid(poles, omega=None, points=400):
    """Log frequency grid (rad/s) spanning the poles, plus the pole frequencies and 0."""
    if omega is not None:
        return np.unique(np.abs(np.asarray(omega, float)))
    mags = np.abs(poles)
    mags = mags[np.isfinite(mags) & (mags > 0)]
    lo, hi = (mags.min(), mags.max()) if mags.size else (1e-2, 1e3)
    grid = np.geomspace(lo / 100.0, hi * 100.0, points)
    imag = np.abs(poles.imag)
    extra = np.concatenate([imag[imag > 0], mags, imag[imag > 0] * (1 + 1e-3),
                            imag[imag > 0] * (1 - 1e-3)])
    return np.unique(np.concatenate([[0.0], grid, extra]))


def _sigma_max(G):
    """Largest singular value per frequency (NaN where the response is not finite)."""
    if G.shape[1] == 1 or G.shape[2] == 1:
        return np.sqrt(np.sum(np.abs(G) ** 2, axis=(1, 2)))
    out = np.full(G.shape[0], np.nan)
    ok = np.all(np.isfinite(G), axis=(1, 2))
    if np.any(ok):
        out[ok] = np.linalg.norm(G[ok], 2, axis=(1, 2))
    return out


def _peak(fun, grid, refine=True, top=6):
    """``(peak, omega)`` of ``fun(omega) -> sigma_max`` over ``grid``, refined near the top values."""
    from scipy.optimize import minimize_scalar
    vals = np.asarray(fun(grid), float)
    if not np.any(np.isfinite(vals)):
        return float("nan"), float("nan")
    vals = np.where(np.isfinite(vals), vals, -np.inf)      # poles exactly on the grid are skipped
    k = int(np.argmax(vals))
    best, wbest = float(vals[k]), float(grid[k])
    if not refine or len(grid) < 3:
        return best, wbest
    order = np.argsort(vals)[::-1]
    seen = 0
    for k in order:
        if seen >= top:
            break
        if 0 < k < len(grid) - 1 and not (vals[k] >= vals[k - 1] and vals[k] >= vals[k + 1]):
            continue
        seen += 1
        a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        if b <= a:
            continue
        r = minimize_scalar(lambda w: -np.nan_to_num(float(fun(np.array([w]))[0]), nan=-np.inf),
                            bounds=(a, b), method="bounded",
                            options={"xatol": 1e-7 * max(b, 1e-12), "maxiter": 60})
        if -r.fun > best:
            best, wbest = float(-r.fun), float(r.x)
    return best, wbest


def _small_blas(n):
    """Single-threaded BLAS for small dense work (many tiny solves are slower threaded)."""
    from contextlib import nullcontext
    if n > 400:
        return nullcontext()
    from threadpoolctl import threadpool_limits
    return threadpool_limits(1)


def hinf_norm(model, omega=None, refine=True):
    """Measured peak gain ``(max sigma_max(G(i omega)), omega_peak)`` on the imaginary axis.

    The grid (rad/s) spans the poles (log-spaced from ``min|lambda|/100`` to ``100 max|lambda|``,
    plus each pole's imaginary part and magnitude, and 0); the largest local maxima are refined by
    a bounded scalar search. For an unstable model this is the L-infinity norm on the axis.
    """
    A, B, C, D = as_statespace(model)[:4]
    R = _Resolvent(A, B, C, D)
    with _small_blas(A.shape[0]):
        return _peak(lambda w: _sigma_max(R(1j * w)), _grid(_poles(A), omega), refine)


def hinf_error(full, rom, omega=None, refine=True):
    """Measured ``(max_omega sigma_max(G(i omega) - G_r(i omega)), omega_peak)`` (see :func:`hinf_norm`)."""
    A, B, C, D = as_statespace(full)[:4]
    Ar, Br, Cr, Dr = as_statespace(rom)[:4]
    R, Rr = _Resolvent(A, B, C, D), _Resolvent(Ar, Br, Cr, Dr)
    with _small_blas(A.shape[0]):
        poles = np.concatenate([_poles(A), _poles(Ar)])
        return _peak(lambda w: _sigma_max(R(1j * w) - Rr(1j * w)), _grid(poles, omega), refine)


# ---------------------------------------------------------------------------------- the result
@dataclass
class ReducedModel:
    """A reduced-order model and its error report.

    Attributes
    ----------
    sys : control.StateSpace
        The reduced model; inputs and outputs named as in the full model; states ``<method>1..``
        (reduced part) and ``unstable1..`` (the exactly kept unstable part, balanced truncation).
    method : str
    order : int
        Number of states of ``sys``.
    n_unstable : int
        States of the unstable/marginal part kept exactly (balanced and modal truncation).
    hsv : ndarray
        Hankel singular values of the full model's stable part, descending (balanced truncation;
        empty otherwise).
    error_bound : float or None
        ``2 sum`` of the discarded Hankel singular values (balanced truncation).
    hinf_error : float
        Measured peak of ``sigma_max(G - G_r)`` on the imaginary axis (output units per input unit).
    omega_peak : float
        Frequency of that peak (rad/s).
    hinf_full : float
        Measured peak of the full model's stable part (balanced) or of the full model.
    relative_error : float
        ``hinf_error / hinf_full``.
    reference : dict
        The full model's reference conditions (operating point, speed, density, ...).
    V, W : ndarray or None
        Right and left projection bases in the full model's coordinates (``x ~ V z``,
        ``z' = W^T A V z + ...``) where the method is a projection.
    shifts : ndarray
        Krylov expansion points (1/s).
    elapsed : float
        Wall time of the reduction (s), error measurement excluded.
    """

    sys: object
    method: str
    order: int
    n_unstable: int = 0
    hsv: np.ndarray = field(default_factory=lambda: np.zeros(0))
    error_bound: float | None = None
    hinf_error: float = float("nan")
    omega_peak: float = float("nan")
    hinf_full: float = float("nan")
    relative_error: float = float("nan")
    reference: dict = field(default_factory=dict)
    V: np.ndarray | None = None
    W: np.ndarray | None = None
    shifts: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    elapsed: float = 0.0

    A = property(lambda self: np.asarray(self.sys.A))
    B = property(lambda self: np.asarray(self.sys.B))
    C = property(lambda self: np.asarray(self.sys.C))
    D = property(lambda self: np.asarray(self.sys.D))
    input_names = property(lambda self: list(self.sys.input_labels))
    output_names = property(lambda self: list(self.sys.output_labels))
    state_names = property(lambda self: list(self.sys.state_labels))

    def to_dict(self):
        """JSON-ready summary: ``order``, ``method``, ``hsv``, ``error_bound``, ``hinf_error``, ..."""
        return {"method": self.method, "order": int(self.order), "n_unstable": int(self.n_unstable),
                "hsv": [float(h) for h in self.hsv], "error_bound": self.error_bound,
                "hinf_error": float(self.hinf_error), "omega_peak": float(self.omega_peak),
                "hinf_full": float(self.hinf_full), "relative_error": float(self.relative_error),
                "inputs": self.input_names, "outputs": self.output_names,
                "shifts": [[float(s.real), float(s.imag)] for s in np.atleast_1d(self.shifts)],
                "elapsed": float(self.elapsed), "reference": self.reference}

    def save(self, path):
        """Write the reduced model to ``.npz`` or ``.mat`` (by extension): A, B, C, D, the signal
        names, the reference conditions and the error report (see :mod:`aerotrim.lti.export`)."""
        from .export import save_statespace
        extra = {"method": self.method, "hsv": np.asarray(self.hsv, float),
                 "error_bound": np.nan if self.error_bound is None else float(self.error_bound),
                 "hinf_error": float(self.hinf_error), "hinf_full": float(self.hinf_full),
                 "relative_error": float(self.relative_error), "n_unstable": int(self.n_unstable)}
        save_statespace(self.sys, path, reference=self.reference, extra=extra)

    def __str__(self):
        bound = "" if self.error_bound is None else f", bound 2 sum(tail HSV) {self.error_bound:.4g}"
        return (f"{self.method} reduction to {self.order} states ({self.n_unstable} unstable kept "
                f"exactly): H-inf error {self.hinf_error:.4g} at {self.omega_peak:.4g} rad/s = "
                f"{100 * self.relative_error:.3g} % of {self.hinf_full:.4g}{bound}")


def _finish(rom, full_err_model, measure, omega, full_norm_model=None):
    if measure:
        rom.hinf_error, rom.omega_peak = hinf_error(full_err_model, rom.sys, omega)
        rom.hinf_full = hinf_norm(full_norm_model or full_err_model, omega)[0]
        rom.relative_error = rom.hinf_error / rom.hinf_full if rom.hinf_full > 0 else float("inf")
    return rom


# ---------------------------------------------------------------------------------- splitting
def _is_stable(tol):
    """Predicate on an eigenvalue ``(re, im)``: ``re < -tol`` (absolute, if given) or, by default,
    ``re < -1e-9 max(1, |lambda|)`` (so exact and round-off zeros stay in the kept part)."""
    if tol is not None:
        return lambda re, im: re < -tol
    return lambda re, im: re < -1e-9 * max(1.0, float(np.hypot(re, im)))


def stable_unstable_split(A, B, C, tol=None):
    """Additive split ``G = G_s + G_u`` by an ordered real Schur form and a Sylvester equation.

    Returns ``(As, Bs, Cs, Au, Bu, Cu, X)`` with ``As`` holding the eigenvalues with
    ``Re(lambda) < -tol`` (default ``-1e-9 max(1, |lambda|)``) and ``Au`` the rest; ``X`` (n, n) maps
    ``[x_s; x_u]`` to the original coordinates (``x = X [x_s; x_u]``).
    """
    A = _dense(A)
    n = A.shape[0]
    T, Z, k = scipy.linalg.schur(A, output="real", sort=_is_stable(tol))
    T11, T12, T22 = T[:k, :k], T[:k, k:], T[k:, k:]
    Xs = scipy.linalg.solve_sylvester(T11, -T22, -T12) if 0 < k < n else np.zeros((k, n - k))
    S = np.eye(n)
    S[:k, k:] = Xs
    Sinv = np.eye(n)
    Sinv[:k, k:] = -Xs
    Bt = Sinv @ (Z.T @ B)
    Ct = C @ Z @ S
    return T11, Bt[:k], Ct[:, :k], T22, Bt[k:], Ct[:, k:], Z @ S


def _psd_factor(P):
    P = 0.5 * (P + P.T)
    d, U = np.linalg.eigh(P)
    d = np.clip(d, 0.0, None)
    return U * np.sqrt(d)


def _gramian_factors(As, Bs, Cs):
    P = scipy.linalg.solve_continuous_lyapunov(As, -Bs @ Bs.T)
    Q = scipy.linalg.solve_continuous_lyapunov(As.T, -Cs.T @ Cs)
    Lc, Lo = _psd_factor(P), _psd_factor(Q)
    U, s, Vt = scipy.linalg.svd(Lo.T @ Lc)
    return Lc, Lo, U, s, Vt.T


def hankel_singular_values(model, tol=None):
    """Hankel singular values (descending) of the stable part of a model."""
    A, B, C = as_statespace(model)[:3]
    As, Bs, Cs = stable_unstable_split(A, B, C, tol)[:3]
    return _gramian_factors(As, Bs, Cs)[3] if As.shape[0] else np.zeros(0)


# ---------------------------------------------------------------------------------- balanced truncation
def balanced_truncation(model, order=None, *, rtol=None, tol=None, measure=True, omega=None,
                        reference=None, max_order=None):
    """Square-root balanced truncation with the unstable part kept exactly.

    Parameters
    ----------
    model : StateSpace, Linearization, (A, B, C, D) or path
    order : int, optional
        Total order of the reduced model (unstable states included).
    rtol : float, optional
        Instead of ``order``: the smallest order whose measured H-infinity error of the stable part
        is at most ``rtol`` times the full stable part's peak gain (orders tried upwards from the
        number of unstable states, up to ``max_order``).
    tol : float, optional
        Stability margin of the split: eigenvalues with ``Re(lambda) >= -tol`` are kept exactly.
    measure : bool
        Measure the H-infinity error (frequency grid plus refinement).
    omega : array, optional
        Frequency grid (rad/s) for the error measurement.
    reference : dict, optional
        Reference conditions stored with the result (added to the model's own).

    Returns
    -------
    ReducedModel
        ``hsv`` of the stable part, ``error_bound = 2 sum(hsv[r_s:])``, ``hinf_error`` of the stable
        part (the unstable part cancels exactly), ``relative_error`` against the full stable part.
    """
    bt = BalancedTruncation(model, tol=tol, reference=reference)
    if order is None:
        if rtol is None:
            raise InputError("order", None, "an integer order or rtol (relative H-infinity error)")
        top = bt.n if max_order is None else min(int(max_order), bt.n)
        rom = None
        for r in range(max(bt.n_unstable, 1), top + 1):
            rom = bt(r, measure=True, omega=omega)
            if rom.relative_error <= rtol:
                return rom
        return rom
    return bt(order, measure=measure, omega=omega)


class BalancedTruncation:
    """The expensive part of balanced truncation done once: split, Gramians, Hankel SVD.

    ``bt = BalancedTruncation(model)``; ``bt(order)`` then builds a :class:`ReducedModel` of any
    order cheaply (its ``elapsed`` includes the set-up time, ``setup_time``). ``bt.hsv`` are the
    Hankel singular values of the stable part, ``bt.n_unstable`` the states kept exactly.
    """

    def __init__(self, model, tol=None, reference=None):
        A, B, C, D, _, self.inputs, self.outputs, self.reference = as_statespace(model, reference)
        t0 = time.perf_counter()
        A = _dense(A)
        self.B_shape, self.C_shape = B.shape, C.shape
        As, Bs, Cs, Au, Bu, Cu, X = stable_unstable_split(A, B, C, tol)
        self.stable, self.unstable = (As, Bs, Cs, D), (Au, Bu, Cu)
        self.n_unstable, self.n_stable = Au.shape[0], As.shape[0]
        self.n = self.n_unstable + self.n_stable
        if self.n_stable:
            self.Lc, self.Lo, self.U, self.hsv, self.Vv = _gramian_factors(As, Bs, Cs)
        else:
            self.hsv = np.zeros(0)
        self.X, self.Xinv = X, np.linalg.inv(X)
        self.setup_time = time.perf_counter() - t0
        self._norm = None

    def __call__(self, order, measure=True, omega=None):
        order = _check_order(order, self.n)
        nu, ns, s = self.n_unstable, self.n_stable, self.hsv
        if order < nu:
            raise InputError("order", order, f"at least {nu} (the unstable states, kept exactly)")
        t1 = time.perf_counter()
        As, Bs, Cs, D = self.stable
        Au, Bu, Cu = self.unstable
        rs = order - nu
        if ns and rs > 0:
            rs = int(np.count_nonzero(s[:rs] > 0))
            isq = 1.0 / np.sqrt(s[:rs])
            T = self.Lc @ self.Vv[:, :rs] * isq
            W = self.Lo @ self.U[:, :rs] * isq
            Ar, Br, Cr = W.T @ As @ T, W.T @ Bs, Cs @ T
        else:
            rs, T, W = 0, np.zeros((ns, 0)), np.zeros((ns, 0))
            Ar, Br, Cr = np.zeros((0, 0)), np.zeros((0, self.B_shape[1])), np.zeros((self.C_shape[0], 0))
        names = [f"balanced{i + 1}" for i in range(rs)] + [f"unstable{i + 1}" for i in range(nu)]
        sys = _ss(scipy.linalg.block_diag(Ar, Au), np.vstack([Br, Bu]), np.hstack([Cr, Cu]), D,
                  names, self.inputs, self.outputs, "rom")
        Vfull = self.X @ scipy.linalg.block_diag(T, np.eye(nu))
        Wfull = (scipy.linalg.block_diag(W, np.eye(nu)).T @ self.Xinv).T
        bound = 2.0 * float(np.sum(s[rs:])) if ns else 0.0
        rom = ReducedModel(sys, "balanced", rs + nu, nu, s.copy(), bound, reference=dict(self.reference),
                           V=Vfull, W=Wfull, elapsed=self.setup_time + time.perf_counter() - t1)
        if measure:
            rom.hinf_error, rom.omega_peak = hinf_error(self.stable, (Ar, Br, Cr, D), omega)
            if self._norm is None or omega is not None:
                self._norm = hinf_norm(self.stable, omega)[0]
            rom.hinf_full = self._norm
            rom.relative_error = rom.hinf_error / rom.hinf_full if rom.hinf_full > 0 else float("inf")
        return rom


def _check_order(order, n):
    if not (isinstance(order, (int, np.integer)) and 0 <= order <= n):
        raise InputError("order", order, f"an integer from 0 to {n} (the model's states)")
    return int(order)


# ---------------------------------------------------------------------------------- modal truncation
def _real_modal_basis(A):
    """``(T, lambdas, groups)``: real modal basis (real eigenvector or [Re v, Im v] per pair)."""
    w, V = scipy.linalg.eig(A)
    cols, groups, lams = [], [], []
    used = np.zeros(len(w), bool)
    for i in np.argsort(np.abs(w)):
        if used[i]:
            continue
        used[i] = True
        if abs(w[i].imag) <= 1e-10 * max(1.0, abs(w[i])):
            groups.append([len(cols)])
            cols.append(V[:, i].real)
            lams.append(w[i].real)
        else:
            cand = [j for j in range(len(w)) if not used[j]]
            j = cand[int(np.argmin(np.abs(w[cand] - np.conj(w[i]))))]
            used[j] = True
            v = V[:, i] if w[i].imag > 0 else V[:, j]
            groups.append([len(cols), len(cols) + 1])
            cols += [v.real, v.imag]
            lams.append(complex(w[i].real, abs(w[i].imag)))
    return np.column_stack(cols) if cols else np.zeros((A.shape[0], 0)), np.array(lams, complex), groups


def modal_truncation(model, order, *, criterion="frequency", residualise=True, tol=None,
                     measure=True, omega=None, reference=None):
    """Modal truncation to ``order`` states, discarded modes statically residualised.

    Parameters
    ----------
    order : int
        Total order; unstable and marginal modes (``Re(lambda) >= -tol``) are always kept, then
        stable modes by ``criterion``; a complex pair counts two states (the order is reduced by
        one if the next mode is a pair that does not fit).
    criterion : {"frequency", "dominance"}
        ``"frequency"``: lowest ``|lambda|`` first; ``"dominance"``: largest
        ``||C v|| ||w^H B|| / |Re(lambda)|`` first (the mode's peak contribution).
    residualise : bool
        Add the discarded modes' static gain ``-C_2 A_2^-1 B_2`` to ``D`` (exact steady state).
    """
    A, B, C, D, _, inputs, outputs, ref = as_statespace(model, reference)
    t0 = time.perf_counter()
    A = _dense(A)
    n = A.shape[0]
    order = _check_order(order, n)
    if criterion not in ("frequency", "dominance"):
        raise InputError("criterion", criterion, "'frequency' or 'dominance'")
    # unstable/marginal part split off first (ordered Schur + Sylvester: robust for the defective
    # zero eigenvalues of an aircraft's position states); modes only of the stable part
    As, Bs, Cs, Au, Bu, Cu, X = stable_unstable_split(A, B, C, tol)
    nu, ns = Au.shape[0], As.shape[0]
    if order < nu:
        raise InputError("order", order, f"at least {nu} (the unstable/marginal modes, kept exactly)")
    T, lams, groups = _real_modal_basis(As)
    if ns and np.linalg.cond(T) > 1e12:
        raise InputError("model", "defective stable part",
                         "diagonalisable stable dynamics for modal truncation (use balanced)")
    Ti = np.linalg.inv(T) if ns else T.T
    Az, Bz, Cz = Ti @ As @ T, Ti @ Bs, Cs @ T
    stable = list(zip(groups, lams))
    if criterion == "dominance":
        score = [np.linalg.norm(Cz[:, g]) * np.linalg.norm(Bz[g]) / abs(l.real) for g, l in stable]
        stable = [stable[i] for i in np.argsort(score)[::-1]]
    keep, disc = [], []
    for g, _ in stable:
        if nu + len(keep) + len(g) <= order and len(disc) == 0:
            keep += g
        else:
            disc += g
    A11, B1, C1 = Az[np.ix_(keep, keep)], Bz[keep], Cz[:, keep]
    Dr = D.copy()
    if residualise and disc:
        A22 = Az[np.ix_(disc, disc)]
        Dr = D - Cz[:, disc] @ np.linalg.solve(A22, Bz[disc])
    names = [f"modal{i + 1}" for i in range(len(keep))] + [f"unstable{i + 1}" for i in range(nu)]
    sys = _ss(scipy.linalg.block_diag(A11, Au), np.vstack([B1, Bu]), np.hstack([C1, Cu]), Dr,
              names, inputs, outputs, "rom")
    Xi = np.linalg.inv(X)
    V = X @ scipy.linalg.block_diag(T[:, keep], np.eye(nu))
    W = (scipy.linalg.block_diag(Ti[keep], np.eye(nu)) @ Xi).T
    rom = ReducedModel(sys, "modal", len(keep) + nu, nu, reference=ref, V=V, W=W,
                       elapsed=time.perf_counter() - t0)
    if measure:       # the unstable part is kept exactly: the error is that of the stable part
        rom.hinf_error, rom.omega_peak = hinf_error((As, Bs, Cs, D), (A11, B1, C1, Dr), omega)
        rom.hinf_full = hinf_norm((As, Bs, Cs, D), omega)[0]
        rom.relative_error = rom.hinf_error / rom.hinf_full if rom.hinf_full > 0 else float("inf")
    return rom


# ---------------------------------------------------------------------------------- Krylov
class _ShiftSolver:
    """Repeated solves with ``(s I - A)`` (and its transpose) at one shift: sparse or dense LU."""

    def __init__(self, A, s):
        n = A.shape[0]
        self.real = abs(complex(s).imag) == 0
        dt = float if self.real else complex
        pole = InputError("shifts", complex(s), "expansion points that are not poles of the model "
                          "(s I - A singular; e.g. no 0 for a model with integrators)")
        if scipy.sparse.issparse(A):
            M = (complex(s) if not self.real else float(complex(s).real)) * \
                scipy.sparse.identity(n, format="csc") - A
            try:
                self.lu = scipy.sparse.linalg.splu(M.tocsc().astype(dt))
            except RuntimeError:
                raise pole from None
            self.sparse = True
        else:
            import warnings
            M = (s if not self.real else complex(s).real) * np.eye(n) - A
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
                self.lu = scipy.linalg.lu_factor(M.astype(dt))
            d = np.abs(np.diag(self.lu[0]))
            if not np.all(np.isfinite(d)) or np.min(d) <= 1e-13 * max(np.max(d), 1e-300):
                raise pole
            self.sparse = False

    def solve(self, b, trans=False):
        if self.sparse:
            return self.lu.solve(b, trans="T" if trans else "N")
        return scipy.linalg.lu_solve(self.lu, b, trans=1 if trans else 0)


def _orth_append(Vcols, vecs, tol=1e-10):
    """Append real vectors to an orthonormal list by twice-iterated Gram-Schmidt; returns how many."""
    added = 0
    for v in vecs:
        v = np.array(v, float)
        nv0 = np.linalg.norm(v)
        if nv0 == 0:
            continue
        for _ in range(2):
            if Vcols:
                Vm = np.column_stack(Vcols)
                v -= Vm @ (Vm.T @ v)
        nv = np.linalg.norm(v)
        if nv > tol * nv0:
            Vcols.append(v / nv)
            added += 1
    return added


def _krylov_basis(A, Bm, shifts, order, trans=False):
    """Orthonormal real basis (n, <= order) of the rational Krylov space, shifts used round-robin."""
    solvers = [_ShiftSolver(A, s) for s in shifts]
    last = [None] * len(shifts)
    cols = []
    stalled = 0
    while len(cols) < order and stalled < len(shifts):
        stalled = 0
        for j, sol in enumerate(solvers):
            if len(cols) >= order:
                break
            rhs = Bm if last[j] is None else last[j]
            X = sol.solve(rhs.astype(float if sol.real else complex), trans)
            X = np.atleast_2d(X.T).T
            last[j] = X
            vecs = []
            for c in X.T:
                vecs.append(c.real)
                if not sol.real:
                    vecs.append(c.imag)
            room = order - len(cols)
            got = _orth_append(cols, vecs[:room] if len(vecs) > room else vecs)
            if got == 0:
                stalled += 1
            # next moment from the normalised solution block (keeps the recursion well scaled)
            scale = np.linalg.norm(X, axis=0)
            scale[scale == 0] = 1.0
            last[j] = X / scale
    return np.column_stack(cols) if cols else np.zeros((A.shape[0], 0))


def default_shifts(band=(1e-2, 1e3), count=6):
    """Expansion points ``0`` and ``i omega`` at ``count - 1`` log-spaced frequencies in ``band`` (rad/s)."""
    lo, hi = float(band[0]), float(band[1])
    if not (0 < lo < hi):
        raise InputError("band", band, "0 < omega_low < omega_high (rad/s)")
    return np.concatenate([[0.0], 1j * np.geomspace(lo, hi, max(count - 1, 1))])


def krylov(model, order, shifts=None, *, two_sided=False, band=None, measure=True, omega=None,
           reference=None):
    """Rational Krylov (moment-matching) reduction to ``order`` states.

    Parameters
    ----------
    model : StateSpace, Linearization, (A, B, C, D) (A may be a scipy sparse matrix) or path
    order : int
        Order of the reduced model (the basis may come out smaller if the Krylov space is exhausted).
    shifts : sequence of complex, optional
        Expansion points ``s_j`` (1/s); ``i omega`` for frequency ``omega`` (rad/s), ``0`` for the
        steady state. One LU of ``s_j I - A`` each; moments are added round-robin over the shifts
        until the order is reached. Default :func:`default_shifts` over ``band``.
    two_sided : bool
        Petrov-Galerkin projection with the left space from ``(s_j I - A)^-T C^T`` (matches twice as
        many moments; needs ``order`` columns from each side).
    band : (omega_low, omega_high), optional
        Frequency band (rad/s) of the default shifts (default 0.01-1000 rad/s).

    Returns
    -------
    ReducedModel
        ``relative_error`` against the full model's peak on the imaginary axis. A Krylov ROM of an
        unstable model keeps the unstable poles only approximately (place shifts near them).
    """
    A, B, C, D, _, inputs, outputs, ref = as_statespace(model, reference)
    n = A.shape[0]
    order = _check_order(order, n)
    if shifts is None:
        shifts = default_shifts(band or (1e-2, 1e3))
    shifts = np.atleast_1d(np.asarray(shifts, complex))
    if shifts.size == 0:
        raise InputError("shifts", list(shifts), "at least one expansion point")
    t0 = time.perf_counter()
    Asp = A if scipy.sparse.issparse(A) else (scipy.sparse.csc_matrix(A) if n > 400 and
                                              np.count_nonzero(A) < 0.15 * n * n else A)
    V = _krylov_basis(Asp, B, shifts, order)
    if two_sided:
        W = _krylov_basis(Asp, C.T, shifts, V.shape[1], trans=True)
        r = min(V.shape[1], W.shape[1])
        V, W = V[:, :r], W[:, :r]
        E = W.T @ V
        AV = Asp @ V
        Ar = np.linalg.solve(E, W.T @ AV)
        Br = np.linalg.solve(E, W.T @ B)
        Wp = W @ np.linalg.inv(E).T
    else:
        Ar = V.T @ (Asp @ V)
        Br = V.T @ B
        Wp = V
    Cr = C @ V
    r = V.shape[1]
    sys = _ss(Ar, Br, Cr, D, [f"krylov{i + 1}" for i in range(r)], inputs, outputs, "rom")
    rom = ReducedModel(sys, "krylov" + ("_two_sided" if two_sided else ""), r, 0, reference=ref,
                       V=V, W=Wp, shifts=shifts, elapsed=time.perf_counter() - t0)
    return _finish(rom, (A, B, C, D), measure, omega)


def reduce(model, order, method="balanced", **kw):
    """Dispatch to :func:`balanced_truncation`, :func:`modal_truncation` or :func:`krylov`."""
    if method not in METHODS:
        raise InputError("method", method, f"one of {METHODS}")
    fun = {"balanced": balanced_truncation, "modal": modal_truncation, "krylov": krylov}[method]
    return fun(model, order, **kw)
