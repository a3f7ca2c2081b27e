"""Exact NLP derivatives of a collocation transcription assembled interval by interval.

CasADi's automatic Jacobian and Hessian of the whole NLP cost (number of colours) x (size of the
whole expression graph) to build, which is linear in N but large (about 3 s of symbolic work at
N = 100 on the Navion). Every collocation interval has the same structure: its collocation
equations, continuity condition and path constraints depend only on its own variables
``y_k = (T_k, z_k, v_k, Zc_k, z_{k+1})``. So the Jacobian and Hessian of the Lagrangian are built
symbolically once for one interval, mapped over the N intervals, and scattered into the global
sparse matrices (Hessian contributions of neighbouring intervals that share a node are summed).
The few remaining rows (final-time copies, the last node's path constraints, boundary conditions,
end trim) and the Mayer/time objective are differentiated on their own small graph.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["interval_derivatives"]


def _scatter(nrow, ncol, rows, cols, n_src, summed):
    """Sparsity and a constant map from source values to its nonzeros (CCS order)."""
    rows, cols = np.asarray(rows, int), np.asarray(cols, int)
    key = cols * nrow + rows
    uniq, inverse = np.unique(key, return_inverse=True)
    sp = ca.Sparsity.triplet(nrow, ncol, (uniq % nrow).tolist(), (uniq // nrow).tolist())
    if not summed:
        if uniq.size != key.size:
            raise RuntimeError("overlapping Jacobian contributions")
        perm = np.empty(key.size, int)
        perm[inverse] = np.arange(key.size)
        return sp, perm
    A = ca.DM(ca.Sparsity.triplet(uniq.size, n_src, inverse.tolist(), list(range(n_src))), 1.0)
    return sp, A


def interval_derivatives(tr, F, f_rest):
    """``{"jac_g": Function, "hess_lag": Function}`` for ``nlpsol`` from per-interval derivatives.

    Parameters
    ----------
    tr : Transcription
        A collocation transcription of an SX model (blocks, layout and scales built).
    F : casadi.Function
        The interval function ``(z0, Zc, v, p, t0, h, T) -> (defect, z1, q, g)``.
    f_rest : casadi.MX
        The objective without the interval quadratures (time weight and Mayer term).
    """
    S, N, d = tr.stage, tr.N, tr.d
    nz, nv, npar = S.nz, S.nv, S.np
    n_w, n_g = tr.n_w, len(tr.lbg)
    zsc, vsc = ca.DM(S.z_scale), ca.DM(S.v_scale)

    # ---- one interval in scaled variables y = (T, z0, v, Zc, z1)
    y = ca.SX.sym("y", 1 + nz + nv + nz * d + nz)
    p, k = ca.SX.sym("p", npar), ca.SX.sym("k")
    T = y[0] * tr.T_scale
    z0 = y[1:1 + nz] * zsc
    v = y[1 + nz:1 + nz + nv] * vsc
    Zc = y[1 + nz + nv:1 + nz + nv + nz * d] * ca.repmat(zsc, d, 1)
    z1n = y[1 + nz + nv + nz * d:] * zsc
    h = T / N
    t0 = k * h
    defect, z1, q, gc = F(z0, Zc, v, p, t0, h, T)
    pieces = [("collocation equations", defect), ("continuity", (z1n - z1) / zsc)]
    if S.ng:
        pieces += [("path constraint", S.path(t0, z0, v, p, T)), ("path constraint between nodes", gc)]
    blocks = {b.name: b for b in tr.blocks}
    pieces = [(name, e) for name, e in pieces if e.numel() and name in blocks]
    c = ca.vertcat(*[e for _, e in pieces])
    nc = c.numel()

    # global indices of each interval's variables and constraint rows
    i_T, i_Z = 0, N
    i_V = i_Z + nz * (N + 1)
    i_C = i_V + nv * N
    ks = np.arange(N)
    yidx = np.vstack([ks[None, :] + i_T,
                      i_Z + ks[None, :] * nz + np.arange(nz)[:, None],
                      i_V + ks[None, :] * nv + np.arange(nv)[:, None],
                      i_C + ks[None, :] * nz * d + np.arange(nz * d)[:, None],
                      i_Z + (ks[None, :] + 1) * nz + np.arange(nz)[:, None]])
    ridx = np.vstack([blocks[name].offset + ks[None, :] * e.numel() + np.arange(e.numel())[:, None]
                      for name, e in pieces])
    rest_rows = np.setdiff1d(np.arange(n_g), ridx.ravel())

    lam_f, lam_c = ca.SX.sym("lam_f"), ca.SX.sym("lam_c", nc)
    Jl = ca.jacobian(c, y)
    Hl = ca.hessian(lam_f * q + ca.dot(lam_c, c), y)[0]
    jac_local = ca.Function("interval_jac", [y, p, k], [ca.vertcat(*Jl.nonzeros())])
    hess_local = ca.Function("interval_hess", [y, p, k, lam_f, lam_c], [ca.vertcat(*Hl.nonzeros())])

    # ---- the remaining rows and the objective outside the intervals, on their own graph: only
    # the blocks that own such rows are expanded to SX (never the mapped collocation equations,
    # whose expansion grows with N: 3 GB per 20 intervals for the flexible Helios at degree 5)
    xs, ps = ca.SX.sym("x", n_w), ca.SX.sym("p", npar)
    rest_parts = []
    for b, e in zip(tr.blocks, tr.g_blocks):
        local = rest_rows[(rest_rows >= b.offset) & (rest_rows < b.offset + b.size)] - b.offset
        if local.size:
            rest_parts.append(e if local.size == b.size else e[local.tolist()])
    g_rest_mx = ca.vertcat(*rest_parts) if rest_parts else ca.MX(0, 1)
    rest = ca.Function("nlp_rest", [tr.nlp["x"], tr.nlp["p"]], [f_rest, g_rest_mx]).expand()
    fr, g_rest = rest(xs, ps)
    lam_r = ca.SX.sym("lam_rest", rest_rows.size)
    Jr = ca.jacobian(g_rest, xs)
    Hr = ca.triu(ca.hessian(lam_f * fr + ca.dot(lam_r, g_rest), xs)[0])
    jac_rest = ca.Function("rest_jac", [xs, ps], [ca.vertcat(*Jr.nonzeros())])
    hess_rest = ca.Function("rest_hess", [xs, ps, lam_f, lam_r], [ca.vertcat(*Hr.nonzeros())])

    # ---- scatter patterns
    Jr_r, Jr_c = Jr.sparsity().get_triplet()
    Jl_r, Jl_c = Jl.sparsity().get_triplet()
    Jl_r, Jl_c = np.asarray(Jl_r, int), np.asarray(Jl_c, int)
    rows = np.concatenate([ridx[Jl_r, :].ravel(order="F"), rest_rows[np.asarray(Jr_r, int)]])
    cols = np.concatenate([yidx[Jl_c, :].ravel(order="F"), np.asarray(Jr_c, int)])
    sp_J, perm_J = _scatter(n_g, n_w, rows, cols, rows.size, summed=False)

    Hl_r, Hl_c = (np.asarray(a, int) for a in Hl.sparsity().get_triplet())
    Hr_r, Hr_c = (np.asarray(a, int) for a in Hr.sparsity().get_triplet())
    R = yidx[Hl_r, :].ravel(order="F")
    C = yidx[Hl_c, :].ravel(order="F")
    keep_local = np.flatnonzero(R <= C)          # the global upper triangle of the local blocks
    rows = np.concatenate([R[keep_local], Hr_r])
    cols = np.concatenate([C[keep_local], Hr_c])
    sp_H, A_H = _scatter(n_w, n_w, rows, cols, rows.size, summed=True)

    # ---- the MX functions Ipopt calls
    x, pm = ca.MX.sym("x", n_w), ca.MX.sym("p", npar)
    lf, lg = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", n_g)
    Y = ca.reshape(x[yidx.ravel(order="F").tolist()], yidx.shape[0], N)
    Pm = ca.repmat(pm, 1, N)
    Km = ca.DM(ks.astype(float)).T
    src_J = ca.vertcat(ca.vec(jac_local.map(N)(Y, Pm, Km)), jac_rest(x, pm))
    J = ca.MX(sp_J, src_J[perm_J.tolist()])
    Lc = ca.reshape(lg[ridx.ravel(order="F").tolist()], nc, N)
    src_H = ca.vertcat(ca.vec(hess_local.map(N)(Y, Pm, Km, ca.repmat(lf, 1, N), Lc))[keep_local.tolist()],
                       hess_rest(x, pm, lf, lg[rest_rows.tolist()]))
    H = ca.MX(sp_H, ca.mtimes(A_H, src_H))
    # g itself: the transcription's MX function (the mapped intervals, not expanded)
    return {"jac_g": ca.Function("nlp_jac_g", [x, pm], [tr.g_function(x, pm), J], ["x", "p"],
                                 ["g", "jac_g_x"]),
            "hess_lag": ca.Function("nlp_hess_l", [x, pm, lf, lg], [H],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])}
