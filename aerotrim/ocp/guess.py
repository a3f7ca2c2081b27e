"""Initial guesses for a transcription: trim, linear interpolation, simulation, previous solution."""

from __future__ import annotations

import numpy as np

__all__ = ["initial_guess"]


def _clip(value, lower, upper):
    lo = lower if np.isfinite(lower) else -np.inf
    hi = upper if np.isfinite(upper) else np.inf
    return float(np.clip(value, lo, hi))


def initial_guess(ocp, tr, warm=None):
    """Physical ``(T, Z, V, Zc, xdot_end)`` to start Ipopt from.

    Precedence per signal: a previous solution (``warm``, interpolated onto the new grid), then
    the manoeuvre's guesses (:meth:`~Manoeuvre.guess_linear`, :meth:`~Manoeuvre.guess_from_simulation`),
    then a straight line for a state fixed at both ends to different values, then a trim
    (:meth:`~Manoeuvre.guess_from_trim`, else the start trim), then the fixed initial values and
    the model's nominal values, clipped to the bounds.
    """
    S, N, m = tr.stage, tr.N, ocp.model
    T = ocp.fixed_final_time or (warm.final_time if warm is not None else None) \
        or ocp.guess_time or 1.0
    trim = ocp.guess_trim or ocp.start_trim
    x_base = m.state_vector(base=None if trim is None else np.asarray(trim.x, float))
    u_base = m.control_vector(base=None if trim is None else np.asarray(trim.u, float))
    if trim is None:
        for k, v in ocp.initial_values.items():
            if k in m.state_names:
                x_base[m.state_index(k)] = v
    for i, c in enumerate(m.controls):
        lo, hi = ocp.control_bounds.get(c.name, (c.lower, c.upper))
        if not lo <= u_base[i] <= hi:
            u_base[i] = 0.5 * (lo + hi) if np.isfinite(lo) and np.isfinite(hi) else _clip(u_base[i], lo, hi)

    z_funcs, v_funcs = [], []
    for name in S.z_names:
        j = len(z_funcs)
        if j >= S.nx + len(S.rated):      # a derivative of a smooth control: at rest
            z_funcs.append(ocp.guesses.get(name, lambda s: np.zeros_like(s)))
            continue
        base = x_base[j] if j < S.nx else u_base[m.control_index(name)]
        a, b = S.z0_lower[j], S.zN_lower[j]
        if (S.z0_lower[j] == S.z0_upper[j] and S.zN_lower[j] == S.zN_upper[j] and a != b
                and np.isfinite(a) and np.isfinite(b)):
            # fixed at both ends to different values (a climb's altitude): a straight line
            # between them, not the start value with a jump at the last node
            z_funcs.append(ocp.guesses.get(name, lambda s, a=a, b=b: a + (b - a) * s))
            continue
        z_funcs.append(ocp.guesses.get(name, lambda s, b=base: np.full_like(s, b)))
    for i, name in enumerate(m.control_names):
        if i in S.rated:
            g = ocp.guesses.get(name)
            if g is None or S.order[i] > 1:     # higher derivatives of a guess: start at rest
                v_funcs.append(lambda s: np.zeros_like(s))
            else:   # slope of the guessed control history
                v_funcs.append(lambda s, g=g: (g(np.minimum(s + 1e-3, 1)) - g(np.maximum(s - 1e-3, 0)))
                               / ((np.minimum(s + 1e-3, 1) - np.maximum(s - 1e-3, 0)) * T))
        else:
            v_funcs.append(ocp.guesses.get(name, lambda s, b=u_base[i]: np.full_like(s, b)))

    def z_at(s):
        if warm is not None:
            return warm._z_at(s * warm.final_time, S.z_names)
        return np.array([np.asarray(f(s), float) * np.ones_like(s) for f in z_funcs])

    def v_at(s):
        if warm is not None:
            return warm._v_at(s * warm.final_time, S.v_names, m.control_names)
        return np.array([np.asarray(f(s), float) * np.ones_like(s) for f in v_funcs])

    s_nodes = np.arange(N + 1) / N
    Z = z_at(s_nodes)
    V = v_at((np.arange(N) + 0.5) / N)
    if tr.d:
        tau = np.asarray(tr.method.tau[1:])
        sc = ((np.arange(N)[None, :] + tau[:, None]) / N).ravel(order="F")
        Zc = z_at(sc).reshape(S.nz, tr.d, N, order="F").reshape(S.nz * tr.d, N, order="F")
    else:
        Zc = np.zeros((0, N))
    # respect fixed boundary values and bounds so Ipopt starts near feasibility
    for j in range(S.nz):
        Z[j] = np.clip(Z[j], S.z_lower[j], S.z_upper[j])
        if S.z0_lower[j] == S.z0_upper[j]:
            Z[j, 0] = S.z0_lower[j]
        if S.zN_lower[j] == S.zN_upper[j]:
            Z[j, N] = S.zN_lower[j]
    for i in range(S.nv):
        V[i] = np.clip(V[i], S.v_lower[i], S.v_upper[i])
    XD = np.zeros(tr.n_end_xdot)
    if tr.n_end_xdot:
        XD = np.array(S.f(Z[:, N], V[:, N - 1], ocp.parameter_values)).ravel()[:S.nx]
        XD = np.where(np.isfinite(XD), XD, 0.0)
    return float(T), Z, V, Zc, XD
