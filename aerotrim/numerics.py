"""Newton solvers for square nonlinear systems ``g(z, theta) = 0`` with exact Jacobians.

Two solvers share one compiled CasADi residual ``g(z, theta)`` (``z`` the unknowns, ``theta``
numeric parameters that change from solve to solve without a rebuild):

* :class:`SquareNewton.solve` -- CasADi's ``rootfinder`` ("fast_newton"): full Newton steps on the
  exact sparse Jacobian, every iteration in compiled code, called through preallocated buffers (one
  ~20 us call per solve for a 24-unknown aircraft trim). Fast near a root.
* :class:`SquareNewton.solve_damped` -- a globalised Newton in Python: exact first Jacobian, reused
  (chord Newton) while it keeps contracting the residual, refreshed otherwise, with a backtracking
  (Armijo) line search on ``0.5 |g|^2`` and a clear failure message. The fallback when the full
  steps diverge, and the first choice for large systems (:attr:`SquareNewton.chord_first`): for a
  free-flying flexible aircraft with hundreds of strains one exact Jacobian costs as much as ~100
  residuals, so reusing it over the steps of a continuation beats refreshing it at every step.

The Jacobian may be given (``jacobian=``) instead of derived from ``g``: a model that assembles its
residual Jacobians once (shared with its linearisation) passes them on, and both solvers use it.

Neither imposes bounds: the caller checks the bounds at the root and falls back to an
inequality-aware solver (Ipopt) when one is violated.

Thread note (measured on the 2-core development machine, loaded): the compiled Newton does its
linear algebra in CasADi's own sparse QR (no BLAS); a dense 24 x 24 LU in numpy/scipy takes ~10-16 us
and OpenBLAS does not thread it; an Ipopt trim took the same time with and without
``threadpoolctl.threadpool_limits(1)``; and entering and leaving that context costs ~0.3 ms, more than
a whole cached trim. So small systems do not limit BLAS threads. Large ones do (the dense LU of
:meth:`SquareNewton.solve_damped` above :data:`CHORD_SIZE` unknowns, through the once-created
controller of :func:`aerotrim.beam.tangent.single_thread`): a 220 x 220 LU took 0.28 s with two
OpenBLAS threads at load 8 on 2 cores and 1 ms with one.
"""

from __future__ import annotations

import contextlib
import math
import threading
import warnings
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["Buffered", "NewtonResult", "SquareNewton"]

#: unknowns above which a trim tries the chord Newton first (:attr:`SquareNewton.chord_first`)
CHORD_SIZE = 200
#: contraction of ``max |g|`` per step below which a trim's chord Newton keeps its Jacobian: 0.1
#: bounds a continuation step from 1e-2 to 1e-12 by about 10 steps (with 0.5 a Jacobian kept
#: along a payload continuation took up to 26)
CHORD_RATE = 0.1


@dataclass
class NewtonResult:
    """Outcome of a Newton solve.

    Attributes
    ----------
    z : ndarray
        Last iterate (the root when ``converged``).
    residual : ndarray
        ``g(z, theta)`` at the last iterate.
    iterations : int
        Newton iterations (steps taken).
    jacobians : int
        Jacobian evaluations (equal to ``iterations`` for full Newton; fewer for chord steps).
    converged : bool
        ``max |g| <= tol`` with every entry finite.
    message : str
        Empty when converged, else why not (divergence, singular Jacobian, NaN, iteration limit).
    extra : list of ndarray
        The ``extra`` expressions of :class:`SquareNewton` at ``z`` (at a converged root).
    """

    z: np.ndarray
    residual: np.ndarray
    iterations: int
    jacobians: int
    converged: bool
    message: str = ""
    extra: list = None

    @property
    def max_residual(self):
        """Largest absolute residual (inf when any residual is not finite)."""
        r = self.residual
        if r.size == 0:
            return 0.0
        m = float(np.abs(r).max())
        return m if m < math.inf else math.inf        # NaN compares false: reported as inf


class Buffered:
    """A CasADi Function called on preallocated numpy buffers (no DM conversion per call).

    Converting numpy arrays to CasADi ``DM`` costs ~15 us per argument; evaluating a small compiled
    Function through its buffer costs ~1-2 us. Evaluations are serialised by a lock (the buffers are
    shared), so concurrent threads get correct, if not parallel, results.
    """

    def __init__(self, fun):
        self.fun = fun
        self.args = [np.zeros(fun.nnz_in(i)) for i in range(fun.n_in())]
        self.res = [np.zeros(fun.nnz_out(i)) for i in range(fun.n_out())]
        self._buf, self._trigger = fun.buffer()
        for i, a in enumerate(self.args):
            self._buf.set_arg(i, memoryview(a))
        for i, r in enumerate(self.res):
            self._buf.set_res(i, memoryview(r))
        self.lock = threading.RLock()

    def __call__(self, *args):
        """Evaluate at ``args`` (dense vectors); returns copies of the (dense) outputs."""
        with self.lock:
            for a, v in zip(self.args, args):
                a[:] = v
            self._trigger()
            return [r.copy() for r in self.res]

    def call_with_stats(self, *args):
        """Like calling, and also the Function's statistics of this evaluation (e.g. the iteration
        count of a rootfinder), read under the same lock."""
        with self.lock:
            out = self(*args)
            return out, self._buf.stats()


class SquareNewton:
    """Newton solver of ``g(z, theta) = 0``, ``len(g) == len(z)``, built once, solved many times.

    Parameters
    ----------
    z, theta : casadi.SX
        Column symbols of the unknowns and of the parameters.
    g : casadi.SX
        Residual expression (same length as ``z``), in the units of each equation.
    tol : float
        Convergence threshold on ``max |g|`` (and on the largest step) of the compiled iteration.
    max_iter : int
        Iteration limit of the compiled Newton iteration.
    extra : list of casadi.SX, optional
        Further expressions of ``(z, theta)`` evaluated with the residual at the root (e.g. bound
        checks), returned in :attr:`NewtonResult.extra`.
    jacobian : casadi.Function, optional
        ``(z, theta) -> (dg/dz, g)``, the exact Jacobian assembled by the caller (e.g. from a
        model's own residual Jacobians,
        :meth:`aerotrim.aircraft.flexible.FlexibleAircraft.residual_jacobian`); default: CasADi
        differentiates ``g``.
    chord_first : bool, optional
        Whether a trim should try :meth:`solve_damped` (chord Newton: one Jacobian reused over
        several steps) before the full steps of :meth:`solve`. Default: when there are more than
        :data:`CHORD_SIZE` unknowns, where one Jacobian costs as much as hundreds of residuals.
    """

    def __init__(self, z, theta, g, tol=1e-12, max_iter=30, extra=(), jacobian=None,
                 chord_first=None):
        if g.numel() != z.numel():
            raise ValueError(f"not square: {g.numel()} equations for {z.numel()} unknowns")
        self.n = z.numel()
        self.tol = float(tol)
        self.chord_first = self.n > CHORD_SIZE if chord_first is None else bool(chord_first)
        self.g = ca.Function("g", [z, theta], [g])
        # CasADi "fast_newton": full steps on the exact Jacobian with a sparse QR, all in C
        opts = {"abstol": self.tol, "abstolStep": self.tol, "max_iter": int(max_iter),
                "error_on_fail": False}
        if jacobian is not None:
            opts["jacobian_function"] = jacobian
        self._rf = Buffered(ca.rootfinder("trim_newton", "fast_newton", self.g, opts))
        self._g = Buffered(self.g)
        self._g_extra = Buffered(ca.Function("g_extra", [z, theta], [g, *extra])) if extra else self._g
        self._z, self._theta, self._expr = z, theta, g
        self._jac = jacobian
        self._gj = None
        self._lu = None                  # the last factorised Jacobian of solve_damped (reuse=True)

    def solve(self, z0, theta, tol):
        """Full Newton steps (compiled) from ``z0``; returns a :class:`NewtonResult` whose
        ``converged`` means every residual finite and ``max |g| <= tol``."""
        (z,), st = self._rf.call_with_stats(z0, theta)
        r, *extra = self._g_extra(z, theta)
        it = int(st.get("iter_count", -1))
        res = NewtonResult(z, r, it, it, False, "", extra)
        m = res.max_residual
        res.converged = m <= tol
        if not res.converged:
            res.message = (f"full Newton steps stopped ({st.get('return_status')}) after {it} "
                           f"iterations at max |g| = {m:.3e}" if math.isfinite(m) else
                           f"full Newton steps reached NaN/inf after {it} iterations")
        return res

    def solve_damped(self, z0, theta, tol=1e-10, max_iter=100, chord_rate=0.5, accept=None,
                     reuse=False):
        """Globalised Newton: exact Jacobian (CasADi), reused while ``|g|`` contracts by at least
        ``chord_rate`` per step (chord Newton), refreshed otherwise; Armijo backtracking on
        ``0.5 |g|^2``. Returns a :class:`NewtonResult` (``message`` says why it failed).

        ``accept`` (>= ``tol``): when the iteration stops short of ``tol`` (no descent with a fresh
        Jacobian, the iteration limit) at ``max |g| <= accept``, that iterate counts as converged
        (aiming at a tighter ``tol`` than needed without failing at round-off).

        ``reuse``: start from the factorised Jacobian of the previous :meth:`solve_damped` of this
        solver (a continuation step: the previous trim's last Jacobian, at a nearby point) instead
        of a new one; it is kept as long as it contracts ``|g|`` like any chord step and refreshed
        otherwise, so the root is the same. The Jacobian evaluations of the solve are
        :attr:`NewtonResult.jacobians` (0 when the reused one sufficed)."""
        import scipy.linalg as sl
        if self._gj is None:
            self._gj = _DenseJacobian(self._jac if self._jac is not None else
                                      ca.Function("jg", [self._z, self._theta],
                                                  [ca.jacobian(self._expr, self._z), self._expr]))
        if self.n > CHORD_SIZE:
            from .beam.tangent import single_thread as threads
        else:
            threads = contextlib.nullcontext
        z = np.array(z0, float).ravel()
        if reuse and self._lu is not None:
            g, J = self._g(z, theta)[0], None
            n_jac, lu, fresh = 0, self._lu, False
        else:
            g, J = self._gj(z, theta)
            n_jac, lu, fresh = 1, None, True
        it = 0
        while True:
            norm = float(np.max(np.abs(g))) if g.size else 0.0
            if not math.isfinite(norm):
                return NewtonResult(z, g, it, n_jac, False, f"NaN/inf residual after {it} iterations")
            if norm <= tol:
                return self._at_root(z, g, theta, it, n_jac)
            if it >= max_iter:
                if accept is not None and norm <= accept:
                    return self._at_root(z, g, theta, it, n_jac)
                worst = int(np.argmax(np.abs(g)))
                return NewtonResult(z, g, it, n_jac, False,
                                    f"no convergence in {max_iter} iterations: max |g| = {norm:.3e} "
                                    f"(equation {worst})")
            if lu is None:
                Jd = J
                try:
                    with warnings.catch_warnings(), threads():  # singularity: reported below
                        warnings.simplefilter("ignore", sl.LinAlgWarning)
                        lu = sl.lu_factor(Jd, check_finite=False)
                except (ValueError, np.linalg.LinAlgError):
                    lu = None
                if lu is None or np.min(np.abs(np.diag(lu[0]))) <= 1e-14 * max(1.0, np.max(np.abs(Jd))):
                    return NewtonResult(z, g, it, n_jac, False,
                                        f"singular Jacobian at iteration {it} (max |g| = {norm:.3e})")
                self._lu = lu
            with threads():
                dz = -sl.lu_solve(lu, g, check_finite=False)
            phi0 = 0.5 * float(g @ g)
            step, accepted = 1.0, False
            while step >= 1e-8:
                zt = z + step * dz
                gt = self._g(zt, theta)[0]
                phit = 0.5 * float(gt @ gt)
                if math.isfinite(phit) and phit <= (1.0 - 1e-4 * step) * phi0:
                    accepted = True
                    break
                step *= 0.5
            if not accepted:
                if not fresh:            # a stale (chord) Jacobian: refresh it and retry the step
                    g, J = self._gj(z, theta)
                    n_jac, lu, fresh = n_jac + 1, None, True
                    continue
                if accept is not None and norm <= accept:
                    return self._at_root(z, g, theta, it, n_jac)
                return NewtonResult(z, g, it, n_jac, False,
                                    f"line search failed at iteration {it} (max |g| = {norm:.3e}): "
                                    "no descent along the Newton direction")
            it += 1
            contracted = step == 1.0 and math.sqrt(phit) <= chord_rate * math.sqrt(phi0)
            z = zt
            if contracted:               # keep the factorised Jacobian (chord step)
                g, fresh = gt, False
            else:
                g, J = self._gj(z, theta)
                n_jac, lu, fresh = n_jac + 1, None, True

    def _at_root(self, z, g, theta, it, n_jac):
        extra = self._g_extra(z, theta)[1:] if self._g_extra is not self._g else []
        return NewtonResult(z, g, it, n_jac, True, "", list(extra))


class _DenseJacobian:
    """``(z, theta) -> (g, dense dg/dz)`` from a Function ``(z, theta) -> (sparse dg/dz, g)``,
    evaluated through preallocated buffers (no DM conversion of a large sparse matrix)."""

    def __init__(self, fun):
        self._f = Buffered(fun)
        sp = fun.sparsity_out(0)
        self.shape = (sp.size1(), sp.size2())
        rows, cols = sp.get_triplet()
        self._rows, self._cols = np.asarray(rows, int), np.asarray(cols, int)

    def __call__(self, z, theta):
        nz, g = self._f(z, theta)
        J = np.zeros(self.shape)
        J[self._rows, self._cols] = nz
        return g, J
