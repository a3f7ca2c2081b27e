"""Flutter of a free-flying flexible aircraft with chosen rigid-body degrees of freedom held
(seed 001, W. Su / NAST: "Comparison of flutter modes with rigid-body constraints").

    import aerotrim as at
    from aerotrim.aircraft.flexible_flutter import flutter_table, format_table
    ac = at.load("patil_flying_wing")
    free = at.flutter(ac, speeds=(20.0, 36.0, 9))                      # free flight
    clamped = at.flutter(ac, constrain="all", speeds=(20.0, 36.0, 9))   # wind-tunnel clamp
    print(clamped)                     # speed (m/s), frequency (rad/s, Hz), mode, crossings
    print(format_table(flutter_table(ac, (20.0, 36.0, 9))))            # seed 001's four cases

At every speed of the sweep the *free* aircraft is trimmed in level flight (:func:`aerotrim.trim`,
continuation: each trim warm-started from the nearest one already found) and linearised exactly;
the chosen rigid-body degrees of freedom are then held at that trim and the eigenvalues of what
remains are the aeroelastic roots. Every case is therefore trimmed, as in seed 001's table.

Rigid-body degrees of freedom (names of ``constrain``), held at the reference point O of the
aircraft: translations along the Earth axes (the frame of the free stream, as a wind-tunnel
support holds them; level trims fly north), rotations about the body axes (x forward, y right,
z down)::

    surge   v_north (m/s) with north   sway  v_east (m/s) with east   plunge v_up (m/s) with altitude
    roll    p (rad/s)     with phi     pitch q (rad/s)    with theta  yaw    r (rad/s)  with psi

``constrain`` lists the degrees of freedom *held*; ``()`` is free flight and ``"all"`` holds all six
(the aircraft clamped at its trimmed state, the wind-tunnel model of seed 001). Seed 001's four
cases are :data:`SEED001_CASES`.

Holding a degree of freedom, exactly: the linearised equations are the implicit pencil
``F_xdot dx' + F_x dx = 0`` of the model (exact algorithmic Jacobians), one row per state. The
quaternion's unit norm is eliminated as in :func:`aerotrim.linearize` (``dx = T dx_r``, the
dependent state's kinematic row dropped); when an attitude is held the attitude perturbation is
changed to 3-2-1 Euler perturbations ``(dphi, dtheta, dpsi) = T_a dq`` (``T_a`` the exact Jacobian
of the ``phi, theta, psi`` outputs, applied to the columns and, from the left, to the three
attitude kinematic rows). A held degree of freedom then removes the columns of its velocity state
and of its kinematic partner (their perturbations are zero) and the rows of their equations (the
body force or moment equation is carried by the reaction of the support, the kinematic equation
is void); the elastic rows keep their coupling with every free state, in particular the
generalised-mass coupling of strain and body accelerations. Nothing held gives the roots of
:func:`aerotrim.linearize`. When a translation is held, the body velocities ``(u, v, w)`` are first
changed to the Earth velocities of O, ``(v_north, v_east, v_up)`` (the exact right-hand sides of
the position kinematics: the trim's rotation plus the attitude terms), and the three translational
force equations to their components along the Earth axes, so that a held translation removes one
Earth velocity, its position, and the force equation along it. (Holding body-axis velocities with
the pitch free would hold the angle of attack too: the air would turn with the aircraft.)

The constraint acts at O (the Helios and flying-wing problems: the wing centre on the spar), not
at the centre of mass, which the bent wings lift far above O in trim. A free pitch with the
horizontal translation of O held is a pivot at O: its roots are those of a pivoted aircraft, not of
free flight. Measured for the flying wing at 25 m/s: seed 001's "+ pitch and plunge" case has a real
unstable root, +1.30 1/s (+0.12 1/s stiffened x 1e4), which free flight does not have.

Modes are named as :func:`aerotrim.aircraft.flexible.aircraft_modes` does: a mode is *elastic* when
the kinetic energy of its strain rates exceeds that of its body velocities, named after its
dominant strain (``"wing bending 1"``, ``"wing torsion 1"``, ...; numbered by frequency among the
elastic modes of that constrained system); rigid-body modes get flight-mode names (phugoid, short
period, dutch roll, ...). Each mode also carries ``strain_energy_ratio`` (strain over kinetic
energy: near 0 for a flight mode of a stiff aircraft, about 1 for a vibration mode): a very
flexible aircraft has rigid-named modes with much strain energy (body-freedom coupling), and
their crossings are listed for the user to judge.

Flutter is the first *oscillatory elastic* root whose damping ``g = 2 Re(s)/|s|`` crosses
:data:`ONSET` (1e-6), refined by Brent's method on re-trimmed points; extension roots (``EA``
effectively infinite: stiff and undamped, their sign is rounding) are left out. Divergence is a
*real* elastic root crossing zero. Rigid-body roots crossing zero (an unstable phugoid, spiral or a
body-coupled mode) are not flutter: they are listed in :attr:`FlightFlutterResult.rigid_crossings`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from ..aeroelastic.result import FlutterResult
from ..aeroelastic.tracking import check_speeds, damping_g, follow_branches, pick_branch
from ..errors import InputError, TrimError
from ..trim import TrimResult
from .flexible import _ELASTIC_NAMES     # the same names as the linearisation's modes
from ..modes import Mode, ModeTable, _name_flight_modes, _scaling, upper_root

__all__ = ["DOFS", "RIGID_DOFS", "SEED001_CASES", "ConstrainedSystem", "constrained_system",
           "flexible_flutter", "flutter_table", "format_table", "undeformed_state",
           "FlightFlutterResult", "ONSET"]

#: rigid-body degree of freedom -> (velocity state, kinematic partner state after the Euler change
#: and, for translations, the change to Earth velocities)
DOFS = {"surge": ("v_north", "north"), "sway": ("v_east", "east"), "plunge": ("v_up", "altitude"),
        "roll": ("p", "phi"), "pitch": ("q", "theta"), "yaw": ("r", "psi")}
RIGID_DOFS = tuple(DOFS)
#: seed 001's table: (case, held degrees of freedom)
SEED001_CASES = (("fully constrained", RIGID_DOFS),
                 ("+ plunge", ("surge", "sway", "roll", "pitch", "yaw")),
                 ("+ pitch and plunge", ("surge", "sway", "roll", "yaw")),
                 ("free flight", ()))
_BODY = ("u", "v", "w", "p", "q", "r")
_TRANSLATIONS = ("surge", "sway", "plunge")
_BODY_TO_EARTH = {"u": "v_north", "v": "v_east", "w": "v_up"}
#: quaternion names in the model's mode groups -> the Euler names that replace them
_QUAT_TO_EULER = {"q0": (), "q1": ("phi",), "q2": ("theta",), "q3": ("psi",)}


def constraint_set(constrain):
    """The held degrees of freedom as a tuple in :data:`RIGID_DOFS` order.

    ``constrain``: ``"all"``, ``()`` / ``None`` (free flight), one name or an iterable of names of
    :data:`RIGID_DOFS`. Raises :class:`InputError` naming ``constrain``, the value and the names.
    """
    expected = f"'all', () for free flight, or names among {list(RIGID_DOFS)}"
    if constrain is None:
        return ()
    if isinstance(constrain, str):
        constrain = RIGID_DOFS if constrain == "all" else (constrain,)
    try:
        names = list(constrain)
    except TypeError:
        raise InputError("constrain", constrain, expected) from None
    bad = [c for c in names if not (isinstance(c, str) and c in DOFS)]
    if bad:
        raise InputError("constrain", constrain, expected)
    return tuple(d for d in RIGID_DOFS if d in names)


@dataclass
class ConstrainedSystem:
    """The linearised aircraft with some rigid-body degrees of freedom held: ``dx' = A dx``.

    Attributes
    ----------
    A : ndarray (n, n)
        System matrix (1/s) on :attr:`state_names` (SI units, rad).
    state_names, units : list of str
        Remaining states (attitude as ``phi, theta, psi`` when an attitude is held).
    held : tuple of str
        Held degrees of freedom (names of :data:`RIGID_DOFS`).
    removed : list of str
        States removed by the constraints.
    mass : ndarray
        Generalised mass (N, N m per unit acceleration) of (strain accelerations, body
        accelerations) at the trim, for the kinetic-energy split of the modes.
    op : TrimResult
        The trim it is linearised about.
    groups : dict
        Mode groups of the remaining states (for flight-mode names).
    """

    A: np.ndarray
    state_names: list
    units: list
    held: tuple
    removed: list
    mass: np.ndarray
    op: object
    groups: dict
    aircraft: object = None
    #: (3, n) map from the remaining states to the body velocities (du, dv, dw) when translations
    #: are held in Earth axes (their velocity states are then v_north, v_east, v_up); else None
    body_velocity: np.ndarray = None

    @property
    def eigenvalues(self):
        """Eigenvalues of A (1/s)."""
        return np.linalg.eigvals(self.A)

    def modes(self):
        """:class:`aerotrim.modes.ModeTable` of the constrained system, named; every mode carries
        ``kind`` (``"elastic"`` or ``"rigid"``) and ``raw`` (its eigenvector in SI units)."""
        return _named_modes(self)


_EULER = ("phi", "theta", "psi")


def _jacobians(aircraft):
    """CasADi Function ``(xdot, x, u, p) -> (F_xdot, F_x, G, h_x of phi, theta, psi)``: the blocks
    this analysis needs, cached on the model.

    ``F_xdot`` and ``F_x`` come from the model's own residual Jacobians when it has them
    (``aircraft.residual_jacobian()``, shared with the trim's Newton), else from a full
    :func:`aerotrim.linearize.jacobians` already built (after an ``at.linearize``), else from a
    Jacobian of the residual built here (no control, parameter, disturbance or output blocks:
    about 40 % less build time than the full one). ``G`` (invariants) and the Euler-angle rows
    are small and differentiated here.
    """
    import casadi as ca
    cache = aircraft._cache
    if "flutter_jacobians" in cache:
        return cache["flutter_jacobians"]
    xd, x, u, p = aircraft.xdot, aircraft.x, aircraft.u, aircraft.p
    y = aircraft.outputs_implicit(xd, x, u, p)
    h = ca.vertcat(*[y[aircraft.output_names.index(s)] for s in _EULER])
    small = [ca.jacobian(aircraft.invariants(x), x), ca.jacobian(h, x)]
    own = getattr(aircraft, "residual_jacobian", None)
    if own is None and "jacobians" not in cache:
        F = aircraft.residual(xd, x, u, p)
        fn = ca.Function("flutter_jacobians", [xd, x, u, p],
                         [ca.jacobian(F, xd), ca.jacobian(F, x)] + small)
    else:
        kin = ca.Function("flutter_kinematics", [xd, x, u, p], small)
        args = [ca.MX.sym(k, n) for k, n in (("xdot", aircraft.nx), ("x", aircraft.nx),
                                              ("u", aircraft.nu), ("p", aircraft.npar))]
        blocks = own()(*args)[0:2] if own is not None else cache["jacobians"](*args)[0:2]
        fn = ca.Function("flutter_jacobians", args, list(blocks) + list(kin(*args)))
    cache["flutter_jacobians"] = fn
    return fn


def constrained_system(aircraft, op, constrain=()):
    """Exact linearisation of ``aircraft`` about the trim ``op`` with ``constrain`` held.

    See the module docstring for how a degree of freedom is held. Returns a
    :class:`ConstrainedSystem`.
    """
    from ..linearize import _invariant_reduction
    held = constraint_set(constrain)
    names = list(aircraft.state_names)
    nx = len(names)
    E, F, G, hx = (np.array(b, float) for b in _jacobians(aircraft)(op.xdot, op.x, op.u, op.p))
    G = G.reshape(-1, nx)
    if np.any(np.abs(E).max(axis=0) == 0.0):
        raise InputError("aircraft", aircraft.name, "a flexible aircraft whose every state "
                         "derivative appears in its equations")
    # unscaled generalised mass of (strain accelerations, body accelerations): rows of F_xdot
    mass_names = [s + "_dot" for s in aircraft.strain_names] + list(_BODY)
    mi = [names.index(s) for s in mass_names]
    scale = np.array([aircraft._row_unscale[s] for s in mass_names])
    M = scale[:, None] * E[np.ix_(mi, mi)]
    # unit quaternion norm: dx = T dx_r, the dependent state's (kinematic) row dropped
    T, keep, _ = _invariant_reduction(G, nx)
    E, F = E[keep] @ T, F[keep] @ T
    names_r = [names[i] for i in keep]
    groups = {k: tuple(v) for k, v in aircraft.mode_groups.items()}
    attitude_held = any(d in held for d in ("roll", "pitch", "yaw"))
    quat = [s for s in ("q1", "q2", "q3") if s in names_r]
    if attitude_held and aircraft.flight.attitude == "quaternion":
        # Euler perturbations (dphi, dtheta, dpsi) = T_a dq_r: columns by T_a^-1, rows by T_a
        att = [names_r.index(s) for s in quat]
        Ta = (hx.reshape(3, nx) @ T)[:, att]
        S, L = np.eye(len(names_r)), np.eye(len(names_r))
        S[np.ix_(att, att)] = np.linalg.inv(Ta)
        L[np.ix_(att, att)] = Ta
        E, F = L @ E @ S, L @ F @ S
        for i, s in zip(att, ("phi", "theta", "psi")):
            names_r[i] = s
        groups = {k: tuple(dict.fromkeys(e for s in v for e in _QUAT_TO_EULER.get(s, (s,))))
                  for k, v in groups.items()}
    body_map = None
    if any(d in held for d in _TRANSLATIONS):
        E, F, body_map = _earth_velocities(E, F, names_r)
        groups = {k: tuple(_BODY_TO_EARTH.get(s, s) for s in v) for k, v in groups.items()}
    removed = [s for d in held for s in DOFS[d]]
    idx = [i for i, s in enumerate(names_r) if s not in removed]
    E, F = E[np.ix_(idx, idx)], F[np.ix_(idx, idx)]
    if body_map is not None:
        body_map = body_map[:, idx]
    # row equilibration (the model's rows carry 1/EA, 1/m scalings): no effect on the roots
    d = 1.0 / np.maximum(np.maximum(np.abs(E).max(axis=1), np.abs(F).max(axis=1)), 1e-300)
    A = -sla.lu_solve(sla.lu_factor(d[:, None] * E), d[:, None] * F)
    state_names = [names_r[i] for i in idx]
    units = [aircraft.signal(s).unit if s in names else "rad" for s in state_names]
    return ConstrainedSystem(A, state_names, units, held, removed, M, op, groups, aircraft,
                             body_map)


def _earth_velocities(E, F, names):
    """Change the body velocities ``(u, v, w)`` of the pencil ``E dx' + F dx = 0`` to the Earth
    velocities ``(v_north, v_east, v_up)`` of O, and the three translational body equations to
    their components along the Earth axes (north, east, up), in place of the names in ``names``.

    The Earth velocities are the right-hand sides of the kinematic rows of ``north, east,
    altitude`` (``dV = T_b dv_B + T_o dx_o``: the trim's rotation and the attitude terms), so
    ``dv_B = T_b^-1 (dV - T_o dx_o)`` (columns) and the force rows are combined by ``T_b`` (the
    translational rows share one scale, ``1/m``). Holding a translation then removes an Earth
    velocity and the force equation along it, whose reaction the support carries. Returns
    ``(E, F, body_map)`` with ``body_map`` (3, n) giving ``(du, dv, dw)`` of a state vector."""
    n = len(names)
    iu = [names.index(s) for s in ("u", "v", "w")]
    ik = [names.index(s) for s in ("north", "east", "altitude")]
    Tv = np.empty((3, n))
    for j, i in enumerate(ik):           # row i is the kinematic equation of state i
        others = np.delete(E[i], i)
        if E[i, i] == 0.0 or np.abs(others).max() > 1e-12 * abs(E[i, i]):
            raise InputError("aircraft", names[i], "a kinematic row x' = f(x) for the Earth "
                             "position (to hold a translation in Earth axes)")
        Tv[j] = -F[i] / E[i, i]
    Tb = Tv[:, iu]
    Tb_inv = np.linalg.inv(Tb)
    To = Tv.copy()
    To[:, iu] = 0.0
    S = np.eye(n)
    S[iu, :] = -Tb_inv @ To
    S[np.ix_(iu, iu)] = Tb_inv
    L = np.eye(n)
    L[np.ix_(iu, iu)] = Tb
    for i, s in zip(iu, ("v_north", "v_east", "v_up")):
        names[i] = s
    return L @ E @ S, L @ F @ S, S[iu, :]


def _named_modes(sys):
    """Elastic / rigid split and names (see the module docstring)."""
    ac = sys.aircraft
    names = sys.state_names
    lam, V = np.linalg.eig(sys.A)
    speed = float(sys.op.outputs.get("airspeed", 1.0))
    n = len(ac.strain_names)
    pos = {s: i for i, s in enumerate(names)}
    i_rate = [pos[s + "_dot"] for s in ac.strain_names]
    i_eps = [pos[s] for s in ac.strain_names]
    jb = [j for j, s in enumerate(_BODY) if s in pos or (j < 3 and sys.body_velocity is not None)]
    K = np.diag(ac.structure.stiffness)
    kinds = np.array([nm.rsplit("_", 1)[1] for nm in ac.strain_names])
    M = sys.mass
    i_m = list(range(n)) + [n + j for j in jb]          # rows of M: strain rates, free body
    Mf = M[np.ix_(i_m, i_m)]
    # kinetic energies of the strain rates alone, the body velocities alone, the whole motion;
    # strain energy in total and by kind (columns: modes)
    Ve, Vx = V[i_rate], V[i_eps]
    Vb = np.vstack([sys.body_velocity[j] @ V if j < 3 and sys.body_velocity is not None
                    else V[pos[_BODY[j]]] for j in jb]) if jb else np.zeros((0, V.shape[1]))
    quad = lambda X, Q: np.real(np.einsum("im,ij,jm->m", X.conj(), Q, X))
    t_el = quad(Ve, M[:n, :n])
    t_rb = quad(Vb, M[n:, n:][np.ix_(jb, jb)]) if jb else np.zeros(len(lam))
    t_all = quad(np.vstack([Ve, Vb]), Mf)
    e2 = K[:, None] * np.abs(Vx) ** 2
    u_kind = {kd: e2[kinds == kd].sum(axis=0) for kd in _ELASTIC_NAMES}
    u_all = e2.sum(axis=0)
    rigid, elastic = [], []
    for i in np.argsort(np.abs(lam)):
        l = upper_root(lam[i])
        if l is None:
            continue
        raw = V[:, i]
        v = raw * _scaling(sys.units, l, speed) if abs(l) > 1e-9 else raw.copy()
        k = int(np.argmax(np.abs(v)))
        v = v / v[k] if abs(v[k]) > 0 else v
        mode = Mode("", l, v, list(names))
        mode.raw = raw
        # strain energy over kinetic energy of the mode (about 1 for a vibration mode in vacuo)
        mode.strain_energy_ratio = float(u_all[i] / max(t_all[i], 1e-300))
        if abs(l) > 1e-9 and t_el[i] > t_rb[i]:
            mode.kind = "elastic"
            mode.strain_kind = max(_ELASTIC_NAMES, key=lambda kd: u_kind[kd][i])
            elastic.append(mode)
        else:
            mode.kind, mode.strain_kind = "rigid", None
            rigid.append(mode)
    _name_flight_modes(rigid, sys.groups, 1e-9)
    count = {}
    for mode in sorted(elastic, key=lambda m: m.natural_frequency):
        count[mode.strain_kind] = count.get(mode.strain_kind, 0) + 1
        mode.name = f"{_ELASTIC_NAMES[mode.strain_kind]} {count[mode.strain_kind]}"
    return ModeTable(sorted(rigid + elastic, key=lambda m: m.natural_frequency))


def undeformed_state(aircraft, speed, altitude=0.0, parameters=None, controls=None, tol=1e-9):
    """The undeformed aircraft in straight and level flight at zero angle of attack, as an
    operating point (a :class:`~aerotrim.trim.TrimResult`, not trimmed).

    Strains at their initial (undeformed) values, rates and inflow zero, ``u = speed`` (m/s), level
    attitude, ``altitude`` (m), the controls zero unless given. It is an equilibrium only where
    nothing loads the aircraft: gravity off (``parameters={"g": 0.0}``), no drag (``cd0 = 0``),
    no camber or flap: then it is the clamped-wing reference state of a linear flutter analysis.
    Raises :class:`InputError` when a model equation is not satisfied there (residual > ``tol``,
    the model's row scaling).
    """
    from ..conditions import LevelFlight
    x = aircraft.state_vector({"u": float(speed), "altitude": float(altitude)})
    u = aircraft.control_vector({c: 0.0 for c in aircraft.control_names})
    u = aircraft.control_vector(controls or {}, base=u)
    p = aircraft.parameter_vector(parameters)
    # the only non-zero rate of the steady state is north' = speed: check every model equation
    # there (the residual is affine in the rates, so this is the equilibrium test)
    xdot = np.zeros(aircraft.nx)
    xdot[aircraft.state_index(aircraft.flight.position[0])] = float(speed)
    r = np.asarray(aircraft.residual(xdot, x, u, p), float).ravel()
    res = {f"eq_{s}": float(r[i]) for i, s in enumerate(aircraft.state_names)}
    worst = max(res, key=lambda k: abs(res[k]))
    if abs(res[worst]) > tol:
        raise InputError("undeformed_state", f"residual {worst} = {res[worst]:.3g}",
                         "an equilibrium (no gravity, drag, camber or flap load: e.g. parameters="
                         "{'g': 0.0} and cd0 = 0)")
    return TrimResult(aircraft, LevelFlight(speed=float(speed), altitude=float(altitude)), x, u, p,
                      xdot, res, "Solve_Succeeded", 0, 0.0, [], "given")


# ---------------------------------------------------------------------- result
@dataclass
class FlightFlutterResult(FlutterResult):
    """Flutter of a flexible aircraft with rigid-body degrees of freedom held
    (:func:`flexible_flutter`); a :class:`aerotrim.FlutterResult` with:

    Attributes
    ----------
    constrain : tuple of str
        Held degrees of freedom (``()`` free flight).
    flutter_frequency : float or None
        Flutter frequency (rad/s); :attr:`flutter_frequency_hz` in Hz.
    flutter_growth : float or None
        Real part (1/s) of the flutter root at the refined speed (about 0).
    rigid_crossings : list of dict
        Rigid-body roots crossing zero along the sweep: ``speed`` (m/s, interpolated), ``mode``,
        ``eigenvalue`` (1/s, just past the crossing), ``frequency`` (rad/s) and
        ``strain_energy_ratio`` (strain energy over kinetic energy of the mode: near 0 for a flight
        mode of a stiff aircraft, about 1 for a vibration mode). Not flutter (unless
        ``coupled_share`` made such a root a flutter candidate: then ``flutter_kind`` says so).
    flutter_kind : str or None
        ``"elastic"`` or ``"body-coupled"`` (a rigid-named root counted through
        ``coupled_share``), None without flutter.
    unstable_at_first_speed : list of str
        Modes already unstable at the first speed (elastic and rigid).
    trims : list of TrimResult
        The level-flight trims of the sweep (free aircraft).
    modes : list of ModeTable
        Named modes of the constrained system at every speed of the sweep.
    trim_limit : float or None
        First speed (m/s) that could not be trimmed (the sweep stops there), else None.
    """

    record_kind = "flight_flutter"

    constrain: tuple = ()
    flutter_kind: str | None = None
    flutter_growth: float | None = None
    rigid_crossings: list = field(default_factory=list)
    unstable_at_first_speed: list = field(default_factory=list)
    trims: list = field(default_factory=list, repr=False)
    modes: list = field(default_factory=list, repr=False)
    trim_limit: float | None = None

    @property
    def flutter_frequency_hz(self):
        """Flutter frequency (Hz), None without flutter."""
        return None if self.flutter_frequency is None else self.flutter_frequency / (2 * np.pi)

    def to_dict(self):
        d = super().to_dict()
        d.update(constrain=list(self.constrain), flutter_frequency_hz=self.flutter_frequency_hz,
                 flutter_kind=self.flutter_kind,
                 flutter_growth=self.flutter_growth, rigid_crossings=self.rigid_crossings,
                 unstable_at_first_speed=list(self.unstable_at_first_speed),
                 trim_limit=self.trim_limit)
        return d

    def __str__(self):
        held = ", ".join(self.constrain) if self.constrain else "none (free flight)"
        f = lambda v, unit, fmt=".4g": "none in range" if v is None else f"{v:{fmt}} {unit}"
        lines = [f"Flutter of a free-flying flexible aircraft (trimmed level flight, exact "
                 f"linearisation, {self.aero} aerodynamics)",
                 f"  held DOFs          {held}",
                 f"  speeds             {self.speeds[0]:.4g} to {self.speeds[-1]:.4g} m/s "
                 f"({len(self.speeds)} points)",
                 f"  flutter speed      {f(self.flutter_speed, 'm/s')}",
                 f"  flutter frequency  {f(self.flutter_frequency, 'rad/s')}"
                 + ("" if self.flutter_frequency is None else f" ({self.flutter_frequency_hz:.4g} Hz)"),
                 f"  flutter mode       {self.flutter_mode or '-'}"
                 + (f" ({self.flutter_kind})" if self.flutter_kind == "body-coupled" else ""),
                 f"  divergence speed   {f(self.divergence_speed, 'm/s')}"]
        if self.unstable_at_first_speed:
            lines.append(f"  unstable at {self.speeds[0]:.4g} m/s: "
                         + ", ".join(self.unstable_at_first_speed))
        for c in self.rigid_crossings:
            lines.append(f"  rigid-body mode {c['mode']} ({c['frequency'] / (2 * np.pi):.3g} Hz, strain/"
                         f"kinetic energy {c['strain_energy_ratio']:.2g}) crosses zero at "
                         f"{c['speed']:.4g} m/s")
        if self.trim_limit is not None:
            lines.append(f"  no level-flight trim at {self.trim_limit:.4g} m/s: sweep stopped")
        return "\n".join(lines)


# ---------------------------------------------------------------------- the analysis
class _Sweep:
    """Trims and constrained modes along the speed, each trim warm-started from the nearest."""

    def __init__(self, aircraft, held, condition, trim_kw, trims):
        self.ac, self.held, self.condition, self.kw = aircraft, held, condition, trim_kw
        self.trims, self.tables = trims, {}

    def trim(self, v, guess=None):
        """Level-flight trim at ``v`` (m/s), warm-started from the nearest trim already found."""
        from ..trim import trim
        v = float(v)
        if v not in self.trims:
            cond = self.condition(v)
            if isinstance(cond, TrimResult):         # an operating point given as it is
                self.trims[v] = cond
                return cond
            if self.trims:
                guess = self.trims[min(self.trims, key=lambda s: abs(s - v))]
            self.trims[v] = trim(self.ac, cond, guess=guess, **self.kw)
        return self.trims[v]

    def modes(self, v):
        v = float(v)
        if v not in self.tables:
            from ..beam.tangent import single_thread
            op = self.trim(v)
            with single_thread():          # small dense eigenproblems: one BLAS thread is fastest
                self.tables[v] = constrained_system(self.ac, op, self.held).modes()
        return self.tables[v]


#: an elastic root is unstable once its damping g = 2 Re(s)/|s| exceeds this: the stiff, undamped
#: extension roots (|s| ~ 1e4 rad/s) sit at |g| ~ 1e-7 and their sign is rounding noise
ONSET = 1e-6


def _candidate(m, rule):
    """A root that may flutter (or diverge), ``rule = (max_frequency, coupled_share)``: an elastic
    root that is not an extension root (``EA`` is "effectively infinite" in the problem files:
    those roots are stiff and undamped), or, with ``coupled_share``, a rigid-named oscillatory
    root whose strain energy is at least ``coupled_share`` of its kinetic energy (body-freedom
    flutter); below ``max_frequency`` (rad/s) if given."""
    max_frequency, coupled_share = rule
    if m.neutral or (max_frequency is not None and m.natural_frequency > max_frequency):
        return False
    if m.kind == "elastic":
        return m.strain_kind != "ext"
    return (coupled_share is not None and m.is_oscillatory
            and m.strain_energy_ratio >= coupled_share)


def _growth(modes, rule, oscillatory=True):
    """``(measure, mode)`` of the least stable candidate, > 0 unstable: for oscillatory roots the
    largest ``g - ONSET``; for real roots (divergence) the largest real part (1/s; their ``g`` is
    +-2, no measure of distance to the crossing)."""
    best, mode = -np.inf, None
    for m in modes:
        if not _candidate(m, rule) or m.is_oscillatory != oscillatory:
            continue
        g = (float(damping_g(m.eigenvalue)) - ONSET) if oscillatory else m.eigenvalue.real
        if g > best:
            best, mode = g, m
    return best, mode


def flexible_flutter(aircraft, constrain=(), speeds=None, *, altitude=None, condition=None,
                     parameters=None, fix=None, guess=None, trims=None, tol=1e-3,
                     max_frequency=None, coupled_share=None, n_branches=6, refine=True):
    """Flutter of a free-flying :class:`~aerotrim.aircraft.flexible.FlexibleAircraft` with the
    rigid-body degrees of freedom ``constrain`` held at the trim (``at.flutter(aircraft, ...)``).

    Parameters
    ----------
    aircraft : FlexibleAircraft
    constrain : "all", str or iterable of str
        Held degrees of freedom among ``surge, sway, plunge, roll, pitch, yaw`` (at O:
        translations along the Earth axes, rotations about the body axes; see the module
        docstring); ``()`` free flight (default), ``"all"`` clamped at the trim.
    speeds : (start, stop, count) or array
        True airspeeds of the sweep (m/s), ascending.
    altitude : float, optional
        Altitude (m) of the level-flight trims; default the problem file's ``[trim] altitude``.
    condition : callable, optional
        ``speed (m/s) -> Condition`` to trim at instead of ``LevelFlight(speed, altitude)``, or
        ``speed -> TrimResult``: an operating point used as it is (e.g. :func:`undeformed_state`).
    parameters, fix : dict, optional
        Passed to every trim (e.g. ``{"payload": 100.0}`` kg, ``{"g": 0.0}`` m/s^2 for the
        gravity-free undeformed state).
    guess : TrimResult or dict, optional
        Start of the first trim.
    trims : dict, optional
        Cache speed (m/s) -> TrimResult, read and filled in place: pass one dict to the analyses
        of several constraint cases at the same condition (the trims are those of the free
        aircraft, the same for every case; :func:`flutter_table` does this).
    tol : float
        Relative speed tolerance of the refined flutter speed.
    max_frequency : float, optional
        Ignore elastic roots above this natural frequency (rad/s). Extension roots (dominant
        strain ``ext``: stiff, undamped, ``EA`` effectively infinite) are never flutter candidates.
    coupled_share : float, optional
        Also count as flutter an oscillatory rigid-named root (by the kinetic-energy rule) whose
        strain energy is at least this fraction of its kinetic energy (e.g. 0.25: body-freedom
        flutter of a very flexible aircraft); default None: elastic roots only.
    n_branches : int
        Lowest-frequency oscillatory elastic branches tracked for ``damping`` / ``frequency``.
    refine : bool
        Refine the crossing by Brent's method on re-trimmed points (else linear interpolation).

    Returns
    -------
    FlightFlutterResult
        ``flutter_speed`` (m/s), ``flutter_frequency`` (rad/s; ``flutter_frequency_hz``),
        ``flutter_mode`` (elastic mode name at the crossing), ``divergence_speed`` (a real elastic
        root crossing zero, linearly interpolated in its real part), ``damping`` ``g = 2 Re(s)/|s|`` (negative stable) and ``frequency``
        (rad/s) of the tracked branches, ``rigid_crossings`` (not flutter), the trims and the named
        modes of every speed. ``flutter_speed`` is None when no elastic root crosses in the range.
    """
    from scipy.optimize import brentq
    from ..conditions import LevelFlight
    held = constraint_set(constrain)
    rule = (max_frequency, coupled_share)
    if coupled_share is not None and not coupled_share > 0:
        raise InputError("coupled_share", coupled_share, "a positive strain/kinetic energy ratio "
                         "(e.g. 0.25), or None")
    if speeds is None:
        raise InputError("speeds", None, "(start, stop, count) airspeeds in m/s")
    V = check_speeds(tuple(speeds) if isinstance(speeds, list) and len(speeds) == 3 else speeds)
    if altitude is None:
        altitude = float(getattr(aircraft, "trim_altitude", 0.0) or 0.0)
    if condition is None:
        condition = lambda v: LevelFlight(speed=v, altitude=altitude)
    kw = {k: v for k, v in (("parameters", parameters), ("fix", fix)) if v}
    sweep = _Sweep(aircraft, held, condition, kw, {} if trims is None else trims)
    # the sweep: trims by continuation (each from the last), stopped at the first speed without one
    trims, trim_limit = [], None
    for v in V:
        try:
            trims.append(sweep.trim(v, guess))
        except TrimError:
            trim_limit = float(v)
            break
    V = V[:len(trims)]
    if len(V) < 2:
        raise InputError("speeds", list(map(float, V)) or speeds,
                         f"at least two trimmable speeds (no level-flight trim at {trim_limit} m/s)")
    tables = [sweep.modes(v) for v in V]
    s_f = np.array([_growth(t, rule)[0] for t in tables])
    s_d = np.array([_growth(t, rule, oscillatory=False)[0] for t in tables])

    # tracked branches for the V-g diagram
    first = [m for m in tables[0] if _candidate(m, rule) and m.is_oscillatory]
    first = sorted(first, key=lambda m: m.natural_frequency)[:n_branches]
    branch_names = [m.name for m in first]
    ref = [(m.eigenvalue, m.raw) for m in first]
    roots = []
    for t in tables:
        eigs = np.array([m.eigenvalue for m in t])
        vecs = np.column_stack([m.raw for m in t])
        roots.append(follow_branches(ref, eigs, vecs))
    roots = np.asarray(roots, complex).reshape(len(V), len(first))

    vf = wf = mode = growth = kind = None
    unstable = [m.name for m in tables[0] if not m.neutral and (
        m.eigenvalue.real > 0 if m.kind == "rigid" else
        _candidate(m, rule) and damping_g(m.eigenvalue) > ONSET)]
    for i in range(len(V) - 1):
        if s_f[i] <= 0.0 < s_f[i + 1]:
            lo, hi = float(V[i]), float(V[i + 1])
            vf = lo + (hi - lo) * (-s_f[i]) / (s_f[i + 1] - s_f[i])
            if refine:
                try:
                    vf = brentq(lambda v: _growth(sweep.modes(v), rule)[0], lo, hi,
                                xtol=tol * hi)
                except (ValueError, TrimError):
                    pass
            # the root that crossed: of the unstable roots past the crossing, followed back (MAC
            # of the eigenvectors and closeness of the eigenvalues), the one that was stable and
            # crosses first; then its continuation at vf
            g = lambda q: float(damping_g(q.eigenvalue))
            osc = lambda t: [q for q in t if _candidate(q, rule) and q.is_oscillatory]
            follow = lambda t, s_ref, ref: t[pick_branch(
                np.array([q.eigenvalue for q in t]), np.column_stack([q.raw for q in t]), s_ref, ref)]
            cand_lo = osc(tables[i])
            pairs = []
            for q_hi in osc(tables[i + 1]):
                if g(q_hi) > ONSET:
                    q_lo = follow(cand_lo, q_hi.eigenvalue, q_hi.raw)
                    if g(q_lo) <= ONSET:
                        pairs.append((lo + (hi - lo) * (ONSET - g(q_lo)) / (g(q_hi) - g(q_lo)),
                                      q_lo, q_hi))
            if pairs:
                _, q_lo, q_hi = min(pairs, key=lambda e: e[0])
                t = (vf - lo) / (hi - lo)
                m = follow(osc(sweep.modes(vf)), (1 - t) * q_lo.eigenvalue + t * q_hi.eigenvalue,
                           q_hi.raw)
            else:                      # no clear partner: the least stable root at vf
                m = _growth(sweep.modes(vf), rule)[1]
            wf, mode, growth = float(abs(m.eigenvalue.imag)), m.name, float(m.eigenvalue.real)
            kind = "elastic" if m.kind == "elastic" else "body-coupled"
            break
    vd = None
    for i in range(len(V) - 1):
        if s_d[i] <= 0.0 < s_d[i + 1] and np.isfinite(s_d[i]):
            vd = float(V[i] + (V[i + 1] - V[i]) * (-s_d[i]) / (s_d[i + 1] - s_d[i]))
            break
    crossings = []                 # rigid roots going unstable, each followed back by MAC
    for i in range(len(V) - 1):
        before = [q for q in tables[i] if not q.neutral]     # elastic too: names may change
        for m in tables[i + 1]:
            if m.kind != "rigid" or m.neutral or m.eigenvalue.real <= 0.0 or not before:
                continue
            q = before[pick_branch(np.array([b.eigenvalue for b in before]),
                                   np.column_stack([b.raw for b in before]), m.eigenvalue, m.raw)]
            if q.eigenvalue.real <= 0.0:
                s0 = q.eigenvalue.real
                v = V[i] + (V[i + 1] - V[i]) * (-s0) / (m.eigenvalue.real - s0)
                crossings.append({"speed": float(v), "mode": m.name,
                                  "eigenvalue": [m.eigenvalue.real, m.eigenvalue.imag],
                                  "frequency": float(abs(m.eigenvalue.imag)),
                                  "strain_energy_ratio": m.strain_energy_ratio})
    inflow = any(a.inflow_states for a in aircraft.aero.values())
    return FlightFlutterResult(
        np.asarray(V, float), damping_g(roots), np.abs(roots.imag), branch_names,
        None if vf is None else float(vf), wf, mode, vd, "state-space",
        "peters" if inflow else "quasi-steady", "g",
        {"altitude": float(altitude), "constrain": list(held)},
        constrain=held, flutter_kind=kind, flutter_growth=growth, rigid_crossings=crossings,
        unstable_at_first_speed=unstable, trims=trims, modes=tables, trim_limit=trim_limit)


def flutter_table(aircraft, speeds, cases=SEED001_CASES, **kw):
    """Seed 001's comparison: :func:`flexible_flutter` for each ``(case, constrain)`` of ``cases``.

    The level-flight trims are computed once and shared by the cases. Returns a list of
    ``(case, FlightFlutterResult)``; ``print(format_table(rows))`` prints it.
    """
    trims = kw.pop("trims", None)
    trims = {} if trims is None else trims
    return [(name, flexible_flutter(aircraft, held, speeds, trims=trims, **kw))
            for name, held in cases]


def format_table(rows):
    """Seed-001-style table of :func:`flutter_table` rows: case, speed (m/s), frequency (Hz), mode."""
    lines = [f"{'case':<22s} {'speed m/s':>10s} {'freq Hz':>8s}  mode"]
    for name, r in rows:
        if r.flutter_speed is None:
            lines.append(f"{name:<22s} {'none':>10s} {'-':>8s}  (up to {r.speeds[-1]:.4g} m/s)")
        else:
            lines.append(f"{name:<22s} {r.flutter_speed:10.2f} {r.flutter_frequency_hz:8.3f}  "
                         f"{r.flutter_mode}" + (" (body-coupled)" if r.flutter_kind == "body-coupled"
                                                else ""))
    return "\n".join(lines)
