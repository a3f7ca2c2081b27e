"""Control-law synthesis on named state-space models, and closing the laws around the plant.

Every controller is a python-control ``StateSpace`` with named signals, in perturbation variables
about the plant's operating point (SI units, rad):

* inputs: the command signals (``<signal>_cmd``, the commanded change of ``<signal>``) followed by
  the measurements (plant state or output names);
* outputs: the plant's control names (e.g. ``elevator``, ``flap_cmd``); ``u = C_c x_c + D_c [r; y]``
  is the control *added* to the trim value, every feedback sign is inside the controller;
* attributes ``gain`` (the LQR gain on the design states), ``design`` (what was designed, weights,
  closed-loop poles) and ``commands`` / ``measurements`` (the input names by role).

So :func:`close_loop` (python-control ``interconnect``, by signal name) closes any of them around a
linear plant, and :func:`simulate_closed_loop` around the NONLINEAR model with :func:`aerotrim.simulate`
(the controller's states are added to a copy of the model, see :func:`closed_loop_model`).

Designs:

* :func:`lqr`: ``min int x^T Q x + u^T R u dt`` on the plant, ``u = -K x``;
* :func:`lqr_tracking`: LQR with integral action: the plant is augmented with
  ``x_i' = r - y_t`` for each tracked signal (state or output), ``u = -K_x x - K_i x_i`` (zero
  steady-state error to a step command; Stevens & Lewis, *Aircraft Control and Simulation*, 5.5);
* :func:`model_following`: explicit model following: a reference model ``x_m' = A_m x_m + B_m r``,
  ``y_m = C_m x_m`` is part of the controller and the LQR on ``[x; x_m; x_i]`` weights the error
  ``e = y_t - y_m`` (and its integral) so the closed loop responds like the reference model (seed 002,
  Babcock, model-following block diagram); :func:`second_order_reference` builds the reference
  ``omega^2 / (s^2 + 2 zeta omega s + omega^2)``;
* :func:`mixed_sensitivity`: H-infinity mixed-sensitivity ``|| [W1 S; W2 K S; W3 T] ||_inf < gamma``
  (python-control ``mixsyn``, which needs the optional ``slycot``), for flutter suppression and
  gust-load alleviation.
"""

from __future__ import annotations

from types import SimpleNamespace

import casadi as ca
import numpy as np
import scipy.linalg

from ..errors import InputError

__all__ = ["lqr", "lqr_tracking", "model_following", "second_order_reference",
           "mixed_sensitivity", "close_loop", "with_state_outputs", "closed_loop_model",
           "simulate_closed_loop", "step_info", "controller_ss"]


# ---------------------------------------------------------------------------------- helpers
def _plant(plant):
    """``control.StateSpace`` with names from a StateSpace or a Linearization."""
    import control
    from ..linearize import Linearization
    if isinstance(plant, Linearization):
        return plant.statespace()
    if isinstance(plant, control.StateSpace):
        return plant
    raise InputError("plant", type(plant).__name__, "a python-control StateSpace or a Linearization")


def with_state_outputs(plant):
    """The plant with every state appended as an output of the same name (unless it already is one)."""
    import control
    P = _plant(plant)
    outs = list(P.output_labels)
    states = list(P.state_labels)
    add = [i for i, s in enumerate(states) if s not in outs]
    n = P.nstates
    C = np.vstack([np.asarray(P.C), np.eye(n)[add]])
    D = np.vstack([np.asarray(P.D), np.zeros((len(add), P.ninputs))])
    return control.ss(P.A, P.B, C, D, states=states, inputs=list(P.input_labels),
                      outputs=outs + [states[i] for i in add], name=P.name)


def _select(P, states, inputs):
    """``(A, B, state indices, input indices)`` of a state/input subset of the plant."""
    snames, inames = list(P.state_labels), list(P.input_labels)
    states = snames if states is None else list(states)
    inputs = inames if inputs is None else list(inputs)
    for s in states:
        if s not in snames:
            raise InputError("state", s, f"one of the plant states {snames}")
    for u in inputs:
        if u not in inames:
            raise InputError("input", u, f"one of the plant inputs {inames}")
    si = [snames.index(s) for s in states]
    ui = [inames.index(u) for u in inputs]
    A, B = np.asarray(P.A), np.asarray(P.B)
    return A[np.ix_(si, si)], B[np.ix_(si, ui)], states, inputs, si


def _weight(W, names, what):
    """Weight matrix from an array, a scalar, or a dict ``{name: weight}`` (others zero)."""
    n = len(names)
    if isinstance(W, dict):
        M = np.zeros((n, n))
        for k, v in W.items():
            if k not in names:
                raise InputError(f"{what} weight", k, f"one of {names}")
            M[names.index(k), names.index(k)] = float(v)
        return M
    M = np.asarray(W, float)
    if M.ndim == 0:
        return float(M) * np.eye(n)
    if M.ndim == 1:
        M = np.diag(M)
    if M.shape != (n, n):
        raise InputError(f"{what} weight", M.shape, f"({n}, {n}) for {names}")
    return M


def _signal_row(P, name):
    """``(c, d)`` rows giving a tracked signal (a state or an output of the plant)."""
    outs, states = list(P.output_labels), list(P.state_labels)
    if name in states:
        c = np.zeros(P.nstates)
        c[states.index(name)] = 1.0
        return c, np.zeros(P.ninputs)
    if name in outs:
        i = outs.index(name)
        return np.asarray(P.C)[i].copy(), np.asarray(P.D)[i].copy()
    raise InputError("tracked signal", name, f"a plant state or output ({states + outs})")


def _care(A, B, Q, R, N=None):
    X = scipy.linalg.solve_continuous_are(A, B, Q, R, s=N)
    K = np.linalg.solve(R, B.T @ X + (0 if N is None else N.T))
    return K, X


def controller_ss(A, B, C, D, states, inputs, outputs, name, **attrs):
    """A named controller ``StateSpace`` carrying ``attrs`` as attributes."""
    import control
    nx = np.shape(A)[0]
    A = np.zeros((0, 0)) if nx == 0 else A
    K = control.ss(A, np.asarray(B).reshape(nx, len(inputs)), np.asarray(C).reshape(len(outputs), nx),
                   np.asarray(D).reshape(len(outputs), len(inputs)), states=list(states),
                   inputs=list(inputs), outputs=list(outputs), name=name)
    for k, v in attrs.items():
        setattr(K, k, v)
    return K


# ---------------------------------------------------------------------------------- LQR
def lqr(plant, Q, R, *, states=None, inputs=None, name="lqr"):
    """LQR state feedback ``u = -K x`` minimising ``int (x^T Q x + u^T R u) dt``.

    Parameters
    ----------
    plant : StateSpace or Linearization
    Q, R : array, scalar or dict
        Weights; a dict ``{name: weight}`` sets diagonal entries (others 0), e.g. Bryson's rule
        ``1 / max_value^2``.
    states, inputs : list of str, optional
        Design on this subset (default all states and inputs).

    Returns
    -------
    control.StateSpace
        Static gain: inputs the ``states`` (measurements), outputs the ``inputs`` (controls),
        ``D = -K``; attributes ``gain`` (K), ``design`` (closed-loop poles, Riccati solution).
    """
    P = _plant(plant)
    A, B, states, inputs, _ = _select(P, states, inputs)
    Qm, Rm = _weight(Q, states, "Q"), _weight(R, inputs, "R")
    K, X = _care(A, B, Qm, Rm)
    poles = np.linalg.eigvals(A - B @ K)
    return controller_ss(np.zeros((0, 0)), np.zeros((0, len(states))), np.zeros((len(inputs), 0)),
                         -K, [], states, inputs, name, gain=K, commands=[], measurements=states,
                         design={"method": "lqr", "Q": Qm, "R": Rm, "poles": poles, "riccati": X})


def lqr_tracking(plant, track, Q, R, Qi, *, states=None, inputs=None, name="lqr_tracker"):
    """LQR tracker with integral action.

    The design model is the plant augmented with one integrator per tracked signal,
    ``x_i' = r - y_t`` (``y_t = c x + d u``, a state or an output), and the LQR on ``[x; x_i]`` with
    weights ``blkdiag(Q, Qi)``, ``R`` gives ``u = -K_x x - K_i x_i``: a step in ``r`` is followed
    with zero steady-state error.

    Parameters
    ----------
    track : list of str
        Tracked signals (plant states or outputs); the commands are named ``<signal>_cmd``.
    Q, R : weights on the design states and inputs (see :func:`lqr`).
    Qi : weights on the integrator states (array, scalar or ``{signal: weight}``).

    Returns
    -------
    control.StateSpace
        States ``int_<signal>``; inputs ``<signal>_cmd`` then the design states; outputs the controls.
    """
    P = _plant(plant)
    A, B, states, inputs, si = _select(P, states, inputs)
    track = [track] if isinstance(track, str) else list(track)
    rows = [_signal_row(P, t) for t in track]
    ui = [list(P.input_labels).index(u) for u in inputs]
    Ct = np.array([c for c, _ in rows]).reshape(len(track), -1)
    Dt = np.array([d for _, d in rows]).reshape(len(track), -1)
    others = [j for j in range(P.nstates) if j not in si]
    if np.any(np.abs(Ct[:, others]) > 0):
        raise InputError("tracked signals", track, f"signals of the design states {states}")
    Ct, Dt = Ct[:, si], Dt[:, ui]
    nt, n, m = len(track), len(states), len(inputs)
    Aa = np.block([[A, np.zeros((n, nt))], [-Ct, np.zeros((nt, nt))]])
    Ba = np.vstack([B, -Dt])
    Qa = scipy.linalg.block_diag(_weight(Q, states, "Q"), _weight(Qi, track, "Qi"))
    Rm = _weight(R, inputs, "R")
    K, X = _care(Aa, Ba, Qa, Rm)
    Kx, Ki = K[:, :n], K[:, n:]
    # x_i' = r - Ct x - Dt u,  u = -Kx x - Ki x_i
    cmds = [f"{t}_cmd" for t in track]
    Ac = Dt @ Ki
    Bc = np.hstack([np.eye(nt), -Ct + Dt @ Kx])
    Cc, Dc = -Ki, np.hstack([np.zeros((m, nt)), -Kx])
    poles = np.linalg.eigvals(Aa - Ba @ K)
    return controller_ss(Ac, Bc, Cc, Dc, [f"int_{t}" for t in track], cmds + states, inputs, name,
                         gain=K, commands=cmds, measurements=states,
                         design={"method": "lqr_tracking", "track": track, "Q": Qa, "R": Rm,
                                 "poles": poles, "riccati": X})


def second_order_reference(omega, zeta, signal, name="reference"):
    """Reference model ``y_m / r = omega^2 / (s^2 + 2 zeta omega s + omega^2)``.

    States ``<signal>_ref`` and ``<signal>_ref_rate``; input ``<signal>_cmd``; output ``<signal>_ref``.
    ``omega`` in rad/s, ``zeta`` dimensionless (overshoot ``exp(-pi zeta / sqrt(1 - zeta^2))``).
    """
    import control
    if not (omega > 0 and zeta > 0):
        raise InputError("reference model (omega, zeta)", (omega, zeta), "positive values")
    A = np.array([[0.0, 1.0], [-omega ** 2, -2 * zeta * omega]])
    B = np.array([[0.0], [omega ** 2]])
    return control.ss(A, B, [[1.0, 0.0]], [[0.0]], states=[f"{signal}_ref", f"{signal}_ref_rate"],
                      inputs=[f"{signal}_cmd"], outputs=[f"{signal}_ref"], name=name)


def model_following(plant, reference, follow, Qe, R, *, Q=None, Qi=None, states=None, inputs=None,
                    name="model_follower"):
    """Explicit LQR model following: the plant's ``follow`` signals track a reference model.

    Parameters
    ----------
    reference : control.StateSpace
        Stable reference model driven by the commands (its inputs), one output per followed signal
        (e.g. :func:`second_order_reference`).
    follow : list of str
        Plant signals (states or outputs of the design states) following the reference outputs, in
        order.
    Qe : weight on the following error ``e = y_t - y_m`` (array, scalar or ``{signal: w}``).
    R : weight on the controls.
    Q : optional weight on the plant's design states (regulates the rest of the motion).
    Qi : optional weight on the integral of the error (integral action: zero steady-state error).

    Returns
    -------
    control.StateSpace
        The controller holds the reference model and the error integrators: states
        ``<reference states>`` + ``int_<signal>``; inputs the reference inputs (commands) then the
        design states; outputs the controls. ``u = -K_x x - K_m x_m - K_i x_i``.
    """
    import control
    P = _plant(plant)
    A, B, states, inputs, si = _select(P, states, inputs)
    follow = [follow] if isinstance(follow, str) else list(follow)
    if not isinstance(reference, control.StateSpace) or reference.noutputs != len(follow):
        raise InputError("reference", getattr(reference, "noutputs", None),
                         f"a StateSpace with {len(follow)} outputs (one per followed signal)")
    Am, Bm, Cm, Dm = (np.asarray(M) for M in (reference.A, reference.B, reference.C, reference.D))
    if np.any(np.linalg.eigvals(Am).real >= 0):
        raise InputError("reference model poles", np.linalg.eigvals(Am).tolist(), "all stable")
    if np.any(Dm != 0):
        raise InputError("reference model D", Dm.tolist(), "zero (a strictly proper reference)")
    ui = [list(P.input_labels).index(u) for u in inputs]
    rows = [_signal_row(P, t) for t in follow]
    Ct = np.array([c for c, _ in rows])[:, si]
    Dt = np.array([d for _, d in rows])[:, ui]
    n, m, nm, nf = len(states), len(inputs), Am.shape[0], len(follow)
    ni = nf if Qi is not None else 0
    # augmented design state z = [x; x_m; x_i], error e = Ct x - Cm x_m + Dt u
    Ce = np.hstack([Ct, -Cm, np.zeros((nf, ni))])
    Aa = scipy.linalg.block_diag(A, Am, np.zeros((ni, ni)))
    Ba = np.vstack([B, np.zeros((nm, m)), np.zeros((ni, m))])
    if ni:
        Aa[n + nm:, :] = -Ce[:, :]           # x_i' = -(y_t - y_m): integral of the error
        Ba[n + nm:, :] = -Dt
    We = _weight(Qe, follow, "Qe")
    Qa = Ce.T @ We @ Ce
    Na = Ce.T @ We @ Dt
    Rm = _weight(R, inputs, "R") + Dt.T @ We @ Dt
    if Q is not None:
        Qa[:n, :n] += _weight(Q, states, "Q")
    if ni:
        Qa[n + nm:, n + nm:] += _weight(Qi, follow, "Qi")
    K, X = _care(Aa, Ba, Qa, Rm, Na)
    Kx, Km, Ki = K[:, :n], K[:, n:n + nm], K[:, n + nm:]
    # controller state xc = [x_m; x_i]; inputs [r; x]
    cmds = list(reference.input_labels)
    nr = len(cmds)
    Ac = np.zeros((nm + ni, nm + ni))
    Ac[:nm, :nm] = Am
    Bc = np.zeros((nm + ni, nr + n))
    Bc[:nm, :nr] = Bm
    if ni:
        # x_i' = -(Ct x + Dt u) + Cm x_m with u = -Kx x - Km x_m - Ki x_i
        Ac[nm:, :nm] = Cm + Dt @ Km
        Ac[nm:, nm:] = Dt @ Ki
        Bc[nm:, nr:] = -Ct + Dt @ Kx
    Cc = -np.hstack([Km, Ki])
    Dc = np.hstack([np.zeros((m, nr)), -Kx])
    poles = np.linalg.eigvals(Aa - Ba @ K)
    xnames = list(reference.state_labels) + [f"int_{t}" for t in follow[:ni]]
    return controller_ss(Ac, Bc, Cc, Dc, xnames, cmds + states, inputs, name, gain=K, commands=cmds,
                         measurements=states, reference_model=reference,
                         design={"method": "model_following", "follow": follow, "Q": Qa, "R": Rm,
                                 "poles": poles, "riccati": X})


# ---------------------------------------------------------------------------------- H-infinity
def mixed_sensitivity(plant, W1, W2=None, W3=None, *, measurement=None, control_input=None,
                      name="hinf"):
    """H-infinity mixed-sensitivity controller (python-control ``mixsyn``; needs ``slycot``).

    Minimises ``gamma`` with ``|| [W1 S; W2 K S; W3 T] ||_inf < gamma`` for the negative-feedback
    loop ``u = -K_m y`` around ``y = G u`` (``S = (I + G K_m)^-1``, ``T = G K_m S``).

    Parameters
    ----------
    plant : StateSpace
        Design model (e.g. a balanced-truncation ROM); ``measurement`` and ``control_input`` pick one
        output and one input by name (default: all).
    W1, W2, W3 : StateSpace, transfer function or scalar, optional
        Weights on ``S`` (performance), ``K S`` (control effort: deflection per unit measurement)
        and ``T`` (robustness to multiplicative uncertainty).

    Returns
    -------
    control.StateSpace
        ``u = K y`` with ``K = -K_m`` (the loop's negative sign inside): inputs the measurement
        names, outputs the control names, states ``hinf1..``; attributes ``gamma`` and ``design``.
    """
    import control
    P = _plant(plant)
    outs = list(P.output_labels) if measurement is None else \
        ([measurement] if isinstance(measurement, str) else list(measurement))
    ins = list(P.input_labels) if control_input is None else \
        ([control_input] if isinstance(control_input, str) else list(control_input))
    for o in outs:
        if o not in P.output_labels:
            raise InputError("measurement", o, f"one of {list(P.output_labels)}")
    for i in ins:
        if i not in P.input_labels:
            raise InputError("control_input", i, f"one of {list(P.input_labels)}")
    G = P[[list(P.output_labels).index(o) for o in outs], [list(P.input_labels).index(i) for i in ins]]
    G = control.ss(G.A, G.B, G.C, G.D)

    def as_ss(W):
        if W is None:
            return None
        if np.isscalar(W):
            return control.ss([], [], [], np.atleast_2d(float(W)))
        return control.ss(W)
    import warnings
    from threadpoolctl import threadpool_limits
    try:
        # python-control's augw still calls its deprecated connect(); slycot's many small LAPACK
        # calls run ~7x slower with threaded BLAS on a loaded machine (measured 7.4 s vs 1.1 s)
        with warnings.catch_warnings(), threadpool_limits(1):
            warnings.simplefilter("ignore", FutureWarning)
            Km, CL, info = control.mixsyn(G, as_ss(W1), as_ss(W2), as_ss(W3))
    except ImportError as exc:
        raise InputError("slycot", "not installed",
                         "the optional slycot package for H-infinity synthesis: "
                         "pip install 'aerotrim[slycot]'") from exc
    except Exception as exc:  # slycot reports infeasible weights as errors
        raise InputError("H-infinity weights", type(exc).__name__,
                         f"weights with a stabilising solution ({str(exc).splitlines()[0]})") from None
    gamma = float(info[0])
    nk = Km.nstates
    return controller_ss(np.asarray(Km.A), np.asarray(Km.B), -np.asarray(Km.C), -np.asarray(Km.D),
                         [f"{name}{i + 1}" for i in range(nk)], outs, ins, name, gamma=gamma,
                         commands=[], measurements=outs,
                         design={"method": "mixed_sensitivity", "gamma": gamma,
                                 "closed_loop_poles": np.linalg.eigvals(np.asarray(CL.A))})


# ---------------------------------------------------------------------------------- closing loops
def close_loop(plant, controller, inputs=None, outputs=None, name="closed_loop"):
    """Close ``controller`` around a linear ``plant`` by signal name (python-control ``interconnect``).

    The controller's outputs (control names) are added to the plant inputs of the same name; its
    measurement inputs are the plant outputs or states of the same name (states are appended as
    outputs where needed); its command inputs stay external. ``inputs`` default to the commands and
    the plant inputs the controller does not drive; ``outputs`` to all plant outputs and the controls.
    """
    import control
    P = with_state_outputs(plant)
    K = controller
    commands = _commands(K, list(P.output_labels))
    driven = list(K.output_labels)
    for u in driven:
        if u not in P.input_labels:
            raise InputError("controller output", u, f"a plant input ({list(P.input_labels)})")
    free = [u for u in P.input_labels if u not in driven]
    # a summing junction per driven input keeps external access: plant input = controller + external
    sums = [control.summing_junction(inputs=[f"{u}_ctrl", f"{u}_ext"], output=u, name=f"sum_{u}")
            for u in driven]
    Kr = control.ss(K.A, K.B, K.C, K.D, states=list(K.state_labels), inputs=list(K.input_labels),
                    outputs=[f"{u}_ctrl" for u in driven], name="controller")
    Pn = control.ss(P.A, P.B, P.C, P.D, states=list(P.state_labels), inputs=list(P.input_labels),
                    outputs=list(P.output_labels), name="plant")
    inplist = commands + free + [f"{u}_ext" for u in driven] if inputs is None else list(inputs)
    n_plant_out = plant.noutputs if hasattr(plant, "noutputs") else len(P.output_labels)
    outlist = list(P.output_labels)[:n_plant_out] + [f"{u}_ctrl" for u in driven] \
        if outputs is None else list(outputs)
    sysl = [Pn, Kr] + sums
    return control.interconnect(sysl, inplist=inplist, outlist=outlist, inputs=list(inplist),
                                outputs=[o.split(".")[-1] for o in outlist], name=name,
                                check_unused=False, warn_duplicate=False)


def _commands(K, measurable):
    """Command inputs of a controller: its ``commands`` attribute, or (a controller read from a
    file) the inputs that are not measurable plant signals; the rest must be measurable."""
    cmds = getattr(K, "commands", None)
    if cmds is None:
        cmds = [i for i in K.input_labels if i not in measurable]
    cmds = list(cmds)
    for y in K.input_labels:
        if y not in cmds and y not in measurable:
            raise InputError("controller input", y, f"a plant output or state ({measurable})")
    return cmds


def closed_loop_model(model, op, controller, name=None):
    """The nonlinear model with the (linear) controller's states added, for :func:`aerotrim.simulate`.

    The model is copied (:func:`aerotrim.compose.connect` of the one part), the controller states
    ``x_c`` are added as states (prefixed ``ctrl_``) and its commands as controls, with
    ``x_c' = A_c x_c + B_c [r; y - y_op]`` where ``y`` are the measured plant states. Returns
    ``(closed_model, start, law)``: ``law(t, x)`` gives the whole control vector
    ``u = u_op + C_c x_c + D_c [r; y - y_op]`` (CasADi-compatible, so it is integrated exactly) and
    ``start`` the trim with zero controller states.

    ``commands`` are set through ``law.commands = {"theta_cmd": f(t)}`` (default 0) before simulating
    or with :func:`simulate_closed_loop`.
    """
    from ..compose import connect
    K = controller
    cmds = _commands(K, list(model.state_names))
    meas = [s for s in K.input_labels if s not in cmds]
    for u in K.output_labels:
        if u not in model.control_names:
            raise InputError("controller output", u, f"a control of model {model.name}")
    m = connect([model], name=name or f"{model.name}_closed_loop", auto=False)
    Ac, Bc, Cc, Dc = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
    nc = Ac.shape[0] if Ac.size else 0
    xc = [m.state(f"ctrl_{s}", description="controller state") for s in K.state_labels]
    r = [m.control(c, description="command (change from trim)") for c in cmds]
    x0 = np.asarray(op.x, float)
    y0 = np.array([x0[model.state_index(s)] for s in meas])
    dy = [m.expr(s) - y0[i] for i, s in enumerate(meas)]
    vin = ca.vertcat(*(r + dy))
    if nc:
        xcv = ca.vertcat(*xc)
        der = ca.mtimes(ca.DM(Ac), xcv) + ca.mtimes(ca.DM(Bc), vin)
        for i, s in enumerate(xc):
            m.set_der(s, der[i])
    start = SimpleNamespace(
        x=np.concatenate([x0, np.zeros(nc)]),
        u=np.array([op.u[model.control_index(c)] if c in model.control_names else 0.0
                    for c in m.control_names]),
        p=np.asarray(getattr(op, "p", model.parameter_values), float))
    u0 = start.u
    names = m.control_names
    ci = [names.index(u) for u in K.output_labels]
    ri = [names.index(c) for c in cmds]
    mi = [m.state_index(s) for s in meas]
    ki = [m.state_index(f"ctrl_{s}") for s in K.state_labels]

    def law(t, x):
        rv = [law.commands.get(c, 0.0) for c in cmds]
        rv = [f(t) if callable(f) else f for f in rv]
        v = ca.vertcat(*(rv + [x[j] - y0[i] for i, j in enumerate(mi)]))
        du = ca.mtimes(ca.DM(Dc), v)
        if nc:
            du = du + ca.mtimes(ca.DM(Cc), ca.vertcat(*[x[j] for j in ki]))
        u = [u0[j] for j in range(len(u0))]
        for k, j in enumerate(ci):
            u[j] = u[j] + du[k]
        for k, j in enumerate(ri):
            u[j] = rv[k]
        return ca.vertcat(*u)

    law.commands = {}
    return m, start, law


def simulate_closed_loop(model, op, controller, t_final, commands=None, **kw):
    """Simulate the NONLINEAR ``model`` from ``op`` with ``controller`` in the loop.

    ``commands`` maps command names (``theta_cmd``, changes from trim in SI units) to numbers or
    CasADi-compatible functions of time; other keywords go to :func:`aerotrim.simulate`
    (``disturbances``, ``points``, ``method``, ...). Returns the :class:`SimulationResult` of the
    closed-loop model (plant states, ``ctrl_*`` states, controls).
    """
    from ..simulate import simulate
    m, start, law = closed_loop_model(model, op, controller)
    known = _commands(controller, list(model.state_names))
    for c in commands or {}:
        if c not in known:
            raise InputError("command", c, f"one of {known}")
    law.commands = dict(commands or {})
    return simulate(m, start, t_final, controls=law, **kw)


def step_info(t, y, final=None, settle=0.02):
    """Overshoot (fraction of the final change), 2 % settling time (s) and 10-90 % rise time (s)
    of a step response ``y(t)`` starting at ``y[0]``."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    y = y - y[0]
    yf = y[-1] if final is None else float(final)
    if yf == 0:
        raise InputError("step response", "zero final change", "a response that moves")
    yn = y / yf
    overshoot = max(0.0, float(np.max(yn)) - 1.0)
    outside = np.nonzero(np.abs(yn - 1.0) > settle)[0]
    ts = float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < len(t) else \
        (float(t[0]) if not outside.size else float("inf"))
    try:
        t10 = float(t[np.nonzero(yn >= 0.1)[0][0]])
        t90 = float(t[np.nonzero(yn >= 0.9)[0][0]])
        rise = t90 - t10
    except IndexError:
        rise = float("inf")
    return {"overshoot": overshoot, "settling_time": ts, "rise_time": rise, "final": float(yf)}
