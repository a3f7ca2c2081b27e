"""Nonlinear aeroelasticity of very flexible clamped wings (seed 001).

* :func:`static_aeroelastic`: the nonlinear static equilibrium at a speed, density, root angle and
  with or without weight.
* :func:`nonlinear_flutter`: at every speed of a sweep, recompute the equilibrium (continuation),
  linearise structure + Peters inflow about it (:meth:`FlexibleWing.linearize_equilibrium`) and
  follow the aeroelastic roots; the first root to cross into the right half plane with non-zero
  frequency is flutter (refined by Brent's method on the recomputed equilibrium), a real root of the
  static aeroelastic stiffness crossing zero is divergence.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq

from ..aeroelastic.result import FlutterResult
from ..aeroelastic.tracking import check_speeds, damping_g, follow_branches
from ..errors import InputError, SolveError
from .flexible_wing import FlexibleWing

__all__ = ["static_aeroelastic", "nonlinear_flutter", "divergence_speed", "as_wing"]

#: a branch is unstable once g exceeds this (an undamped in-plane mode sits at |g| ~ 1e-11)
_ONSET = 1e-7


def as_wing(problem):
    """A :class:`FlexibleWing` from a wing object, a problem name or a path."""
    if isinstance(problem, FlexibleWing):
        return problem
    from ..problems import load
    wing = load(problem)
    if not isinstance(wing, FlexibleWing):
        raise InputError("problem", problem, "a problem of kind 'flexible_wing'")
    return wing


def static_aeroelastic(problem, speed, root_angle=0.0, gravity=False, density=None, controls=None):
    """Nonlinear static aeroelastic equilibrium of a clamped flexible wing.

    Parameters
    ----------
    problem : FlexibleWing or str
    speed : float
        Airspeed (m/s).
    root_angle : float
        Root pitch angle, nose up (rad).
    gravity : bool
        Include the weight (9.80665 m/s^2 along +z_B).
    density : float or None
        Air density (kg/m^3); default from the problem.
    controls : dict or None
        Flap deflections (rad) by control name.

    Returns
    -------
    Equilibrium
        ``tip_displacement`` (m, body axes: x forward, y right, z down), ``tip_twist`` (rad, nose
        up), ``root_loads``.
    """
    wing = as_wing(problem)
    return wing.equilibrium(speed=speed, root_angle=root_angle, gravity=gravity, density=density,
                            controls=controls, steps=4)


def _static_stiffness_root(wing, eq):
    """Smallest real eigenvalue of ``M^-1 K_ae`` at an equilibrium (1/s^2; < 0 past divergence)."""
    from .linear import mass_matrix
    K = np.asarray(wing._static()["J"](eq.eps, eq.u, eq.p), float)
    lam = sla.eigvals(K, mass_matrix(wing.structure, eq.eps))
    lam = lam[np.isfinite(lam)]
    real = lam[np.abs(lam.imag) <= 1e-6 * np.maximum(np.abs(lam), 1.0)].real
    return float(real.min()) if real.size else float(np.min(lam.real))


class _Sweep:
    """Equilibria and roots along a speed sweep, with continuation of the strains."""

    def __init__(self, wing, root_angle, gravity, density, **tip_loads):
        self.wing, self.root_angle, self.gravity, self.density = wing, root_angle, gravity, density
        self.loads = tip_loads
        self._eqs = []          # (speed, Equilibrium)

    def equilibrium(self, v):
        guess = None
        if self._eqs:
            guess = min(self._eqs, key=lambda e: abs(e[0] - v))[1]
        try:
            eq = self.wing.equilibrium(speed=v, root_angle=self.root_angle, gravity=self.gravity,
                                       density=self.density, guess=guess, **self.loads)
        except SolveError:
            eq = self.wing.equilibrium(speed=v, root_angle=self.root_angle, gravity=self.gravity,
                                       density=self.density, steps=8, **self.loads)
        self._eqs.append((v, eq))
        return eq

    def roots(self, v):
        eq = self.equilibrium(v)
        s, vec = self.wing.eigenvalues(eq)
        return eq, s, vec


def nonlinear_flutter(problem, root_angle=0.0, gravity=False, speeds=None, n_modes=6, density=None,
                      refine=True, tip_force=0.0, tip_follower_force=0.0, tip_moment=0.0):
    """Flutter and divergence of a flexible wing about its nonlinear static equilibrium.

    Parameters
    ----------
    problem : FlexibleWing or str
        Wing object or ``kind = "flexible_wing"`` problem name / path.
    root_angle : float
        Root pitch angle, nose up (rad): sets the steady lift, hence the static deflection.
    gravity : bool
        Include the weight in the equilibrium (and its geometric stiffness).
    speeds : (start, stop, count) or array or None
        Airspeeds (m/s); default ``speeds`` of the problem file, else (5, 45, 41).
    n_modes : int
        Number of aeroelastic branches followed (from the lowest frequencies at the first speed).
    density : float or None
        Air density (kg/m^3); default the problem's.
    refine : bool
        Refine the flutter crossing by Brent's method on the recomputed equilibrium.
    tip_force : float
        Upward dead force at the tip (N): the other way to impose a static deflection.
    tip_follower_force : float
        Tip force along the deformed section's upward normal (N), a follower load.
    tip_moment : float
        Flatwise bending moment at the tip about the deformed chord axis (N m, positive bending the
        tip up): bends the wing into a circular arc (uniform curvature ``tip_moment / EI_flap``).

    Returns
    -------
    FlutterResult
        ``damping`` is ``g = 2 Re(s)/|s|`` (negative stable), ``frequency`` in rad/s.
        ``reference`` holds ``root_angle``, ``gravity``, ``tip_displacement`` (upward tip deflection
        at every speed, m), ``flutter_tip_displacement`` (m, at the flutter speed) and
        ``unstable_at_first_speed`` (flutter below the sweep: then ``flutter_speed`` is None).
    """
    from .tangent import single_thread
    wing = as_wing(problem)
    with single_thread():             # small dense eigenproblems: one BLAS thread is fastest
        return _nonlinear_flutter(wing, root_angle, gravity, speeds, n_modes, density, refine,
                                  tip_force, tip_follower_force, tip_moment)


def _nonlinear_flutter(wing, root_angle, gravity, speeds, n_modes, density, refine, tip_force,
                       tip_follower_force, tip_moment):
    if speeds is None:
        speeds = wing.speeds or (5.0, 45.0, 41)
    V = check_speeds(speeds)
    sweep = _Sweep(wing, float(root_angle), bool(gravity), density, tip_force=float(tip_force),
                   tip_follower_force=float(tip_follower_force), tip_moment=float(tip_moment))
    roots, tips, kept, stiff, gmax_list = [], [], [], [], []
    ref = None
    for v in V:
        try:
            eq, s, vec = sweep.roots(v)
        except SolveError:
            break                      # no static equilibrium beyond this speed (divergence)
        if ref is None:
            osc = [i for i in np.argsort(np.abs(s.imag)) if s[i].imag > 1e-6]
            sel = osc[:n_modes]
            sel = sorted(sel, key=lambda i: s[i].imag)
            ref = [(s[i], vec[:, i]) for i in sel]
            names = _names(wing, eq, [vec[:, i] for i in sel])
            cap = 2.0 * max(abs(s[i].imag) for i in sel)      # ignore stiff (extension) roots
        roots.append(follow_branches(ref, s, vec))
        gmax_list.append(_max_oscillatory_damping(s, cap))
        tips.append(eq.tip_vertical_displacement)
        stiff.append(_static_stiffness_root(wing, eq))
        kept.append(v)
    if len(kept) < 2:
        raise SolveError("nonlinear flutter sweep", "no static equilibrium",
                         [f"equilibrium failed at {V[0]:.4g} m/s (root angle {root_angle:g} rad)"])
    V = np.asarray(kept)
    roots = np.asarray(roots)
    g = damping_g(roots)
    freq = np.abs(roots.imag)

    vf = wf = mode = tip_f = None
    gmax = np.asarray(gmax_list)
    for i in range(len(V) - 1):
        if gmax[i] <= _ONSET < gmax[i + 1]:
            vf = V[i] + (V[i + 1] - V[i]) * (_ONSET - gmax[i]) / (gmax[i + 1] - gmax[i])
            if refine:
                try:
                    vf = brentq(lambda v: _max_oscillatory_damping(sweep.roots(v)[1], cap) - _ONSET,
                                V[i], V[i + 1], xtol=1e-4 * V[i + 1])
                except (ValueError, SolveError):
                    pass
            j = int(np.argmax(g[i + 1]))                   # the branch that crossed
            eq, s, vec = sweep.roots(vf)
            t = (vf - V[i]) / (V[i + 1] - V[i])
            s_guess = (1 - t) * roots[i, j] + t * roots[i + 1, j]
            k = int(np.argmin(np.abs(s - s_guess)))
            wf, tip_f = float(abs(s[k].imag)), eq.tip_vertical_displacement
            mode = names[j]
            break

    vd = None
    stiff = np.asarray(stiff)
    for i in range(len(V) - 1):
        if stiff[i] > 0 >= stiff[i + 1]:
            vd = V[i] + (V[i + 1] - V[i]) * stiff[i] / (stiff[i] - stiff[i + 1])
            try:
                vd = brentq(lambda v: _static_stiffness_root(wing, sweep.equilibrium(v)),
                            V[i], V[i + 1], xtol=1e-4 * V[i + 1])
            except (ValueError, SolveError):
                pass
            break
    aero = "peters" if any(a.inflow_states for a in wing.aero.values()) else "quasi-steady"
    return FlutterResult(V, g, freq, names, None if vf is None else float(vf), wf, mode,
                         None if vd is None else float(vd), "state-space", aero, "g",
                         {"root_angle": float(root_angle), "gravity": bool(gravity),
                          "tip_force": float(tip_force),
                          "tip_follower_force": float(tip_follower_force),
                          "tip_moment": float(tip_moment),
                          "unstable_at_first_speed": bool(gmax[0] > _ONSET),
                          "tip_displacement": list(map(float, tips)),
                          "flutter_tip_displacement": tip_f})


def _oscillatory(s, cap):
    return np.flatnonzero((s.imag > 1e-2) & (s.imag < cap))


def _max_oscillatory_damping(s, cap):
    """Largest damping g among the oscillatory roots below ``cap`` rad/s (flutter when > 0)."""
    k = _oscillatory(s, cap)
    return float(damping_g(s[k]).max()) if k.size else -np.inf




def _names(wing, eq, vectors):
    """Name aeroelastic branches after the in-vacuo mode of the deformed wing that dominates
    their strain part (largest mass-weighted projection)."""
    modes = wing.modes(eq, n=12)
    n = wing.n_strains
    names = []
    for v in vectors:
        c = np.abs(modes.shapes.T @ modes.mass @ v[:n])
        nm = modes.names[int(np.argmax(c))]
        while nm in names:
            nm += "'"
        names.append(nm)
    return names


def divergence_speed(problem, root_angle=0.0, gravity=False, speeds=(5.0, 60.0, 23), density=None):
    """Static divergence speed (m/s): the static aeroelastic stiffness about the equilibrium
    becomes singular (a real root crosses zero). None if not in ``speeds``."""
    from .tangent import single_thread
    wing = as_wing(problem)
    with single_thread():
        return _divergence_speed(wing, root_angle, gravity, speeds, density)


def _divergence_speed(wing, root_angle, gravity, speeds, density):
    sweep = _Sweep(wing, float(root_angle), bool(gravity), density)
    V = check_speeds(speeds)
    prev = None
    for v in V:
        try:
            f = _static_stiffness_root(wing, sweep.equilibrium(v))
        except SolveError:
            return float(v) if prev is None else float(prev[0])
        if prev is not None and prev[1] > 0 >= f:
            return float(brentq(lambda x: _static_stiffness_root(wing, sweep.equilibrium(x)),
                                prev[0], v, xtol=1e-4 * v))
        prev = (v, f)
    return None
