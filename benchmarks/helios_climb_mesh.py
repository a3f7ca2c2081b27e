"""Benchmark: which collocation mesh resolves the Helios climb to a re-simulation defect of 1e-6?

``manoeuvres/helios_climb`` is solved by Radau collocation; ``ManoeuvreSolution.verify`` then
re-simulates the optimal controls (piecewise-linear flap and throttle, their rates constant over
each interval) and reports the largest node error in units of each state's scale. This script
predicts that error for a mesh of N intervals of degree d without solving the NLP: on the model
linearised about the start trim, the same piecewise-linear control history is integrated exactly
(matrix exponential) and by the Radau collocation equations, and the node errors are compared,
for the elastic states (strains and strain rates) and for the rest (rigid body, controls).

The control history is the N = 20, degree-5 solution's (T = 38.19 s): its flap and throttle at the
21 nodes, linear in between; a finer mesh (N a multiple of 20) carries the same function, so the
kinks, which excite the lightly damped torsion and in-plane modes (12-47 rad/s and faster), stay
at the same instants and only the resolution changes. The linear model is a lower bound on the
work: the nonlinear NLP also has to resolve the same modes.

Measured (largest node error in units of the state scales; elastic / rest):

    N   d  elastic   rest          N   d  elastic   rest
   20   5  3.8e-2   2.7e-4       320   7  8.1e-6   5.2e-9
  160   5  1.6e-3   1.4e-6       160   9  3.1e-6   2.7e-9
  640   5  5.3e-6   3.2e-9       320   9  1.8e-6   2.6e-9
 1280   5  3.4e-6   1.5e-9       640   7  2.4e-6   2.1e-9

The rigid-body states reach 1e-6 near N = 160 at degree 5. The elastic states level off at
2-3e-6, in the extension rates: the stiffness-proportional damping C = mu K (mu = 0.01 s) makes
every extension mode overdamped with a slow root at -1/mu = -100 1/s (six of them), which the
kinks excite and a 0.03-0.06 s interval does not resolve to 1e-6. For scale: an Ipopt iteration
of the climb at N = 40, degree 7 (17 000 variables) takes 11.5 s (derivatives 7 s, MUMPS with
METIS 3 s), and it grows linearly in N: N = 320 at degree 9 would cost about 2 minutes per
iteration on this machine.

With smooth controls (``derivative_bound``: the snap, the fourth derivative, is the decision and
the control is three times continuously differentiable, at rest at the start) the same model is
resolved by far coarser meshes: ``--smooth`` integrates the fastest full-throttle ramp such a
control makes (0.37 to 1 in eight equal pieces of snap +-, one or more intervals each; T as
above) exactly and by collocation. Measured:

    N   d  ramp    elastic   rest
   20   5  15.3 s  2.8e-5   1.8e-7
   20   7  15.3 s  1.2e-6   1.4e-8
   20   8  15.3 s  1.7e-7   4.5e-9
   20   9  15.3 s  6.7e-8   5.1e-10
   30   7  10.2 s  4.6e-7   1.8e-8
   40   7   7.6 s  4.1e-7   6.3e-9

The kinks of a piecewise-linear control excite every mode at every node; a snap-bang ramp ends
with its rate, acceleration and jerk at zero, and the modes follow it quasi-statically. Hence the
spec's snap bounds and its N = 20 at degree 9.

Run: python benchmarks/helios_climb_mesh.py [N,d ...] [--smooth]
"""

from __future__ import annotations

import sys

import casadi as ca
import numpy as np
import scipy.linalg as sl

import aerotrim as at
from aerotrim.ocp.stage import Stage

from _common import header

T_SOLVED = 38.18624461222734        # s, the N = 20 degree-5 solution
FLAP = [0.0985, 0.0928, 0.1044, 0.1100, 0.1083, 0.1057, 0.1051, 0.1057, 0.1062, 0.1062, 0.1059,
        0.1056, 0.1055, 0.1057, 0.1058, 0.1047, 0.1023, 0.1020, 0.1071, 0.1103, 0.1027]   # rad
THROTTLE = [0.3739] + [1.0] * 20                                                          # -


def linearised_stage():
    """Scaled (A, B) of the climb's transcription dynamics at the start trim, the state names and
    the columns of B that drive the flap and throttle rates."""
    ocp = at.load("manoeuvres/helios_climb")
    ocp.derivative_bounds.clear()          # flap and throttle rate-limited: their rates drive B
    S = Stage(ocp)
    trim = ocp.start_trim
    x0, u0 = np.asarray(trim.x, float), np.asarray(trim.u, float)
    z0 = np.concatenate([x0, [u0[i] for i in S.rated]])
    v0 = np.array([0.0 if i in S.rated else u0[i] for i in range(S.nu)])
    z, v = ca.MX.sym("z", S.nz), ca.MX.sym("v", S.nv)
    f = S.f(z, v, ocp.parameter_values)
    jac = ca.Function("AB", [z, v], [ca.jacobian(f, z), ca.jacobian(f, v)])
    A, B = (np.array(M) for M in jac(z0, v0))
    s = S.z_scale
    cols = [S.v_names.index("rate of flap"), S.v_names.index("rate of throttle")]
    return A * s[None, :] / s[:, None], B[:, cols] / s[:, None], S.z_names, s


def radau_derivative_matrix(d):
    """Derivative of the Lagrange basis on (0, Radau points) at the Radau points (d x d+1)."""
    tau = np.array([0.0] + ca.collocation_points(d, "radau"))
    D = np.zeros((d, d + 1))
    for l in range(d + 1):
        c = np.poly1d([1.0])
        for m in range(d + 1):
            if m != l:
                c = c * np.poly1d([1.0, -tau[m]]) / (tau[l] - tau[m])
        D[:, l] = c.deriv()(tau[1:])
    return D


def node_errors(A, B, N, d, T=T_SOLVED):
    """Largest |collocation - exact| at the N + 1 nodes, per state (units of its scale)."""
    n = A.shape[0]
    rates = np.diff(np.array([FLAP, THROTTLE]), axis=1) / (T / 20)       # (2, 20) per coarse interval
    h = T / N
    E = sl.expm(np.block([[A, B], [np.zeros((2, n + 2))]]) * h)
    Phi, Gam = E[:n, :n], E[:n, n:]
    D = radau_derivative_matrix(d)
    lu = sl.lu_factor(np.kron(D[:, 1:], np.eye(n)) - h * np.kron(np.eye(d), A))
    ze, zc = np.zeros(n), np.zeros(n)
    err = np.zeros(n)
    for k in range(N):
        w = rates[:, k * 20 // N]
        ze = Phi @ ze + Gam @ w
        zc = sl.lu_solve(lu, -np.kron(D[:, :1], np.eye(n)) @ zc + h * np.tile(B @ w, d))[-n:]
        err = np.maximum(err, np.abs(ze - zc))
    return err


def snap_ramp(N, T=T_SOLVED, rise=THROTTLE[1] - THROTTLE[0]):
    """Throttle snap per interval (N,) of the fastest ramp a snap-limited control makes on N
    intervals of a climb of T s: eight equal pieces (+ - - + - + + -) of ``N // 20`` intervals
    each, scaled to the rise; the ramp time (s)."""
    per = max(N // 20, 1)
    pattern = np.repeat([1.0, -1.0, -1.0, 1.0, -1.0, 1.0, 1.0, -1.0], per)
    tau = pattern.size * T / N
    w = np.zeros(N)
    w[:pattern.size] = pattern * rise * 512.0 / tau ** 4      # rise = snap tau^4 / 512
    return w, tau


def smooth_node_errors(A, B, N, d, T=T_SOLVED):
    """Node errors (units of the scales) of the snap ramp of :func:`snap_ramp`, the throttle a
    chain of four integrators (rate, acceleration, jerk, then the snap decision)."""
    n = A.shape[0]
    Aa = np.zeros((n + 3, n + 3))
    Aa[:n, :n] = A
    Aa[:n, n] = B[:, 1]                    # the throttle's rate drives the model
    Aa[n, n + 1] = Aa[n + 1, n + 2] = 1.0
    Ba = np.zeros((n + 3, 2))
    Ba[n + 2, 1] = 1.0
    w, tau = snap_ramp(N, T)
    h = T / N
    E = sl.expm(np.block([[Aa, Ba], [np.zeros((2, n + 5))]]) * h)
    Phi, Gam = E[:n + 3, :n + 3], E[:n + 3, n + 3:]
    D = radau_derivative_matrix(d)
    na = n + 3
    lu = sl.lu_factor(np.kron(D[:, 1:], np.eye(na)) - h * np.kron(np.eye(d), Aa))
    ze, zc = np.zeros(na), np.zeros(na)
    err = np.zeros(n)
    for k in range(N):
        u = np.array([0.0, w[k]])
        ze = Phi @ ze + Gam @ u
        zc = sl.lu_solve(lu, -np.kron(D[:, :1], np.eye(na)) @ zc + h * np.tile(Ba @ u, d))[-na:]
        err = np.maximum(err, np.abs(ze - zc)[:n])
    return err, tau


def main(meshes, smooth=False):
    header("Helios climb: re-simulation defect of a collocation mesh, linearised model")
    A, B, names, _ = linearised_stage()
    elastic = np.array(["_e" in nm for nm in names])
    print(f"{A.shape[0]} states ({elastic.sum()} elastic); the defect target is 1e-6 of the scale")
    print(f"{'N':>5s} {'d':>2s} {'NLP variables':>14s} {'elastic':>9s} {'rigid, controls':>16s}  worst state")
    if smooth:
        print("smooth throttle (snap decision): the fastest snap-bang ramp 0.37 -> 1 on the mesh")
    for N, d in meshes:
        if smooth:
            err, tau = smooth_node_errors(A, B, N, d)
        else:
            err, tau = node_errors(A, B, N, d), None
        j = int(np.argmax(err))
        ramp = f"  ramp {tau:5.1f} s" if smooth else ""
        print(f"{N:5d} {d:2d} {N * (d + 1) * A.shape[0]:14d} {err[elastic].max():9.2e} "
              f"{err[~elastic].max():16.2e}  {names[j]}{ramp}")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    smooth = "--smooth" in sys.argv
    if args:
        meshes = [tuple(int(a) for a in s.split(",")) for s in args]
    elif smooth:
        meshes = [(20, 5), (20, 7), (20, 8), (20, 9), (40, 5), (40, 7), (80, 5)]
    else:
        meshes = [(20, 5), (40, 5), (80, 5), (160, 5), (320, 5), (640, 5),
                  (40, 7), (80, 7), (160, 7), (320, 7), (80, 9), (160, 9)]
    main(meshes, smooth)
