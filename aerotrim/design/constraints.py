"""Design responses of the fixed-basis ASE model with exact sensitivities.

All responses are functions of the design vector ``z = [t_1..t_n (gauges), gains]`` built on the
CasADi state matrices of :class:`aerotrim.ase.ASEModel` (``A(V, rho, p)``, ``p = [t - 1, gains]``):

* **flutter damping** (KS-aggregated): for every speed ``V_j`` of the flutter sweep and every root
  ``lambda`` of ``A(V_j)`` with ``Im >= 0`` and ``|lambda| <= omega_max`` (the aeroelastic roots),
  ``s = Re(lambda) / sqrt(Im(lambda)^2 + omega_floor^2)`` (``~ -zeta`` for the oscillatory roots,
  ``omega_floor`` = 10 rad/s; real roots, e.g. divergence, enter smoothly; ``s = 0`` exactly on the
  imaginary axis);
  ``KS = s_max + ln(sum exp(rho_KS (s - s_max))) / rho_KS``; constraint ``KS <= -zeta_req``.
  Derivative of an eigenvalue from the left/right eigenvectors:
  ``d lambda = u^H dA v / (u^H v)``, so ``d KS / dz = d/dz <W, A(z)>`` with the numeric weight
  ``W = sum_k w_k Re(ds_k/d lambda_k conj(u_k) v_k^T / (u_k^H v_k))``, one reverse sweep of CasADi
  per speed.
* **flutter speed** ``V_F`` (m/s): lowest speed with ``Re lambda = 0`` of an oscillatory root
  (bracketed on the sweep, Brent); implicit function theorem:
  ``dV_F/dz = -Re(d lambda/dz) / Re(d lambda/dV)``.
* **divergence**: the largest real ``mu`` of ``A0_hh v = mu K(z) v`` (1/Pa; divergence dynamic
  pressure ``1/mu``, speed ``sqrt(2/(rho mu))``), ``d mu = -mu u^T dK v / (u^T K v)``.
* **gust RMS** of the root bending moment (N m; summation of forces, Eq. 40) under Dryden
  turbulence at speed ``V_g``:
  ``A P + P A^T + pi B_g B_g^T = 0`` (unit noise, one-sided PSD per rad/s), ``sigma^2 = c P c^T``;
  adjoint ``A^T L + L A + c^T c = 0``, ``d sigma^2 = <2 L P, dA> + <2 pi L B_g, dB_g> + <2 c P, dc>``.
* **control effectiveness** of the flap in root bending (static aeroelastic, exact CasADi).
* **structural mass** (kg), linear.
* **gain and phase margins** of the loop broken at the flap command (see :func:`margins`).

Gradients are exact to round-off (tested against central differences).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.linalg import eig, matrix_balance, solve_continuous_lyapunov
from scipy.optimize import brentq

from ..errors import InputError

__all__ = ["ASEDesign", "ks"]


def ks(values, rho):
    """Kreisselmeier-Steinhauser envelope and its weights: ``(KS, w)`` with ``sum w = 1``."""
    v = np.asarray(values, float)
    m = v.max()
    e = np.exp(rho * (v - m))
    return float(m + np.log(e.sum()) / rho), e / e.sum()


class ASEDesign:
    """Fixed-basis ASE model of a :class:`~aerotrim.design.model.DesignModel` as functions of ``z``.

    Parameters
    ----------
    dm : DesignModel
    gains : list of (sensor name, gain name)
        Feedback ``flap_cmd = v + g * y_sensor`` (rad per sensor unit); each ``g`` a design variable.
    sensors : list of Sensor
        Sensors of the control law (feedback signals).
    actuator : Actuator, optional
        Flap actuator (default: 3rd order, 60 rad/s, zeta 0.7); used when ``gains`` are given.
    gust : GustFilter, optional
        Default: Dryden, L = 762 m, sigma = 1 m/s, with a 200 rad/s roll-off (so the gust rate and
        the force-summation load carry no white-noise feedthrough and the RMS is finite).
    load_method : {"sof", "md"}
        Root bending moment by summation of forces (Eq. 40: aerodynamic moment about the root from a
        loads fit sharing the lags, minus the inertia moment ``r^T M_fe(t) Phi xi''``, exact in the
        gauges; default) or by the FE reaction of the root element ``K_rf(t) Phi xi`` (mode
        displacement; poor in a fixed basis when the root gauge changes).
    density : float
        kg/m^3 (default the wing's).
    """

    def __init__(self, dm, gains=(), sensors=(), actuator=None, gust=None, density=None,
                 load_method="sof"):
        from ..ase import ASEModel, Actuator
        from ..ase.gust import GustFilter
        self.dm = dm
        self.density = float(density or dm.density)
        self.gain_names = [g for _, g in gains]
        self.sensor_outputs = [s for s, _ in gains]
        self.names = [f"t{i + 1}" for i in range(dm.n_zones)] + self.gain_names
        self.n = len(self.names)
        acts = ()
        if gains or sensors:
            if dm.wing.flap is None:
                raise InputError("gains", list(gains), "a wing with a flap (control surface)")
            acts = (actuator or Actuator.from_poles("flap", 60.0, 0.7),)
        self.gust = gust or GustFilter("dryden", 762.0, 1.0, rolloff=200.0)
        self.load_method = load_method
        loads = []
        if load_method == "sof":
            from ..ase import SectionLoad
            m_fix, m_z = dm.load_mass_rows()
            m_ref = m_fix + sum(ti * mi for ti, mi in zip(dm.t_ref, m_z))
            loads = [SectionLoad("root_bending", m_ref, "sof", aero=dm.load_fit, unit="N m")]
        elif load_method != "md":
            raise InputError("load_method", load_method, "'sof' (summation of forces) or 'md'")
        self.ase = ASEModel(dm.modal, dm.fit, actuators=acts, gust=self.gust, sensors=list(sensors),
                            loads=loads, gains=[(s, "flap_cmd", g) for s, g in gains],
                            design=dm.design_dict())
        ase = self.ase
        nz = dm.n_zones
        nb = dm.n_basis
        z = ca.MX.sym("z", self.n)
        V = ca.MX.sym("V")
        p = ca.vertcat(z[:nz] - ca.DM(dm.t_ref), z[nz:])
        A, B, C, D = ase.function(V, self.density, p)
        nx = A.shape[0]
        self.nx = nx
        self._aero_states = np.array([i for i, nm in enumerate(ase.state_names)
                                      if not nm.startswith("gust")])
        W = ca.MX.sym("W", nx, nx)
        inner = ca.dot(W, A)
        self._A = ca.Function("A", [z, V], [A])
        self._ABCD = ca.Function("ABCD", [z, V], [A, B, C, D])
        self._gA = ca.Function("gA", [z, V, W], [ca.gradient(inner, z), ca.gradient(inner, V)])
        # gust: input column and the root bending output row
        ig = ase.input_names.index("gust_noise")
        Bg = B[:, ig]
        if load_method == "sof":
            # Eq. 40 with the inertia row exact in the gauges: ASE row (inertia at t_ref) minus
            # sum (t_i - t_ref_i) m_i xi'' (xi'' = rows nb..2nb of the closed-loop A and B)
            iL = ase.output_names.index("root_bending")
            dmL = sum((z[i] - dm.t_ref[i]) * ca.DM(m_z[i][None, :]) for i in range(nz))
            c = C[iL, :] - dmL @ A[nb:2 * nb, :]
            dg = D[iL, ig] - dmL @ B[nb:2 * nb, ig]
        else:
            row = dm.root_bending_row(z[:nz])
            c = ca.horzcat(row, ca.MX.zeros(1, nx - nb))
            dg = ca.MX.zeros(1, 1)
        self._dg = ca.Function("dg", [z, V], [dg])
        WB = ca.MX.sym("WB", nx, 1)
        Wc = ca.MX.sym("Wc", 1, nx)
        inner_g = ca.dot(W, A) + ca.dot(WB, Bg) + ca.dot(Wc, c)
        self._gust = ca.Function("gust", [z, V], [A, Bg, c])
        self._ggust = ca.Function("ggust", [z, V, W, WB, Wc], [ca.gradient(inner_g, z)])
        # divergence: K(z) and the fit's static aerodynamic stiffness
        Kz = dm.generalised(z[:nz])[1]
        WK = ca.MX.sym("WK", dm.n_basis, dm.n_basis)
        self._K = ca.Function("K", [z], [Kz])
        self._gK = ca.Function("gK", [z, WK], [ca.gradient(ca.dot(WK, Kz), z)])
        h = dm.fit.partitions.get("structural", list(range(dm.n_basis)))
        self.A0 = np.asarray(dm.fit.A0)[:, h]
        # static control effectiveness of the flap in root bending (exact CasADi in z and V)
        cc = dm.fit.partitions.get("control", [])
        self._eff = None
        if cc:
            Lf = dm.load_fit
            A0hc = ca.DM(np.asarray(dm.fit.A0)[:, cc[:1]])
            q = 0.5 * self.density * V ** 2
            xi = ca.solve(Kz - q * ca.DM(self.A0), q * A0hc)
            Lc = float(np.asarray(Lf.A0)[0, cc[0]])
            eta = 1 + (ca.DM(np.asarray(Lf.A0)[:, h]) @ xi) / Lc
            self._eff = ca.Function("eff", [z, V], [eta, ca.gradient(eta, z)])
        self.mass_grad = np.concatenate([dm.zm.mass_per_gauge, np.zeros(len(self.gain_names))])
        self._cache = {}
        self.z0 = np.concatenate([dm.t_ref, np.zeros(len(self.gain_names))])

    # ------------------------------------------------------------------ helpers
    def _check(self, z):
        z = np.asarray(z, float).ravel()
        if z.size != self.n:
            raise InputError("design vector", z.size, f"{self.n} values {self.names}")
        return z

    def A(self, z, V):
        """State matrix (numeric) at design ``z`` and speed ``V`` (m/s)."""
        return np.array(self._A(self._check(z), V))

    def _eig(self, z, V):
        key = (self._check(z).tobytes(), float(V))
        if key not in self._cache:
            if len(self._cache) > 512:
                self._cache.clear()
            # the gust-filter states are not driven by the others (block triangular A): their poles
            # (a defective double pole for Dryden) are left out, the rest are exactly the
            # eigenvalues of the remaining block
            k = self._aero_states
            lam, vl, vr = eig(self.A(z, V)[np.ix_(k, k)], left=True, right=True)
            self._cache[key] = (lam, vl, vr)
        return self._cache[key]

    def _pmat(self, vl, vr, k):
        """``d lambda_k / dA`` (complex, full state size): ``conj(u) v^T / (u^H v)`` on the
        aeroelastic block, zero on the gust-filter states."""
        u, v = vl[:, k], vr[:, k]
        P = np.zeros((self.nx, self.nx), complex)
        idx = self._aero_states
        P[np.ix_(idx, idx)] = np.outer(np.conj(u), v) / (np.conj(u) @ v)
        return P

    def _grad_lambda(self, z, V, k):
        """``(d lambda/dz, d lambda/dV)`` of root ``k`` of ``A(z, V)`` (complex)."""
        lam, vl, vr = self._eig(z, V)
        P = self._pmat(vl, vr, k)
        gr, vr_ = self._gA(z, V, P.real)
        gi, vi_ = self._gA(z, V, P.imag)
        return (np.array(gr).ravel() + 1j * np.array(gi).ravel(),
                float(vr_) + 1j * float(vi_))

    def roots(self, z, V, omega_max=np.inf):
        """Indices of the aeroelastic roots at ``V``: ``Im >= 0`` and ``|lambda| <= omega_max``."""
        lam = self._eig(z, V)[0]
        return [k for k in range(lam.size) if lam[k].imag >= 0 and abs(lam[k]) <= omega_max]

    # ------------------------------------------------------------------ flutter
    def flutter_ks(self, z, speeds, rho_ks=200.0, omega_max=np.inf, gradient=True,
                   speed_gradient=False, omega_floor=10.0):
        """KS envelope of ``s = Re(lambda)/|lambda|`` (= -zeta) over ``speeds`` (m/s) and the
        aeroelastic roots; returns ``(KS, dKS/dz)`` (and ``dKS/dV_j`` per speed with
        ``speed_gradient=True``). The measure is ``s = Re(lambda) / sqrt(Im(lambda)^2 +
        omega_floor^2)`` (``~ -zeta`` for an oscillatory root well above ``omega_floor`` rad/s,
        ``Re(lambda) / omega_floor`` for a real one), smooth everywhere and zero exactly where a
        root crosses the imaginary axis (flutter or divergence)."""
        z = self._check(z)
        vals, where = [], []
        for V in speeds:
            lam = self._eig(z, V)[0]
            for k in self.roots(z, V, omega_max):
                vals.append(lam[k].real / np.hypot(lam[k].imag, omega_floor))
                where.append((V, k))
        val, w = ks(vals, rho_ks)
        if not gradient:
            return val, None
        g = np.zeros(self.n)
        gV = np.zeros(len(speeds))
        for j, V in enumerate(speeds):
            lam, vl, vr = self._eig(z, V)
            Wm = np.zeros((self.nx, self.nx))
            for wk, (Vk, k) in zip(w, where):
                if Vk != V or wk < 1e-14:
                    continue
                a, b = lam[k].real, lam[k].imag
                P = self._pmat(vl, vr, k)
                D = np.hypot(b, omega_floor)
                Wm += wk * (P.real / D - (a * b / D ** 3) * P.imag)
            if np.any(Wm):
                gz, gv = self._gA(z, V, Wm)
                g += np.array(gz).ravel()
                gV[j] = float(gv)
        return (val, g, gV) if speed_gradient else (val, g)

    def _max_re(self, z, V, omega_max):
        lam = self._eig(z, V)[0]
        ks_ = [k for k in self.roots(z, V, omega_max) if abs(lam[k].imag) > 1e-6 * abs(lam[k])]
        k = max(ks_, key=lambda i: lam[i].real)
        return lam[k].real, k

    def flutter_speed(self, z, speeds, omega_max=np.inf, gradient=True):
        """Lowest speed (m/s) in the sweep ``speeds`` where an oscillatory aeroelastic root crosses
        ``Re = 0``, and ``dV_F/dz``; ``(None, None)`` if none."""
        z = self._check(z)
        V = np.asarray(speeds, float)
        re = [self._max_re(z, v, omega_max)[0] for v in V]
        i = next((j for j in range(len(V) - 1) if re[j] <= 0 < re[j + 1]), None)
        if i is None:
            return None, None
        vf = brentq(lambda v: self._max_re(z, v, omega_max)[0], V[i], V[i + 1], xtol=1e-12 * V[i + 1],
                    rtol=1e-14)
        if not gradient:
            return vf, None
        k = self._max_re(z, vf, omega_max)[1]
        dz, dV = self._grad_lambda(z, vf, k)
        return vf, -dz.real / dV.real

    # ------------------------------------------------------------------ divergence
    def divergence(self, z, gradient=True):
        """Largest real ``mu`` (1/Pa) of ``A0 v = mu K(z) v`` and ``dmu/dz``; divergence dynamic
        pressure ``1/mu`` when ``mu > 0``."""
        z = self._check(z)
        K = np.array(self._K(z))
        mu, vl, vr = eig(self.A0, K, left=True, right=True)
        ok = [i for i in range(mu.size) if np.isfinite(mu[i]) and abs(mu[i].imag) <= 1e-9 * max(abs(mu[i]), 1e-30)]
        i = max(ok, key=lambda j: mu[j].real)
        m = float(mu[i].real)
        if not gradient:
            return m, None
        u, v = vl[:, i].real, vr[:, i].real
        Wk = -m * np.outer(u, v) / (u @ K @ v)
        return m, np.array(self._gK(z, Wk)).ravel()

    def divergence_speed(self, z, gradient=True):
        """Divergence speed ``sqrt(2/(rho mu))`` (m/s) and its gradient; ``(inf, 0)`` if ``mu <= 0``."""
        m, g = self.divergence(z, gradient)
        if m <= 0:
            return np.inf, (np.zeros(self.n) if gradient else None)
        vd = np.sqrt(2.0 / (self.density * m))
        return float(vd), (None if g is None else -0.5 * vd / m * g)

    # ------------------------------------------------------------------ gust
    def gust_rms(self, z, speed, gradient=True):
        """RMS root bending moment (N m) under the gust filter's turbulence at ``speed`` (m/s) and
        its gradient (adjoint Lyapunov equation)."""
        z = self._check(z)
        A, Bg, c = (np.array(x) for x in self._gust(z, speed))
        if np.max(np.linalg.eigvals(A).real) >= 0:
            raise InputError("gust speed", speed, "a speed where the closed loop is stable (below flutter)")
        if abs(float(self._dg(z, speed))) > 0:
            raise InputError("gust filter", self.gust, "a roll-off (white noise reaches the load)")
        # diagonal balancing of A (the gust-filter and modal states differ by ~1e7 in scale):
        # Bartels-Stewart is then accurate to ~1e-12 instead of ~1e-8 relative
        _, (sc, _) = matrix_balance(A, permute=False, separate=True)
        Ab = A * (1.0 / sc)[:, None] * sc[None, :]
        Bb, cb = Bg / sc[:, None], c * sc[None, :]
        Pb = solve_continuous_lyapunov(Ab, -np.pi * Bb @ Bb.T)
        s2 = float((cb @ Pb @ cb.T)[0, 0])
        sig = np.sqrt(s2)
        if not gradient:
            return sig, None
        Lb = solve_continuous_lyapunov(Ab.T, -cb.T @ cb)
        P = Pb * sc[:, None] * sc[None, :]
        L = Lb / sc[:, None] / sc[None, :]
        g = np.array(self._ggust(z, speed, 2 * L @ P, 2 * np.pi * L @ Bg, 2 * c @ P)).ravel()
        return sig, g / (2 * sig)

    # ------------------------------------------------------------------ control effectiveness
    def control_effectiveness(self, z, speed, gradient=True):
        """Static flap effectiveness in root bending at ``speed`` (m/s): the root bending moment
        of a flap deflection on the flexible wing over that on the rigid wing,
        ``1 + Q_Lh(0) xi / Q_Lc(0)`` with ``(K(z) - q A0_hh) xi = q A0_hc`` (dimensionless; 1 rigid,
        0 at reversal), and its exact gradient (CasADi)."""
        if self._eff is None:
            raise InputError("control effectiveness", None, "a wing with a flap")
        eta, g = self._eff(self._check(z), speed)
        return float(eta), (np.array(g).ravel() if gradient else None)

    # ------------------------------------------------------------------ mass
    def mass(self, z):
        """Structural mass (kg) and its (constant) gradient."""
        z = self._check(z)
        return float(self.mass_grad @ z), self.mass_grad.copy()
