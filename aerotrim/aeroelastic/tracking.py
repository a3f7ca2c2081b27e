"""Mode tracking and instability detection shared by the flutter methods."""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["mac", "check_speeds", "damping_g", "pick_branch", "assign_branches", "first_crossing",
           "ONSET"]

#: a branch counts as unstable once its damping g exceeds this (uncoupled modes sit at 0 +- 1e-14)
ONSET = 1e-9


def mac(phi, psi):
    """Modal assurance criterion ``|phi^H psi|^2 / (|phi|^2 |psi|^2)`` of complex vectors (0..1)."""
    num = abs(np.vdot(phi, psi)) ** 2
    den = np.vdot(phi, phi).real * np.vdot(psi, psi).real
    return float(num / den) if den > 0 else 0.0


def check_speeds(speeds):
    """Airspeeds (m/s) from ``(start, stop, count)`` or an array; ascending and positive."""
    if isinstance(speeds, tuple) and len(speeds) == 3 and float(speeds[2]).is_integer():
        start, stop, count = speeds
        if int(count) < 2 or not 0 < start < stop:
            raise InputError("speeds", speeds, "(start, stop, count) with 0 < start < stop, count >= 2")
        return np.linspace(float(start), float(stop), int(count))
    v = np.atleast_1d(np.asarray(speeds, float))
    if v.size < 2 or np.any(v <= 0) or np.any(np.diff(v) <= 0):
        raise InputError("speeds", list(np.round(v, 6)) if v.size < 8 else f"{v.size} values",
                         "at least two ascending positive airspeeds (m/s)")
    return v


def damping_g(s):
    """Damping measure ``g = 2 Re(s) / |s|`` (about ``2 Re(s)/Im(s)`` when small; < 0 stable)."""
    s = np.asarray(s, complex)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(abs(s) > 0, 2 * s.real / np.maximum(abs(s), 1e-300), 0.0)


def pick_branch(eigs, vecs, s_ref, phi_ref, taken=()):
    """Index of the eigenpair continuing a branch: MAC with the reference shape, weighted by
    closeness to the reference eigenvalue; only roots with Im(s) >= 0 are candidates."""
    best, score = None, -np.inf
    scale = max(abs(s_ref), 1e-6)
    for i, s in enumerate(eigs):
        if s.imag < -1e-9 * scale or i in taken:
            continue
        sc = mac(vecs[:, i], phi_ref) / (1.0 + abs(s - s_ref) / scale)
        if sc > score:
            best, score = i, sc
    return best


def follow_branches(refs, eigs, vecs):
    """One step of tracking: each branch ``(s_ref, phi_ref)`` of ``refs``, in order, takes its
    :func:`pick_branch` root among those not taken by an earlier branch; ``refs`` is updated in
    place to the roots taken (the reference for the next step). Returns their eigenvalues."""
    row, taken = [], []
    for j, (s_ref, phi_ref) in enumerate(refs):
        i = pick_branch(eigs, vecs, s_ref, phi_ref, taken)
        taken.append(i)
        row.append(eigs[i])
        refs[j] = (eigs[i], vecs[:, i])
    return row


def assign_branches(eigs, vecs, refs, tie=1e-9):
    """Indices of the eigenpairs continuing several branches at once, one root per branch.

    Each branch ``(s_ref, phi_ref)`` of ``refs``, in order, takes the free root with the best
    :func:`pick_branch` score (MAC with the reference shape over ``1 + |s - s_ref| / |s_ref|``;
    candidates Im(s) >= 0). Roots already taken by an earlier branch are not candidates, and an
    exact tie (scores equal to ``tie``, relative: the mirror pair ``+-sigma + i omega`` of a
    coalescence of undamped modes) goes to the root with the larger real part, so the first branch
    of a merging pair is the one that turns unstable.

    Parameters
    ----------
    eigs : ndarray (m,)
        Eigenvalues s (1/s).
    vecs : ndarray (n, m)
        Their (modal part of the) eigenvectors, by column.
    refs : list of (complex, ndarray (n,))
        Reference root and shape of each branch.

    Returns
    -------
    list of int
        One column of ``eigs`` per branch (or None if a branch has no candidate left).
    """
    eigs = np.asarray(eigs, complex)
    vecs = np.asarray(vecs, complex)
    nv = np.einsum("ij,ij->j", vecs.conj(), vecs).real
    free = np.ones(eigs.size, bool)
    out = []
    for s_ref, phi_ref in refs:
        scale = max(abs(s_ref), 1e-6)
        phi_ref = np.asarray(phi_ref, complex)
        den = nv * np.vdot(phi_ref, phi_ref).real
        with np.errstate(invalid="ignore", divide="ignore"):
            m = np.where(den > 0, abs(phi_ref.conj() @ vecs) ** 2 / den, 0.0)
        score = m / (1.0 + abs(eigs - s_ref) / scale)
        score[~free | (eigs.imag < -1e-9 * scale)] = -np.inf
        best = score.max() if score.size else -np.inf
        if not np.isfinite(best):
            out.append(None)
            continue
        tied = np.flatnonzero(score >= best - tie * abs(best))
        i = int(tied[np.argmax(eigs[tied].real)]) if tied.size > 1 else int(tied[0])
        free[i] = False
        out.append(i)
    return out


def first_crossing(speeds, g, frequency=None):
    """Index ``i`` of the first sweep interval ``[i, i+1]`` where g goes from <= ONSET to > ONSET.

    With ``frequency`` (rad/s) given, a crossing by a non-oscillatory root (zero frequency: static
    divergence, not flutter) is skipped.
    """
    scale = 1e-6 * (np.nanmax(frequency) if frequency is not None and np.size(frequency) else 0.0)
    for i in range(len(speeds) - 1):
        if g[i] <= ONSET < g[i + 1]:
            if frequency is not None and frequency[i + 1] <= scale:
                continue
            return i
    return None
