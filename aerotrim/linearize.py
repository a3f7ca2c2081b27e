"""Exact linearisation of a model about an operating point.

For the implicit equations ``F(xdot, x, u, p) = 0`` the small-perturbation model is
``F_xdot dxdot + F_x dx + F_u du = 0``, so ``A = -F_xdot^-1 F_x`` and ``B = -F_xdot^-1 F_u``; the
outputs ``y = h(xdot, x, u, p)`` give ``C = h_x + h_xdot A`` and ``D = h_u + h_xdot B``. Every
Jacobian comes from CasADi's algorithmic differentiation (no finite differences).

Invariants ``g(x) = 0`` (a quaternion's norm) are eliminated: for each one, the state with the largest
pivot in ``dg/dx`` becomes dependent, ``dx = T dx_r``, and ``A_r = P A T`` on the remaining, still
named, states. The state-space model then has no spurious zero eigenvalue.
"""

from __future__ import annotations

import contextlib

import casadi as ca
import numpy as np
import scipy            # scipy.linalg loads on first use (scipy imports submodules lazily)

from .errors import InputError
from .results import Record
from .modes import modal_analysis

__all__ = ["Linearization", "linearize", "jacobians"]


def jacobians(model, state_blocks=True, disturbances=True):
    """CasADi Function ``(xdot, x, u, p) -> (F_xdot, F_x, F_u, F_p, h_xdot, h_x, h_u, h_p, G, F_w, h_w)``.

    ``F_w`` and ``h_w`` are the Jacobians with respect to the disturbances, at ``w = 0``. With
    ``state_blocks=False`` the two large blocks ``F_xdot`` and ``F_x`` are left out (empty), for
    models that assemble them faster themselves (:meth:`state_jacobians`, see :func:`linearize`);
    with ``disturbances=False`` ``F_w`` and ``h_w`` are left out (empty, ``nx x 0`` and ``ny x 0``).
    A model with its own residual Jacobians (``model.residual_jacobian()``, e.g. the free-flying
    flexible aircraft, whose trim builds them) supplies ``F_xdot`` and ``F_x`` from there.
    """
    key = ("jacobians" if state_blocks else "jacobians_inputs") + ("" if disturbances else "_nw")
    if key in model._cache:
        return model._cache[key]
    names_in = ["xdot", "x", "u", "p"]
    names_out = ["F_xdot", "F_x", "F_u", "F_p", "h_xdot", "h_x", "h_u", "h_p", "G", "F_w", "h_w"]
    own = getattr(model, "residual_jacobian", None)
    xd, x, u, p = model.xdot, model.x, model.u, model.p
    if own is not None:
        # F's blocks from the model (built once, shared with the trim), the rest differentiated
        # here in an SX Function of its own, joined by an MX Function
        if "jacobians_outputs" not in model._cache:
            # by blocks of 16 outputs: light rows (strip positions) and heavy ones (the load
            # factor: every strip load) then get their own AD mode (Helios at 4 elements per
            # member: 2.9 s CPU instead of 4.5 for the whole output Jacobian at once)
            h = model.outputs_implicit(xd, x, u, p)
            rows = [h[i:min(i + 16, model.ny)] for i in range(0, model.ny, 16)] or [h]
            model._cache["jacobians_outputs"] = ca.Function(
                "jacobians_outputs", [xd, x, u, p],
                [ca.vertcat(*[ca.jacobian(r, v) for r in rows]) for v in (xd, x, u, p)]
                + [ca.jacobian(model.invariants(x), x)])
        args = [ca.MX.sym(k, n) for k, n in zip(names_in, (model.nx, model.nx, model.nu, model.npar))]
        F_xd, F_x, F_u, F_p = own()(*args)
        if not state_blocks:
            F_xd, F_x = ca.MX(0, 0), ca.MX(0, 0)
        outs = [F_xd, F_x, F_u, F_p] + list(model._cache["jacobians_outputs"](*args))
        outs += (list(_disturbance_jacobians(model)(*args)) if disturbances and model.nw
                 else [ca.MX(model.nx, 0), ca.MX(model.ny, 0)])
        model._cache[key] = ca.Function(key, args, outs, names_in, names_out)
        return model._cache[key]
    F = model.residual(xd, x, u, p)
    h = model.outputs_implicit(xd, x, u, p)
    g = model.invariants(x)
    outs = [ca.jacobian(F, v) if state_blocks or k >= 2 else ca.SX(0, 0)
            for k, v in enumerate((xd, x, u, p))]
    outs += [ca.jacobian(h, v) for v in (xd, x, u, p)]
    outs.append(ca.jacobian(g, x))
    if disturbances and model.nw:
        outs += list(_disturbance_jacobians(model)(xd, x, u, p))
    else:
        outs += [ca.SX(model.nx, 0), ca.SX(model.ny, 0)]
    model._cache[key] = ca.Function(key, [xd, x, u, p], outs, names_in, names_out)
    return model._cache[key]


def _disturbance_jacobians(model):
    """CasADi Function ``(xdot, x, u, p) -> (F_w, h_w)`` at ``w = 0`` (cached)."""
    if "jacobians_w" not in model._cache:
        xd, x, u, p = model.xdot, model.x, model.u, model.p
        w = ca.SX.sym("w", model.nw)
        wz = ca.DM.zeros(model.nw)
        Fw = ca.jacobian(model.residual_w(xd, x, u, w, p), w)
        hw = ca.jacobian(model.outputs_implicit_w(xd, x, u, w, p), w)
        model._cache["jacobians_w"] = ca.Function(
            "jacobians_w", [xd, x, u, p], [ca.substitute(Fw, w, wz), ca.substitute(hw, w, wz)],
            ["xdot", "x", "u", "p"], ["F_w", "h_w"])
    return model._cache["jacobians_w"]


class Linearization(Record):
    """A linear model ``dx' = A dx + B du``, ``dy = C dx + D du`` about an operating point.

    Attributes
    ----------
    A, B, C, D : ndarray
        State-space matrices (SI units, rad).
    Bp, Dp : ndarray
        Sensitivities of state derivatives and outputs to the model parameters.
    Bw, Dw : ndarray
        Disturbance input matrices (``dx' = ... + Bw dw``, ``dy = ... + Dw dw``), columns named by
        ``disturbance_names``; computed on first use (the Jacobians by the disturbances are
        built then: for a flexible aircraft with a wind per strip they cost as much as ``A``).
    state_names, input_names, output_names : list of str
    op : TrimResult
        The operating point.
    """

    record_kind = "linearization"

    def __init__(self, model, op, A, B, C, D, Bp, Dp, state_names, eliminated, Bw=None, Dw=None,
                 disturbances=None):
        self.model, self.op = model, op
        self.A, self.B, self.C, self.D, self.Bp, self.Dp = A, B, C, D, Bp, Dp
        # disturbances: a callable () -> (Bw, Dw), evaluated on first use of Bw or Dw (their
        # Jacobians cost as much as the state blocks for a flexible aircraft with per-strip gusts)
        self._disturbances = disturbances if Bw is None else None
        if Bw is None and disturbances is None:
            Bw, Dw = np.zeros((A.shape[0], 0)), np.zeros((C.shape[0], 0))
        self._Bw, self._Dw = Bw, Dw
        self.disturbance_names = (list(model.disturbance_names)
                                  if Bw is not None or disturbances is not None else [])
        self.state_names = state_names
        self.input_names = list(model.control_names)
        self.output_names = list(model.output_names)
        self.eliminated = eliminated
        self._modes = None

    @property
    def Bw(self):
        """Disturbance input matrix (``dx' = ... + Bw dw``), columns ``disturbance_names``."""
        if self._Bw is None:
            self._Bw, self._Dw = self._disturbances()
        return self._Bw

    @property
    def Dw(self):
        """Disturbance feedthrough (``dy = ... + Dw dw``)."""
        if self._Dw is None:
            self._Bw, self._Dw = self._disturbances()
        return self._Dw

    @property
    def eigenvalues(self):
        """Eigenvalues of A (1/s)."""
        return np.linalg.eigvals(self.A)

    @property
    def units(self):
        return [self.model.signal(n).unit for n in self.state_names]

    @property
    def modes(self):
        """:class:`aerotrim.modes.ModeTable` of the full linear model: flight modes named (phugoid,
        short period, dutch roll, ...), and renamed by the model where it knows better (a model's
        ``name_modes(lin, modes)``: a flexible aircraft names its elastic modes by their dominant
        strain, "wing bending 1", ...)."""
        if self._modes is None:
            speed = self.op.outputs.get("airspeed") if hasattr(self.op, "outputs") else None
            modes = modal_analysis(self.A, self.state_names, self.units,
                                   self.model.mode_groups, speed)
            rename = getattr(self.model, "name_modes", None)
            self._modes = rename(self, modes) if rename is not None else modes
        return self._modes

    def subset(self, name):
        """``(A, B, state_names, input_names)`` of a named subset (e.g. ``"longitudinal"``)."""
        if name not in self.model.subsets:
            raise InputError("subset", name, f"one of {sorted(self.model.subsets)}")
        states, inputs = self.model.subsets[name]
        si = [self.state_names.index(s) for s in states if s in self.state_names]
        ui = [self.input_names.index(c) for c in inputs]
        return (self.A[np.ix_(si, si)], self.B[np.ix_(si, ui)],
                [self.state_names[i] for i in si], [self.input_names[i] for i in ui])

    def statespace(self, subset=None, disturbances=False):
        """python-control ``StateSpace`` with named signals.

        ``subset=None`` gives all states, inputs and the model outputs; a subset name (e.g.
        ``"longitudinal"``, ``"lateral"``) gives that block with the states as outputs.
        ``disturbances=True`` appends the disturbance inputs (e.g. ``wind_down``) after the
        controls (full model only).
        """
        import control
        if subset is None:
            B, D, inputs = self.B, self.D, list(self.input_names)
            if disturbances:
                B, D = np.hstack([B, self.Bw]), np.hstack([D, self.Dw])
                inputs += self.disturbance_names
            return control.ss(self.A, B, self.C, D, states=self.state_names,
                              inputs=inputs, outputs=self.output_names, name=self.model.name)
        A, B, s, i = self.subset(subset)
        return control.ss(A, B, np.eye(len(s)), np.zeros((len(s), len(i))), states=s,
                          inputs=i, outputs=list(s), name=f"{self.model.name}_{subset}")

    def to_dict(self):
        ev = self.eigenvalues
        return {"model": self.model.name, "state_names": self.state_names,
                "input_names": self.input_names, "output_names": self.output_names,
                "disturbance_names": self.disturbance_names, "A": self.A, "B": self.B,
                "C": self.C, "D": self.D, "Bw": self.Bw, "Dw": self.Dw, "eigenvalues": [[e.real, e.imag] for e in ev],
                "modes": [{k: m.to_dict()[k] for k in ("name", "eigenvalue", "natural_frequency",
                                                         "damping_ratio")} for m in self.modes]}

    def save(self, path):
        """Write A, B, C, D, the signal names and the operating point (``x0``, ``u0``).

        The format follows the extension: ``.mat`` (MATLAB, ``scipy.io.savemat``; names as cell
        arrays of char, plus ``Bw``, ``Dw``, ``disturbance_names``) or ``.npz`` (numpy; anything
        else, ``.npz`` appended by numpy if missing). Read back with
        :func:`aerotrim.lti.export.load_statespace`.
        """
        from .lti.export import write_matrices
        arrays = {"A": self.A, "B": self.B, "C": self.C, "D": self.D,
                  "x0": np.asarray(self.op.x, float), "u0": np.asarray(self.op.u, float)}
        names = {"state_names": self.state_names, "input_names": self.input_names,
                 "output_names": self.output_names}
        if str(path).lower().endswith(".mat"):
            arrays.update(Bw=self.Bw, Dw=self.Dw)
            names["disturbance_names"] = self.disturbance_names
        write_matrices(path, arrays, names)

    def __str__(self):
        return (f"Linearization of '{self.model.name}': {len(self.state_names)} states, "
                f"{len(self.input_names)} inputs, {len(self.output_names)} outputs\n{self.modes}")


def _invariant_reduction(G, nx):
    """``(T, keep, dependent)`` mapping reduced to full perturbations on ``G dx = 0``."""
    ng = G.shape[0]
    if ng == 0:
        return np.eye(nx), list(range(nx)), []
    _, _, piv = scipy.linalg.qr(G, pivoting=True)
    dep = sorted(piv[:ng].tolist())
    keep = [i for i in range(nx) if i not in dep]
    T = np.zeros((nx, len(keep)))
    T[keep, range(len(keep))] = 1.0
    T[dep, :] = -np.linalg.solve(G[:, dep], G[:, keep])
    return T, keep, dep


def linearize(model, op, x=None, u=None, p=None, xdot=None):
    """Exact linearisation of ``model`` about an operating point.

    Parameters
    ----------
    model : aerotrim.Model
    op : TrimResult or None
        Operating point (its ``x, u, p, xdot`` are used unless given explicitly).
    x, u, p, xdot : array, optional
        Override the operating point (``xdot`` defaults to the model dynamics there).

    Returns
    -------
    Linearization
    """
    x = np.asarray(op.x if x is None else x, float)
    u = np.asarray(op.u if u is None else u, float)
    p = np.asarray((op.p if op is not None else model.parameter_values) if p is None else p, float)
    if xdot is None:
        xdot = op.xdot if op is not None and hasattr(op, "xdot") else \
            np.array(model.dynamics(x, u, p)).ravel()
    # a model may assemble the two large state blocks itself, exactly and faster than the generic
    # symbolic Jacobian (the strain beam about a static equilibrium: E dx' = A dx); it returns
    # (F_xdot, F_x) or None where its assembly does not apply
    hook = getattr(model, "state_jacobians", None)
    blocks = hook(xdot, x, u, p) if hook is not None else None
    # (a model with its own residual Jacobians, ``residual_jacobian()``, gets them through
    # :func:`jacobians`: built once and shared with its trim)
    J = [np.array(v) for v in jacobians(model, state_blocks=blocks is None,
                                         disturbances=False)(xdot, x, u, p)]
    Fxd, Fx, Fu, Fp, hxd, hx, hu, hp, G, _, _ = J
    if blocks is not None:
        Fxd, Fx = (np.asarray(b, float) for b in blocks)
    nx = model.nx

    def disturbance_blocks():
        Fw, hw = (np.array(v) for v in _disturbance_jacobians(model)(xdot, x, u, p))
        return Fw.reshape(nx, model.nw), hw.reshape(model.ny, model.nw)

    # one BLAS thread for the dense algebra of a large model: with two OpenBLAS threads on a loaded
    # 2-core machine the 109-state Helios' SVD took 0.37 s (spin-waiting), with one a few ms
    threads = contextlib.nullcontext
    if nx > 50:
        from .beam.tangent import single_thread as threads
    with threads():
        G = G.reshape(-1, nx)
        dif, alg = _differential_states(Fxd, model)
        if alg:
            # descriptor form (index 1): states whose derivative appears nowhere (a massless node,
            # inertia lumped elsewhere) are algebraic; the rows of F that carry no derivative
            # determine them, dx_a = S [dx_d; du; dp; dw], and the differential rows give the
            # regular model on dx_d
            Fw, hw = (disturbance_blocks() if model.nw
                      else (np.zeros((nx, 0)), np.zeros((model.ny, 0))))
            Q, _ = scipy.linalg.qr(Fxd[:, dif])
            Q1, Q2 = Q[:, :len(dif)], Q[:, len(dif):]
            Ma = Q2.T @ Fx[:, alg]
            if np.linalg.matrix_rank(Ma) < len(alg):
                raise InputError("model", model.name, "a descriptor system of index 1 (the algebraic "
                                 "equations must determine the algebraic states "
                                 f"{[model.state_names[i] for i in alg]})")
            rest = np.hstack([Fx[:, dif], Fu, Fp, Fw])
            S = -np.linalg.solve(Ma, Q2.T @ rest)
            eff = rest + Fx[:, alg] @ S                      # F's sensitivities with dx_a eliminated
            if np.abs(hxd[:, alg]).max(initial=0.0) > 0.0:
                raise InputError("model", model.name, "outputs that do not use the derivatives of the "
                                 f"algebraic states {[model.state_names[i] for i in alg]}")
            lu = scipy.linalg.lu_factor(Q1.T @ Fxd[:, dif])
            nd, nu, npar = len(dif), model.nu, model.npar
            blocks = -scipy.linalg.lu_solve(lu, Q1.T @ eff)
            A, B, Bp, Bw = np.split(blocks, np.cumsum([nd, nu, npar]), axis=1)
            Sx, Su, Sp, Sw = np.split(S, np.cumsum([nd, nu, npar]), axis=1)
            hxa = hx[:, alg]
            C = hx[:, dif] + hxa @ Sx + hxd[:, dif] @ A
            D = hu + hxa @ Su + hxd[:, dif] @ B
            Dp = hp + hxa @ Sp + hxd[:, dif] @ Bp
            Dw = hw + hxa @ Sw + hxd[:, dif] @ Bw
            G = G[:, dif] + G[:, alg] @ Sx
            sub = dif
            disturbances = None
        else:
            lu = scipy.linalg.lu_factor(Fxd)
            A = -scipy.linalg.lu_solve(lu, Fx)
            B = -scipy.linalg.lu_solve(lu, Fu)
            Bp = -scipy.linalg.lu_solve(lu, Fp)
            C = hx + hxd @ A
            D = hu + hxd @ B
            Dp = hp + hxd @ Bp
            sub = list(range(nx))
            Bw = Dw = None

            def disturbances():             # Bw, Dw on first use (see Linearization.Bw)
                Fw, hw = disturbance_blocks() if model.nw else (np.zeros((nx, 0)),
                                                                np.zeros((model.ny, 0)))
                Bw_full = -scipy.linalg.lu_solve(lu, Fw)
                return P @ Bw_full, hw + hxd @ Bw_full
        T, keep, dep = _invariant_reduction(G, len(sub))
        P = np.zeros((len(keep), len(sub)))
        P[range(len(keep)), keep] = 1.0
        names = [model.state_names[sub[i]] for i in keep]
        eliminated = [model.state_names[sub[i]] for i in dep] + [model.state_names[i] for i in alg]
        if Bw is not None:
            Bw = P @ Bw
        return Linearization(model, op, P @ A @ T, P @ B, C @ T, D, P @ Bp, Dp, names, eliminated,
                             Bw=Bw, Dw=Dw, disturbances=disturbances)


def _differential_states(Fxd, model):
    """``(differential, algebraic)`` state indices: a state is algebraic when its derivative appears
    in no equation (a zero column of ``dF/dxdot``). Any other singularity of ``dF/dxdot`` is an
    error naming it."""
    nx = Fxd.shape[0]
    col = np.abs(Fxd).max(axis=0) if nx else np.zeros(0)
    tol = 1e-13 * max(float(col.max(initial=0.0)), 1.0)
    alg = [i for i in range(nx) if col[i] <= tol]
    dif = [i for i in range(nx) if col[i] > tol]
    if dif:
        # singularity is invariant under row and column scaling, the singular values are not: the
        # check is made on the equilibrated matrix (rows, then columns, to unit largest entry), so
        # equations in different units do not look singular (the Helios at 8 elements per member:
        # strain rows scaled by 1/K_ii next to unit kinematic rows)
        M = Fxd[:, dif]
        row = np.abs(M).max(axis=1)
        M = M / np.where(row > 0.0, row, 1.0)[:, None]
        M = M / np.abs(M).max(axis=0)[None, :]
        sv = np.linalg.svd(M, compute_uv=False)
        if sv[-1] <= 1e-12 * sv[0]:
            raise InputError("model", model.name, "equations solvable for the state derivatives "
                             "(dF/dxdot singular beyond states whose derivative appears nowhere)")
    return dif, alg
