"""Linearisation of the strain-based beam about a (deformed) equilibrium, and its modes.

About an equilibrium ``eps*`` the equations of motion give ``M(eps*) d eps'' + C d eps' +
K_T d eps = 0`` with the tangent stiffness ``K_T = d r / d eps`` (elastic plus geometric stiffness of
the loads acting at the equilibrium, e.g. gravity) from CasADi. Modes solve
``K_T phi = omega^2 M phi``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..structures.modal import ModalModel

__all__ = ["Modes", "structural_modes", "tangent_matrices", "modes_from_matrices"]


@dataclass
class Modes:
    """Natural modes of a (deformed) beam.

    Attributes
    ----------
    frequencies : ndarray (n,)
        Natural frequencies (rad/s), ascending.
    shapes : ndarray (n_strains, n)
        Mode shapes in strain coordinates, mass normalised.
    names : list of str
        ``flap``/``chord``/``torsion``/``extension`` by the dominant strain energy, numbered.
    mass, stiffness : ndarray (n_strains, n_strains)
        The generalised matrices the modes come from.
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    names: list
    mass: np.ndarray
    stiffness: np.ndarray

    def modal_model(self, n=None):
        """The first ``n`` modes as a :class:`aerotrim.ModalModel` (unit modal mass)."""
        n = len(self.frequencies) if n is None else n
        return ModalModel(np.eye(n), np.zeros((n, n)), np.diag(self.frequencies[:n] ** 2),
                          list(self.names[:n]), {"strain": self.shapes[:, :n]})

    def __str__(self):
        rows = [f"  {i + 1:3d}  {nm:<12s} {w:12.4f} rad/s  {w / (2 * np.pi):10.4f} Hz"
                for i, (nm, w) in enumerate(zip(self.names, self.frequencies))]
        return "Modes of the beam\n" + "\n".join(rows[:12])


_KINDS = ("extension", "torsion", "flap", "chord")


def modes_from_matrices(M, K, n=None):
    """Modes of ``K phi = omega^2 M phi`` (M symmetric positive definite, or semi-definite when
    inertia is lumped at nodes: its massless directions are dropped; K possibly unsymmetric):
    frequencies (rad/s, ascending), mass-normalised shapes and names (one BLAS thread)."""
    from .tangent import single_thread
    with single_thread():
        return _modes_from_matrices(M, K, n)


def _modes_from_matrices(M, K, n):
    Ms = 0.5 * (M + M.T)
    symmetric = np.allclose(K, K.T, rtol=1e-9, atol=1e-9 * np.abs(K).max())
    try:
        sla.cholesky(Ms, check_finite=False)
        singular = False
    except sla.LinAlgError:
        singular = True               # inertia lumped at nodes: massless strain directions
    if singular:
        w2, V = _singular_mass_modes(Ms, K, symmetric)
    elif symmetric:
        w2, V = sla.eigh(0.5 * (K + K.T), Ms)
    else:
        w2, V = sla.eig(K, Ms)
        keep = np.argsort(w2.real)
        w2, V = w2.real[keep], V.real[:, keep]
    w = np.sqrt(np.clip(w2, 0.0, None))
    n = len(w) if n is None else min(n, len(w))
    w, V = w[:n], V[:, :n]
    V = V / np.sqrt(np.abs(np.einsum("in,ij,jn->n", V, Ms, V)))
    counts = dict.fromkeys(_KINDS, 0)
    names = []
    for j in range(n):
        energy = V[:, j] * (K @ V[:, j])
        share = [np.abs(energy[k::4]).sum() for k in range(4)]
        kind = _KINDS[int(np.argmax(share))]
        counts[kind] += 1
        names.append(f"{kind}{counts[kind]}")
    return w, V, names


def _singular_mass_modes(Ms, K, symmetric):
    """``K phi = omega^2 M phi`` with a singular (positive semi-definite) ``M``: the massless
    directions have infinite frequency and are dropped. Symmetric ``K`` (positive definite): the
    inverse problem ``M phi = mu K phi``, ``omega^2 = 1 / mu`` for ``mu > 0`` (``eigh``);
    otherwise the QZ pencil with its infinite eigenvalues removed. Returns ``(omega^2, shapes)``
    ascending, one column per finite mode."""
    if symmetric:
        mu, V = sla.eigh(Ms, 0.5 * (K + K.T))
        keep = mu > 1e-12 * max(mu.max(), 0.0)
        mu, V = mu[keep], V[:, keep]
        order = np.argsort(-mu)
        return 1.0 / mu[order], V[:, order]
    w2, V = sla.eig(K, Ms)
    ok = np.isfinite(w2) & (np.abs(w2) < 1e12 * np.abs(K).max() / max(np.abs(Ms).max(), 1e-300))
    w2, V = w2[ok], V[:, ok]
    order = np.argsort(w2.real)
    return w2.real[order], V.real[:, order]


def mass_matrix(structure, eps):
    """Generalised mass ``M(eps) = sum_k J_k^T Q_k J_k`` (n_strains square, numeric).

    ``J_k`` is the Jacobian of point k's ``h`` (rows p, w_x, w_y, w_z), ``Q_k`` its 4x4 inertia;
    assembled by recursion along the chain (:meth:`aerotrim.beam.tangent.BeamChain.mass_matrix`,
    ``O(n^2)``, exact).
    """
    from .tangent import chain_of
    return chain_of(structure).mass_matrix(np.asarray(eps, float))


def tangent_matrices(structure, eps, loads=(), gravity=None):
    """``(M, C, K_T)`` of the bare structure at rest at strains ``eps`` (numeric, n_strains square).

    ``loads`` (PointLoad) and ``gravity`` (body-frame acceleration, m/s^2) enter the tangent
    stiffness ``K_T`` through their geometric stiffness. At rest the gyroscopic terms vanish, so
    ``C`` is the strain-rate damping.
    """
    from .statics import static_tangent
    eps = np.asarray(eps, float)
    K = static_tangent(structure, loads, gravity).jacobian(eps, 1.0)
    return mass_matrix(structure, eps), structure.damping.copy(), K


def structural_modes(structure, eps=None, loads=(), gravity=None, n=None):
    """Natural modes of the beam linearised about strains ``eps`` (default: undeformed).

    Parameters
    ----------
    structure : BeamStructure
    eps : array (n_strains,) or StaticSolution or None
    loads, gravity
        Loads acting at the equilibrium (their geometric stiffness is included).
    n : int or None
        Number of modes kept.

    Returns
    -------
    Modes
    """
    if eps is None:
        eps = structure.initial_strain
    eps = getattr(eps, "eps", eps)
    M, _, K = tangent_matrices(structure, np.asarray(eps, float), loads, gravity)
    w, V, names = modes_from_matrices(M, K, n)
    return Modes(w, V, names, M, K)
