"""Exact static residual, tangent stiffness and Jacobians of a strain-based beam by recursion along
its members (issue 9).

The kinematics of :mod:`aerotrim.beam.structure` is a chain: element ``g`` starts at the frame
``(p0_g, C0_g)`` of its anchor (the end of the previous element, of the parent member's node, or the
root) and every point ``k`` of it sits at ``h_k = (p0 + C0 d(eps_g, s_k), C0 R(eps_g, s_k))`` with
the closed-form element maps of :mod:`aerotrim.beam.rotation`. A strain of an element therefore
moves everything outboard of the element rigidly, with the *twist* ``xi_j = (v0_j, omega_j)``
(velocity of the body-frame origin and angular velocity, body axes) of the element's end frame, and
acts locally only on the points inside its element. With the generalised external forces ``F_h`` at
the points depending on their own ``h_k`` only (strip loads, tip loads, gravity, point loads) this
gives, exactly,

* the static residual ``r = J^T (-F_h) + K (eps - eps0)`` as a sum of element-local terms
  ``D_k^T g_k`` (``D_k`` the 12x4 derivative of the local map, ``g_k`` the force rotated into
  element-start axes) where the outboard loads act through one effective generalised force at the
  element end (their resultant and first moments), accumulated tip to root;
* the tangent stiffness ``dr/deps = K + J^T G J + sum_k g_k . d^2 h_k / deps^2`` (``G`` the
  block-diagonal 12x12 load derivatives ``d(-F_k)/dh_k``) in ``O(n^2)`` operations: the same-element
  blocks from the local second derivatives, the blocks coupling an element with an inboard one as
  products of twists with per-element moment derivatives and of the 6x6 rigid-body condensations
  ``Phi^T G Phi`` summed over the outboard points;
* the generalised mass ``J^T Q J`` the same way, and any rows of ``J = dh/deps``.

Every derivative of the element maps and of the loads comes from CasADi (SX, exact); what is
assembled here in numpy is the chain rule along the chain, so the result equals the symbolic
``casadi.jacobian`` of the assembled residual to round-off (tests/test_beam_tangent.py).
"""

from __future__ import annotations

import os

import casadi as ca
import numpy as np

from .rotation import element_maps

__all__ = ["BeamChain", "LoadModel", "StaticTangent", "Buffered", "chain_of", "compiled", "single_thread"]

_LOCAL = {}
_CONTROLLER = []


def single_thread():
    """Context manager limiting BLAS/OpenMP to one thread (``threadpoolctl``; the controller is
    created once, so entering costs microseconds instead of a scan of the loaded libraries)."""
    if not _CONTROLLER:
        from threadpoolctl import ThreadpoolController
        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0].limit(limits=1)


def compiled(fun):
    """``fun`` compiled to C by CasADi code generation and the system C compiler, or ``fun`` itself.

    The shared library is cached under ``$AEROTRIM_CACHE`` (default ``~/.cache/aerotrim``, else the
    temporary directory) keyed by a hash of the generated source, so a machine compiles each
    function once. It is compiled with ``-O2 -ffp-contract=off`` (IEEE arithmetic, no fused
    multiply-add, no fast-math) and used only after it reproduces ``fun`` on test inputs to 1e-13;
    any failure (no compiler, ``AEROTRIM_JIT=0``, a build error) keeps the CasADi virtual machine.
    """
    if os.environ.get("AEROTRIM_JIT", "1").strip().lower() in ("0", "false", "no", "off"):
        return fun
    import hashlib
    import shutil
    import subprocess
    import tempfile
    from pathlib import Path
    cc = shutil.which(os.environ.get("CC", "gcc")) or shutil.which("cc")
    if cc is None:
        return fun
    flags = ["-O2", "-ffp-contract=off", "-fPIC", "-shared"]
    try:
        cg = ca.CodeGenerator(fun.name(), {"with_header": False})
        cg.add(fun)
        src = cg.dump()
        key = hashlib.sha256("\n".join([src, cc, " ".join(flags), ca.__version__]).encode())
        name = f"{fun.name()}_{key.hexdigest()[:16]}.so"
        roots = [os.environ.get("AEROTRIM_CACHE"), Path.home() / ".cache" / "aerotrim",
                 Path(tempfile.gettempdir()) / "aerotrim-cache"]
        so = None
        for root in [Path(r) for r in roots if r]:
            if (root / name).exists():
                so = root / name
                break
        if so is None:
            for root in [Path(r) for r in roots if r]:
                try:
                    root.mkdir(parents=True, exist_ok=True)
                    with tempfile.TemporaryDirectory(dir=root) as tmp:
                        c, out = Path(tmp) / "f.c", Path(tmp) / "f.so"
                        c.write_text(src)
                        subprocess.run([cc, *flags, str(c), "-o", str(out), "-lm"], check=True,
                                       capture_output=True, timeout=300)
                        os.replace(out, root / name)
                    so = root / name
                    break
                except (OSError, subprocess.SubprocessError):
                    continue
        if so is None:
            return fun
        ext = ca.external(fun.name(), str(so))
        rng = np.random.default_rng(0)
        for scale in (1e-3, 0.3):
            args = [rng.normal(scale=scale, size=fun.size_in(i)) for i in range(fun.n_in())]
            for a, b in zip(fun(*args) if fun.n_out() > 1 else [fun(*args)],
                            ext(*args) if fun.n_out() > 1 else [ext(*args)]):
                a, b = np.asarray(a), np.asarray(b)
                if not np.all(np.abs(a - b) <= 1e-13 * max(1.0, np.abs(a).max())):
                    return fun
        return ext
    except Exception:                       # any code generation / compiler / loader problem
        return fun


def _local_functions():
    """CasADi Functions of one element map (cached): ``maps(eps (4), s) -> (h_loc (12), D (12x4))``
    with ``h_loc = (d, R e1, R e2, R e3)`` in element-start axes and ``D = dh_loc/deps``, and
    ``hess(eps, s, g (12)) -> d^2 (g . h_loc) / deps^2`` (4x4), both dense and exact."""
    if not _LOCAL:
        eps, s, g = ca.SX.sym("eps", 4), ca.SX.sym("s"), ca.SX.sym("g", 12)
        R, d = element_maps(eps, s)
        h = ca.vertcat(d, ca.vec(R))
        _LOCAL["maps"] = compiled(ca.Function("aerotrim_element_maps", [eps, s],
                                              [h, ca.densify(ca.jacobian(h, eps))]))
        _LOCAL["hess"] = compiled(ca.Function("aerotrim_element_hessian", [eps, s, g],
                                              [ca.densify(ca.hessian(ca.dot(g, h), eps)[0])]))
    return _LOCAL


class Buffered:
    """Call a CasADi Function ``fun`` on numpy arrays through its zero-copy buffer (no DM conversions).

    Arguments are passed as arrays holding the dense column-major data of each input (a row-major
    ``(m, k)`` array is the column-major ``k x m`` matrix); results are returned as flat copies of
    the dense column-major outputs. A lock makes concurrent calls from threads safe.
    """

    def __init__(self, fun):
        import threading
        self._lock = threading.Lock()
        self.function = fun
        self._buf, self._eval = fun.buffer()
        self._res = [np.zeros(fun.nnz_out(i)) for i in range(fun.n_out())]
        for i, r in enumerate(self._res):
            self._buf.set_res(i, memoryview(r))
        self._sizes = [fun.nnz_in(i) for i in range(fun.n_in())]
        self._args = [None] * fun.n_in()

    def __call__(self, *args):
        """Evaluate: one flat float array per output."""
        args = [np.ascontiguousarray(a, dtype=float).ravel() for a in args]
        for i, a in enumerate(args):
            if a.size != self._sizes[i]:
                raise ValueError(f"{self.function.name()}: input {i} has {a.size} values, "
                                 f"expected {self._sizes[i]}")
        with self._lock:
            for i, a in enumerate(args):
                self._args[i] = a
                self._buf.set_arg(i, memoryview(a))
            self._eval()
            return [r.copy() for r in self._res]


def _skew(v):
    """Stack of cross-product matrices ``[v]x`` (..., 3, 3) of vectors (..., 3)."""
    S = np.zeros(v.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2], S[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    S[..., 1, 0], S[..., 2, 0], S[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return S


def _rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


class _Frames:
    """Numeric kinematics of one strain vector (internal: what the assembly needs)."""
    __slots__ = ("E", "D", "C0", "p0", "CE", "pE", "Ck", "pk", "H", "Xi")


class BeamChain:
    """The chain topology of a :class:`BeamStructure` and its numeric kinematics with derivatives.

    Parameters
    ----------
    structure : BeamStructure

    Notes
    -----
    Elements are numbered globally in member order (``g = strain index // 4``); a point ``k`` of
    :attr:`BeamStructure.points` belongs to element :attr:`point_element` ``[k]`` at arc
    :attr:`point_arc` ``[k]`` (m) from the element start. ``ancestors[g, e]`` is True when element
    ``e`` lies inboard of element ``g`` on its path to the root.
    """

    def __init__(self, structure):
        from .structure import _SIDE_FRAMES
        st = self.structure = structure
        self.n = st.n_strains
        N = self.N = self.n // 4
        first = [int(o) // 4 for o in st._offsets[:-1]]
        anchor = np.full(N, -1)
        Q = np.tile(np.eye(3), (N, 1, 1))
        length = np.zeros(N)
        for i, m in enumerate(st.members):
            g0 = first[i]
            joint = np.array(st._joint(m, st.side_sign[i]), float)
            if m.parent is None:
                Q[g0] = _SIDE_FRAMES[m.side] @ joint
            else:
                pi = st.member_index(m.parent)
                node = st.node_index(m.parent, m.parent_node) - st._node_start[pi]
                if node == 0:
                    anchor[g0], Q[g0] = anchor[first[pi]], Q[first[pi]] @ joint
                else:
                    anchor[g0], Q[g0] = first[pi] + node - 1, joint
            for e in range(1, m.elements):
                anchor[g0 + e] = g0 + e - 1
            length[g0:g0 + m.elements] = m.element_length
        self.anchor, self._Q, self.length = anchor, Q, length
        self._Q_identity = np.array([np.array_equal(q, np.eye(3)) for q in Q])
        A = np.zeros((N, N), bool)
        for g in range(N):
            a = anchor[g]
            while a >= 0:
                A[g, a] = True
                a = anchor[a]
        self.ancestors = A
        self._desc = A.T.astype(float)                 # desc[i, g]: g is outboard of i
        self._lower = np.kron(A, np.ones((4, 4))).astype(bool)   # column element inboard of row's
        self._lower_f = self._lower.astype(float)
        self._upper_f = np.ascontiguousarray(self._lower_f.T)
        P = st.n_points
        self.point_element = np.array([first[pt.member] + pt.element for pt in st.points], int)
        self.point_arc = np.array([pt.s for pt in st.points], float)
        self.slot_element = np.concatenate([self.point_element, np.arange(N)])
        slot_s = np.concatenate([self.point_arc, length])
        S = self.n_slots = P + N
        # slots at s = 0 (element-start nodes) have h_loc = (0, I), D = 0: no CasADi call
        self._active = np.flatnonzero(slot_s > 0)
        self._slot_s, self._slot_s_all = slot_s[self._active], slot_s
        self._h_rest = np.zeros((S, 12))
        self._h_rest[:, [3, 7, 11]] = 1.0
        self._agg = np.zeros((N, S))
        self._agg[self.slot_element, np.arange(S)] = 1.0
        self._agg_points = self._agg[:, :P]
        self._maps = {}
        self.n_points = P
        self._chain = self._chain_functions()

    def _chain_functions(self):
        """Per member: ``(g0, count, fun)`` with ``fun(x0 (12), U (12 x count)) -> X (12 x count)``
        the recursion ``p_E = p_0 + C_0 d_E``, ``C_E = C_0 R_E`` along the member's elements
        (``x = (p, vec C)``, ``u = (d_E, vec R_E)``: the layout of ``h``), one mapaccum each."""
        x, u = ca.SX.sym("x", 12), ca.SX.sym("u", 12)
        C = ca.reshape(x[3:12], 3, 3)
        step = ca.Function("chain_step", [x, u], [ca.vertcat(x[0:3] + ca.mtimes(C, u[0:3]),
                                                          ca.vec(ca.mtimes(C, ca.reshape(u[3:12], 3, 3))))])
        out, funs = [], {}
        for i, m in enumerate(self.structure.members):
            g0 = int(self.structure._offsets[i]) // 4
            if m.elements not in funs:
                funs[m.elements] = Buffered(step.mapaccum("chain", m.elements))
            out.append((g0, m.elements, funs[m.elements]))
        return out

    def _mapped(self, name, count=None):
        count = len(self._active) if count is None else int(count)
        if (name, count) not in self._maps:
            self._maps[name, count] = Buffered(_local_functions()[name].map(count, "serial"))
        return self._maps[name, count]

    def slot_hessians(self, fr, gs):
        """``d^2 (g_s . h_loc_s) / deps^2`` (slots, 4, 4) for slot forces ``gs`` (slots, 12); only
        slots that carry a force are evaluated (e.g. no Gauss points without weight)."""
        act = self._active
        sel = act[np.any(gs[act] != 0.0, axis=1)]
        out = np.zeros((self.n_slots, 4, 4))
        if len(sel):
            Hs, = self._mapped("hess", len(sel))(fr.E[self.slot_element[sel]],
                                                  self._slot_s_all[sel], gs[sel])
            out[sel] = Hs.reshape(len(sel), 4, 4).transpose(0, 2, 1)
        return out

    def frames(self, eps, root_angle=0.0, twists=False):
        """Kinematics of the strains ``eps`` (numeric): positions, frames, ``h`` of all points.

        Returns an internal record with ``H`` (P, 12) (the stacked ``h`` of
        :meth:`BeamStructure.kinematics`, body frame, m), the local map derivatives ``D``
        (slots, 12, 4) (points, then element ends) and, with ``twists``, ``Xi`` (n, 6): per strain
        the twist ``(v0, omega)`` (m, rad per unit strain) of the outboard structure.
        """
        eps = np.asarray(eps, float).ravel()
        N, P, S = self.N, self.n_points, self.n_slots
        E = eps.reshape(N, 4)
        act = self._active
        h_a, D_a = self._mapped("maps")(E[self.slot_element[act]], self._slot_s)
        hl = self._h_rest.copy()
        hl[act] = h_a.reshape(len(act), 12)                              # (S, 12)
        fr = _Frames()
        fr.E = E
        fr.D = np.zeros((S, 12, 4))
        fr.D[act] = D_a.reshape(len(act), 4, 12).transpose(0, 2, 1)
        Rl = hl[:, 3:12].reshape(S, 3, 3).transpose(0, 2, 1)            # columns w_x, w_y, w_z
        dl = hl[:, 0:3]
        RE = Rl[P:]
        root = _rot_y(float(root_angle))
        X = np.empty((N, 12))                             # (p_E, vec C_E) of every element end
        x0 = np.empty(12)
        for g0, count, fun in self._chain:
            a = self.anchor[g0]
            if a < 0:
                x0[0:3], C = 0.0, root @ self._Q[g0]
            else:
                x0[0:3], C = X[a, 0:3], X[a, 3:12].reshape(3, 3).T @ self._Q[g0]
            x0[3:12] = C.T.ravel()
            X[g0:g0 + count] = fun(x0, hl[P + g0:P + g0 + count])[0].reshape(count, 12)
        CE = X[:, 3:12].reshape(N, 3, 3).transpose(0, 2, 1)
        pE = X[:, 0:3]
        C0, p0 = np.empty((N, 3, 3)), np.zeros((N, 3))
        for g0, count, _ in self._chain:                 # start frames: anchor ends (x Q)
            a = self.anchor[g0]
            C0[g0] = (root if a < 0 else CE[a]) @ self._Q[g0]
            if a >= 0:
                p0[g0] = pE[a]
            C0[g0 + 1:g0 + count] = CE[g0:g0 + count - 1]
            p0[g0 + 1:g0 + count] = pE[g0:g0 + count - 1]
        pe = self.point_element
        C0k = C0[pe]
        fr.Ck = np.matmul(C0k, Rl[:P])
        fr.pk = p0[pe] + np.matmul(C0k, dl[:P, :, None])[:, :, 0]
        fr.H = np.concatenate([fr.pk, fr.Ck.transpose(0, 2, 1).reshape(P, 9)], axis=1)
        fr.C0, fr.p0, fr.CE, fr.pE = C0, p0, CE, pE
        if twists:
            DE = fr.D[P:]
            dR = DE[:, 3:12, :].reshape(N, 3, 3, 4).transpose(0, 3, 2, 1)   # (N, c, 3, 3)
            W = np.matmul(dR, RE.transpose(0, 2, 1)[:, None])               # dR R^T (skew)
            om = 0.5 * np.stack([W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0],
                                 W[..., 1, 0] - W[..., 0, 1]], axis=-1)     # (N, c, 3) local
            om = np.matmul(om, C0.transpose(0, 2, 1))
            v = np.matmul(C0, DE[:, 0:3, :]).transpose(0, 2, 1)
            v0 = v - np.cross(om, pE[:, None, :])
            fr.Xi = np.concatenate([v0, om], axis=2).reshape(self.n, 6)
        return fr

    def h(self, eps, root_angle=0.0):
        """Stacked ``h`` (12 P,) of every point (m, body frame), as :meth:`BeamStructure.kinematics`."""
        return self.frames(eps, root_angle).H.ravel()

    # ------------------------------------------------------------------ Jacobians
    def _local_jacobians(self, fr, points):
        """``dh_k/deps_g`` (m, 12, 4) of points ``k`` w.r.t. their own element's strains (body axes)."""
        C0k = fr.C0[self.point_element[points]]
        D = fr.D[points].reshape(len(points), 4, 3, 4)
        return np.matmul(C0k[:, None], D).reshape(len(points), 12, 4)

    def _rigid_maps(self, fr, points):
        """``Phi_k`` (m, 12, 6): ``dh_k = Phi_k xi`` for a rigid twist ``xi = (v0, omega)``."""
        m = len(points)
        Phi = np.zeros((m, 12, 6))
        Phi[:, 0:3, 0:3] = np.eye(3)
        Phi[:, 0:3, 3:6] = -_skew(fr.pk[points])
        for a in range(3):
            Phi[:, 3 + 3 * a:6 + 3 * a, 3:6] = -_skew(fr.Ck[points, :, a])
        return Phi

    def point_jacobian(self, fr, points):
        """Rows of ``J = dh/deps`` (len(points), 12, n) of the given points (needs ``twists``):
        position rows in m, frame rows dimensionless, per unit strain (body axes)."""
        points = np.asarray(points, int)
        m = len(points)
        J = np.einsum("kab,nb->kan", self._rigid_maps(fr, points), fr.Xi)
        el = self.point_element[points]
        J *= np.repeat(self.ancestors[el], 4, axis=1)[:, None, :]
        L = self._local_jacobians(fr, points)
        for i in range(m):
            J[i, :, 4 * el[i]:4 * el[i] + 4] = L[i]
        return J

    def condensed(self, fr, points, G):
        """``sum_k J_k^T G_k J_k`` (n, n) for 12x12 blocks ``G`` (m, 12, 12) at ``points`` (needs
        ``twists``), assembled through the 6x6 rigid-body condensations summed outboard."""
        return self._assemble(fr, *self._condense(fr, np.asarray(points, int), G))

    def _condense(self, fr, points, G):
        N = self.N
        Phi = self._rigid_maps(fr, points)
        L = self._local_jacobians(fr, points)
        GPhi, GL = np.matmul(G, Phi), np.matmul(G, L)
        Pt = Phi.transpose(0, 2, 1)
        Lt = L.transpose(0, 2, 1)
        agg = np.zeros((N, len(points)))
        agg[self.point_element[points], np.arange(len(points))] = 1.0
        Sloc = (agg @ np.matmul(Pt, GPhi).reshape(-1, 36)).reshape(N, 6, 6)
        Y = (agg @ np.matmul(Pt, GL).reshape(-1, 24)).reshape(N, 6, 4)
        Yp = (agg @ np.matmul(Lt, GPhi).reshape(-1, 24)).reshape(N, 4, 6)
        Z = (agg @ np.matmul(Lt, GL).reshape(-1, 16)).reshape(N, 4, 4)
        Sd = (self._desc @ Sloc.reshape(N, 36)).reshape(N, 6, 6)
        Xg = fr.Xi.reshape(N, 4, 6)                                      # rows: strains
        V = Yp + np.matmul(Xg, Sd)                                       # (N, 4, 6)
        U = Y + np.matmul(Sd, Xg.transpose(0, 2, 1))                     # (N, 6, 4)
        diag = Z + np.matmul(np.matmul(Xg, Sd), Xg.transpose(0, 2, 1))
        return V, U, diag

    def _assemble(self, fr, V, U, diag, out=None):
        """``out += mask_lower * (V Xi^T) + mask_upper * (Xi U) + blockdiag(diag)`` (n, n)."""
        n, N = self.n, self.N
        Xi = fr.Xi
        low = V.reshape(n, 6) @ Xi.T
        low *= self._lower_f
        up = Xi @ U.transpose(0, 2, 1).reshape(n, 6).T
        up *= self._upper_f
        low += up
        if out is not None:
            low += out
        b = low.reshape(N, 4, N, 4)
        idx = np.arange(N)
        b[idx, :, idx, :] += diag
        return low

    def mass_matrix(self, eps):
        """Generalised mass ``M(eps) = J^T Q J`` (n, n; kg, kg m, kg m^2 per strain unit)."""
        st = self.structure
        pts = np.flatnonzero(np.abs(st.point_inertia).sum(axis=(1, 2)) > 0)
        fr = self.frames(eps, 0.0, twists=True)
        G = np.einsum("kab,ij->kaibj", st.point_inertia[pts], np.eye(3)).reshape(len(pts), 12, 12)
        return self.condensed(fr, pts, G)


def chain_of(structure):
    """The :class:`BeamChain` of a structure, built once and kept on it."""
    ch = structure.__dict__.get("_chain")
    if ch is None:
        ch = structure._chain = BeamChain(structure)
    return ch


class LoadModel:
    """Generalised external forces ``F_h(H, *args)`` (12 P,) with block-diagonal derivatives.

    Parameters
    ----------
    H : SX (12 P,) or int
        Free symbol of the stacked point vectors (or just the number of points P when ``F`` is
        None).
    args : list of SX
        Further inputs (parameters, controls, load factor) of ``F``.
    F : SX (12 P,) or None
        Generalised forces (N, N m) as expression of ``H`` and ``args``; ``F_k`` must depend on
        ``h_k`` only (:attr:`block_diagonal` is False otherwise and :class:`StaticTangent` refuses
        it).
    mapped : sequence of ``(points, fun, inputs)``
        Forces of many alike points by one mapped Function: ``fun(h (12), *extra) -> (F_k (12),
        dF_k/dh_k (12x12, dense))`` evaluated at the points ``points`` (indices into the structure's
        points) with ``inputs(*args) -> extra`` (one value per input, repeated for every point, or
        one column per point). Added to ``F``.
    constant : callable ``(*args) -> ndarray (P, 12)`` or None
        Forces independent of ``H`` (e.g. the weight), added to ``F``.
    """

    def __init__(self, H, args, F=None, mapped=(), constant=None):
        self.args = list(args)
        P = self.n_points = H if isinstance(H, (int, np.integer)) else H.numel() // 12
        pts = set()
        self.block_diagonal = True
        rows = cols = np.zeros(0, int)
        if F is not None:
            JF = ca.jacobian(F, H)
            rows, cols = JF.sparsity().get_triplet()
            rows, cols = np.asarray(rows, int), np.asarray(cols, int)
            self.block_diagonal = bool(np.all(rows // 12 == cols // 12))
            pts.update(np.unique(rows // 12).tolist())
            nz = JF.nz[:] if JF.nnz() else ca.SX(0, 1)
            self.function = ca.Function("load_hforce", [H] + self.args, [F, nz])
            self._fast = Buffered(self.function)
        else:
            self.function = self._fast = None
        self._mapped = []
        for points, fun, inputs in mapped:
            points = np.asarray(points, int)
            pts.update(points.tolist())
            self._mapped.append((points, Buffered(fun.map(len(points), "serial")), inputs))
        self.points = np.array(sorted(pts), int)
        where = np.full(P, -1)
        where[self.points] = np.arange(len(self.points))
        self._where = where
        self._scatter = (where[rows // 12], rows % 12, cols % 12)
        self._constant = constant

    def __call__(self, H, *args):
        """``(F (P, 4, 3), G (m, 12, 12))``: forces and ``dF_k/dh_k`` at :attr:`points`."""
        G = np.zeros((len(self.points), 12, 12))
        if self._fast is not None:
            F, nz = self._fast(H, *args)
            G[self._scatter] = nz
            F = F.reshape(-1, 12)
        else:
            F = np.zeros((self.n_points, 12))
        if self._mapped:
            Hp = np.asarray(H, float).reshape(-1, 12)
            for points, fun, inputs in self._mapped:
                m = len(points)
                extra = [np.broadcast_to(np.asarray(a, float).ravel(), (m,)) if np.size(a) in (1, m)
                         else np.asarray(a, float) for a in inputs(*args)]
                Fm, Gm = fun(Hp[points], *extra)
                F[points] += Fm.reshape(m, 12)
                G[self._where[points]] += Gm.reshape(m, 12, 12).transpose(0, 2, 1)
        if self._constant is not None:
            F += self._constant(*args)
        return F.reshape(-1, 4, 3), G


class StaticTangent:
    """Static residual ``J^T (-F_h) + K (eps - eps0)`` and its exact tangent by chain recursion.

    Parameters
    ----------
    structure : BeamStructure
    loads : LoadModel
        External generalised forces (N, N m) as functions of the point vectors.
    root_angle : callable ``args -> float`` or None
        Root pitch (rad, nose up) from the load arguments (default 0).
    names : list of str or None
        Names of the residual equations (the strains), for error messages.
    """

    def __init__(self, structure, loads, root_angle=None, names=None):
        if not loads.block_diagonal:
            raise ValueError("StaticTangent needs loads F_k that depend on h_k only")
        self.structure = structure
        self.names = list(names) if names is not None else None
        self.chain = chain_of(structure)
        self.loads = loads
        self._root_angle = root_angle or (lambda *a: 0.0)
        self._K = structure.stiffness
        self._eps0 = structure.initial_strain

    def forces(self, eps, *args):
        """External generalised forces ``F_h`` (P, 12) at the points for strains ``eps``: per point
        the force (N, body axes) and the three ``M x w_i / 2`` blocks of applied moments (N m)."""
        fr = self.chain.frames(eps, self._root_angle(*args))
        return self.loads(fr.H, *args)[0].reshape(-1, 12)

    def _forces(self, fr, args):
        ch = self.chain
        P, N = ch.n_points, ch.N
        F, G = self.loads(fr.H, *args)
        g = -F                                                         # (P, 4, 3) blocks f, m_a
        Hm = fr.H.reshape(P, 4, 3)
        Pk = np.matmul(g.transpose(0, 2, 1), Hm).reshape(P, 9)           # sum_b g_b h_b^T
        Floc = ch._agg_points @ g[:, 0, :]
        Ploc = ch._agg_points @ Pk
        Fd, Pd = ch._desc @ Floc, (ch._desc @ Ploc).reshape(N, 3, 3)
        C0 = fr.C0
        gE = np.empty((N, 4, 3))
        gE[:, 0] = np.matmul(Fd[:, None, :], C0)[:, 0]
        Nm = np.matmul(np.matmul(C0.transpose(0, 2, 1), Pd - Fd[:, :, None] * fr.pE[:, None, :]),
                       fr.CE)
        gE[:, 1:4] = Nm.transpose(0, 2, 1)
        gk = np.matmul(g, C0[ch.point_element])
        return np.concatenate([gk, gE]), G

    def residual(self, eps, *args):
        """Static residual (n,) at strains ``eps``: internal minus external virtual work per unit
        strain, ``J^T (-F_h) + K (eps - eps0)`` (N m for extension rows, N m^2 for twist and
        curvature rows); zero at equilibrium."""
        fr = self.chain.frames(eps, self._root_angle(*args))
        gs, _ = self._forces(fr, args)
        return self._r(eps, fr, gs)

    def _r(self, eps, fr, gs):
        S = self.chain.n_slots
        r_slot = np.matmul(gs.reshape(S, 1, 12), fr.D)[:, 0]
        return (self.chain._agg @ r_slot).ravel() + self._K @ (np.asarray(eps, float).ravel() - self._eps0)

    def residual_and_jacobian(self, eps, *args):
        """``(r, dr/deps)`` (n,), (n, n) at strains ``eps``: the residual of :meth:`residual` and
        its exact tangent stiffness (elastic + geometric + load stiffness, unsymmetric with
        aerodynamic or follower loads), equal to ``casadi.jacobian`` of the SX residual to
        round-off."""
        ch = self.chain
        N, S = ch.N, ch.n_slots
        fr = ch.frames(eps, self._root_angle(*args), twists=True)
        gs, G = self._forces(fr, args)
        r = self._r(eps, fr, gs)
        gflat = gs.reshape(S, 12)
        Hs = (ch._agg @ ch.slot_hessians(fr, gflat).reshape(S, 16)).reshape(N, 4, 4)
        Db = fr.D.reshape(S, 4, 3, 4).transpose(0, 1, 3, 2)              # (S, b, c, 3)
        qloc = np.cross(Db, gs[:, :, None, :]).sum(axis=1)                # (S, c, 3)
        qloc = (ch._agg @ qloc.reshape(S, 12)).reshape(N, 4, 3)
        q = np.matmul(qloc, fr.C0.transpose(0, 2, 1))                    # d(moment)/d eps_j
        if len(self.loads.points):
            V, U, diag = ch._condense(fr, self.loads.points, -G)
        else:
            V, U, diag = np.zeros((N, 4, 6)), np.zeros((N, 6, 4)), np.zeros((N, 4, 4))
        V = V.copy()
        V[:, :, 3:6] += q
        U = U.copy()
        U[:, 3:6, :] += q.transpose(0, 2, 1)
        return r, ch._assemble(fr, V, U, diag + Hs, out=self._K)

    def jacobian(self, eps, *args):
        """Tangent stiffness ``dr/deps`` (n, n) at strains ``eps`` (see :meth:`residual_and_jacobian`)."""
        return self.residual_and_jacobian(eps, *args)[1]
