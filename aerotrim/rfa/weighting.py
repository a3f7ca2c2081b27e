"""Least-squares weights ``W_ijl`` of Eq. 31: none, normalised, user-given and physical (seed 004).

Physical weighting (Karpel, Eqs. 33, 35, 37) weighs each tabulated term by the estimated effect of a
unit approximation error on an aeroelastic property at a design dynamic pressure ``q_d`` where the
open-loop system is stable:

* structural terms: ``W_hh,l = q_d |C_s(ik_l)^-1|^T`` (effect on ``ln det C_s``),
* control terms: ``W_hc,l = q_d |T phi_sh C_s(ik_l)^-1|^T`` (Nyquist return signal, ``T = I``),
* gust terms: ``W_hg,l = (k_l^2 q_d V / b^2) |phi_zh C_s(ik_l)^-1|^T sqrt(Phi_w(k_l))``: the effect
  on the ACCELERATION response ``-omega^2 phi_zh xi`` at a point (``omega^2 = k^2 V^2 / b^2``, hence
  the ``k^2`` factor) to Dryden turbulence. It leaves the low-k gust data almost unweighted, so it
  suits acceleration outputs only; for displacement or load outputs (whose gust response is mostly
  quasi-static) use ``gust_output="displacement"``: ``W_hg,l = (q_d / V) |phi C_s^-1|^T
  sqrt(Phi_w)`` with ``phi`` a displacement row or a mode-displacement load row ``M_Lh M^-1 K``,

with ``C_s(s) = M s^2 + B s + K - q_d Q(ik)`` at ``s = i k V / b`` (aerotrim's sign of Q: forces on
the right-hand side). Extreme weight variations are moderated (seed 004) by extra modal damping in
``C_s`` and by raising weights below ``floor`` times the largest weight of the same partition.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["weights"]


def _normalised(Q):
    peak = np.abs(Q).max(axis=0)
    return np.broadcast_to(1.0 / np.maximum(peak, 1e-3 * peak.max()), Q.shape).copy()


def _structure_matrices(structure):
    modal = getattr(structure, "modal", structure)
    try:
        M, B, K = (np.asarray(modal.mass, float), np.asarray(modal.damping, float),
                   np.asarray(modal.stiffness, float))
    except AttributeError:
        raise InputError("structure", type(structure).__name__,
                         "a ModalModel (or an object with .modal) for physical weighting") from None
    return M, B, K


def physical(gaf, structure, speed, density, damping=0.02, floor=1e-2, control_sensors=None,
             gust_sensor=None, gust_scale=762.0, gust_output="acceleration"):
    """Physical weights (see module docstring).

    Parameters
    ----------
    gaf : GAF
    structure : ModalModel or object with ``.modal``
        Generalised mass, damping and stiffness of the structural columns' modes.
    speed, density : float
        Design airspeed (m/s) and air density (kg/m^3) of ``q_d`` (open loop must be stable there).
    damping : float
        Extra modal damping ratio added in ``C_s`` for weighting only (moderates resonance peaks).
    floor : float
        Weights are raised to at least ``floor`` times the largest weight of their partition.
    control_sensors : array (n_control, n_modes) or None
        ``phi_sh`` rows (sensor modal values feeding each actuator); default: normalised weights
        for control columns.
    gust_sensor : array (n_modes,) or None
        ``phi_zh``, modal displacements at the response point for gust weights (default: normalised).
        With ``gust_output="displacement"`` also a load row (``M_Lh M^-1 K`` for a mode-displacement
        section load).
    gust_scale : float
        Dryden scale length L (m) of ``Phi_w`` in Eq. 37.
    gust_output : {"acceleration", "displacement"}
        What the gust weights target: ``"acceleration"`` is Karpel's Eq. 37 (the ``k^2`` factor,
        accelerations at ``gust_sensor``); ``"displacement"`` drops ``omega^2`` (displacements or
        loads), weighting the quasi-static gust force that dominates those responses. The
        acceleration form used for displacement or load outputs gets the static gust force
        badly wrong unless the column is constrained (``Q~(0) = Q(0)``, the default); an
        :class:`~aerotrim.ase.ASEModel` built from such a fit with displacement sensors or loads
        warns.
    """
    if gust_output not in ("acceleration", "displacement"):
        raise InputError("gust_output", gust_output, "'acceleration' (Eq. 37) or 'displacement'")
    M, B, K = _structure_matrices(structure)
    h = gaf.columns("structural")
    n = len(h)
    if M.shape != (n, n) or gaf.Q.shape[1] != n:
        raise InputError("structure modes", M.shape[0], f"{n} (structural columns/rows of the GAF)")
    if not (speed > 0 and density > 0):
        raise InputError("physical weighting speed/density", (speed, density), "positive numbers")
    qd = 0.5 * density * speed ** 2
    b = gaf.semichord
    # modal damping added in the modal basis of (M, K)
    lam, V = np.linalg.eig(np.linalg.solve(M, K))
    V = V.real
    Mm = V.T @ M @ V
    Badd = np.linalg.inv(V.T) @ np.diag(2 * damping * np.sqrt(np.clip(lam.real, 0, None))
                                         * np.diag(Mm)) @ np.linalg.inv(V)
    W = _normalised(gaf.Q)
    Ws = np.zeros((gaf.k.size, n, n))
    Cinv = []
    for l, k in enumerate(gaf.k):
        s = 1j * k * speed / b
        Cs = M * s ** 2 + (B + Badd) * s + K - qd * gaf.Q[l][:, h]
        Ci = np.linalg.inv(Cs)
        Cinv.append(Ci)
        Ws[l] = qd * np.abs(Ci).T
    Ws = np.maximum(Ws, floor * Ws.max())
    W[:, :, h] = Ws
    top = Ws.max()
    c = gaf.columns("control")
    if c:
        if control_sensors is None:
            W[:, :, c] *= top / W[:, :, c].max()
        else:
            S = np.atleast_2d(np.asarray(control_sensors, float))
            if S.shape != (len(c), n):
                raise InputError("control_sensors shape", S.shape, (len(c), n))
            Wc = np.array([qd * np.abs(S @ Ci).T for Ci in Cinv])
            W[:, :, c] = np.maximum(Wc, floor * Wc.max())
    g = gaf.columns("gust")
    if g:
        if gust_sensor is None:
            W[:, :, g] *= top / W[:, :, g].max()
        else:
            phi = np.asarray(gust_sensor, float).ravel()
            if phi.size != n:
                raise InputError("gust_sensor", phi.size, f"{n} modal values")
            L = float(gust_scale)
            x = gaf.k * speed / b * L / speed
            psd = L / (np.pi * speed) * (1 + 3 * x ** 2) / (1 + x ** 2) ** 2
            if gust_output == "acceleration":                # Eq. 37: omega^2 q / V = k^2 q V / b^2
                fac = gaf.k ** 2 * qd * speed / b ** 2
            else:
                fac = np.full(gaf.k.size, qd / speed)
            Wg = np.array([f * np.abs(phi @ Ci) * np.sqrt(p) for f, Ci, p in zip(fac, Cinv, psd)])
            Wg = np.maximum(Wg, floor * Wg.max())
            W[:, :, g] = Wg[:, :, None]
    return W


def weights(gaf, weighting="none", **kw):
    """Weights ``W_ijl`` (array like ``gaf.Q``) for a fit.

    Parameters
    ----------
    weighting : {"none", "normalised", "physical"} or array
        ``"normalised"`` divides each term by its peak magnitude over k; ``"physical"`` needs
        ``structure=``, ``speed=`` and ``density=`` (see :func:`physical`); an array is used as given.
    """
    if weighting is None or (isinstance(weighting, str) and weighting == "none"):
        return np.ones(gaf.Q.shape)
    if isinstance(weighting, str):
        if weighting in ("normalised", "normalized"):
            return _normalised(gaf.Q)
        if weighting == "physical":
            missing = [key for key in ("structure", "speed", "density") if kw.get(key) is None]
            if missing:
                raise InputError("weighting='physical'", missing,
                                 "structure=, speed= and density= (the design dynamic pressure)")
            return physical(gaf, **kw)
        raise InputError("weighting", weighting, "'none', 'normalised', 'physical' or an array")
    W = np.asarray(weighting, float)
    if W.shape != gaf.Q.shape:
        raise InputError("weights shape", W.shape, gaf.Q.shape)
    return W
