"""Elimination of structural states: truncation, static and dynamic residualisation (seed 004, Eq. 38).

The states are split into retained ``x1`` and eliminated ``x2 = [xi_2, xi_2_dot]`` (modal
displacements and velocities of the eliminated modes), with ``x2 = F x1 + G u + H x1'`` (Eq. 38):

* truncation: ``F = G = H = 0``;
* static residualisation: ``xi_2_dot = xi_2_ddot = 0`` -> ``x2 = -A22^-1 (A21 x1 + B2 u)``; the
  steady-state (zero-frequency) response is preserved exactly;
* dynamic residualisation: ``xi_2_ddot = 0`` only; ``xi_2_dot`` follows the rate of the static
  solution, ``xi_2_dot = F0 x1'``, which keeps the effect of ``xi_2_dot`` on the retained states
  (the aerodynamic lag states in particular) and gives output feed-through terms.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["residualise"]


def _indices(sys, modes):
    names = list(sys.state_labels)
    s_idx, v_idx = [], []
    for m in modes:
        a, b = f"xi_{m}", f"xidot_{m}"
        if a not in names or b not in names:
            raise InputError("residualise mode", m, "a mode with states xi_<mode> and xidot_<mode>")
        s_idx.append(names.index(a))
        v_idx.append(names.index(b))
    return s_idx, v_idx


def residualise(sys, modes, method="static"):
    """Eliminate the structural states of ``modes`` from an ASE ``StateSpace``.

    Parameters
    ----------
    sys : control.StateSpace
        With state names ``xi_<mode>``, ``xidot_<mode>`` (as built by :class:`ASEModel`).
    modes : sequence of str
        Mode names to eliminate.
    method : {"truncation", "static", "dynamic"}

    Returns
    -------
    control.StateSpace
        Same inputs and outputs, the retained states keep their names.
    """
    import control
    if method not in ("truncation", "static", "dynamic"):
        raise InputError("residualise method", method, "'truncation', 'static' or 'dynamic'")
    A, B, C, D = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    s_idx, v_idx = _indices(sys, modes)
    x2 = s_idx + v_idx
    x1 = [i for i in range(A.shape[0]) if i not in x2]
    A11, B1, C1 = A[np.ix_(x1, x1)], B[x1], C[:, x1]
    if method == "truncation":
        Ar, Br, Cr, Dr = A11, B1, C1, D
    elif method == "static":
        A12, A21, A22 = A[np.ix_(x1, x2)], A[np.ix_(x2, x1)], A[np.ix_(x2, x2)]
        B2, C2 = B[x2], C[:, x2]
        X = np.linalg.solve(A22, np.hstack([A21, B2]))
        F, G = -X[:, :len(x1)], -X[:, len(x1):]
        Ar, Br = A11 + A12 @ F, B1 + A12 @ G
        Cr, Dr = C1 + C2 @ F, D + C2 @ G
    else:
        Avs, Av1, Avv, Bv = A[np.ix_(v_idx, s_idx)], A[np.ix_(v_idx, x1)], A[np.ix_(v_idx, v_idx)], B[v_idx]
        A1s, A1v = A[np.ix_(x1, s_idx)], A[np.ix_(x1, v_idx)]
        Cs, Cv = C[:, s_idx], C[:, v_idx]
        F0 = -np.linalg.solve(Avs, Av1)
        Gs = -np.linalg.solve(Avs, Bv)
        Hs = -np.linalg.solve(Avs, Avv @ F0)
        H1 = A1s @ Hs + A1v @ F0
        Mi = np.eye(len(x1)) - H1
        Ar = np.linalg.solve(Mi, A11 + A1s @ F0)
        Br = np.linalg.solve(Mi, B1 + A1s @ Gs)
        P = Cs @ Hs + Cv @ F0
        Cr = C1 + Cs @ F0 + P @ Ar
        Dr = D + Cs @ Gs + P @ Br
    names = [sys.state_labels[i] for i in x1]
    red = control.ss(Ar, Br, Cr, Dr, states=names, inputs=list(sys.input_labels),
                     outputs=list(sys.output_labels), name=f"{sys.name}_{method}")
    for attr in ("noise_psd", "output_units"):                # conventions carried over
        if hasattr(sys, attr):
            setattr(red, attr, dict(getattr(sys, attr)))
    return red
