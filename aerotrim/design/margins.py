"""Gain and phase margins of the flap loop with exact sensitivities.

The control law ``flap_cmd = v + sum_k g_k y_k`` (velocity sensors ``y_k``, gains ``g_k`` design
variables) is broken at the flap command. With ``H_k(s)`` the open-loop transfer from ``flap_cmd``
(rad) to sensor ``k`` (gains zero, gauges as designed) at the margin speed, the loop transfer in the
negative-feedback convention is ``L(s) = -sum_k g_k H_k(s)``: the closed loop is ``1 + L = 0``.

* gain margin (dB): at every phase crossover ``Im L(i w) = 0, Re L < 0``,
  ``|20 log10(-1 / Re L)|`` (a factor up or down reaching -1); the smallest one;
* phase margin (deg): at every gain crossover ``|L(i w)| = 1``, ``180 - |arg L|``; the smallest one.

Crossings are located on a logarithmic frequency grid and refined by Brent's method; derivatives
follow from the implicit function theorem on the crossing condition, e.g.
``dRe L / dz |_{Im L = 0} = dRe L/dz - dRe L/dw (dIm L/dz) / (dIm L/dw)``, with the partial
derivatives of ``L(i w) = -g C (i w I - A)^-1 b`` from CasADi (real 2n x 2n form of the complex
solve). No crossover: margin reported as 100 dB / 180 deg with zero gradient.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from ..errors import InputError

__all__ = ["LoopMargins"]

NO_MARGIN_DB, NO_MARGIN_DEG = 100.0, 180.0


class LoopMargins:
    """Margins of the flap loop of an :class:`~aerotrim.design.constraints.ASEDesign`.

    Parameters
    ----------
    design : ASEDesign
        With gains (sensor -> ``flap_cmd``).
    speed : float
        Airspeed (m/s) of the margin evaluation.
    omega : array, optional
        Frequency grid (rad/s) for locating crossings (default 400 points, 0.5 to 3000 rad/s).
    """

    def __init__(self, design, speed, omega=None):
        if not design.gain_names:
            raise InputError("gains", [], "at least one control gain for loop margins")
        self.d, self.speed = design, float(speed)
        self.omega = np.geomspace(0.5, 3000.0, 400) if omega is None else np.asarray(omega, float)
        ase = design.ase
        nz = design.dm.n_zones
        ng = len(design.gain_names)
        z = ca.MX.sym("z", design.n)
        w = ca.MX.sym("w")
        p = ca.vertcat(z[:nz] - ca.DM(design.dm.t_ref), ca.MX.zeros(ng))   # open loop
        A, B, C, D = ase.function(self.speed, design.density, p)
        iu = ase.input_names.index("flap_cmd")
        rows = [ase.output_names.index(f"{s}") for s in design.sensor_outputs]
        nx = A.shape[0]
        b = B[:, iu]
        Cs = ca.vertcat(*[C[r, :] for r in rows])
        Ds = ca.vertcat(*[D[r, iu] for r in rows])
        Mbig = ca.blockcat([[-A, -w * ca.MX.eye(nx)], [w * ca.MX.eye(nx), -A]])
        x = ca.solve(Mbig, ca.vertcat(b, ca.MX.zeros(nx, 1)))
        Hr = Cs @ x[:nx] + Ds
        Hi = Cs @ x[nx:]
        g = z[nz:]
        Lr, Li = -ca.dot(g, Hr), -ca.dot(g, Hi)
        out = ca.vertcat(Lr, Li)
        self._L = ca.Function("L", [z, w], [Lr, Li])
        self._J = ca.Function("LJ", [z, w], [ca.jacobian(out, z), ca.jacobian(out, w)])
        self._ol = ca.Function("ol", [z], [A, b, Cs, Ds])

    def _modal(self, z):
        key = np.asarray(z, float).tobytes()
        if getattr(self, "_mkey", None) != key:
            A, b, Cs, Ds = (np.array(m) for m in self._ol(z))
            g = np.asarray(z)[self.d.dm.n_zones:]
            lam, X = np.linalg.eig(A)
            left = -(g @ Cs) @ X                     # loop in modal form: O(n) per frequency
            right = np.linalg.solve(X, b[:, 0])
            self._mkey, self._mod = key, (lam, left * right, -(g @ Ds[:, 0]))
        return self._mod

    def _Lnum(self, z, omega):
        lam, res, d0 = self._modal(z)
        w = np.atleast_1d(np.asarray(omega, float))
        return (res[None, :] / (1j * w[:, None] - lam[None, :])).sum(axis=1) + d0

    def _L1(self, z, w):
        return complex(self._Lnum(z, w)[0])

    def transfer(self, z, omega=None):
        """Loop transfer ``L(i omega)`` (complex array) at design ``z``."""
        return self._Lnum(np.asarray(z, float), self.omega if omega is None else omega)

    def _crossings(self, f, grid, vals):
        out = []
        for i in range(len(grid) - 1):
            if np.sign(vals[i]) != np.sign(vals[i + 1]) and np.isfinite(vals[i]) and np.isfinite(vals[i + 1]):
                out.append(brentq(f, grid[i], grid[i + 1], xtol=1e-13 * grid[i + 1], rtol=1e-14))
        return out

    def gain_margin(self, z):
        """Smallest gain margin (dB) over the phase crossovers and its gradient."""
        z = np.asarray(z, float)
        L = self._Lnum(z, self.omega)
        ws = self._crossings(lambda w: self._L1(z, w).imag, self.omega, L.imag)
        best = None
        for w in ws:
            re = self._L1(z, w).real
            if re >= 0:
                continue
            gm = -20 * np.log10(-re)                   # 20 log10(-1/Re L)
            if best is None or abs(gm) < abs(best[0]):
                best = (gm, w, re)
        if best is None:
            return NO_MARGIN_DB, np.zeros(z.size)
        gm, w, re = best
        Jz, Jw = (np.array(m) for m in self._J(z, w))
        dre = Jz[0] - Jw[0, 0] * Jz[1] / Jw[1, 0]
        dgm = -20 / np.log(10) / re * dre
        return float(abs(gm)), np.sign(gm) * dgm

    def phase_margin(self, z):
        """Smallest phase margin (deg) over the gain crossovers and its gradient."""
        z = np.asarray(z, float)
        L = self._Lnum(z, self.omega)
        ws = self._crossings(lambda w: abs(self._L1(z, w)) ** 2 - 1.0, self.omega, np.abs(L) ** 2 - 1)
        best = None
        for w in ws:
            Lw = self._L1(z, w)
            pm = 180.0 - abs(np.degrees(np.angle(Lw)))
            if best is None or pm < best[0]:
                best = (pm, w, Lw)
        if best is None:
            return NO_MARGIN_DEG, np.zeros(z.size)
        pm, w, Lw = best
        Jz, Jw = (np.array(m) for m in self._J(z, w))
        a, b = Lw.real, Lw.imag
        # |L|^2 = 1 fixes w(z); phi = atan2(b, a)
        dm2_z = 2 * (a * Jz[0] + b * Jz[1])
        dm2_w = 2 * (a * Jw[0, 0] + b * Jw[1, 0])
        dw = -dm2_z / dm2_w
        da = Jz[0] + Jw[0, 0] * dw
        db = Jz[1] + Jw[1, 0] * dw
        dphi = (a * db - b * da) / (a * a + b * b)
        return float(pm), -np.sign(np.angle(Lw)) * np.degrees(dphi)
