"""The aeroservoelastic state-space model (seed 004, Karpel, Eqs. 20-26).

States ``x = [xi, xi_dot, x_a, x_c, x_g]``: modal displacements and velocities, the ``n_a``
aerodynamic lag states of a rational fit (Eq. 18), three states per third-order actuator (Eq. 22)
and the gust-filter states (Eq. 23). Inputs: actuator commands ``<name>_cmd`` (rad) and the unit
white noise ``gust_noise`` of the gust filter. With aerotrim's GAF sign
(``M xi'' + B xi' + K xi = q Q xi``) Eq. 20 reads::

    (M - q b^2/V^2 A2h) xi'' = -(K - q A0h) xi - (B - q b/V A1h) xi' + q D x_a
                               + q (A0c d + b/V A1c d' + b^2/V^2 A2c d'') - M_hc d''
                               + q/V (A0g w_g + b/V A1g w_g')
    x_a' = (V/b) R x_a + E_h xi' + E_c d' + E_g w_g' / V

(the gust column is per unit gust angle ``w_g / V``; its ``A2`` must be zero). The loop is closed by
``u = v + G_c y`` (Eq. 25). All matrices are CasADi expressions of speed V (m/s), density rho
(kg/m^3) and the design parameters (structural perturbations ``M = M0 + sum p_k M_k`` etc., Eqs. 3-4,
and named control gains), so their derivatives are exact.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..errors import InputError
from .actuators import Actuator
from .gust import GustFilter
from .sensors import SectionLoad, Sensor

__all__ = ["ASEModel", "statespace"]


def _dm(a):
    return ca.DM(np.atleast_2d(np.asarray(a, float)))


class ASEModel:
    """Aeroservoelastic model built from a modal structure and a rational fit.

    Parameters
    ----------
    structure : ModalModel or object with ``.modal``
    fit : RationalFit
        Eq. 18 coefficients; columns partitioned into ``structural`` (the modes, in the order of
        the modal model), ``control`` and ``gust``.
    actuators : sequence of Actuator
        One per control column, in order (none: control columns are not used).
    gust : GustFilter, optional
        Turbulence filter driving the gust column (none: the gust column is not used).
    sensors : sequence of Sensor
    loads : sequence of SectionLoad
    gains : sequence of (output name, input name, value or parameter name)
        Feedback ``u = v + G_c y`` (Eq. 25); a string value is a design parameter (default 0).
    design : dict, optional
        ``{name: {"mass": dM, "damping": dB, "stiffness": dK, "value": p0}}``: structural design
        variables entering linearly (seed 004, Eqs. 3-4).
    control_mass : array (n_modes, n_controls), optional
        Inertial coupling ``M_hc`` of the control surfaces.
    """

    def __init__(self, structure, fit, actuators=(), gust=None, sensors=(), loads=(), gains=(),
                 design=None, control_mass=None):
        modal = getattr(structure, "modal", structure)
        self.modal, self.fit = modal, fit
        n = modal.n_modes
        parts = fit.partitions or {"structural": list(range(fit.A0.shape[1]))}
        self.h = list(parts.get("structural", range(n)))
        self.c = list(parts.get("control", [])) if actuators else []
        self.g = list(parts.get("gust", [])) if gust is not None else []
        if len(self.h) != n or fit.A0.shape[0] != n:
            raise InputError("fit shape", fit.A0.shape, f"{n} rows and {n} structural columns")
        self.actuators = [a for a in actuators]
        for a in self.actuators:
            if not isinstance(a, Actuator):
                raise InputError("actuators", type(a).__name__, "Actuator objects")
        if actuators and len(self.actuators) != len(parts.get("control", [])):
            raise InputError("actuators", len(self.actuators),
                             f"{len(parts.get('control', []))} (one per control column of the fit)")
        if gust is not None and not isinstance(gust, GustFilter):
            raise InputError("gust", type(gust).__name__, "a GustFilter (dryden(), von_karman())")
        if len(self.g) > 1:
            raise InputError("gust columns", len(self.g), "one gust column")
        if self.g and np.any(np.abs(fit.A2[:, self.g]) > 1e-12 * max(1.0, np.abs(fit.A2).max())):
            raise InputError("fit A2 gust column", "nonzero", "zero (fit with gust_a2=False)")
        self.gust = gust
        self.sensors = list(sensors)
        self.loads = list(loads)
        hist = getattr(fit, "history", None) or {}
        if self.g and hist.get("gust_weights") == "acceleration" and (
                self.loads or any(s.kind != "acceleration" for s in self.sensors)):
            from ..errors import warn_input
            warn_input("ASE model: the fit's gust weights are Karpel's Eq. 37 acceleration weights "
                       "(k^2 factor), but the model has displacement/velocity sensors or section loads; "
                       "fit with gust_output='displacement' for those outputs")
        for s in self.sensors:
            if len(s.row) != n:
                raise InputError(f"sensor {s.name} row", len(s.row), f"{n} modal values")
        for ld in self.loads:
            if len(ld.mass_row) != n:
                raise InputError(f"load {ld.name} mass_row", len(ld.mass_row), f"{n} modal values")
        self.design = dict(design or {})
        self.control_mass = (np.zeros((n, len(self.c))) if control_mass is None
                             else np.asarray(control_mass, float).reshape(n, len(self.c)))
        self._names()
        gain_params = [g[2] for g in gains if isinstance(g[2], str) and g[2] not in self.design]
        self.parameters = list(self.design) + list(dict.fromkeys(gain_params))
        self.defaults = np.array([float(self.design[k].get("value", 0.0)) for k in self.design]
                                 + [0.0] * (len(self.parameters) - len(self.design)))
        for out, inp, _ in gains:
            if out not in self.output_names:
                raise InputError("gain output", out, f"one of {self.output_names}")
            if inp not in self.input_names:
                raise InputError("gain input", inp, f"one of {self.input_names}")
        self.gains = list(gains)
        self._build()

    # ------------------------------------------------------------------ names
    def _names(self):
        m = self.modal.mode_names
        self.state_names = ([f"xi_{x}" for x in m] + [f"xidot_{x}" for x in m]
                            + [f"lag{i + 1}" for i in range(self.fit.n_states)])
        for a in self.actuators:
            self.state_names += [f"{a.name}_delta", f"{a.name}_rate", f"{a.name}_accel"]
        if self.g:
            self.state_names += [f"gust{i + 1}" for i in range(self.gust.order)]
        self.input_names = [f"{a.name}_cmd" for a in self.actuators] + (["gust_noise"] if self.g else [])
        outs = [s.name for s in self.sensors] + [ld.name for ld in self.loads]
        outs += [f"{a.name}_delta" for a in self.actuators]
        if self.g:
            outs.append("gust_velocity")
        self.output_names = outs or [f"xi_{x}" for x in m]
        if len(set(self.output_names)) != len(self.output_names):
            raise InputError("output names", self.output_names, "unique names")

    # ------------------------------------------------------------------ assembly
    def _aero_map(self, f, S, b, V):
        """``F = Fx x + Fu u + F2 xi''`` for the rows of fit ``f`` (per unit dynamic pressure)."""
        h, c, g = self.h, self.c, self.g
        Fx = _dm(f.A0[:, h]) @ S["xi"] + (b / V) * _dm(f.A1[:, h]) @ S["xid"] + _dm(f.D) @ S["xa"]
        Fu = ca.MX.zeros(f.A0.shape[0], S["nu"])
        if c:
            Fx += (_dm(f.A0[:, c]) @ S["d"] + (b / V) * _dm(f.A1[:, c]) @ S["dd"]
                   + (b / V) ** 2 * _dm(f.A2[:, c]) @ S["ddd"])
        if g:
            Fx += (1 / V) * _dm(f.A0[:, g]) @ S["wg"] + (b / V ** 2) * _dm(f.A1[:, g]) @ S["wgd"]
            Fu += (b / V ** 2) * _dm(f.A1[:, g]) @ S["wgdu"]
        return Fx, Fu, (b / V) ** 2 * _dm(f.A2[:, h])

    def _build(self):
        n, fit = self.modal.n_modes, self.fit
        na, nact = fit.n_states, len(self.actuators)
        ng = self.gust.order if self.g else 0
        nx = 2 * n + na + 3 * nact + ng
        nu = len(self.input_names)
        V, rho = ca.MX.sym("V"), ca.MX.sym("rho")
        p = ca.MX.sym("p", len(self.parameters))
        q = 0.5 * rho * V ** 2
        b = fit.semichord
        I = np.eye(nx)
        o = 2 * n + na
        sel = lambda rows: ca.DM(I[rows]) if I[rows].shape[0] else ca.DM(0, nx)
        S = {"xi": sel(slice(0, n)), "xid": sel(slice(n, 2 * n)), "xa": sel(slice(2 * n, o)),
             "d": sel(slice(o, o + 3 * nact, 3)), "dd": sel(slice(o + 1, o + 3 * nact, 3)),
             "ddd": sel(slice(o + 2, o + 3 * nact, 3)), "nu": nu}
        M, B, K = (_dm(self.modal.mass), _dm(self.modal.damping), _dm(self.modal.stiffness))
        for i, (name, d) in enumerate(self.design.items()):
            M += p[i] * _dm(d.get("mass", np.zeros((n, n))))
            B += p[i] * _dm(d.get("damping", np.zeros((n, n))))
            K += p[i] * _dm(d.get("stiffness", np.zeros((n, n))))
        if self.g:
            Ag, Bg, Cg = self.gust.matrices(V)
            Ag = ca.vertcat(*[ca.horzcat(*row) for row in Ag])
            Bg = ca.vertcat(*Bg)
            Cg = ca.horzcat(*Cg)
            Sg = _dm(I[o + 3 * nact:])
            eu = np.zeros((1, nu))
            eu[0, nu - 1] = 1.0
            S["wg"], S["wgd"], S["wgdu"] = Cg @ Sg, Cg @ Ag @ Sg, (Cg @ Bg) @ _dm(eu)
        Fx, Fu, F2 = self._aero_map(fit, S, b, V)
        Mbar = M - q * F2
        rhs_x = -K @ S["xi"] - B @ S["xid"] + q * Fx
        if self.c:
            rhs_x -= _dm(self.control_mass) @ S["ddd"]
        Xx = ca.solve(Mbar, rhs_x)
        Xu = ca.solve(Mbar, q * Fu)
        rows_x, rows_u = [S["xid"], Xx], [ca.MX.zeros(n, nu), Xu]
        if na:
            h, c, g = self.h, self.c, self.g
            La = (V / b) * _dm(np.diag(fit.R)) @ S["xa"] + _dm(fit.E[:, h]) @ S["xid"]
            Lu = ca.MX.zeros(na, nu)
            if c:
                La += _dm(fit.E[:, c]) @ S["dd"]
            if g:
                La += (1 / V) * _dm(fit.E[:, g]) @ S["wgd"]
                Lu += (1 / V) * _dm(fit.E[:, g]) @ S["wgdu"]
            rows_x.append(La)
            rows_u.append(Lu)
        for i, a in enumerate(self.actuators):
            Aa, Ba = a.matrices()
            blk = np.zeros((3, nx))
            blk[:, o + 3 * i:o + 3 * i + 3] = Aa
            bu = np.zeros((3, nu))
            bu[:, i] = Ba[:, 0]
            rows_x.append(_dm(blk))
            rows_u.append(_dm(bu))
        if self.g:
            rows_x.append(Ag @ Sg)
            eu = np.zeros((1, nu))
            eu[0, nu - 1] = 1.0
            rows_u.append(Bg @ _dm(eu))
        A = ca.vertcat(*rows_x)
        Bm = ca.vertcat(*rows_u)
        C_rows, D_rows = [], []
        for s in self.sensors:
            phi = _dm(np.array(s.row)[None, :])
            if s.kind == "displacement":
                C_rows.append(phi @ S["xi"])
                D_rows.append(ca.MX.zeros(1, nu))
            elif s.kind == "velocity":
                C_rows.append(phi @ S["xid"])
                D_rows.append(ca.MX.zeros(1, nu))
            else:
                C_rows.append(phi @ Xx)
                D_rows.append(phi @ Xu)
        for ld in self.loads:
            mL = _dm(np.array(ld.mass_row)[None, :])
            if ld.method == "md":                                   # Eq. 39
                C_rows.append(mL @ ca.solve(M, K) @ S["xi"])
                D_rows.append(ca.MX.zeros(1, nu))
            else:                                                   # Eq. 40
                LFx, LFu, LF2 = self._aero_map(ld.aero, S, b, V)
                C_rows.append(q * (LFx + LF2 @ Xx) - mL @ Xx)
                D_rows.append(q * (LFu + LF2 @ Xu) - mL @ Xu)
        for i, a in enumerate(self.actuators):
            C_rows.append(S["d"][i, :])
            D_rows.append(ca.MX.zeros(1, nu))
        if self.g:
            C_rows.append(S["wg"])
            D_rows.append(ca.MX.zeros(1, nu))
        if not C_rows:
            C_rows, D_rows = [S["xi"]], [ca.MX.zeros(n, nu)]
        C = ca.vertcat(*C_rows)
        D = ca.vertcat(*D_rows)
        if self.gains:                                              # Eq. 25
            G = ca.MX.zeros(nu, C.shape[0])
            for out, inp, val in self.gains:
                gval = p[self.parameters.index(val)] if isinstance(val, str) else float(val)
                G[self.input_names.index(inp), self.output_names.index(out)] = gval
            Sinv = ca.solve(ca.MX.eye(nu) - G @ D, ca.MX.eye(nu))
            A, Bm, C, D = (A + Bm @ Sinv @ G @ C, Bm @ Sinv, C + D @ Sinv @ G @ C, D @ Sinv)
        self._sym = (V, rho, p)
        self._mats = (A, Bm, C, D)
        self.function = ca.Function("ase", [V, rho, p], [A, Bm, C, D],
                                    ["speed", "density", "params"], ["A", "B", "C", "D"])
        self.state_matrix = ca.Function("ase_A", [V, rho, p], [A], ["speed", "density", "params"], ["A"])

    # ------------------------------------------------------------------ evaluation
    def _params(self, params):
        pv = self.defaults.copy()
        for key, val in (params or {}).items():
            if key not in self.parameters:
                raise InputError("ASE parameter", key, f"one of {self.parameters}")
            pv[self.parameters.index(key)] = float(val)
        return pv

    @staticmethod
    def _check(speed, density):
        if not (np.isfinite(speed) and speed > 0 and np.isfinite(density) and density > 0):
            raise InputError("speed/density", (speed, density), "positive airspeed (m/s) and density")

    def matrices(self, speed, density, **params):
        """Numeric ``(A, B, C, D)`` at airspeed (m/s) and density (kg/m^3)."""
        self._check(speed, density)
        return tuple(np.array(m) for m in self.function(speed, density, self._params(params)))

    def statespace(self, speed, density, **params):
        """python-control ``StateSpace`` with named states, inputs and outputs."""
        import control
        A, B, C, D = self.matrices(speed, density, **params)
        if B.shape[1] == 0:
            B, D = np.zeros((A.shape[0], 1)), np.zeros((C.shape[0], 1))
            inputs = ["none"]
        else:
            inputs = self.input_names
        sys = control.ss(A, B, C, D, states=self.state_names, inputs=inputs,
                         outputs=self.output_names, name="ase")
        if self.g:
            sys.noise_psd = {"gust_noise": self.gust.NOISE_PSD}
        sys.output_units = self.output_units
        return sys

    @property
    def output_units(self):
        """``{output name: unit}`` (sensors and loads by their ``unit``, actuators rad, gust m/s)."""
        units = {s.name: s.unit for s in self.sensors}
        units.update({ld.name: ld.unit for ld in self.loads})
        units.update({f"{a.name}_delta": "rad" for a in self.actuators})
        if self.g:
            units["gust_velocity"] = "m/s"
        for name in self.output_names:
            units.setdefault(name, "")
        return units

    def sensitivity(self, speed, density, wrt="speed", **params):
        """Exact derivatives ``(dA, dB, dC, dD)`` with respect to ``"speed"``, ``"density"`` or a
        design parameter name, from CasADi's algorithmic differentiation."""
        V, rho, p = self._sym
        if wrt == "speed":
            var, col = V, 0
        elif wrt == "density":
            var, col = rho, 0
        elif wrt in self.parameters:
            var, col = p, self.parameters.index(wrt)
        else:
            raise InputError("sensitivity wrt", wrt, f"'speed', 'density' or one of {self.parameters}")
        outs = [ca.reshape(ca.jacobian(ca.vec(m), var)[:, col], m.shape[0], m.shape[1])
                for m in self._mats]
        f = ca.Function("ase_sens", [V, rho, p], outs)
        self._check(speed, density)
        return tuple(np.array(m) for m in f(speed, density, self._params(params)))

    @property
    def n_states(self):
        return len(self.state_names)


def statespace(structure, fit, speed, density, **kw):
    """The ASE ``StateSpace`` of a wing/modal model and a rational fit at one flight condition.

    ``kw`` are :class:`ASEModel` options (``actuators``, ``gust``, ``sensors``, ``loads``,
    ``gains``, ``design``, ``control_mass``) and design-parameter values (by name).
    """
    opts = {k: kw.pop(k) for k in ("actuators", "gust", "sensors", "loads", "gains", "design",
                                   "control_mass") if k in kw}
    return ASEModel(structure, fit, **opts).statespace(speed, density, **kw)
