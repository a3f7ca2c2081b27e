"""A clamped very flexible wing: strain-based beam + strip aerodynamics as an :class:`aerotrim.Model`.

States: element strains ``eps`` (named ``<member>_e<k>_<ext|twist|flap|chord>``), their rates
(``..._dot``) and Peters inflow states of every strip (``lam_<member>_e<k>_<i>``, m/s).
Controls: one flap per lifting member (``flap_<member>``, rad, trailing edge down positive lift).
Parameters: ``speed`` (m/s), ``density`` (kg/m^3), ``root_angle`` (rad, nose up about body y),
``gravity`` (m/s^2 along +z_B; 0 switches weight off) and three tip loads that impose a static
deflection: ``tip_force`` (N, upward dead force), ``tip_follower_force`` (N, along the deformed
section's upward normal) and ``tip_moment`` (N m, flatwise bending moment about the deformed chord
axis, positive bending the tip up: uniform curvature). The residual is implicit: mass matrix,
apparent mass and inflow are coupled through the state derivatives.

Problem files (``kind = "flexible_wing"``)::

    name = "patil_hale_wing_nonlinear"
    kind = "flexible_wing"
    [flight]   speed = 25.0, density = 0.0889, root_angle_deg = 0.0, gravity = false
    [[member]] name, length, elements, EA, GJ, EI_flap, EI_chord (or stiffness = 4x4),
               mass, inertia (or inertia_chord + inertia_flap), cg = [y, z], damping_ratio,
               parent, side, sweep_deg, dihedral_deg, twist_deg, initial_strain
               [member.aero] chord, ref_axis, cl_alpha, cl0, cd0, cm0, cm_alpha, cl_delta,
                             cm_delta, alpha_stall_deg, inflow_states, tip_loss, speed_of_sound,
                             force_direction = "wind" (default) | "normal"
               [[member.element]]  one per element: any section key (EA .. stiffness, mass,
                             inertia, cg, damping_ratio) and [member.element.aero] keys that
                             override the member's for that element (spanwise tables)
    [[lumped_mass]] member, node, mass, offset = [x, y, z] (local frame: y along the chord
                    towards the leading edge), inertia = [Ixx, Iyy, Izz]
    [[point_load]]  member, node, force, moment (N, N m; body frame, or local if follower),
                    follower = false, offset = [x, y, z] (point of application, local frame)

Parameters are read by name everywhere (``speed``, ``density``, ``root_angle``, ``gravity``, the tip
loads). The static equilibrium is ``aerotrim.trim(wing, aerotrim.Equilibrium(), ...)``: the wing's
:meth:`FlexibleWing.solve_trim` hook gives the generic trim the beam's Newton with load stepping
(:meth:`FlexibleWing.equilibrium` is a thin wrapper). Strip loads: :mod:`aerotrim.aero.strip_nonlinear`
(local air velocity) coupled by :mod:`aerotrim.aeroelastic.strips`.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import casadi as ca
import numpy as np

from ..errors import InputError
from ..model import Model
from ..problems import number, section
from ..results import Record
from ..trim import TrimResult
from .members import Aerofoil, LumpedMass, Member, PointLoad, Section
from .statics import continuation
from .strip import strip_function
from .structure import BeamStructure, moment_hforce

__all__ = ["FlexibleWing", "Equilibrium", "from_problem"]

_KIND = ("ext", "twist", "flap", "chord")
G0 = 9.80665


@dataclass
class Equilibrium(TrimResult, Record):
    """A static aeroelastic equilibrium of a flexible wing: the :class:`aerotrim.TrimResult` of
    ``aerotrim.trim(wing, aerotrim.Equilibrium(), ...)`` with the beam's own quantities.

    Attributes
    ----------
    x, u, p, xdot : ndarray
        Model state (strains, zero rates, zero inflow), controls, parameters, zero derivatives.
    eps : ndarray
        Strains.
    h : ndarray
        Positions and frames of all points (body frame).
    iterations, steps : int
        Newton iterations and load steps.
    """

    record_kind = "equilibrium"
    eps: np.ndarray = None
    h: np.ndarray = None
    steps: int = 1

    @property
    def wing(self):
        """The :class:`FlexibleWing` (the trimmed model)."""
        return self.model

    def _par(self, name):
        return float(self.p[self.model.parameter_index(name)])

    @property
    def speed(self):
        """Airspeed (m/s)."""
        return self._par("speed")

    @property
    def root_angle(self):
        """Root pitch, nose up (rad)."""
        return self._par("root_angle")

    def to_dict(self):
        """:meth:`summary` with the solver status and iterations (``record()`` kind
        ``"equilibrium"``)."""
        return {"status": self.status, "iterations": self.iterations, "steps": self.steps,
                "residual": self.max_residual, **self.summary()}

    @property
    def tip_position(self):
        """Tip of the wing (m, body frame)."""
        return self.wing.structure.node_frame(self.h, self.wing.tip_member, -1)[0]

    @property
    def tip_displacement(self):
        """Tip displacement from the undeformed wing at the same root angle (m, body frame)."""
        return self.tip_position - self.wing.undeformed_tip(self.root_angle)

    @property
    def tip_vertical_displacement(self):
        """Upward tip displacement (m) (``-z_B``)."""
        return float(-self.tip_displacement[2]) + 0.0

    @property
    def tip_twist(self):
        """Elastic twist at the tip, nose up (rad): integral of kappa_x along root-to-tip chain."""
        return float(self.wing.tip_twist(self.eps))

    @property
    def tip_chord_twist(self):
        """Geometric twist of the tip chord in the root frame, nose up (rad): built-in twist plus
        elastic twist plus the twist that bending and sweep of the deformed wing give the chord
        (see :meth:`FlexibleWing.chord_twist`)."""
        return float(self.wing.chord_twist(self.h, self.root_angle))

    def chord_point_displacement(self, member, node, chord_fraction):
        """Displacement (m, body frame) of the point at ``chord_fraction`` of the chord from the
        leading edge at a node of a lifting member, from the undeformed wing at the same root
        angle (see :meth:`FlexibleWing.chord_point`)."""
        w = self.wing
        return (w.chord_point(self.h, member, node, chord_fraction)
                - w.chord_point(w.undeformed_h(self.root_angle), member, node, chord_fraction))

    @property
    def root_loads(self):
        """Loads at the root: ``force``/``moment`` (N, N m, body frame, about the root point) that
        the wing applies to its clamp, and the internal resultants of the root element
        ``axial`` (N), ``torsion``, ``flap_moment``, ``chord_moment`` (N m, local axes)."""
        return self.wing.root_loads(self)

    def summary(self):
        """JSON-ready dict: speed, root angle, gravity, tip displacement [x, y, z] (m, body axes),
        tip twist (rad, nose up) and root loads (the keys of ``aerotrim static --json``)."""
        return {"speed": self.speed, "root_angle": self.root_angle, "gravity": self._par("gravity"),
                "tip_displacement": self.tip_displacement.tolist(), "tip_twist": self.tip_twist,
                "root_loads": self.root_loads}

    def __str__(self):
        d = self.tip_displacement
        return (f"Equilibrium at V = {self.speed:.3f} m/s, root angle {self.root_angle:.4f} rad: tip "
                f"displacement ({d[0]:.4f}, {d[1]:.4f}, {d[2]:.4f}) m, tip twist "
                f"{self.tip_twist:.5f} rad")


def _single_thread():
    """BLAS limited to one thread: the dense algebra of a Newton step is small (n <= ~512), where
    thread start-up and oversubscription on a shared machine cost more than they gain."""
    from .tangent import single_thread
    return single_thread()


class _Lazy(dict):
    """A dict whose entries are built by a builder on first access (and then kept)."""

    def __init__(self, builders):
        super().__init__()
        self._builders = builders

    def __missing__(self, key):
        value = self[key] = self._builders[key]()
        return value


class FlexibleWing(Model):
    """A clamped flexible wing (or any clamped assembly of beam members) with strip aerodynamics.

    Parameters
    ----------
    structure : BeamStructure
    aero : dict member name -> Aerofoil
        Lifting members (others carry no aerodynamic load).
    speed, density, root_angle, gravity : float
        Default parameter values (m/s, kg/m^3, rad, m/s^2).
    name, description : str
    tip_member : str or None
        Member whose last node is "the tip" (default: the last member).
    loads : sequence of PointLoad
        Concentrated dead (body frame) or follower (local frame) loads acting in every analysis.
    gusts : bool
        Add the wind at every strip as disturbances ``wind_<member>_e<k>_<north|east|down>`` (m/s,
        tunnel axes = body axes: north along the flight direction +x_B, down +z_B; an upward gust is
        a negative ``down``), sampled by :func:`aerotrim.simulate` at the strip positions (outputs
        ``pos_<member>_e<k>_<x|y|z>``, m, :attr:`wind_points`). The air velocity at a strip is then
        ``(-V, 0, 0) + wind`` (:mod:`aerotrim.aero.strip_nonlinear`, gust form of the inflow: no
        gust rate needed, no apparent mass from the gust). Off by default (no disturbances).
    """

    def __init__(self, structure, aero=None, speed=10.0, density=1.225, root_angle=0.0, gravity=0.0,
                 name="flexible_wing", description="", tip_member=None, loads=(), gusts=False):
        super().__init__(name, description)
        self.structure = st = structure
        self.loads = list(loads)
        from ..aeroelastic.strips import BeamStrips
        self.aero = dict(aero or {})
        for k in self.aero:
            st.member_index(k)
        #: the strips of the lifting members (:class:`aerotrim.aeroelastic.strips.BeamStrips`)
        self.strips = BeamStrips(st, self.aero)
        self.tip_member = tip_member or st.members[-1].name
        st.member_index(self.tip_member)
        n = st.n_strains
        names = []
        for m in st.members:
            for e in range(m.elements):
                names += [f"{m.name}_e{e}_{k}" for k in _KIND]
        eps = ca.vertcat(*[self.state(nm, unit="-" if nm.endswith("ext") else "1/m",
                                      description="element strain") for nm in names])
        epsd_s = [self.state(nm + "_dot", unit="1/s" if nm.endswith("ext") else "1/(m s)",
                             description="strain rate") for nm in names]
        epsd = ca.vertcat(*epsd_s)
        V = self.parameter("speed", speed, unit="m/s", description="airspeed", lower=0.0)
        rho = self.parameter("density", density, unit="kg/m^3", description="air density", lower=0.0)
        alpha = self.parameter("root_angle", root_angle, unit="rad", description="root pitch, nose up")
        g = self.parameter("gravity", gravity, unit="m/s^2", description="gravity along +z_B")
        self._tip_force = self.parameter("tip_force", 0.0, unit="N",
                                         description="upward (-z_B) dead force at the tip")
        self._tip_follower = self.parameter("tip_follower_force", 0.0, unit="N",
                                            description="tip force along the deformed upward normal")
        self._tip_moment = self.parameter("tip_moment", 0.0, unit="N m",
                                          description="flatwise tip moment, tip up, about the chord")
        self._flap = {}
        for mname in self.aero:
            self._flap[mname] = self.control(f"flap_{mname}", unit="rad",
                                             description=f"flap of member {mname}")
        epsdd = ca.vertcat(*[self.der(s) for s in epsd_s])
        self._ip = {n: self.parameter_index(n) for n in self.parameter_names}
        self._strip_funs = {key: strip_function(a, side)
                            for key, (a, side) in self.strips.groups.items()}
        self._strips = [(sp.point, sp.member, sp.inflow) for sp in self.strips.strips]
        lam_all, lamd_all = [], []
        for sp in self.strips.strips:
            ni = sp.inflow.stop - sp.inflow.start
            syms = [self.state(f"lam_{sp.member}_e{sp.element}_{i + 1}", unit="m/s",
                               description="Peters inflow state") for i in range(ni)]
            lam_all += syms
            lamd_all += [self.der(s) for s in syms]
        self.n_inflow = len(lam_all)
        lam = ca.vertcat(*lam_all) if lam_all else ca.SX(0, 1)
        lamd = ca.vertcat(*lamd_all) if lamd_all else ca.SX(0, 1)

        H = st.kinematics(eps, alpha)
        Hd, Hdd = st.rates(H, eps, epsd, epsdd)
        self.gusts = bool(gusts)
        wind = None
        if self.gusts:
            from ..wind.fields import WindPoint
            wind = []
            for sp in self.strips.strips:
                tag = f"{sp.member}_e{sp.element}"
                dn = tuple(f"wind_{tag}_{a}" for a in ("north", "east", "down"))
                wind.append(ca.vertcat(*[self.disturbance(d, unit="m/s",
                                                          description="wind at the strip") for d in dn]))
                pos = tuple(f"pos_{tag}_{a}" for a in "xyz")
                self.wind_points.append(WindPoint(tag, dn, pos))
        F, inflow = self._external(H, Hd, Hdd, lam, lamd, V, rho, g, tip_force=self._tip_force,
                                   tip_follower=self._tip_follower, tip_moment=self._tip_moment,
                                   wind=wind)
        r = st.residual(eps, epsd, epsdd, F, H=H, Hdd=Hdd)
        for i in range(n):
            self.set_der(eps[i], epsd[i])
        self.set_implicit(epsd_s, [r[i] for i in range(n)])
        for (k, mname, sl), res in zip(self._strips, inflow):
            if sl.stop > sl.start:
                self.set_implicit(lam_all[sl], [res[i] for i in range(res.numel())])

        tip = H[12 * st.node_index(self.tip_member, -1):][0:3]
        for i, ax in enumerate("xyz"):
            self.output(f"tip_{ax}", tip[i], unit="m", description=f"tip position {ax}_B")
        self.output("tip_twist", self.tip_twist(eps), unit="rad",
                    description="elastic tip twist: integral of the twist strain, nose up")
        self.output("tip_chord_twist", self.chord_twist(H, alpha), unit="rad",
                    description="geometric twist of the tip chord in the root frame, nose up")
        root = ca.mtimes(ca.DM(st.stiffness[0:4, 0:4]), eps[0:4] - ca.DM(st.initial_strain[0:4])) \
            / st.members[0].element_length
        for i, nm in enumerate(("root_axial", "root_torsion", "root_flap_moment", "root_chord_moment")):
            self.output(nm, root[i], unit="N" if i == 0 else "N m", description="root element resultant")
        if self.gusts:
            for sp in self.strips.strips:
                for i, a in enumerate("xyz"):
                    self.output(f"pos_{sp.member}_e{sp.element}_{a}", H[12 * sp.point + i], unit="m",
                                description="strip position (body axes)")
        self._cache_static = None
        self._cache_lin = None
        #: default flutter sweep ``(start, stop, count)`` in m/s (problem file ``speeds``)
        self.speeds = None

    # ------------------------------------------------------------------ explicit dynamics
    @property
    def dynamics(self):
        """CasADi Function ``f(x, u, p) -> xdot`` (exact).

        The residual is affine in ``xdot`` (``E(x) xdot + F0(x) = 0``, ``E`` holding the
        generalised and apparent mass and the inflow matrices), so ``xdot = -E^-1 F0`` is formed as
        an MX linear solve, differentiable by CasADi, instead of a symbolic inverse of ``E``.
        """
        if "dynamics" not in self._cache:
            X, U, P = (ca.MX.sym(k, n) for k, n in (("x", self.nx), ("u", self.nu), ("p", self.npar)))
            xd = ca.SX.sym("xd", self.nx)
            x, u, p = ca.SX.sym("x", self.nx), ca.SX.sym("u", self.nu), ca.SX.sym("p", self.npar)
            r = self.residual(xd, x, u, p)
            parts = ca.Function("affine_parts", [x, u, p],
                                [ca.jacobian(r, xd),
                                 ca.substitute(r, xd, ca.DM.zeros(self.nx))])
            E, F0 = parts(X, U, P)
            self._cache["dynamics"] = ca.Function("dynamics", [X, U, P], [ca.solve(E, -F0)],
                                                  ["x", "u", "p"], ["xdot"])
        return self._cache["dynamics"]

    # ------------------------------------------------------------------ loads
    def _external(self, H, Hd, Hdd, lam, lamd, V, rho, g, u=None, tip_force=0.0, tip_follower=0.0,
                  tip_moment=0.0, strips=True, wind=None):
        st = self.structure
        F = st.gravity_hforce(ca.vertcat(0, 0, g)) if g is not None else ca.SX.zeros(12 * st.n_points)
        k = st.node_index(self.tip_member, -1)
        s = st.side_sign[st.member_index(self.tip_member)]
        h_tip = H[12 * k:12 * k + 12]
        F[12 * k + 2] = F[12 * k + 2] - tip_force
        F[12 * k:12 * k + 3] = F[12 * k:12 * k + 3] + tip_follower * s * h_tip[9:12]
        F[12 * k:12 * k + 12] = F[12 * k:12 * k + 12] \
            + moment_hforce(-s * tip_moment * h_tip[6:9], h_tip)
        if self.loads:
            F = F + st.point_load_hforce(H, self.loads)
        blocks = [F[12 * k:12 * k + 12] for k in range(st.n_points)]
        inflow = []
        names = list(self.aero)
        for j, sp in enumerate(self.strips.strips if strips else ()):
            k, sl = sp.point, sp.inflow
            delta = self._flap[sp.member] if u is None else u[names.index(sp.member)]
            sl_h = slice(12 * k, 12 * k + 12)
            if wind is None:
                Fh, res = self._strip_funs[sp.group](H[sl_h], Hd[sl_h], Hdd[sl_h], lam[sl], lamd[sl],
                                                     V, rho, delta, sp.d_tip)
            else:
                Fh, res = self._gust_fun(sp.group)(H[sl_h], Hd[sl_h], Hdd[sl_h], lam[sl], lamd[sl],
                                                   ca.vertcat(-V, 0, 0) + wind[j], wind[j], rho,
                                                   delta, sp.d_tip)
            blocks[k] = blocks[k] + sp.weight * Fh
            inflow.append(res)
        return ca.vertcat(*blocks), inflow

    def _gust_fun(self, key):
        """Strip Function ``(h, h', h'', mu, mu', v_air, gust, rho, delta, d_tip)`` of a group in the
        gust form (:func:`aerotrim.aero.strip_nonlinear.strip_load_expressions`, ``gust``)."""
        funs = self.__dict__.setdefault("_gust_funs", {})
        if key not in funs:
            from ..aero.strip_nonlinear import strip_load_expressions
            a, side = self.strips.groups[key]
            n = a.inflow_states
            h, hd, hdd = (ca.SX.sym(k, 12) for k in ("h", "h_dot", "h_ddot"))
            lam, lamd = ca.SX.sym("mu", n), ca.SX.sym("mu_dot", n)
            va, gust = ca.SX.sym("v_air", 3), ca.SX.sym("gust", 3)
            rho, delta, dtip = (ca.SX.sym(k) for k in ("rho", "delta", "d_tip"))
            F, r = strip_load_expressions(a, side, h, hd, hdd, lam, lamd, va, ca.SX.zeros(3), rho,
                                          delta, dtip, gust=gust)
            funs[key] = ca.Function("gust_strip", [h, hd, hdd, lam, lamd, va, gust, rho, delta, dtip],
                                    [F, r])
        return funs[key]

    def tip_twist(self, eps):
        """Elastic twist (rad, nose up) at the tip: sum of ``(kappa_x - kappa_x0) L_e`` along the
        root-to-tip chain of members (numeric or SX ``eps``)."""
        st = self.structure
        w = np.zeros(st.n_strains)
        m = st.members[st.member_index(self.tip_member)]
        while True:
            i = st.member_index(m.name)
            w[st.strain_slice(m.name)][1::4] = st.side_sign[i] * m.element_length
            if m.parent is None:
                break
            m = st.members[st.member_index(m.parent)]
        d = eps - (ca.DM(st.initial_strain) if isinstance(eps, (ca.SX, ca.MX)) else st.initial_strain)
        return ca.dot(ca.DM(w), d) if isinstance(eps, (ca.SX, ca.MX)) else float(w @ d)

    def chord_twist(self, H, root_angle=0.0, member=None, node=-1):
        """Geometric twist of the chord at a node in the root frame, nose up (rad).

        ``atan2(-c_z, c_x)`` of the chord direction ``c = R^T w_y`` (towards the leading edge) in
        the root frame ``R`` (body axes turned nose up by ``root_angle``): the built-in twist of the
        members, the elastic twist and the twist that bending with sweep or dihedral gives the chord.
        Zero for the undeformed untwisted wing; not the integral of the twist strain (that is
        :meth:`tip_twist`, the elastic twist). ``H`` numeric (returns a float) or SX; default
        node: the tip.
        """
        from .rotation import axis_rotation
        k = self.structure.node_index(member or self.tip_member, node)
        symbolic = isinstance(H, (ca.SX, ca.MX)) or isinstance(root_angle, (ca.SX, ca.MX))
        wy = H[12 * k + 6:12 * k + 9]
        c = ca.mtimes(axis_rotation(1, root_angle).T, wy if symbolic else ca.DM(np.asarray(wy, float)))
        th = ca.atan2(-c[2], c[0])
        return th if symbolic else float(th)

    def chord_point(self, H, member, node, chord_fraction):
        """Position (m, body frame) of the point at ``chord_fraction`` of the chord from the
        leading edge at a node of a lifting member: ``p + (ref_axis - chord_fraction) c w_y``
        (``w_y`` along the chord towards the leading edge). Numeric ``H``."""
        if member not in self.strips.aerofoils:
            raise InputError("member", member, f"a lifting member: one of {list(self.aero)}")
        st = self.structure
        m = st.members[st.member_index(member)]
        node_ = int(node) % (m.elements + 1)
        a = self.strips.aerofoils[member][min(node_, m.elements - 1)]
        p, C = st.node_frame(H, member, node)
        return p + (a.ref_axis - chord_fraction) * a.chord * C[:, 1]

    def undeformed_h(self, root_angle=0.0):
        """``h`` of every point of the undeformed wing at a root angle (numeric)."""
        return self._static()["tangent"].chain.h(self.structure.initial_strain, root_angle)

    def undeformed_tip(self, root_angle=0.0):
        """Tip position of the undeformed wing at a root angle (m, body frame)."""
        h = self._static()["tangent"].chain.h(self.structure.initial_strain, root_angle)
        return self.structure.node_frame(h, self.tip_member, -1)[0]

    # ------------------------------------------------------------------ indices
    @property
    def n_strains(self):
        """Number of strain states (4 per element); the rates follow, then the inflow states."""
        return self.structure.n_strains

    def parameters_for(self, speed=None, density=None, root_angle=None, gravity=None, tip_force=None,
                       tip_follower_force=None, tip_moment=None):
        """Parameter vector with the given overrides (``gravity`` True/False or m/s^2; ``tip_force``
        upward dead tip force in N; ``tip_follower_force`` tip force along the deformed upward
        normal in N; ``tip_moment`` flatwise tip moment in N m, positive bending the tip up)."""
        if gravity is not None:
            gravity = G0 if gravity is True else (0.0 if gravity is False else float(gravity))
        given = dict(speed=speed, density=density, root_angle=root_angle, gravity=gravity,
                     tip_force=tip_force, tip_follower_force=tip_follower_force,
                     tip_moment=tip_moment)
        p = self.parameter_vector({k: v for k, v in given.items() if v is not None})
        if not self._par(p, "speed") > 0:
            raise InputError("speed", float(self._par(p, "speed")), "a positive airspeed (m/s)")
        if not self._par(p, "density") >= 0:
            raise InputError("density", float(self._par(p, "density")),
                             "a non-negative density (kg/m^3)")
        return p

    # ------------------------------------------------------------------ static aeroelasticity
    def _static(self):
        """Cached pieces of the static problem (rates and inflow zero), each built on first use.

        ``tangent``: :class:`aerotrim.beam.tangent.StaticTangent` (residual and exact tangent
        stiffness by recursion along the chain, what Newton uses); ``J(eps, u, p)``: the tangent
        stiffness (ndarray); ``r``, ``F``, ``h``: CasADi Functions of the residual (the SX graph of
        ``J^T (-F_h) + K (eps - eps0)``), of the external generalised forces and of the kinematics
        ``h(eps, root_angle)``.
        """
        if self._cache_static is None:
            self._cache_static = _Lazy({"tangent": self._build_tangent, "r": self._build_residual,
                                        "F": self._build_forces, "h": self._build_h,
                                        "J": lambda: self._static()["tangent"].jacobian})
        return self._cache_static

    def _static_symbols(self):
        n = self.structure.n_strains
        return ca.SX.sym("eps", n), ca.SX.sym("u", self.nu), ca.SX.sym("p", self.npar)

    def _par(self, p, name):
        """Parameter ``name`` of a parameter vector (numeric or symbolic)."""
        return p[self._ip[name]]

    def _static_forces(self, H, u, p):
        z = ca.SX.zeros(H.numel())
        q = lambda n: self._par(p, n)
        F, _ = self._external(H, z, z, ca.SX.zeros(max(self.n_inflow, 0)),
                              ca.SX.zeros(max(self.n_inflow, 0)), q("speed"), q("density"),
                              q("gravity"), u=u, tip_force=q("tip_force"),
                              tip_follower=q("tip_follower_force"), tip_moment=q("tip_moment"))
        return F

    def _build_tangent(self):
        """The :class:`~aerotrim.beam.tangent.StaticTangent` of the static problem: the tip loads
        by a one-point Function, point loads (if any) as an SX Function of ``H``, the strips of each lifting member by one mapped
        strip Function with its 12x12 derivative, the weight numerically (it does not depend on
        ``H``); built in O(1) per strip."""
        from .tangent import LoadModel, StaticTangent
        st = self.structure
        i_a = self._ip["root_angle"]
        _, u, p = self._static_symbols()
        k_tip = st.node_index(self.tip_member, -1)
        s_tip = st.side_sign[st.member_index(self.tip_member)]
        h, tf, tff, tm = ca.SX.sym("h", 12), ca.SX.sym("tf"), ca.SX.sym("tff"), ca.SX.sym("tm")
        F_tip = ca.SX.zeros(12)
        F_tip[2] = F_tip[2] - tf
        F_tip[0:3] = F_tip[0:3] + tff * s_tip * h[9:12]
        F_tip = F_tip + moment_hforce(-s_tip * tm * h[6:9], h)          # as in _external
        tip = ca.Function("static_tip", [h, tf, tff, tm], [F_tip, ca.densify(ca.jacobian(F_tip, h))])
        names = list(self.aero)
        i_tf, i_tff, i_tm = (self._ip[n] for n in ("tip_force", "tip_follower_force", "tip_moment"))
        i_v, i_rho, i_g = (self._ip[n] for n in ("speed", "density", "gravity"))
        mapped = [([k_tip], tip, lambda u, p: (p[i_tf], p[i_tff], p[i_tm]))]
        for key, sf in self._strip_funs.items():
            rows = self.strips.of_group(key)
            if not rows:
                continue
            mname = key[0]
            ni = sf.size1_in(3)
            h, V, rho, delta, dtip, w = (ca.SX.sym(k, 12 if k == "h" else 1)
                                         for k in ("h", "V", "rho", "delta", "d_tip", "w"))
            Fh, _ = sf(h, ca.SX.zeros(12), ca.SX.zeros(12), ca.SX.zeros(ni), ca.SX.zeros(ni), V, rho,
                       delta, dtip)
            Fw = w * Fh
            fun = ca.Function(f"static_strip_{mname}_{key[1]}", [h, V, rho, delta, dtip, w],
                              [Fw, ca.densify(ca.jacobian(Fw, h))])
            pts = [sp.point for sp in rows]
            dtips = np.array([sp.d_tip for sp in rows])
            weights = np.array([sp.weight for sp in rows])
            j = names.index(mname)
            mapped.append((pts, fun, lambda u, p, j=j, dt=dtips, wt=weights:
                           (p[i_v], p[i_rho], u[j], dt, wt)))
        q = st.point_inertia[:, 0, :]
        weight = lambda u, p: (q[:, :, None] * np.array([0.0, 0.0, p[i_g]])).reshape(-1, 12)
        if self.loads:
            H = ca.SX.sym("H", 12 * st.n_points)
            loads = LoadModel(H, [u, p], st.point_load_hforce(H, self.loads), mapped=mapped,
                              constant=weight)
        else:
            loads = LoadModel(st.n_points, [u, p], None, mapped=mapped, constant=weight)
        return StaticTangent(st, loads, root_angle=lambda u, p: p[i_a],
                             names=self.state_names[:self.n_strains])

    def _build_residual(self):
        st = self.structure
        eps, u, p = self._static_symbols()
        H = st.kinematics(eps, self._par(p, "root_angle"))
        r = st.generalised_force(H, eps, -self._static_forces(H, u, p)) \
            + st.elastic_force(eps, ca.SX.zeros(st.n_strains))
        return ca.Function("static_r", [eps, u, p], [r])

    def _build_forces(self):
        eps, u, p = self._static_symbols()
        return ca.Function("static_F", [eps, u, p],
                           [self._static_forces(self.structure.kinematics(eps, self._par(p, "root_angle")),
                                                u, p)])

    def _build_h(self):
        eps, _, _ = self._static_symbols()
        a = ca.SX.sym("a")
        return ca.Function("h", [eps, a], [self.structure.kinematics(eps, a)])

    def equilibrium(self, speed=None, root_angle=None, gravity=None, density=None, controls=None,
                    guess=None, steps=1, tol=1e-10, tip_force=None, method="newton",
                    tip_follower_force=None, tip_moment=None):
        """Nonlinear static aeroelastic equilibrium (Newton, exact Jacobian, load stepping).

        The residual and its exact tangent come from :class:`aerotrim.beam.tangent.StaticTangent`
        (recursion along the chain, built once per wing and kept); Newton reuses the LU factors
        of the last exact Jacobian for chord steps once it converges quadratically
        (:func:`aerotrim.beam.statics.newton`). A failure raises :class:`SolveError` naming the
        residual and the strain with the largest residual.

        Parameters
        ----------
        speed : float
            Airspeed (m/s); default the model's parameter value.
        root_angle : float
            Root pitch angle, nose up (rad).
        gravity : bool or float
            Weight on (9.80665 m/s^2 along +z_B), off, or an acceleration (m/s^2).
        density : float
            Air density (kg/m^3).
        tip_force : float
            Upward dead force at the tip (N), e.g. to impose a static deflection.
        tip_follower_force : float
            Force at the tip along the deformed section's upward normal (N).
        tip_moment : float
            Flatwise bending moment at the tip about the deformed chord axis (N m, tip up).
        controls : dict or None
            Flap deflections by control name (rad).
        guess : Equilibrium or array or None
            Starting strains (continuation along a sweep).
        steps : int
            Initial number of load steps (dynamic pressure and weight ramped together).
        method : "newton" or "ipopt"
            Newton with load stepping, or Ipopt on the feasibility problem (exact Jacobian).

        Returns
        -------
        Equilibrium
        """
        from ..conditions import Equilibrium as Static
        from ..trim import TrimProblem
        p = self.parameters_for(speed, density, root_angle, gravity, tip_force, tip_follower_force,
                                tip_moment)
        if method not in ("newton", "ipopt"):
            raise InputError("method", method, "'newton' or 'ipopt'")
        tp = TrimProblem(self, Static(), dict(zip(self.parameter_names, p)))
        for name, v in zip(self.control_names, self.control_vector(controls)):
            tp.fix(name, v)
        tp.square_options = {"steps": steps,
                             "guess": None if guess is None else getattr(guess, "eps", guess)}
        return tp.solve(tol=tol, method="ipopt" if method == "ipopt" else "newton")

    def solve_trim(self, problem, tol, method="auto"):
        """The square solver :func:`aerotrim.trim` uses for this wing (``TrimProblem.solve`` hook).

        Takes the static equilibrium (condition ``aerotrim.Equilibrium``, no state held, no
        parameter freed, no user equation): at rest the strain-rate, rate and inflow equations hold
        exactly with zero rates and inflow (``A 0 + (V/b) 0 = c w34' = 0``), so the unknowns reduce
        to the strains, solved on the static residual ``J^T(-F) + K(eps - eps0) = 0`` by Newton with
        the exact recursive tangent (:class:`aerotrim.beam.tangent.StaticTangent`, LU reuse) and
        load stepping from the unloaded wing (density, weight and tip loads ramped together,
        ``problem.square_options["steps"]``, default 1), or by Ipopt on the same residual for
        ``method="ipopt"``. Controls not fixed are held at their nominal values (the answer of the
        generic regularised trim: any flap setting balances). Returns None for any other trim (the
        generic path solves it) and raises :class:`SolveError` when Newton fails.
        """
        from ..conditions import Equilibrium as Static
        names = self._cache.get("state_names")
        if names is None:
            names = self._cache["state_names"] = (self.state_names,
                                                  {f"der_{n}" for n in self.state_names})
        names, ders = names
        if type(problem.condition) is not Static or problem._free_params or problem._user \
                or len(problem._equations) != len(ders) or not ders.issuperset(problem._equations) \
                or any(n in problem._fixed for n in names):
            return None
        import time
        t0 = time.perf_counter()
        opts = getattr(problem, "square_options", {})
        f = self._static()
        p = problem.p.copy()
        u = self.control_vector()
        if problem._warm is not None:
            u = problem._warm[2].copy()
        for j, name in enumerate(self.control_names):
            if name in problem._fixed:
                u[j] = problem._fixed[name]
        n = self.n_strains
        guess = opts.get("guess")
        if guess is None and problem._warm is not None:
            guess = problem._warm[1][:n]
        x0 = self.structure.initial_strain if guess is None else np.asarray(guess, float)
        T = f["tangent"]
        last = [None, None]                 # the last residual Newton evaluated, and where
        if method == "ipopt":
            from .statics import _ipopt
            eps, it = _ipopt(lambda x, _: f["r"](x, u, p), None, np.asarray(x0, float), tol)
            ns, solver = 1, "ipopt"
        else:
            def fun(x, q):
                last[0], last[1] = T.residual(x, u, q), np.array(x, float)
                return last[0]

            jac = lambda x, q: T.jacobian(x, u, q)
            kw = dict(tol=tol, what=f"static aeroelastic residual of {self.name}", names=T.names)
            steps = int(opts.get("steps", 1))
            if guess is not None:
                p_of, steps = (lambda t: p), 1
            else:
                ramp = [self._ip[k] for k in ("density", "gravity", "tip_force", "tip_follower_force",
                                              "tip_moment")]

                def p_of(t):
                    q = p.copy()
                    q[ramp] *= t
                    return q
            with _single_thread():
                eps, it, ns, _ = continuation(fun, jac, x0, p_of, steps=steps, **kw)
            solver = "newton"
        x = np.zeros(self.nx)
        x[:n] = eps
        h = T.chain.h(eps, self._par(p, "root_angle"))
        if method == "ipopt" or last[1] is None or not np.array_equal(last[1], eps):
            last = [T.residual(eps, u, p)]
        r = np.asarray(last[0], float).ravel()
        res = {f"eq_{nm}": 0.0 for nm in names}
        for i in range(n):
            res[f"eq_{names[n + i]}"] = float(r[i])
        res.update(dict.fromkeys(ders, 0.0))
        return Equilibrium(self, problem.condition, x, u, p, np.zeros(self.nx), res,
                           "Solve_Succeeded", it, time.perf_counter() - t0, [], solver,
                           eps=eps, h=h, steps=ns)

    def root_loads(self, eq):
        """Root loads of an equilibrium (see :attr:`Equilibrium.root_loads`)."""
        st = self.structure
        F = self._static()["tangent"].forces(eq.eps, eq.u, eq.p).ravel()
        force, moment = np.zeros(3), np.zeros(3)
        for k in range(st.n_points):
            h, f = eq.h[12 * k:12 * k + 12], F[12 * k:12 * k + 12]
            force += f[0:3]
            moment += np.cross(h[0:3], f[0:3])
            for i in (1, 2, 3):
                moment += np.cross(h[3 * i:3 * i + 3], f[3 * i:3 * i + 3])
        res = st.stiffness[0:4, 0:4] @ (eq.eps[0:4] - st.initial_strain[0:4]) / st.members[0].element_length
        return {"force": force.tolist(), "moment": moment.tolist(), "axial": float(res[0]),
                "torsion": float(res[1]), "flap_moment": float(res[2]), "chord_moment": float(res[3])}

    # ------------------------------------------------------------------ linearisation
    def _lin_functions(self):
        """Per lifting member ``(strip points, weights, tip distances, ni, fun)`` with ``fun`` the
        strip load and inflow Jacobians w.r.t. ``(h, h', h'', lambda, lambda')`` at rest (rates and
        inflow zero), mapped over the member's strips: one buffered call per member."""
        if self._cache_lin is None:
            from .tangent import Buffered
            funs = {}
            for key, sf in self._strip_funs.items():
                rows = self.strips.of_group(key)
                pts = [sp.point for sp in rows]
                mname = key[0]
                if not pts:
                    continue
                ni = sf.size1_in(3)
                h, V, rho, delta, dtip = (ca.SX.sym(k, 12 if k == "h" else 1)
                                          for k in ("h", "V", "rho", "delta", "d_tip"))
                hd, hdd, lam, lamd = (ca.SX.sym(k, n) for k, n in
                                      (("hd", 12), ("hdd", 12), ("lam", ni), ("lamd", ni)))
                Fh, res = sf(h, hd, hdd, lam, lamd, V, rho, delta, dtip)
                wrt = ca.vertcat(h, hd, hdd, lam, lamd)
                jac = [ca.densify(ca.substitute(ca.jacobian(e, wrt), ca.vertcat(hd, hdd, lam, lamd),
                                                ca.DM.zeros(24 + 2 * ni))) for e in (Fh, res)]
                fun = ca.Function(f"strip_jac_{mname}_{key[1]}", [h, V, rho, delta, dtip], jac)
                funs[key] = (np.array(pts), np.array([sp.weight for sp in rows]),
                             np.array([sp.d_tip for sp in rows]), ni,
                             Buffered(fun.map(len(pts), "serial")))
            self._cache_lin = {"strip": funs}
        return self._cache_lin

    def state_jacobians(self, xdot, x, u, p):
        """``(F_xdot, F_x)`` of the model residual at a static equilibrium, for :func:`aerotrim.linearize`.

        At rest (``xdot = 0``, zero strain rates) the exact blocks are ``E`` and ``-A`` of
        :meth:`linearize_equilibrium`, assembled from the beam's recursive tangent instead of the
        generic symbolic Jacobian (about 24 s at 16 elements). Elsewhere None: the generic path.
        """
        n = self.structure.n_strains
        x, u, p = (np.asarray(v, float).ravel() for v in (x, u, p))
        scale = max(1.0, float(np.max(np.abs(x[:n]), initial=0.0)))
        if np.max(np.abs(np.asarray(xdot, float)), initial=0.0) > 1e-9 * scale \
                or np.max(np.abs(x[n:2 * n]), initial=0.0) > 1e-12:
            return None
        eps = x[:n]
        T = self._static()["tangent"]
        rest = SimpleNamespace(eps=eps, u=u, p=p, h=np.asarray(T.chain.h(eps, self._par(p, "root_angle"))))
        E, A = self.linearize_equilibrium(rest)
        return E, -A

    def linearize_equilibrium(self, eq):
        """Linearised equations ``E dx' = A dx`` about a static equilibrium (state order of the model).

        Assembled from the exact Jacobians: ``J_he`` at the deformed shape, the tangent stiffness of
        the static aeroelastic residual (elastic + geometric + aerodynamic stiffness), the generalised
        mass ``J^T Q J`` and the strip derivatives of loads and inflow with respect to the local
        ``(h, h', h'', lambda, lambda')`` (at rest the gyroscopic terms vanish).

        Returns
        -------
        E, A : ndarray (nx, nx)
        """
        from .linear import mass_matrix
        st, n, nl = self.structure, self.structure.n_strains, self.n_inflow
        lf = self._lin_functions()
        T = self._static()["tangent"]
        strips = [k for k, _, _ in self._strips]
        with _single_thread():
            fr = T.chain.frames(eq.eps, self._par(eq.p, "root_angle"), twists=True)
            J = dict(zip(strips, T.chain.point_jacobian(fr, strips)))     # dh_k/deps at strips
            K = T.jacobian(eq.eps, eq.u, eq.p)
            # J^T Q J is invariant under the rigid root rotation, so J at zero root angle serves
            M = mass_matrix(st, eq.eps)
        nx = 2 * n + nl
        E, A = np.zeros((nx, nx)), np.zeros((nx, nx))
        ie, iv, il = slice(0, n), slice(n, 2 * n), slice(2 * n, nx)
        E[ie, ie] = np.eye(n)
        A[ie, iv] = np.eye(n)
        Ms, Cm, Km = M.copy(), st.damping.copy(), K.copy()
        Lam = np.zeros((n, nl))
        Ein = np.zeros((nl, nx))
        Ain = np.zeros((nl, nx))
        names = list(self.aero)
        strip_jac = {}
        for key, (pts, wts, dts, ni, fun) in lf["strip"].items():
            m_ = len(pts)
            c = 36 + 2 * ni
            dF, dR = fun(eq.h.reshape(-1, 12)[pts], np.full(m_, self._par(eq.p, "speed")),
                         np.full(m_, self._par(eq.p, "density")),
                         np.full(m_, eq.u[names.index(key[0])]), dts)
            dF = wts[:, None, None] * dF.reshape(m_, c, 12).transpose(0, 2, 1)
            dR = dR.reshape(m_, c, ni).transpose(0, 2, 1)
            strip_jac.update({int(k): (dF[i], dR[i]) for i, k in enumerate(pts)})
        for k, mname, sl in self._strips:
            Jk = J[k]
            ni = sl.stop - sl.start
            dF, dR = strip_jac[k]
            F_hd, F_hdd, F_l = dF[:, 12:24], dF[:, 24:36], dF[:, 36:36 + ni]
            Ms -= Jk.T @ F_hdd @ Jk
            Cm = Cm - Jk.T @ F_hd @ Jk
            Lam[:, sl] -= Jk.T @ F_l
            if ni:
                R_h, R_hd, R_hdd = dR[:, 0:12], dR[:, 12:24], dR[:, 24:36]
                R_l, R_ld = dR[:, 36:36 + ni], dR[:, 36 + ni:36 + 2 * ni]
                Ein[sl, iv] = R_hdd @ Jk
                Ein[sl, 2 * n + sl.start:2 * n + sl.stop] = R_ld
                Ain[sl, ie] = -R_h @ Jk
                Ain[sl, iv] = -R_hd @ Jk
                Ain[sl, 2 * n + sl.start:2 * n + sl.stop] = -R_l
        E[iv, iv] = Ms
        A[iv, ie] = -Km
        A[iv, iv] = -Cm
        A[iv, il] = -Lam
        E[il], A[il] = Ein, Ain
        return E, A

    def eigenvalues(self, eq):
        """Eigenvalues (1/s) and right eigenvectors (unit 2-norm) of the aeroelastic system
        linearised at ``eq``.

        ``E`` (identity, generalised plus apparent mass, Peters inflow matrices) is invertible, so
        the pencil ``A v = s E v`` is solved as the standard problem ``(E^-1 A) v = s v`` (one LU,
        then Hessenberg QR: about half the cost of the QZ algorithm), single-threaded BLAS. A
        singular ``E`` falls back to the generalised problem (its infinite eigenvalues dropped).
        """
        import scipy.linalg as sla
        E, A = self.linearize_equilibrium(eq)
        with _single_thread():
            try:
                lu = sla.lu_factor(E, check_finite=False)
                singular = np.abs(np.diag(lu[0])).min() <= 1e-13 * np.abs(np.diag(lu[0])).max()
            except (ValueError, sla.LinAlgError):
                singular = True
            if not singular:
                w, V = sla.eig(sla.lu_solve(lu, A, check_finite=False), check_finite=False)
                return w, V
            w, V = sla.eig(A, E)
        ok = np.isfinite(w)
        return w[ok], V[:, ok]

    def modes(self, eq=None, n=None):
        """Structural modes of the (deformed) wing in vacuo, with weight's geometric stiffness.

        Parameters
        ----------
        eq : Equilibrium or None
            Deformed state (default: undeformed, no gravity).
        """
        from .linear import Modes, mass_matrix, modes_from_matrices
        st = self.structure
        if eq is None:
            eq = self.equilibrium(speed=1.0, density=0.0, gravity=False)
        p = eq.p.copy()
        p[self._ip["density"]] = 0.0
        K = np.asarray(self._static()["J"](eq.eps, eq.u, p), float)
        M = mass_matrix(st, eq.eps)
        w, V, names = modes_from_matrices(M, K, n)
        return Modes(w, V, names, M, K)

    @property
    def modal(self):
        """Undeformed in-vacuo modes as a :class:`aerotrim.ModalModel` (first 10)."""
        return self.modes(n=10).modal_model()


# ---------------------------------------------------------------------- problem files
def _angle(table, key, where, default=0.0):
    return np.radians(number(table, key + "_deg", where, default=default)) if key + "_deg" in table \
        else number(table, key, where, default=default)


_SECTION_KEYS = ("EA", "GJ", "EI_flap", "EI_chord", "stiffness", "mass", "inertia", "inertia_flap",
                 "inertia_chord", "cg", "damping_ratio")


def _section(t, where):
    """A :class:`Section` from a member (or ``[[member.element]]``) table."""
    if "stiffness" in t:
        K = np.asarray(t["stiffness"], float)
    else:
        K = np.diag([number(t, k, where, positive=True) if k != "EA" else
                     number(t, "EA", where, default=1e9, positive=True)
                     for k in ("EA", "GJ", "EI_flap", "EI_chord")])
    if "inertia" in t:
        i_flap = number(t, "inertia_flap", where, default=0.0, nonnegative=True)
        inertia = (number(t, "inertia", where, nonnegative=True) - i_flap, i_flap, 0.0)
    else:
        inertia = (number(t, "inertia_chord", where, default=0.0, nonnegative=True),
                   number(t, "inertia_flap", where, default=0.0, nonnegative=True), 0.0)
    return Section(K, number(t, "mass", where, nonnegative=True), tuple(t.get("cg", (0.0, 0.0))),
                   inertia, number(t, "damping_ratio", where, default=0.0, nonnegative=True) * K)


def _aerofoil(a, w):
    """An :class:`Aerofoil` from a ``[member.aero]`` table."""
    return Aerofoil(chord=number(a, "chord", w, positive=True),
                    ref_axis=number(a, "ref_axis", w, default=0.5),
                    cl_alpha=number(a, "cl_alpha", w, default=2 * np.pi),
                    cl0=number(a, "cl0", w, default=0.0),
                    cd0=number(a, "cd0", w, default=0.0), cm0=number(a, "cm0", w, default=0.0),
                    cm_alpha=number(a, "cm_alpha", w, default=0.0),
                    cl_delta=number(a, "cl_delta", w, default=0.0),
                    cm_delta=number(a, "cm_delta", w, default=0.0),
                    alpha_stall=_angle(a, "alpha_stall", w, default=np.inf),
                    inflow_states=int(a.get("inflow_states", 6)),
                    tip_loss=number(a, "tip_loss", w, default=0.0, nonnegative=True),
                    speed_of_sound=number(a, "speed_of_sound", w, default=np.inf, positive=True),
                    force_direction=a.get("force_direction", "wind"))


def _member(t, i):
    """``(Member, aero)`` of a ``[[member]]`` table; ``[[member.element]]`` tables (one per element)
    override the member's section keys and its ``aero`` keys element by element (spanwise-varying
    properties inside one member); ``aero`` is then a list of aerofoils."""
    where = f"member[{i}]"
    if "name" not in t:
        raise InputError(f"{where}.name", None, "a member name")
    where = f"member {t['name']}"
    n_el = t.get("elements", 8)
    elements = t.get("element")
    aero = None
    if elements is None:
        sec = _section(t, where)
        if "aero" in t:
            aero = _aerofoil(section(t, "aero"), where + ".aero")
    else:
        if not isinstance(elements, list) or len(elements) != n_el:
            raise InputError(f"{where}: [[member.element]]", None if elements is None else len(elements),
                             f"one table per element ({n_el})")
        base = {k: t[k] for k in _SECTION_KEYS if k in t}
        sec, aeros = [], []
        for e, te in enumerate(elements):
            w = f"{where}.element[{e}]"
            diag = ("EA", "GJ", "EI_flap", "EI_chord")
            merged = {k: v for k, v in base.items()
                      if not ("stiffness" in te and k in diag) and not (k == "stiffness" and
                                                                       any(d in te for d in diag))}
            merged.update({k: v for k, v in te.items() if k != "aero"})
            sec.append(_section(merged, w))
            if "aero" in t:
                aeros.append(_aerofoil(dict(section(t, "aero"), **te.get("aero", {})), w + ".aero"))
            elif "aero" in te:
                raise InputError(f"{w}.aero", te["aero"], "a member with an [member.aero] table")
        aero = aeros or None
    mem = Member(t["name"], number(t, "length", where, positive=True), n_el, sec,
                 parent=t.get("parent"), parent_node=int(t.get("parent_node", -1)),
                 side=t.get("side", "right"), sweep=_angle(t, "sweep", where),
                 dihedral=_angle(t, "dihedral", where), twist=_angle(t, "twist", where),
                 initial_strain=np.asarray(t.get("initial_strain", np.zeros(4)), float))
    return mem, aero


def from_problem(data):
    """Build a :class:`FlexibleWing` from a parsed ``kind = "flexible_wing"`` problem dict.

    Top-level overrides understood: ``elements`` (every member), ``inflow_states`` (every
    lifting member), ``quadrature``.
    """
    members = data.get("member")
    if not isinstance(members, list) or not members:
        raise InputError("[[member]]", members, "at least one [[member]] table")
    built, aero = [], {}
    for i, t in enumerate(members):
        t = dict(t)
        if "elements" in data:
            t["elements"] = data["elements"]
        if "inflow_states" in data and "aero" in t:
            t["aero"] = dict(t["aero"], inflow_states=data["inflow_states"])
        m, a = _member(t, i)
        built.append(m)
        if a is not None:
            aero[m.name] = a
    lumped = []
    for j, t in enumerate(data.get("lumped_mass", [])):
        where = f"lumped_mass[{j}]"
        J = np.asarray(t.get("inertia", (0.0, 0.0, 0.0)), float)
        lumped.append(LumpedMass(t.get("member", built[0].name), int(t.get("node", -1)),
                                 number(t, "mass", where, nonnegative=True),
                                 np.asarray(t.get("offset", (0.0, 0.0, 0.0)), float),
                                 np.diag(J) if J.ndim == 1 else J))
    loads = []
    for j, t in enumerate(data.get("point_load", [])):
        if "member" not in t:
            raise InputError(f"point_load[{j}].member", None, "the member the load acts on")
        loads.append(PointLoad(t["member"], int(t.get("node", -1)),
                               np.asarray(t.get("force", (0.0, 0.0, 0.0)), float),
                               np.asarray(t.get("moment", (0.0, 0.0, 0.0)), float),
                               bool(t.get("follower", False)),
                               np.asarray(t.get("offset", (0.0, 0.0, 0.0)), float)))
    st = BeamStructure(built, lumped, quadrature=int(data.get("quadrature", 2)))
    fl = section(data, "flight", required=False)
    g = fl.get("gravity", False)
    g = G0 if g is True else (0.0 if g is False else number(fl, "gravity", "flight"))
    speeds = data.get("speeds")
    if speeds is not None:
        from ..aeroelastic.tracking import check_speeds
        try:
            check_speeds(tuple(speeds))
        except (InputError, TypeError, ValueError):
            raise InputError(f"{data.get('name', '?')}.speeds", speeds,
                             "[start, stop, count] with 0 < start < stop (m/s), integer count >= 2") from None
        speeds = (float(speeds[0]), float(speeds[1]), int(speeds[2]))
    wing = FlexibleWing(st, aero, speed=number(fl, "speed", "flight", default=20.0, positive=True),
                        density=number(fl, "density", "flight", default=1.225, nonnegative=True),
                        root_angle=_angle(fl, "root_angle", "flight"), gravity=g,
                        name=data.get("name", "flexible_wing"),
                        description=data.get("description", ""), tip_member=data.get("tip_member"),
                        loads=loads)
    wing.speeds = speeds
    return wing
