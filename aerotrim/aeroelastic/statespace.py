"""Time-domain aeroelastic models (structure + finite-state aerodynamics) and their eigenvalue sweeps.

The model is an :class:`aerotrim.Model` with states ``xi_j`` (modal amplitudes), ``eta_j``
(their rates) and aerodynamic lag states, parameters ``speed`` (m/s) and ``density`` (kg/m^3).
With the lumped strip matrices of :mod:`aerotrim.aero.strip` and ``q = rho V^2 / 2``::

    M eta' + B eta + K xi = -rho b^2/2 M_a eta' - rho V b/2 B_a eta - q K_a xi + rho V/2 (w - w_lag)
    w = V E0 xi + b E1 eta                (three-quarter-chord downwash, one entry per mode row)

``w_lag`` is the deficiency that replaces ``(1 - C(k)) w``:

* ``"peters"``: per row j, ``A lam_j' + (V/b) lam_j = c w_j'`` and ``w_lag_j = 0.5 b^T lam_j``
  (Peters' N-state inflow, :mod:`aerotrim.aero.peters`). Because all strips share the semichord
  and the inflow equations are linear, this is exactly strip-by-strip Peters inflow regrouped by
  force row;
* ``"jones"``: R.T. Jones' two lag states per row (:func:`aerotrim.aero.indicial.jones_lag_states`);
* ``"quasi-steady"``: ``w_lag = 0``; ``"steady"``: ``w_lag = 0`` and no mass, rate or E1 terms.

The sweep takes the CasADi Jacobians of the implicit residual ``F(x', x, u, p)`` (exact), evaluates
them at every speed of the sweep in one mapped call and solves the eigenproblems
``(-dF/dx) v = s (dF/dx') v`` of all speeds as one stacked (batched) eigenvalue solve; the branches
are then followed by eigenvalue continuation (shapes only where that is ambiguous).
"""

from __future__ import annotations

import threading
import weakref

import casadi as ca
import numpy as np
from scipy.linalg import eigh
from scipy.optimize import brentq

from ..errors import InputError
from ..model import Model
from ..aero.indicial import jones_lag_states
from ..aero.peters import add_inflow
from .tracking import ONSET, assign_branches, check_speeds, damping_g, first_crossing, pick_branch

__all__ = ["aeroelastic_model", "StateSpaceSweep", "statespace_sweep", "sweep_for", "TIME_DOMAIN_AERO",
           "TRACKING"]

TIME_DOMAIN_AERO = ("peters", "jones", "quasi-steady", "steady")


def aeroelastic_model(system, aero="peters", n_inflow=6, speed=None, density=None):
    """Build the time-domain aeroelastic :class:`aerotrim.Model` of a section or clamped wing.

    Parameters
    ----------
    system : TypicalSection or ClampedWing
        Provides ``modal``, ``aero_matrices`` and ``semichord``.
    aero : str
        One of :data:`TIME_DOMAIN_AERO`.
    n_inflow : int
        Peters inflow states per force row.
    speed, density : float, optional
        Default values of the parameters ``speed`` (m/s) and ``density`` (kg/m^3).
    """
    if aero not in TIME_DOMAIN_AERO:
        raise InputError("aero (time domain)", aero,
                         f"one of {TIME_DOMAIN_AERO} (Theodorsen's C(k) has no finite state form; "
                         "use 'peters' or a rational function approximation)")
    modal, sa = system.modal, system.aero_matrices
    Ma, Ba, Ka, E0, E1 = sa.structural()
    if aero == "steady":
        Ma, Ba, E1 = 0 * Ma, 0 * Ba, 0 * E1
    n, b = modal.n_modes, sa.semichord
    m = Model(f"{getattr(system, 'name', 'aeroelastic')}_{aero}",
              f"modal aeroelastic model with {aero} strip aerodynamics")
    names = modal.mode_names
    xi = ca.vertcat(*[m.state(f"xi_{nm}", unit="-", description=f"amplitude of {nm}") for nm in names])
    eta = ca.vertcat(*[m.state(f"eta_{nm}", unit="1/s", description=f"rate of {nm}") for nm in names])
    V = m.parameter("speed", speed if speed is not None else 1.0, unit="m/s", description="airspeed")
    rho = m.parameter("density", density if density is not None else system.density,
                      unit="kg/m^3", description="air density")
    eta_dot = ca.vertcat(*[m.der(m.expr(f"eta_{nm}")) for nm in names])
    for j, nm in enumerate(names):
        m.set_der(f"xi_{nm}", eta[j])
    D = lambda A: ca.DM(np.asarray(A, float))
    w = V * ca.mtimes(D(E0), xi) + b * ca.mtimes(D(E1), eta)
    w_dot = V * ca.mtimes(D(E0), eta) + b * ca.mtimes(D(E1), eta_dot)
    if aero == "peters":
        lag = ca.vertcat(*[add_inflow(m, f"lam_{nm}_", n_inflow, w_dot[j], V, b)
                           for j, nm in enumerate(names)])
        w_eff = w - lag
    elif aero == "jones":
        rows = []
        for j, nm in enumerate(names):
            y1 = m.state(f"jones1_{nm}", unit="m/s")
            y2 = m.state(f"jones2_{nm}", unit="m/s")
            d1, d2, we = jones_lag_states(w[j], y1, y2, V, b)
            m.set_der(y1, d1)
            m.set_der(y2, d2)
            rows.append(we)
        w_eff = ca.vertcat(*rows)
    else:
        w_eff = w
    q = 0.5 * rho * V ** 2
    f_aero = (-0.5 * rho * b ** 2 * ca.mtimes(D(Ma), eta_dot) - 0.5 * rho * V * b * ca.mtimes(D(Ba), eta)
              - q * ca.mtimes(D(Ka), xi) + 0.5 * rho * V * w_eff)
    res = (ca.mtimes(D(modal.mass), eta_dot) + ca.mtimes(D(modal.damping), eta)
           + ca.mtimes(D(modal.stiffness), xi) - f_aero)
    m.set_implicit([f"eta_{nm}" for nm in names], [res[j] for j in range(n)])
    for j, nm in enumerate(names):
        m.output(f"generalised_force_{nm}", f_aero[j], unit="N m", description="aerodynamic force")
    return m


class StateSpaceSweep:
    """Exact linear system matrices of an aeroelastic :class:`Model` versus airspeed.

    ``matrices(V, rho) -> (E, A)`` with ``E x' = A x`` (``E = dF/dx'``, ``A = -dF/dx`` by CasADi).
    The Jacobians are built once; :meth:`matrices_many` evaluates them at many speeds in one mapped
    CasADi call (nonzeros only) and :meth:`eigenvalues` solves all the eigenproblems of a sweep as
    one stacked ``numpy.linalg.eigvals`` call on the standard form ``E^-1 A``.
    """

    #: E is inverted (standard form) when its condition number is below this; otherwise QZ
    COND_MAX = 1e10

    def __init__(self, model, n_modes):
        self.model, self.n_modes = model, n_modes
        F = model.residual
        xd, x, u, p = (ca.SX.sym(nm, k) for nm, k in
                       (("xd", model.nx), ("x", model.nx), ("u", model.nu), ("p", model.npar)))
        r = F(xd, x, u, p)
        zero = ca.DM.zeros(2 * model.nx + model.nu)
        E = ca.substitute(ca.jacobian(r, xd), ca.vertcat(xd, x, u), zero)
        A = ca.substitute(-ca.jacobian(r, x), ca.vertcat(xd, x, u), zero)
        self._jac = ca.Function("linear_matrices", [p], [E, A])
        # nonzeros only, as dense columns: the form that maps over many parameter vectors cheaply
        self._nz = ca.Function("linear_matrices_nz", [p], [X.nz[:] if X.nnz() else ca.SX(0, 1)
                                                           for X in (E, A)])
        self._pattern = [np.array(X.sparsity().get_triplet()) for X in (E, A)]
        self._maps = {}
        self._lock = threading.Lock()
        self._iv, self._ir = model.parameter_index("speed"), model.parameter_index("density")

    @property
    def nx(self):
        return self.model.nx

    def matrices(self, speed, density):
        """``(E, A)`` (nx, nx) at one airspeed (m/s) and density (kg/m^3)."""
        E, A = self.matrices_many([speed], density)
        return E[0], A[0]

    def _evaluate_nz(self, P):
        """Nonzeros of E and A, (N, nnz) each, at the N parameter columns of ``P`` (npar, N).

        One mapped call writing straight into numpy buffers (``Function.buffer``): converting
        CasADi's DM outputs to numpy would cost more than the evaluation itself.
        """
        N = P.shape[1]
        if N not in self._maps:
            if len(self._maps) >= 8:        # a few sweep sizes in use at most: drop the oldest
                self._maps.pop(next(iter(self._maps)))
            f = self._nz.map(N)
            buf, run = f.buffer()
            arg = np.zeros((N, self.model.npar))
            res = [np.zeros((N, rows.size)) for rows, _ in self._pattern]
            buf.set_arg(0, memoryview(arg))
            for i, r in enumerate(res):
                buf.set_res(i, memoryview(r))
            self._maps[N] = (f, buf, run, arg, res)
        _, _, run, arg, res = self._maps[N]
        with self._lock:        # the buffers are shared: one evaluation at a time
            arg[:] = P.T        # column-major (npar, N) is row-major (N, npar)
            run()
            return [r.copy() for r in res]

    def matrices_many(self, speeds, density):
        """``(E, A)`` stacks (n_V, nx, nx) at airspeeds ``speeds`` (m/s): one mapped CasADi call."""
        V = np.atleast_1d(np.asarray(speeds, float))
        N, nx = V.size, self.nx
        P = np.tile(np.asarray(self.model.parameter_values, float)[:, None], (1, N))
        P[self._iv], P[self._ir] = V, density
        out = []
        for nz, (rows, cols) in zip(self._evaluate_nz(P), self._pattern):
            X = np.zeros((N, nx, nx))
            X[:, rows, cols] = nz
            out.append(X)
        return out[0], out[1]

    def _regular(self, E):
        return bool(np.isfinite(E).all()) and np.linalg.cond(E) < self.COND_MAX

    def standard_form(self, E, A):
        """``E^-1 A`` for a stack (n_V, nx, nx), or None when some E is (nearly) singular.

        An E shared by every speed (the usual case: it depends on the density only) is inverted
        once and applied by one batched matrix product.
        """
        if np.array_equal(E, np.broadcast_to(E[0], E.shape)):
            if not self._regular(E[0]):
                return None
            return np.matmul(np.linalg.inv(E[0]), A)
        if not all(self._regular(e) for e in E):
            return None
        return np.linalg.solve(E, A)

    def eigen(self, speed, density):
        """Eigenvalues s (1/s) and the modal-amplitude part of the eigenvectors at one speed."""
        E, A = self.matrices(speed, density)
        if self._regular(E):
            s, vec = np.linalg.eig(np.linalg.solve(E, A))
        else:
            from scipy.linalg import eig
            s, vec = eig(A, E)
        ok = np.isfinite(s)
        return s[ok], vec[: self.n_modes, ok]

    def eigenvalues(self, speeds, density):
        """Eigenvalues (1/s) at every speed of a sweep: an array (n_V, nx), or a list of arrays
        (finite eigenvalues only) when E is singular and the pencil needs the QZ algorithm."""
        E, A = self.matrices_many(speeds, density)
        S = self.standard_form(E, A)
        if S is not None:
            return np.linalg.eigvals(S)
        from scipy.linalg import eig
        out = []
        for e, a in zip(E, A):
            s = eig(a, e, right=False)
            out.append(s[np.isfinite(s)])
        return out


#: id(system) -> (weak reference to the system, {(aero, n_inflow): (modal, aero_matrices, sweep)});
#: kept here, not on the system, so that systems stay picklable (CasADi SX is not, by default)
_SWEEPS = {}


def sweep_for(system, aero="peters", n_inflow=6):
    """The :class:`StateSpaceSweep` of a system's time-domain model, built once per system.

    The cache is keyed by ``aero`` and ``n_inflow``, holds the system only weakly (an entry goes
    with its system) and checks that the system's ``modal`` and ``aero_matrices`` are still the
    objects the model was built from.
    """
    modal, sa = system.modal, system.aero_matrices
    key = (aero, int(n_inflow))
    entry = _SWEEPS.get(id(system))
    if entry is None or entry[0]() is not system:
        try:
            ref = weakref.ref(system, lambda _, i=id(system): _SWEEPS.pop(i, None))
        except TypeError:        # no weak references to this object: build every time
            return StateSpaceSweep(aeroelastic_model(system, aero, n_inflow), modal.n_modes)
        entry = _SWEEPS[id(system)] = (ref, {})
    hit = entry[1].get(key)
    if hit is not None and hit[0] is modal and hit[1] is sa:
        return hit[2]
    sw = StateSpaceSweep(aeroelastic_model(system, aero, n_inflow), modal.n_modes)
    entry[1][key] = (modal, sa, sw)
    return sw


def _seeds(modal):
    w2, phi = eigh(modal.stiffness, modal.mass)
    return [(1j * np.sqrt(max(w, 1e-12)), phi[:, j].astype(complex)) for j, w in enumerate(w2)]


def _track_mac(sw, V, rho, refs):
    """Reference tracking: full eigen-solution at every speed, each branch by shape (MAC) x
    eigenvalue closeness against the previous speed, one root per branch (:func:`assign_branches`)."""
    roots = np.zeros((V.size, len(refs)), complex)
    for iv, v in enumerate(V):
        s, vec = sw.eigen(v, rho)
        refs = [(s[i], vec[:, i]) for i in assign_branches(s, vec, refs)]
        roots[iv] = [r for r, _ in refs]
    return roots


def _nearest(s, target):
    return int(np.argmin(abs(np.asarray(s) - target)))


def _track_continuation(sw, V, rho, seeds, stats=None):
    """Eigenvalue continuation: all eigenvalues of the sweep in one stacked solve, each branch
    continued to the root nearest its linear extrapolation in V.

    Only where that choice is not clear-cut (the nearest root is not :data:`AMBIGUITY` times closer
    than the next one, or two branches pick one root) are eigenvectors computed, and the branches
    picked by :func:`assign_branches` exactly as :func:`_track_mac` does; the first speed is seeded that
    way from the in-vacuo modes.
    """
    eigs = sw.eigenvalues(V, rho)
    n = len(seeds)
    roots = np.zeros((V.size, n), complex)
    vec_cache = {}

    def vectors(i):
        if i not in vec_cache:
            vec_cache[i] = sw.eigen(V[i], rho)
        return vec_cache[i]

    def by_shape(i, refs):
        s, vec = vectors(i)
        for j, c in enumerate(assign_branches(s, vec, refs)):
            roots[i, j] = eigs[i][_nearest(eigs[i], s[c])]

    by_shape(0, seeds)
    n_fallback = 0
    rows = np.arange(n)
    for i in range(1, V.size):
        prev = roots[i - 1]
        pred = prev if i == 1 else prev + (prev - roots[i - 2]) * ((V[i] - V[i - 1]) / (V[i - 1] - V[i - 2]))
        s = np.asarray(eigs[i])
        scale = np.maximum(abs(prev), 1e-6)
        d = np.where(s.imag[None, :] >= -1e-9 * scale[:, None], abs(s[None, :] - pred[:, None]), np.inf)
        c = d.argmin(axis=1)
        d1 = d[rows, c].copy()
        d[rows, c] = np.inf
        d2 = d.min(axis=1)
        if np.all(d1 <= AMBIGUITY * d2) and np.unique(c).size == n:
            roots[i] = s[c]
            continue
        n_fallback += 1
        sp, vp = vectors(i - 1)
        by_shape(i, [(prev[j], vp[:, _nearest(sp, prev[j])]) for j in range(n)])
    if stats is not None:
        stats["fallback_speeds"] = n_fallback
    return roots


#: continuation accepts the root nearest the predictor when it is this many times closer than any other
AMBIGUITY = 0.25


def _blas_threads(n=1):
    """Context limiting the BLAS pools to ``n`` threads (small dense problems in a hot loop)."""
    global _CONTROLLER
    try:
        if _CONTROLLER is None:
            from threadpoolctl import ThreadpoolController
            _CONTROLLER = ThreadpoolController()
        return _CONTROLLER.limit(limits=n, user_api="blas")
    except ImportError:
        from contextlib import nullcontext
        return nullcontext()


_CONTROLLER = None

TRACKING = ("continuation", "mac")


def statespace_sweep(system, aero="peters", speeds=(1.0, 2.0, 2), density=None, n_inflow=6,
                     refine=True, tracking="continuation"):
    """Eigenvalue sweep of the time-domain model; returns a dict like :func:`pk_sweep`.

    Branches start from the in-vacuo modes. ``tracking="continuation"`` (default) solves all
    speeds in one stacked eigenvalue call and continues each branch by eigenvalue extrapolation,
    with shapes (MAC) only where that is ambiguous; ``tracking="mac"`` picks every branch at every
    speed by shape and closeness (the reference method, several times slower). Both give the same
    branches on the built-in problems. The model and its Jacobians are built once per system
    (:func:`sweep_for`).
    """
    if tracking not in TRACKING:
        raise InputError("tracking", tracking, f"one of {TRACKING}")
    V = check_speeds(speeds)
    rho = system.density if density is None else density
    sw = sweep_for(system, aero, n_inflow)
    modal = system.modal
    n = modal.n_modes
    with _blas_threads(1):
        seeds = _seeds(modal)
        if tracking == "mac":
            roots = _track_mac(sw, V, rho, seeds)
        else:
            roots = _track_continuation(sw, V, rho, seeds)
        g = damping_g(roots)
        best = None
        for j in range(n):
            i = first_crossing(V, g[:, j], abs(roots[:, j].imag))
            if i is None:
                continue
            # follow the unstable root back from V[i+1] (robust at a coalescence onset)
            s_e, vec_e = sw.eigen(V[i + 1], rho)
            c = _nearest(s_e, roots[i + 1, j])
            s_i, phi_i = s_e[c], vec_e[:, c]

            def branch(v, s_i=s_i, phi_i=phi_i):
                s, vec = sw.eigen(v, rho)
                return s[pick_branch(s, vec, s_i, phi_i)]
            vf, wf = None, None
            if refine:
                try:
                    vf = brentq(lambda v: damping_g(branch(v)) - 2 * ONSET, V[i], V[i + 1],
                                xtol=1e-10 * V[i + 1])
                    wf = abs(branch(vf).imag)
                except ValueError:
                    vf = None
            if vf is None:
                t = -g[i, j] / (g[i + 1, j] - g[i, j])
                vf = V[i] + t * (V[i + 1] - V[i])
                wf = abs(roots[i, j].imag) + t * (abs(roots[i + 1, j].imag) - abs(roots[i, j].imag))
            if best is None or vf < best[0]:
                best = (vf, wf, modal.mode_names[j])
    return {"speeds": V, "roots": roots, "damping": g, "frequency": abs(roots.imag),
            "mode_names": list(modal.mode_names), "model": sw.model,
            "flutter_speed": None if best is None else float(best[0]),
            "flutter_frequency": None if best is None else float(best[1]),
            "flutter_mode": None if best is None else best[2]}
