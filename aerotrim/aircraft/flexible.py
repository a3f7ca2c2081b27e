"""A free-flying very flexible aircraft as one :class:`aerotrim.Model` (seed 001, Su & Cesnik, NAST).

Body frame B at a reference point O (in general not the centre of mass; for the built-in Helios the
wing centre on the spar), body axes x forward, y right, z down. States:

* ``u, v, w`` (m/s) velocity of O and ``p, q, r`` (rad/s) angular velocity, body axes (``beta``);
* attitude: unit quaternion ``q0..q3`` (scalar first, unit norm declared as an invariant) or
  3-2-1 Euler angles ``phi, theta, psi`` (``attitude="euler"``);
* ``north, east`` (m) and ``altitude`` (m, positive up) of O;
* element strains ``<member>_e<k>_<ext|twist|flap|chord>`` of every beam member and their rates
  ``..._dot`` (see :mod:`aerotrim.beam.members`);
* Peters inflow states ``lam_<strip>_<i>`` (m/s) of every lifting strip with ``inflow_states > 0``.

Equations (virtual work over the points of :class:`aerotrim.beam.BeamStructure`, each point carrying
``h = (p, w_x, w_y, w_z)`` in body axes and a generalised inertia ``Q``)::

    J_he^T (Q a - F) + K_s (eps - eps0) + C eps' = 0        (strains)
    J_hb^T (Q a - F) = 0                                     (6 body equations about O)

``a`` is the inertial acceleration of every vector of ``h`` in body components,
``a = d/dt(h'_B) + omega x h'_B`` with ``h'_B = J_he eps' + J_hb beta`` (so ``M(eps)`` couples
``eps''`` and ``beta'``, and the gyroscopic and centrifugal terms follow exactly), ``K_s`` is the
beam stiffness times the parameter ``stiffness_scale`` (1e4 makes the aircraft effectively rigid)
and ``F`` the generalised external forces: gravity ``g_B = R_EB (0, 0, g)`` on every mass, strip
aerodynamics, pod aerodynamics and engine thrust. Together these are seed 001's
``M(eps) [eps''; beta'] + C [eps'; beta] + K [eps; b] = R``. Quaternion / Euler kinematics and
``P_B' = C^GB v_B`` close the system.

Aerodynamics: every lifting strip (element mid-point) uses :func:`aerotrim.beam.strip.strip_function`
with its *local* air-relative velocity ``p'_B - R_EB (w_uniform + w_strip)`` (body motion + elastic
motion + wind) and the strip frame's inertial rates (so the pitch rate and plunge of the body enter
exactly); the airspeed argument of the strip is 0 because the free stream is in the velocities.
The strip loads are invariant under a common rotation of all their vectors, which is why the body
components of inertial rates are the right inputs. The rate of the wind itself is not included in
the apparent-mass and inflow terms (the gust enters the circulatory lift quasi-steadily).

Rigid parts (:class:`RigidPart`: pods, booms, payload bays) hang rigidly from a beam node: point
masses and their own strip aerodynamics (a vertical pod makes side force with sideslip and drag).
The payload (kg) is the model parameter ``payload`` at the rigid part flagged ``payload=True``.
Engines (:class:`Engine`) push along the local member axis towards the leading edge (``w_y``) at a
node; their thrust is ``thrust_max * sum(gain * control)`` over named throttle groups (default
``throttle`` for all engines together). Flaps are grouped into named controls
(:class:`ControlGroup`): ``flap`` (symmetric) and ``aileron`` (antisymmetric) for the Helios.

Disturbances: the uniform wind ``wind_north, wind_east, wind_down`` (m/s, Earth axes, acting at
O and on every strip) and one wind per strip ``wind_<strip>_north/east/down``; :attr:`wind_points`
lists the strips (their wind names and their Earth-position outputs ``<strip>_north``,
``<strip>_east``, ``<strip>_altitude``) so gust fields are sampled at every strip.

Outputs: the flight outputs of :func:`aerotrim.aircraft.rigid_body.rigid_body` at O (airspeed,
alpha, beta, alpha_dot, phi, theta, psi and their rates, climb_rate, gamma, dynamic_pressure,
density, load_factor ``-F_z / (m g)`` with ``F`` the non-gravitational body force, specific
forces), ``model.flight`` a :class:`~aerotrim.aircraft.rigid_body.FlightSignals`, plus
``thrust_<engine>`` (N), ``thrust`` (N, total), ``tip_x/y/z`` (m, body axes), ``tip_deflection``
(m, upward tip displacement from the undeformed shape), ``root_bending`` (N m, flatwise moment of
the first element of the first member) and ``total_mass`` (kg).

Steady flight: at.trim's flight conditions hold every state steady (``der = 0``) except the
kinematic ones (position, altitude, attitude; :attr:`FlightSignals.kinematic_states`), so the
strains, strain rates and inflow states are steady too and ``at.trim(aircraft, at.LevelFlight(...))``
is a square problem for the compiled Newton of :class:`aerotrim.trim.TrimProblem`. The model also
publishes ``rate_<state>`` (the derivative of every strain, strain rate and inflow state) with ``steady_limits=True``.
:func:`trim` and :func:`trim_payload` (this module) are that trim and its continuation
along the payload.

Equation rows are scaled (strain rows by ``1/K_ii``, body rows by ``1/m``) so that the absolute
trim tolerance means the same in every row; solutions and linearisations are unaffected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..atmosphere import G0, density
from ..errors import InputError
from ..model import Model
from ..wind.fields import WindPoint
from ..beam.members import Aerofoil
from ..beam.strip import strip_function
from ..beam.structure import BeamStructure
from .rigid_body import (WIND, declare_motion_states, publish_flight_outputs,
                         set_motion_kinematics)

__all__ = ["FlexibleAircraft", "RigidPart", "Engine", "ControlGroup", "trim", "trim_payload",
           "aircraft_modes", "phugoid", "phugoid_onset"]

_KIND = ("ext", "twist", "flap", "chord")
#: operating limit on the rate of every elastic and inflow state in a trim (see ``steady_limits``)
STEADY_TOL = 1e-9


@dataclass
class RigidPart:
    """A rigid part hanging from a beam node (a pod, boom or payload bay).

    Parameters
    ----------
    name : str
    member : str
        Beam member carrying the part.
    node : int
        Node along it (0 = start, -1 = tip).
    mass : float
        Point mass (kg) at ``mass_offset``.
    mass_offset : 3 floats
        Position of the point mass from the node (m) in *body* axes of the undeformed aircraft
        (Helios pods: ``(0, 0, 0.91)``, 0.91 m below the wing); it moves rigidly with the node.
    inertia : 3x3 or 3 floats
        Inertia tensor of the part about its mass centre, body axes (kg m^2).
    length : float
        Span of the part's aerodynamic strip (m); 0 for no aerodynamics.
    aero : Aerofoil or None
        Section properties of the part (Helios pods: cl_alpha 5, cd0 0.02).
    span_direction : 3 floats
        Direction of the part's span from the node, body axes, undeformed (``(0, 0, 1)``: down).
    payload : bool
        The model parameter ``payload`` (kg) is added to this part's point mass.
    """

    name: str
    member: str
    node: int = -1
    mass: float = 0.0
    mass_offset: tuple = (0.0, 0.0, 0.0)
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    length: float = 0.0
    aero: Aerofoil | None = None
    span_direction: tuple = (0.0, 0.0, 1.0)
    payload: bool = False

    def __post_init__(self):
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise InputError("rigid part name", self.name, "a Python identifier such as 'pod_centre'")
        if not (math.isfinite(self.mass) and self.mass >= 0):
            raise InputError(f"rigid part {self.name}: mass", self.mass, "a non-negative mass (kg)")
        self.mass_offset = np.asarray(self.mass_offset, float)
        J = np.asarray(self.inertia, float)
        self.inertia = np.diag(J) if J.shape == (3,) else J
        if self.mass_offset.shape != (3,) or self.inertia.shape != (3, 3):
            raise InputError(f"rigid part {self.name}: mass_offset/inertia",
                             (self.mass_offset.tolist(), self.inertia.tolist()),
                             "3 coordinates (m) and a 3x3 (or 3 principal) inertia (kg m^2)")
        d = np.asarray(self.span_direction, float)
        if d.shape != (3,) or not np.linalg.norm(d) > 0:
            raise InputError(f"rigid part {self.name}: span_direction", self.span_direction,
                             "a non-zero 3-vector")
        self.span_direction = d / np.linalg.norm(d)
        if not self.length >= 0:
            raise InputError(f"rigid part {self.name}: length", self.length, "a length >= 0 (m)")
        if self.aero is not None and not isinstance(self.aero, Aerofoil):
            raise InputError(f"rigid part {self.name}: aero", self.aero, "an aerotrim.beam.Aerofoil")


@dataclass
class Engine:
    """A motor at a beam node, thrust along the local member axis ``w_y`` (towards the leading edge).

    ``thrust = thrust_max * sum(gain * control)`` over ``groups`` (control name -> gain); default
    ``{"throttle": 1.0}``.
    """

    name: str
    member: str
    node: int = -1
    thrust_max: float = 100.0
    groups: dict = field(default_factory=lambda: {"throttle": 1.0})

    def __post_init__(self):
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise InputError("engine name", self.name, "a Python identifier such as 'motor_centre'")
        if not (math.isfinite(self.thrust_max) and self.thrust_max >= 0):
            raise InputError(f"engine {self.name}: thrust_max", self.thrust_max, "a thrust >= 0 (N)")


@dataclass
class ControlGroup:
    """A named flap control: member flap ``delta_m = sum(gain_m * control)`` (rad, trailing edge
    down positive).

    ``gains``: member name -> gain (symmetric flap: 1 on every lifting member; aileron: +1 on the
    left, -1 on the right, so a positive aileron rolls right).
    """

    name: str
    gains: dict
    lower: float = -math.inf
    upper: float = math.inf


def _cross(a, b):
    return ca.cross(a, b)


def _local_frame(H0, k):
    """Numeric position and frame (columns w_x, w_y, w_z) of point k in the undeformed H0."""
    h = np.asarray(H0[12 * k:12 * k + 12], float).ravel()
    return h[0:3], h[3:12].reshape(3, 3, order="F")


def _rigid_map(r_local, R_local):
    """12x12 matrix T with ``h_part = T h_node``: a point at ``r_local`` and a frame ``R_local``
    (columns) given in the node's local axes move rigidly with the node."""
    A = np.zeros((4, 4))
    A[0, 0] = 1.0
    A[0, 1:] = r_local
    for j in range(3):
        A[1 + j, 1:] = R_local[:, j]
    return np.kron(A, np.eye(3))


def _point_q(mass, r, J=None):
    """Generalised 4x4 inertia of a rigid mass at ``r`` (local axes) with inertia ``J`` about its
    centre (local axes): kinetic energy ``1/2 sum Q_kl h_k' . h_l'``."""
    Q = np.zeros((4, 4))
    Q[0, 0] = mass
    Q[0, 1:] = Q[1:, 0] = mass * r
    Q[1:, 1:] = mass * np.outer(r, r)
    if J is not None:
        Q[1:, 1:] += 0.5 * np.trace(J) * np.eye(3) - J
    return Q


class FlexibleAircraft(Model):
    """A free-flying flexible aircraft (see the module docstring for states, equations, outputs).

    Parameters
    ----------
    structure : BeamStructure
        Beam members (root members start at O), with their own lumped masses.
    aero : dict member -> Aerofoil
        Lifting members.
    rigid_parts : sequence of RigidPart
    engines : sequence of Engine
    control_groups : sequence of ControlGroup
        Flap controls; default one ``flap`` on every lifting member.
    body : dict or None
        A rigid centre body fixed to B: ``mass`` (kg), ``cg`` (3, m from O), ``inertia`` (3x3 about
        its cg, body axes, kg m^2).
    payload : float
        Default value of the ``payload`` parameter (kg).
    attitude : {"quaternion", "euler"}
    gravity : float
        (m/s^2) along Earth z.
    speed_scale : float
        Nominal speed (m/s) (state scale and the guess of ``u``).
    tip_member : str or None
        Member whose last node is "the tip" (default: the last right-side member).
    name, description : str
    steady_limits : bool
        Also publish ``rate_<state>`` = d/dt of every strain, strain rate and inflow state with
        the operating limits +-:data:`STEADY_TOL` (default off: the flight conditions already hold
        those states steady; the limits are then redundant inequality checks in a trim).
    """

    def __init__(self, structure, aero=None, rigid_parts=(), engines=(), control_groups=None,
                 body=None, payload=0.0, attitude="quaternion", gravity=G0, speed_scale=10.0,
                 tip_member=None, name="flexible_aircraft", description="", steady_limits=False):
        super().__init__(name, description)
        if attitude not in ("euler", "quaternion"):
            raise InputError("attitude", attitude, "'euler' or 'quaternion'")
        if not isinstance(structure, BeamStructure):
            raise InputError("structure", structure, "an aerotrim.beam.BeamStructure")
        self.structure = st = structure
        self.aero = dict(aero or {})
        for k, a in self.aero.items():
            st.member_index(k)
            if not isinstance(a, Aerofoil):
                raise InputError(f"aero of member {k}", a, "an aerotrim.beam.Aerofoil")
        self.rigid_parts = list(rigid_parts)
        self.engines = list(engines)
        if control_groups is None:
            control_groups = [ControlGroup("flap", {m: 1.0 for m in self.aero})] if self.aero else []
        self.control_groups = list(control_groups)
        for g in self.control_groups:
            for mname in g.gains:
                if mname not in self.aero:
                    raise InputError(f"control {g.name}: member", mname,
                                     f"a lifting member ({', '.join(self.aero)})")
        if sum(p.payload for p in self.rigid_parts) > 1:
            raise InputError("rigid parts", [p.name for p in self.rigid_parts if p.payload],
                             "at most one part carrying the payload")
        right = [m.name for i, m in enumerate(st.members) if st.side_sign[i] > 0]
        self.tip_member = tip_member or (right[-1] if right else st.members[-1].name)
        st.member_index(self.tip_member)
        self.attitude = attitude
        self._build(body, payload, gravity, speed_scale, steady_limits)

    # ------------------------------------------------------------------ model assembly
    def _build(self, body, payload, gravity, speed_scale, steady_limits):
        st = self.structure
        n = st.n_strains
        P = st.n_points
        # ---- states
        ms = declare_motion_states(self, self.attitude, speed_scale, where=" of O")
        R_eb, alt = ms.R_eb, ms.altitude
        self.strain_names = []
        for m in st.members:
            for e in range(m.elements):
                self.strain_names += [f"{m.name}_e{e}_{k}" for k in _KIND]
        eps = ca.vertcat(*[self.state(nm, "-" if nm.endswith("ext") else "1/m", "element strain",
                                      value=float(st.initial_strain[i]))
                           for i, nm in enumerate(self.strain_names)])
        epsd_s = [self.state(nm + "_dot", "1/s" if nm.endswith("ext") else "1/(m s)", "strain rate")
                  for nm in self.strain_names]
        epsd = ca.vertcat(*epsd_s)
        # ---- inputs and parameters
        wind_o = ca.vertcat(*[self.disturbance(nm, "m/s", f"uniform wind, {nm[5:]} (Earth axes)")
                              for nm in WIND])
        flaps = {g.name: self.control(g.name, "rad", "flap group (trailing edge down positive)",
                                      lower=g.lower, upper=g.upper) for g in self.control_groups}
        throttle_names = []
        for e in self.engines:
            for gname in e.groups:
                if gname not in throttle_names:
                    throttle_names.append(gname)
        thr = {}
        for gname in throttle_names:
            if gname in flaps:
                raise InputError("engine group", gname, "a name not used by a flap control")
            lo, hi = (0.0, 1.0) if gname == "throttle" else (-1.0, 1.0)
            thr[gname] = self.control(gname, "-", "throttle group (thrust / thrust_max)", lower=lo,
                                      upper=hi, value=0.5 if gname == "throttle" else 0.0)
        m_pl = self.parameter("payload", float(payload), "kg", "payload mass at the payload part",
                              lower=0.0)
        g = self.parameter("g", float(gravity), "m/s^2", "gravitational acceleration")
        k_scale = self.parameter("stiffness_scale", 1.0, "-",
                                 "factor on the beam stiffness (1e4: effectively rigid)", lower=0.0)
        tmax = {e.name: self.parameter(f"{e.name}_thrust_max", float(e.thrust_max), "N",
                                       "thrust at full throttle") for e in self.engines}

        vel, om = ms.velocity, ms.rates
        beta = ca.vertcat(vel, om)
        betad = ca.vertcat(*[self.der(s) for s in ("u", "v", "w", "p", "q", "r")])
        epsdd = ca.vertcat(*[self.der(s) for s in epsd_s])
        g_b = ca.mtimes(R_eb, ca.vertcat(0, 0, g))
        rho = density(alt)

        # ---- kinematics of every point, and of the rigid parts
        H = st.kinematics(eps)
        H0 = np.asarray(ca.Function("h0", [eps], [H])(st.initial_strain), float).ravel()
        self._H0 = H0
        Q = [ca.SX(st.point_inertia[k]) for k in range(P)]
        extra_h = []               # (label, h (12,), Q (4x4 SX) or None, aero entry or None)
        self._part_maps = {}
        total_mass = ca.SX(float(st.point_inertia[:, 0, 0].sum()))
        for part in self.rigid_parts:
            k = st.node_index(part.member, part.node)
            p0, C0 = _local_frame(H0, k)
            r_loc = C0.T @ part.mass_offset
            Qp = ca.SX(_point_q(part.mass, r_loc, C0.T @ part.inertia @ C0))
            total_mass = total_mass + part.mass
            if part.payload:
                Qp = Qp + m_pl * ca.SX(_point_q(1.0, r_loc))
                total_mass = total_mass + m_pl
            Q[k] = Q[k] + Qp
            if part.aero is not None and part.length > 0:
                d = part.span_direction
                x_fwd = C0[:, 1] - (C0[:, 1] @ d) * d           # chord: the node's chord, normal to span
                x_fwd /= np.linalg.norm(x_fwd)
                Cp = np.column_stack([d, x_fwd, np.cross(d, x_fwd)])
                T = _rigid_map(C0.T @ (0.5 * part.length * d), C0.T @ Cp)
                self._part_maps[part.name] = (k, T)
        if body is not None:
            Jb = np.asarray(body.get("inertia", np.zeros((3, 3))), float)
            Jb = np.diag(Jb) if Jb.shape == (3,) else Jb
            Qb = _point_q(float(body["mass"]), np.asarray(body.get("cg", (0, 0, 0)), float), Jb)
            h_body = ca.SX(np.concatenate([np.zeros(3), np.eye(3).ravel(order="F")]))
            extra_h.append(("body", h_body, ca.SX(Qb)))
            total_mass = total_mass + float(body["mass"])
        self._total_mass = total_mass

        # inertial velocity h'_B = J_he eps' + J_hb beta and acceleration a = d/dt h'_B + w x h'_B
        def body_rate(h):
            out = [vel + _cross(om, h[0:3])]
            out += [_cross(om, h[3 * i:3 * i + 3]) for i in (1, 2, 3)]
            return ca.vertcat(*out)

        Hd_el = ca.jtimes(H, eps, epsd)
        Hb = ca.vertcat(*[body_rate(H[12 * k:12 * k + 12]) for k in range(P)])
        Hd = Hd_el + Hb
        Hd_t = ca.jtimes(Hd, eps, epsd) + ca.jtimes(Hd, epsd, epsdd) + ca.jtimes(Hd, beta, betad)
        Hdd = Hd_t + ca.vertcat(*[ca.vertcat(*[_cross(om, Hd[12 * k + 3 * i:12 * k + 3 * i + 3])
                                               for i in range(4)]) for k in range(P)])
        extra_rates = []
        for label, h, Qe in extra_h:
            hd = body_rate(h)
            hdd = ca.jtimes(hd, beta, betad) + ca.vertcat(*[_cross(om, hd[3 * i:3 * i + 3])
                                                            for i in range(4)])
            extra_rates.append((h, hd, hdd, Qe))

        # ---- generalised forces at the points: gravity, inertia
        def inertia_minus_gravity(hdd, Qk):
            A = ca.reshape(hdd, 3, 4)
            return ca.vec(ca.mtimes(A, Qk)) - ca.vec(ca.mtimes(g_b, Qk[0, :]))

        R = [inertia_minus_gravity(Hdd[12 * k:12 * k + 12], Q[k]) if st.point_inertia[k].any()
             or Q[k].nnz() else ca.SX.zeros(12) for k in range(P)]
        F_ng = [ca.SX.zeros(12) for _ in range(P)]          # non-gravitational external forces

        # ---- strip aerodynamics
        wind_b_o = ca.mtimes(R_eb, wind_o)
        self.strip_names = []
        self.wind_points = []
        inflow_res, lam_states = [], []
        strip_positions = []
        flap_of = {}
        for mname in self.aero:
            flap_of[mname] = sum((gr.gains.get(mname, 0.0) * flaps[gr.name]
                                  for gr in self.control_groups), ca.SX(0))
        funs = {}

        def strip_load(label, aero_, side, h, hd, hdd, delta, dtip):
            key = (id(aero_), side)
            if key not in funs:
                funs[key] = strip_function(aero_, side)
            wn = ca.vertcat(*[self.disturbance(f"wind_{label}_{ax}", "m/s",
                                               f"wind at strip {label}, {ax} (Earth axes)")
                              for ax in ("north", "east", "down")])
            wind_b = wind_b_o + ca.mtimes(R_eb, wn)
            hd_air = ca.vertcat(hd[0:3] - wind_b, hd[3:12])
            ni = aero_.inflow_states
            lam = ca.vertcat(*[self.state(f"lam_{label}_{i + 1}", "m/s", "Peters inflow state")
                               for i in range(ni)]) if ni else ca.SX(0, 1)
            if ni:
                lam_states.extend([f"lam_{label}_{i + 1}" for i in range(ni)])
            lamd = ca.vertcat(*[self.der(f"lam_{label}_{i + 1}") for i in range(ni)]) if ni \
                else ca.SX(0, 1)
            Fh, res = funs[key](h, hd_air, hdd, lam, lamd, 0.0, rho, delta, dtip)
            if ni:
                inflow_res.append(([f"lam_{label}_{i + 1}" for i in range(ni)], res))
            self.strip_names.append(label)
            strip_positions.append((label, h[0:3]))
            self.wind_points.append(WindPoint(label, tuple(f"wind_{label}_{ax}" for ax in
                                                           ("north", "east", "down")),
                                              (f"{label}_north", f"{label}_east",
                                               f"{label}_altitude"), (1.0, 1.0, -1.0)))
            return Fh

        for k in st.strips:
            pt = st.points[k]
            m = st.members[pt.member]
            if m.name not in self.aero:
                continue
            sl = slice(12 * k, 12 * k + 12)
            Fh = strip_load(f"{m.name}_e{pt.element}", self.aero[m.name],
                            float(st.side_sign[pt.member]), H[sl], Hd[sl], Hdd[sl],
                            flap_of[m.name], m.length - pt.arc)
            F_ng[k] = F_ng[k] + pt.weight * Fh
        for part in self.rigid_parts:
            if part.name not in self._part_maps:
                continue
            k, T = self._part_maps[part.name]
            Td = ca.DM(T)
            sl = slice(12 * k, 12 * k + 12)
            Fh = strip_load(part.name, part.aero, 1.0, ca.mtimes(Td, H[sl]), ca.mtimes(Td, Hd[sl]),
                            ca.mtimes(Td, Hdd[sl]), 0.0, 1e3)
            F_ng[k] = F_ng[k] + part.length * ca.mtimes(Td.T, Fh)

        # ---- engines: thrust along the node's w_y
        thrusts = {}
        for e in self.engines:
            k = st.node_index(e.member, e.node)
            T_e = tmax[e.name] * sum((gain * thr[gname] for gname, gain in e.groups.items()), ca.SX(0))
            thrusts[e.name] = T_e
            F_ng[k] = F_ng[k] + ca.vertcat(T_e * H[12 * k + 6:12 * k + 9], ca.SX.zeros(9))

        # ---- equations
        Rtot = ca.vertcat(*[R[k] - F_ng[k] for k in range(P)])
        r_eps = ca.jtimes(H, eps, Rtot, True) \
            + k_scale * ca.mtimes(ca.DM(st.stiffness), eps - ca.DM(st.initial_strain)) \
            + ca.mtimes(ca.DM(st.damping), epsd)

        def resultant(blocks_h):
            f = ca.SX.zeros(3)
            mo = ca.SX.zeros(3)
            for h, Fk in blocks_h:
                f = f + Fk[0:3]
                mo = mo + _cross(h[0:3], Fk[0:3])
                for i in (1, 2, 3):
                    mo = mo + _cross(h[3 * i:3 * i + 3], Fk[3 * i:3 * i + 3])
            return ca.vertcat(f, mo)

        pts = [(H[12 * k:12 * k + 12], Rtot[12 * k:12 * k + 12]) for k in range(P)]
        pts += [(h, inertia_minus_gravity(hdd, Qe)) for h, hd, hdd, Qe in extra_rates]
        r_body = resultant(pts)
        F_res = resultant([(H[12 * k:12 * k + 12], F_ng[k]) for k in range(P)])

        # row scaling (no effect on solutions or linearisations; it makes the absolute trim
        # tolerance meaningful): strain rows by 1/K_ii (strain units), body rows by 1/mass
        k_diag = np.diag(st.stiffness).copy()
        k_diag[k_diag <= 0] = 1.0
        m_ref = float(max(st.point_inertia[:, 0, 0].sum(), 1.0))
        #: factor that turns each scaled equation row back into N, N m (by state name)
        self._row_unscale = dict({s: m_ref for s in ("u", "v", "w", "p", "q", "r")},
                                 **{nm + "_dot": float(k_diag[i])
                                    for i, nm in enumerate(self.strain_names)})
        self.set_implicit(["u", "v", "w", "p", "q", "r"], [r_body[i] / m_ref for i in range(6)])
        for i in range(n):
            self.set_der(eps[i], epsd[i])
        self.set_implicit(epsd_s, [r_eps[i] / float(k_diag[i]) for i in range(n)])
        for names, res in inflow_res:
            self.set_implicit(names, [res[i] for i in range(res.numel())])
        self.inflow_names = lam_states

        rates, v_earth = set_motion_kinematics(self, ms)

        # ---- outputs (the flight outputs of the rigid body, at O)
        publish_flight_outputs(self, ms, rates, v_earth, vel - wind_b_o, F_res, total_mass, g,
                               speed_scale, where=" at O", q_scale=100.0)
        self.output("total_mass", total_mass, "kg", "structure, rigid parts and payload")
        for e in self.engines:
            self.output(f"thrust_{e.name}", thrusts[e.name], "N", f"thrust of engine {e.name}")
        if self.engines:
            self.output("thrust", sum(thrusts.values(), ca.SX(0)), "N", "total thrust")
        kt = st.node_index(self.tip_member, -1)
        tip = H[12 * kt:12 * kt + 3]
        for i, ax in enumerate("xyz"):
            self.output(f"tip_{ax}", tip[i], "m", f"tip position {ax}_B")
        self.output("tip_deflection", -(tip[2] - float(H0[12 * kt + 2])), "m",
                    "upward tip displacement from the undeformed shape (body axes)")
        m0 = st.members[0]
        self.output("root_bending", k_scale * float(st.stiffness[2, 2] / m0.element_length)
                    * (eps[2] - float(st.initial_strain[2])), "N m",
                    "flatwise bending moment of the first element")
        for label, p_b in strip_positions:
            pe = ca.mtimes(R_eb.T, p_b)
            self.output(f"{label}_north", self.expr("north") + pe[0], "m", "strip position north")
            self.output(f"{label}_east", self.expr("east") + pe[1], "m", "strip position east")
            self.output(f"{label}_altitude", alt - pe[2], "m", "strip altitude")

        self._steady_index = [self.state_index(s) for s in
                              self.strain_names + [s + "_dot" for s in self.strain_names]
                              + self.inflow_names]
        if steady_limits:
            # redundant checks of the steady trim (trim imposes them as inequalities; simulation
            # and optimal control do not)
            for i in self._steady_index:
                nm = self.state_names[i]
                self.output(f"rate_{nm}", self.der(nm), self.states[i].unit + "/s",
                            f"d/dt {nm} (trim limit +-{STEADY_TOL:g})", lower=-STEADY_TOL,
                            upper=STEADY_TOL)

    # ------------------------------------------------------------------ helpers
    @property
    def elastic_states(self):
        """Names of the strain, strain-rate and inflow states (held steady in a trim)."""
        return [self.state_names[i] for i in self._steady_index]

    def steady_equations(self, xdot, x, u, p):
        """``der = 0`` of every strain, strain rate and inflow state: the equations a flight
        condition adds for the elastic part (a user equation of :class:`aerotrim.trim.TrimProblem`)."""
        return xdot[self._steady_index]

    def residual_jacobian(self):
        """CasADi Function ``(xdot, x, u, p) -> (F_xdot, F_x, F_u, F_p)``: the exact Jacobians of
        the residual, built once per model (``model._cache``) and shared by the trim's Newton
        (:class:`aerotrim.trim.TrimProblem`) and :func:`aerotrim.linearize` (through
        :func:`aerotrim.linearize.jacobians`), so a linearisation after a trim differentiates only
        the outputs.

        They are the expensive part of both: the strains move every point outboard of them, so
        ``F_x`` is dense and CasADi's symbolic Jacobian costs about ``n`` residuals (``n`` strains).
        Each block is differentiated by its own argument: CasADi's Jacobian by ``(xdot, x, u)``
        together has about twice the operations of the separate ones (4.8e6 vs 2.6e6 at 2
        elements per member; 1.66e7 vs 8.2e6 at 4)."""
        fn = self._cache.get("residual_jacobian")
        if fn is None:
            xd, x, u, p = (ca.SX.sym(k, nn) for k, nn in (("xdot", self.nx), ("x", self.nx),
                                                         ("u", self.nu), ("p", self.npar)))
            r = self.residual(xd, x, u, p)
            blocks = [ca.jacobian(r, v) for v in (xd, x, u, p)]
            fn = self._cache["residual_jacobian"] = ca.Function(
                "residual_jacobian", [xd, x, u, p], blocks,
                ["xdot", "x", "u", "p"], ["F_xdot", "F_x", "F_u", "F_p"])
            # E = F_xdot (free of xdot) and F0 for :attr:`dynamics`, without differentiating again
            # (a Function now: keeping the expressions would keep their graph in memory)
            self._cache["affine_parts"] = ca.Function(
                "affine_parts", [x, u, p], [blocks[0], ca.substitute(r, xd, ca.DM.zeros(self.nx))])
        return fn

    @property
    def dynamics(self):
        """CasADi Function ``f(x, u, p) -> xdot`` (exact): the residual is affine in ``xdot``
        (``E(x) xdot + F0(x) = 0``), so ``xdot = -E^-1 F0`` by an MX linear solve. ``E`` is the
        ``F_xdot`` of :meth:`residual_jacobian` when that is built (after a trim)."""
        if "dynamics" not in self._cache:
            X, U, Pp = (ca.MX.sym(k, nn) for k, nn in (("x", self.nx), ("u", self.nu),
                                                         ("p", self.npar)))
            parts = self._cache.get("affine_parts")   # built by residual_jacobian (a trim)
            if parts is None:
                xd = ca.SX.sym("xd", self.nx)
                x, u, p = (ca.SX.sym(k, nn) for k, nn in (("x", self.nx), ("u", self.nu),
                                                          ("p", self.npar)))
                r = self.residual(xd, x, u, p)
                parts = ca.Function("affine_parts", [x, u, p],
                                    [ca.jacobian(r, xd), ca.substitute(r, xd, ca.DM.zeros(self.nx))])
            E, F0 = parts(X, U, Pp)
            self._cache["dynamics"] = ca.Function("dynamics", [X, U, Pp], [ca.solve(E, -F0)],
                                                  ["x", "u", "p"], ["xdot"])
        return self._cache["dynamics"]

    def name_modes(self, lin, modes):
        """The modes of the linearisation ``lin`` of this aircraft with their names (called by
        ``lin.modes``): rigid-body modes by the flight-mode names, elastic modes by their
        dominant strain ("wing bending 1", "wing torsion 1", ...); see :func:`aircraft_modes`."""
        return _named_modes(self, lin, modes)

    def deformed_shape(self, x):
        """Node positions (m, body axes) of every member at the state vector ``x``:
        dict member -> (n_el + 1, 3) array."""
        st = self.structure
        eps = np.asarray(x, float).ravel()[[self.state_index(s) for s in self.strain_names]]
        fn = self._cache.get("h_function")
        if fn is None:
            e = ca.SX.sym("eps", st.n_strains)
            fn = self._cache["h_function"] = ca.Function("h", [e], [st.kinematics(e)])
        H = np.asarray(fn(eps), float).ravel()
        return {m.name: st.node_positions(H, m.name) for m in st.members}


# ---------------------------------------------------------------------- steady flight
def trim(aircraft, condition, *, fix=None, free=None, constraints=None, guess=None,
         parameters=None, tol=1e-10, options=None, method="auto"):
    """:func:`aerotrim.trim` of a :class:`FlexibleAircraft`: the flight condition holds its elastic
    and inflow states steady as well, so this is the generic trim (kept as the name studies and
    :func:`trim_payload` call)."""
    from ..trim import trim as generic_trim
    return generic_trim(aircraft, condition, fix=fix, free=free, constraints=constraints, guess=guess,
                        parameters=parameters, tol=tol, options=options, method=method)


def trim_payload(aircraft, condition, payloads, *, guess=None, parameters=None, predictor=True,
                 **kw):
    """Trims along the payload (kg) by continuation: each trim starts from the previous one (from
    the secant extrapolation of the last two with ``predictor``).

    Returns a list of :class:`aerotrim.trim.TrimResult`, one per payload.
    """
    from ..errors import TrimError
    out = []
    params = dict(parameters or {})
    for j, m in enumerate(payloads):
        params["payload"] = float(m)
        g = guess if not out else out[-1]
        if predictor and len(out) >= 2:
            g = _extrapolate(out[-2], out[-1], payloads[j - 2], payloads[j - 1], m)
        try:
            op = trim(aircraft, condition, guess=g, parameters=params, **kw)
        except TrimError:
            if not out or g is out[-1]:
                raise
            op = trim(aircraft, condition, guess=out[-1], parameters=params, **kw)
        out.append(op)
    return out


def _extrapolate(a, b, ma, mb, m):
    """A TrimResult-like start point linearly extrapolated in the payload."""
    from dataclasses import replace
    if mb == ma:
        return b
    t = (m - mb) / (mb - ma)
    return replace(b, x=b.x + t * (b.x - a.x), u=b.u + t * (b.u - a.u),
                   xdot=b.xdot + t * (b.xdot - a.xdot))


# ---------------------------------------------------------------------- modes
_ELASTIC_NAMES = {"ext": "wing extension", "twist": "wing torsion", "flap": "wing bending",
                  "chord": "wing chordwise bending"}


def _mass_function(aircraft):
    """CasADi Function ``(x, u, p) -> M``: the generalised mass of (strain accelerations, body
    accelerations) in N, N m (the Jacobian of the unscaled equations by the state derivatives)."""
    fn = aircraft._cache.get("flexible_mass")
    if fn is None:
        names = [s + "_dot" for s in aircraft.strain_names] + ["u", "v", "w", "p", "q", "r"]
        idx = [aircraft.state_index(s) for s in names]
        xd = ca.SX.sym("xd", aircraft.nx)
        x, u, p = (ca.SX.sym(k, nn) for k, nn in (("x", aircraft.nx), ("u", aircraft.nu),
                                                     ("p", aircraft.npar)))
        r = aircraft.residual(xd, x, u, p)
        scale = ca.DM([aircraft._row_unscale[s] for s in names])
        M = ca.jacobian(r[idx] * scale, xd[idx])
        fn = aircraft._cache["flexible_mass"] = ca.Function("flexible_mass", [x, u, p], [M])
    return fn


def aircraft_modes(aircraft, lin):
    """Modes of a linearised :class:`FlexibleAircraft`, named (for a linearisation of this
    aircraft the same table as ``lin.modes``, which calls :meth:`FlexibleAircraft.name_modes`).
    """
    if lin.model is aircraft:
        return lin.modes
    return _named_modes(aircraft, lin, lin.modes)


def _named_modes(aircraft, lin, base):
    """The modes ``base`` of the linearisation ``lin`` of ``aircraft``, named.

    A mode is *elastic* when the kinetic energy of its strain rates exceeds that of its body
    velocities (``eps'^H M_ee eps'`` vs ``beta^H M_bb beta``, ``M`` the generalised mass at the
    trim). Rigid-body modes get the usual flight-mode names (:mod:`aerotrim.modes`: phugoid, short
    period, dutch roll, roll subsidence, spiral, ...), elastic ones the name of their dominant strain
    by strain energy (``"wing bending 1"``, ``"wing torsion 1"``, ``"wing chordwise bending 1"``,
    numbered by frequency).

    Returns an :class:`aerotrim.modes.ModeTable` (the modes of ``base``, renamed).
    """
    from ..modes import ModeTable, _name_flight_modes
    names = list(lin.state_names)
    units = lin.units
    speed = lin.op.outputs.get("airspeed", 1.0)
    op = lin.op
    M = np.asarray(_mass_function(aircraft)(op.x, op.u, op.p), float)
    n = len(aircraft.strain_names)
    i_rate = [names.index(s + "_dot") for s in aircraft.strain_names]
    i_eps = [names.index(s) for s in aircraft.strain_names]
    i_body = [names.index(s) for s in ("u", "v", "w", "p", "q", "r")]
    K = np.diag(aircraft.structure.stiffness)
    kinds = [nm.rsplit("_", 1)[1] for nm in aircraft.strain_names]
    rigid, elastic = ModeTable(), []
    out = ModeTable()
    for m in base:
        w = max(abs(m.eigenvalue), 1e-9)
        table = {"m/s": 1.0 / speed, "rad/s": 1.0 / w, "m": w / speed}
        raw = np.array([c / table.get(un, 1.0) for c, un in zip(m.eigenvector, units)])
        e_dot, b = raw[i_rate], raw[i_body]
        t_el = float(np.real(np.conj(e_dot) @ M[:n, :n] @ e_dot))
        t_rb = float(np.real(np.conj(b) @ M[n:, n:] @ b))
        mode = type(m)(m.name, m.eigenvalue, m.eigenvector, m.state_names)
        if abs(m.eigenvalue) > 1e-9 and t_el > t_rb:
            eps = raw[i_eps]
            energy = {k: float(sum(K[i] * abs(eps[i]) ** 2 for i in range(n) if kinds[i] == k))
                      for k in _ELASTIC_NAMES}
            elastic.append((mode, max(energy, key=energy.get)))
        else:
            rigid.append(mode)
    _name_flight_modes(rigid, aircraft.mode_groups, 1e-9)
    count = {}
    for mode, kind in sorted(elastic, key=lambda e: e[0].natural_frequency):
        count[kind] = count.get(kind, 0) + 1
        mode.name = f"{_ELASTIC_NAMES[kind]} {count[kind]}"
    out.extend(sorted(list(rigid) + [e[0] for e in elastic], key=lambda m: m.natural_frequency))
    return out


def phugoid(aircraft, op):
    """The phugoid (:class:`aerotrim.modes.Mode`) of the aircraft linearised about the trim ``op``:
    the lowest-frequency oscillatory rigid-body mode named phugoid."""
    from ..linearize import linearize
    modes = aircraft_modes(aircraft, linearize(aircraft, op))
    cand = [m for m in modes if m.name == "phugoid" and m.is_oscillatory]
    if not cand:
        raise InputError("phugoid", [m.name for m in modes], "an oscillatory phugoid mode")
    return min(cand, key=lambda m: m.natural_frequency)


def phugoid_onset(aircraft, condition, bracket=(100.0, 200.0), tol=0.5, parameters=None,
                  start=None):
    """Payload (kg) where the phugoid's real part crosses zero, by bisection on ``bracket``.

    Each trim is warm-started from the nearest trim already found. Returns ``(payload, history)``
    with ``history`` a list of ``(payload, eigenvalue)``; raises :class:`InputError` when the
    bracket does not change the phugoid's stability.
    """
    params = dict(parameters or {})
    trims = {}

    def sigma(m):
        near = min(trims, key=lambda k: abs(k - m)) if trims else None
        guess = trims[near] if near is not None else start
        if guess is None:
            guess = trim_payload(aircraft, condition, list(np.linspace(0.0, m, 6)),
                                 parameters=params)[-1]
        op = trim(aircraft, condition, guess=guess, parameters=dict(params, payload=float(m)))
        trims[m] = op
        lam = phugoid(aircraft, op).eigenvalue
        hist.append((float(m), complex(lam)))
        return lam.real

    hist = []
    lo, hi = map(float, bracket)
    s_lo, s_hi = sigma(lo), sigma(hi)
    if np.sign(s_lo) == np.sign(s_hi):
        raise InputError("bracket", bracket, "payloads (kg) with the phugoid stable at one end and "
                         f"unstable at the other (real parts {s_lo:.4g}, {s_hi:.4g} 1/s)")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        s_mid = sigma(mid)
        if np.sign(s_mid) == np.sign(s_lo):
            lo, s_lo = mid, s_mid
        else:
            hi, s_hi = mid, s_mid
    return lo + (hi - lo) * (-s_lo) / (s_hi - s_lo), hist
