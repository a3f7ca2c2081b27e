"""A Nastran SOL 145 modal model as an aerotrim problem (``kind = "nastran_modal"``).

The problem file points at the run's files (paths relative to the problem file)::

    kind = "nastran_modal"
    name = "bah_plane"
    deck = "bah_plane_qhh.bdf"      # MKAERO1/2, AERO(S), FLUTTER/FLFACT, SDAMP/TABDMP1, PARAM LMODES
    op4 = "bah_plane_qhh.op4"       # QHH written by OUTPUT4 (or give op2 = "...")
    f06 = "bah_plane_qhh.f06"       # real eigenvalue table (modal mass, stiffness); SOL 145 summary
    mach = 0.2                      # a tabulated Mach number
    modes = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]   # 1-based, default all modes of QHH
    # optional: density (kg/m^3, default RHOREF x the subcase's FLFACT density ratio),
    #           speeds = [start, stop, count] (m/s, default the subcase's FLFACT velocities),
    #           matrix = "QHH", op2 = "...", subcase = 2, lags = 6, k_max = 3.0

Units are the deck's (SI decks: m, kg, s). The flutter equation is Nastran's
``[M p^2 + B p + K - q QHH(m, k)] u = 0`` with ``k = omega (REFC/2) / V``.

Damping measures. Nastran prints ``g = 2 Re(p) / Im(p)`` for oscillatory roots (and
``Re(p) REFC / (V ln 2)`` for zero-frequency roots); aerotrim's p-k prints ``2 Re(s)/|s|`` and its
state-space sweep ``zeta = -Re(s)/|s|``. Results of this module carry the roots' damping as Nastran's
``g`` (``damping_measure = "g = 2 Re(p)/Im(p) (Nastran)"``) and also ``2 zeta = -2 Re(s)/|s|``
(positive stable), so the comparison with the SOL 145 summary uses the measure Nastran printed.

Minimum-state fits of the Nastran table (:meth:`NastranModal.fit_table`): the fitted k range is
``[0, min(k_table_max, 1.2 omega_max b / V_min)]`` (every retained mode at the lowest sweep speed, as
:func:`aerotrim.ase.flutter.default_k` for strip theory), a k = 0 point is added when the table
starts above zero (``Re Q(0)`` extrapolated in ``k^2`` from the two lowest k, ``Im Q(0) = 0``) so that
the ``Q~(0) = Q(0)`` constraint holds, and the weights are Karpel's physical weights (no floor) at
90 % of the p-k flutter speed of the table itself (the top of the sweep if it does not flutter),
which tame the high-k growth of real tables. All of this is stated in the result.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..aero import nastran as nas
from ..aero.gaf import GAF
from ..aeroelastic.result import FlutterResult
from ..errors import InputError
from .modal import ModalModel

__all__ = ["NastranModal", "NastranFlutterResult", "from_problem", "compare", "analyse",
           "prepare_table", "DAMPING_MEASURE"]

DAMPING_MEASURE = "g = 2 Re(p)/Im(p) (Nastran)"
#: a branch below this fraction of the lowest elastic natural frequency is zero-frequency (static)
STATIC_FRACTION = 0.01


# ------------------------------------------------------------------------------------ results
@dataclass
class NastranFlutterResult(FlutterResult):
    """A :class:`FlutterResult` whose ``damping`` is Nastran's ``g = 2 Re(p)/Im(p)``.

    Extra attributes: ``roots`` (complex, 1/s, per speed and branch, where known), ``damping_2zeta``
    (``-2 Re(s)/|s|``, positive stable), ``notes`` (dict: how the aerodynamics were prepared, e.g. the
    fitted k range), ``comparison`` (dict from :func:`compare`, or None).
    """

    roots: np.ndarray | None = None
    damping_2zeta: np.ndarray | None = None
    notes: dict = field(default_factory=dict)
    comparison: dict | None = None
    damping_measure: str = DAMPING_MEASURE

    def to_dict(self):
        d = super().to_dict()
        d["damping_measure"] = self.damping_measure
        d["flutter_frequency_hz"] = (None if self.flutter_frequency is None
                                     else self.flutter_frequency / (2 * np.pi))
        if self.damping_2zeta is not None:
            d["damping_2zeta"] = np.asarray(self.damping_2zeta).tolist()
        d.update({k: v for k, v in self.notes.items()})
        if self.comparison is not None:
            d["sol145_comparison"] = self.comparison
        return d

    def __str__(self):
        lines = [super().__str__()]
        if self.flutter_frequency is not None:
            lines.append(f"  flutter frequency  {self.flutter_frequency / (2 * np.pi):.4g} Hz")
        lines.append(f"  damping measure    {self.damping_measure}")
        for key, val in self.notes.items():
            lines.append(f"  {key.replace('_', ' '):<18s} {val}")
        if self.comparison is not None:
            lines.append(format_comparison(self.comparison))
        return "\n".join(lines)


def _g_nastran_from(s, speeds, refc):
    return nas.nastran_damping_g(s, np.asarray(speeds, float)[:, None], refc)


def _two_zeta(s):
    s = np.asarray(s, complex)
    return -2 * s.real / np.maximum(np.abs(s), 1e-300)


def table_interpolator(gaf):
    """``Q(k)`` of a Nastran table for p-k: cubic splines in k inside the table
    (:func:`aerotrim.aeroelastic.pk.gaf_interpolator`); below the lowest tabulated k ``k_lo`` the real
    part is held and the imaginary part scaled by ``k / k_lo`` (Re Q is even and Im Q odd in k), so the
    aerodynamic damping ``Im Q(k) / k`` of low-frequency and real roots is ``Im Q(k_lo) / k_lo`` as
    Nastran's PK uses it; above the table Q is held at the last k."""
    from ..aeroelastic.pk import gaf_interpolator
    inner = gaf_interpolator(gaf)
    k_lo = float(gaf.k[0])

    def qfun(k):
        if k >= k_lo or k_lo == 0.0:
            return inner(k)
        Q = inner(k_lo)
        return Q.real + 1j * Q.imag * (max(k, 0.0) / k_lo)
    return qfun


# ------------------------------------------------------------------------------------ table prep
def prepare_table(gaf, k_max=None, add_zero=True):
    """Nastran table made ready for a minimum-state fit: cut to ``k <= k_max``, k = 0 added.

    Parameters
    ----------
    gaf : GAF
    k_max : float, optional
        Largest tabulated k kept (the next tabulated value above it is kept too, so that the range is
        covered); default all.
    add_zero : bool
        When the table starts above k = 0, add ``Q(0)``: ``Re`` extrapolated in ``k^2`` from the two
        lowest k (the real part is even in k), ``Im Q(0) = 0`` (odd in k).

    Returns
    -------
    (GAF, dict)
        The table and notes ``k_range`` ([k_lo, k_hi] fitted) and ``k0`` (what was done at k = 0).
    """
    k, Q = gaf.k, gaf.Q
    if k_max is not None:
        if not k_max > 0:
            raise InputError("k_max", k_max, "a positive reduced frequency")
        n = int(np.searchsorted(k, k_max * (1 - 1e-12), side="left")) + 1
        n = max(min(n, k.size), 3)
        k, Q = k[:n], Q[:n]
    notes = {"k_range": [float(k[0]), float(k[-1])], "k_points": int(k.size)}
    if add_zero and k[0] > 0:
        k1, k2 = k[0], k[1]
        Q0 = Q[0].real - (Q[1].real - Q[0].real) * k1 ** 2 / (k2 ** 2 - k1 ** 2)
        k = np.r_[0.0, k]
        Q = np.concatenate([Q0[None].astype(complex), Q])
        notes["k0"] = (f"k = 0 not tabulated: added Re Q(0) extrapolated in k^2 from k = {k1:g}, {k2:g}, "
                       "Im Q(0) = 0")
        notes["k_range"][0] = 0.0
    else:
        notes["k0"] = "k = 0 tabulated" if k[0] == 0 else "no k = 0 point"
    out = GAF(k, Q, gaf.semichord, gaf.mach, dict(gaf.partitions), list(gaf.row_names), list(gaf.col_names))
    return out, notes


# ------------------------------------------------------------------------------------ the system
@dataclass
class NastranModal:
    """Modal structure + tabulated QHH of a Nastran run at one Mach number.

    Attributes
    ----------
    name : str
    modal : ModalModel
        Generalised mass, damping (from SDAMP/TABDMP1, viscous ``g omega M``) and stiffness.
    gaf : GAF
        QHH at ``mach`` on the deck's k values (sorted), structural partition = the selected modes.
    gafs : dict float -> GAF
        All Mach numbers of the table.
    deck : NastranDeck
    mach, density : float
        Mach number and air density (kg/m^3).
    speeds : array
        Airspeeds of the sweep (m/s).
    modes : list of int
        1-based Nastran mode numbers kept.
    summary : FlutterSummary or None
        The run's SOL 145 summary at this Mach number.
    """

    name: str
    modal: ModalModel
    gaf: GAF
    gafs: dict
    deck: object
    mach: float
    density: float
    speeds: np.ndarray
    modes: list
    summary: object = None
    lags: int = 6
    k_max: float | None = None
    files: dict = field(default_factory=dict)

    kind = "nastran_modal"

    @property
    def semichord(self):
        """``REFC / 2`` (m)."""
        return self.gaf.semichord

    @property
    def reference(self):
        return {"semichord": self.semichord, "mach": self.mach, "density": self.density}

    @property
    def aero_matrices(self):
        raise InputError("aero_matrices", "nastran_modal", "the tabulated QHH of the run: use "
                         "system.run_flutter(method) / system.pk() / system.state_space() (strip-theory "
                         "aerodynamics do not apply)")

    @property
    def qfun(self):
        """``Q(k)`` for p-k (see :func:`table_interpolator`)."""
        if getattr(self, "_qfun", None) is None:
            self._qfun = table_interpolator(self.gaf)
        return self._qfun

    @property
    def design_speed(self):
        """Physical-weighting speed (m/s): 90 % of the table's p-k flutter speed, or the top speed."""
        vf = self.pk_flutter_speed
        return 0.9 * vf if vf else float(self.speeds[-1])

    # -------------------------------------------------------------- flutter
    def pk(self, speeds=None, **kw):
        """p-k flutter on the tabulated QHH (cubic splines in k) and the run's modal matrices.

        Returns
        -------
        NastranFlutterResult
            ``damping``: Nastran's ``g``; ``roots`` the converged p-k roots (1/s).
        """
        from ..aeroelastic.divergence import divergence_speed
        from ..aeroelastic.pk import pk_sweep
        V = self.speeds if speeds is None else speeds
        qfun = self.qfun
        m = self.modal
        out = pk_sweep(m.mass, m.damping, m.stiffness, qfun, self.semichord, self.density, V,
                       m.mode_names, **kw)
        vd = divergence_speed(m.stiffness, qfun(0.0), self.density, max_speed=out["speeds"][-1])
        s = out["roots"]
        res = NastranFlutterResult(
            out["speeds"], _g_nastran_from(s, out["speeds"], self.deck.refc), out["frequency"],
            out["mode_names"], out["flutter_speed"], out["flutter_frequency"], out["flutter_mode"], vd,
            "pk", f"nastran-{self.gaf_name}", "g", dict(self.reference), roots=s,
            damping_2zeta=_two_zeta(s), notes={"aerodynamics": f"tabulated {self.gaf_name}, cubic splines in k "
                                                               f"{self.gaf.k[0]:g}..{self.gaf.k[-1]:g} (below: "
                                                               "Re held, Im proportional to k)"})
        res.root_near = self._pk_root
        return res

    def _pk_root(self, V, p, maxiter=60, tol=1e-9):
        """The p-k root at speed V (m/s) reached from ``p`` (1/s): eigenvalues of the p-k matrix at
        ``k = |Im s| b / V``, the one nearest the current guess, iterated until k converges."""
        from scipy.linalg import eigvals
        m, b, n = self.modal, self.semichord, self.modal.n_modes
        Minv = np.linalg.inv(m.mass)
        q = 0.5 * self.density * V * V
        s = complex(p)
        for _ in range(maxiter):
            k = max(abs(s.imag) * b / V, 1e-5)
            Q = self.qfun(k)
            Bq = m.damping - q * (b / V) * Q.imag / k
            Kq = m.stiffness - q * Q.real
            A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Kq, -Minv @ Bq]])
            ev = eigvals(A)
            s = ev[np.argmin(abs(ev - s))]
            if abs(max(abs(s.imag) * b / V, 1e-5) - k) <= tol * max(k, 1e-3):
                break
        return s

    gaf_name = "QHH"

    def fit_table(self, lags=None, k_max=None, weighting="physical", constraints=1, optimise_roots=False,
                  rfa="ms", weight_speed=None, floor=0.0, roots=None, constraint_k=None):
        """Rational fit of the table with the Nastran-table defaults (see module docstring).

        Parameters
        ----------
        lags : int
            Lag roots (default the problem's ``lags``, 6).
        k_max : float, optional
            Largest k fitted; default ``min(k_table_max, 1.2 omega_max b / V_min)``.
        weighting : {"physical", "normalised", "none"}
            ``"physical"``: Karpel's weights (floor ``floor``, default none) at ``weight_speed`` (m/s;
            default :attr:`design_speed`).
        constraints : int
            0-3 (1: ``Q~(0) = Q(0)`` at the added / tabulated k = 0).
        rfa : {"ms", "roger"}

        Returns
        -------
        (RationalFit, dict)
            The fit and notes (``k_range``, ``k0``, ``weighting``, ``weight_speed``).
        """
        from ..rfa import minimum_state, roger
        from ..rfa.weighting import physical
        lags = self.lags if lags is None else lags
        if k_max is None:
            k_max = self.k_max
        if k_max is None:
            k_max = 1.2 * float(np.max(self.modal.frequencies)) * self.semichord / float(np.min(self.speeds))
            rule = "min(k_table_max, 1.2 omega_max b / V_min)"
        else:
            rule = "given"
        table, notes = prepare_table(self.gaf, k_max, add_zero=constraints >= 1 or self.gaf.k[0] > 0)
        notes["k_range_rule"] = rule
        if weighting == "physical":
            vw = self.design_speed if weight_speed is None else float(weight_speed)
            data = GAF(table.k[table.k > 0], table.Q[table.k > 0], table.semichord, table.mach)
            W1 = physical(data, self.modal, vw, self.density, floor=floor)
            W = np.concatenate([W1[:1]] * int(np.sum(table.k == 0)) + [W1]) if np.any(table.k == 0) else W1
            notes["weighting"] = (f"physical (Karpel) at {vw:.4g} m/s"
                                  + (" = 0.9 x p-k flutter speed of the table" if weight_speed is None
                                     and self.pk_flutter_speed else "") + f", floor {floor:g}")
            notes["weight_speed"] = vw
        else:
            W = weighting
            notes["weighting"] = str(weighting)
        if rfa == "roger":
            fit = roger(table, lags=lags, roots=roots, constraints=constraints, constraint_k=constraint_k,
                        weighting=W)
        elif rfa == "ms":
            fit = minimum_state(table, lags=lags, roots=roots, constraints=constraints,
                                constraint_k=constraint_k, weighting=W, optimise_roots=optimise_roots)
        else:
            raise InputError("rfa", rfa, "'ms' or 'roger'")
        return fit, notes

    @property
    def pk_flutter_speed(self):
        if not hasattr(self, "_pkv"):
            self._pkv = self.pk().flutter_speed
        return self._pkv

    def state_space(self, rfa="ms", lags=None, speeds=None, fit=None, **fit_kw):
        """Flutter of the ASE state space of a rational fit (default: :meth:`fit_table`).

        Returns
        -------
        NastranFlutterResult
            ``damping`` Nastran's ``g``; flutter = first crossing of an oscillatory branch
            (zero-frequency branches, below 1 % of the lowest elastic natural frequency, are static
            instabilities and reported in ``notes``); ``result.fit`` is the fit.
        """
        from ..ase.flutter import state_space_flutter
        from ..ase.model import ASEModel
        notes = {}
        if fit is None:
            fit, notes = self.fit_table(lags=lags, rfa=rfa, **fit_kw)
        V = self.speeds if speeds is None else speeds
        model = ASEModel(self.modal, fit)
        res = state_space_flutter(model, self.density, V, aero=f"rfa-{rfa}")
        zeta, freq = np.asarray(res.damping), np.asarray(res.frequency)
        s = freq * 1j - zeta * np.abs(freq) / np.sqrt(np.clip(1 - zeta ** 2, 1e-300, None))
        g = np.where(freq > 0, -2 * zeta / np.sqrt(np.clip(1 - zeta ** 2, 1e-300, None)), np.nan)
        vf, wf, mode, static = self._oscillatory_crossing(model, res, zeta, freq)
        if static:
            notes["zero_frequency_instabilities"] = static
        notes["fit"] = (f"{fit.method}, {fit.n_states} lag states, relative error "
                        f"{fit.relative_error:.3g} (unweighted, all k)" if fit.Q is not None else fit.method)
        k_top = float(fit.k[-1]) if fit.k is not None else None
        if k_top:
            w = np.asarray(self.modal.frequencies)
            out_of = [f"{nm} (k = {wi * self.semichord / float(np.min(V)):.3g})"
                      for nm, wi in zip(self.modal.mode_names, w) if wi * self.semichord / float(np.min(V)) > k_top]
            if out_of:
                notes["beyond_fitted_k_at_lowest_speed"] = ", ".join(out_of)
        out = NastranFlutterResult(res.speeds, g, freq, res.mode_names, vf, wf, mode, res.divergence_speed,
                                   "state-space", res.aero, "g", dict(self.reference), roots=s,
                                   damping_2zeta=2 * zeta, notes=notes)
        out.fit = fit

        def root_near(v, p, _A=model.state_matrix, _pv=model.defaults):
            ev = np.linalg.eigvals(np.array(_A(v, self.density, _pv)))
            return ev[np.argmin(abs(ev - p))]
        out.root_near = root_near
        return out

    def _oscillatory_crossing(self, model, res, zeta, freq):
        """First ``-zeta > ONSET`` crossing among oscillatory branches, refined by bisection on the
        eigenvalues of ``A(V)``; zero-frequency crossings listed apart."""
        from scipy.optimize import brentq
        from ..aeroelastic.tracking import ONSET
        w = np.asarray(self.modal.frequencies)
        elastic = w[w > 1e-3 * w.max()]
        w_static = STATIC_FRACTION * (elastic.min() if elastic.size else w.max())
        V = np.asarray(res.speeds)
        static, best = [], None
        Afun, pv = model.state_matrix, model.defaults
        for j in range(zeta.shape[1]):
            for i in range(V.size - 1):
                if -zeta[i, j] <= ONSET < -zeta[i + 1, j]:
                    if freq[i + 1, j] < w_static:
                        static.append({"mode": res.mode_names[j], "speed": float(V[i + 1])})
                        break
                    sa = -zeta[i, j] * freq[i, j] + 1j * freq[i, j]
                    sb = -zeta[i + 1, j] * freq[i + 1, j] + 1j * freq[i + 1, j]

                    def root(v, i=i, sa=sa, sb=sb):
                        t = (v - V[i]) / (V[i + 1] - V[i])
                        ev = np.linalg.eigvals(np.array(Afun(v, self.density, pv)))
                        return ev[np.argmin(np.abs(ev - (sa + t * (sb - sa))))]
                    try:
                        vf = brentq(lambda v: root(v).real / abs(root(v)) - ONSET, V[i], V[i + 1],
                                    xtol=1e-10 * V[i + 1])
                        wf = abs(root(vf).imag)
                    except ValueError:
                        t = (ONSET + zeta[i, j]) / (zeta[i, j] - zeta[i + 1, j])
                        vf, wf = V[i] + t * (V[i + 1] - V[i]), freq[i, j] + t * (freq[i + 1, j] - freq[i, j])
                    if best is None or vf < best[0]:
                        best = (float(vf), float(wf), res.mode_names[j])
                    break
        return (*(best or (None, None, None)), static)

    def run_flutter(self, method="pk", speeds=None, rfa=None, lags=None, aero=None, inflow=None, **kw):
        """What ``aerotrim flutter`` runs: p-k on the table (``method="pk"``), the k method, or the
        state space of a rational fit (``method="state-space"``, ``rfa`` "ms" (default) or "roger").
        The result carries the comparison with the run's SOL 145 summary when the F06 has one.
        ``aero`` and ``inflow`` must be None (the aerodynamics are the run's tabulated QHH)."""
        for flag, value in (("--aero", aero), ("--inflow", inflow)):
            if value is not None:
                raise InputError(flag, value, f"to be left out for a nastran_modal problem (the aerodynamics "
                                 f"are the run's tabulated {self.gaf_name})")
        if method == "pk":
            if rfa is not None:
                raise InputError("--rfa", rfa, "to be used with --method state-space")
            res = self.pk(speeds, **kw)
        elif method == "state-space":
            res = self.state_space(rfa or "ms", lags, speeds)
        elif method == "k":
            from ..aeroelastic.kmethod import k_sweep
            m = self.modal
            out = k_sweep(m.mass, m.stiffness, self.qfun, self.semichord, self.density,
                          self.speeds if speeds is None else speeds, m.mode_names, **kw)
            res = NastranFlutterResult(out["speeds"], out["damping"], out["frequency"], out["mode_names"],
                                       out["flutter_speed"], out["flutter_frequency"], out["flutter_mode"],
                                       None, "k", f"nastran-{self.gaf_name}", "g", dict(self.reference),
                                       notes={"aerodynamics": f"tabulated {self.gaf_name}"},
                                       damping_measure="g = structural damping needed (k method)")
        else:
            raise InputError("method", method, "'pk', 'k' or 'state-space'")
        if self.summary is not None and method != "k":
            res.comparison = compare(res, self.summary, self.modes, self.deck.refc)
        return res

    def rfa_command(self, args, roots=None, out=None, plot=None):
        """``aerotrim rfa PROBLEM`` on the Nastran table (flags of :mod:`aerotrim.cli.rfa`, already
        checked there; ``out`` / ``plot`` the checked destinations)."""
        from ..cli import emit_json
        from ..cli.common import atomic_path
        if args.density is not None:
            raise InputError("--density", args.density, "to be left out for a nastran_modal problem "
                             f"(its density is {self.density:g} kg/m^3; set 'density' in the problem file)")
        lags = args.lags or (None if roots is not None else self.lags)
        fit, notes = self.fit_table(lags=lags, weighting=args.weighting,
                                    constraints=1 if args.constraints is None else args.constraints,
                                    optimise_roots=args.optimise_roots, rfa=args.method,
                                    weight_speed=args.speed, roots=roots, constraint_k=args.constraint_k)
        if out is not None:
            with atomic_path(out) as tmp:
                fit.save(tmp)
        if plot is not None:
            with atomic_path(plot) as tmp:
                fit.plot(path=tmp)
        if args.json:
            emit_json({**fit.to_dict(), **notes, "mach": self.mach,
                       "relative_error_note": "unweighted over all fitted k (the weights favour the "
                                              "terms that move the flutter roots)"})
        else:
            print(fit)
            for key, val in notes.items():
                print(f"  {key.replace('_', ' ')}: {val}")
        return 0


# ------------------------------------------------------------------------------------ compare
def _crossing(V, g, f, onset=1e-9):
    """First interpolated crossing of g above ``onset`` with nonzero frequency: (speed, frequency)."""
    for i in range(len(V) - 1):
        if g[i] <= onset < g[i + 1] and f[i + 1] > 0:
            t = (onset - g[i]) / (g[i + 1] - g[i])
            return float(V[i] + t * (V[i + 1] - V[i])), float(f[i] + t * (f[i + 1] - f[i]))
    return None, None


def compare(result, summary, modes=None, refc=None):
    """aerotrim's flutter against the SOL 145 summary of the same Mach number, mode by mode.

    Each Nastran root is compared with aerotrim's root reached from it at the same velocity: with a
    ``result.root_near(V, p)`` (set by :meth:`NastranModal.pk`: p-k iteration started at Nastran's
    root; by :meth:`NastranModal.state_space`: nearest eigenvalue of ``A(V)``), else the nearest of the
    result's tracked roots (the result must then be computed at the summary's velocities). Both
    damping series are Nastran's ``g`` (:func:`aerotrim.aero.nastran.nastran_damping_g`).
    Onsets on both sides are linear interpolations of g between the velocities, as Nastran's summary
    is read; the ``flutter`` entry compares aerotrim's refined flutter point with Nastran's onset.

    Parameters
    ----------
    result : NastranFlutterResult
        With ``roots`` (1/s; p-k or state space).
    summary : FlutterSummary
    modes : list of int, optional
        1-based Nastran mode numbers kept in the result (default 1..n).
    refc : float
        Reference chord (m), for Nastran's damping of zero-frequency roots.

    Returns
    -------
    dict with ``damping_measure``, ``flutter`` (first oscillatory onset each way: speed m/s, frequency
    Hz, relative differences) and ``modes`` (per Nastran mode: its onset speed / frequency or
    ``unstable_from_start``, aerotrim's on the matched roots, largest |g| and frequency (Hz)
    differences over the velocities).
    """
    n = len(result.mode_names)
    modes = list(range(1, n + 1)) if modes is None else list(modes)
    V = np.asarray(result.speeds, float)
    roots = result.roots
    root_near = getattr(result, "root_near", None)
    per_mode = []
    for jn in range(summary.damping.shape[0]):
        if jn + 1 not in modes:
            continue
        vN, gN, fN = summary.velocity[jn], summary.damping[jn], summary.frequency[jn]
        vN, first = np.unique(vN, return_index=True)
        gN, fN, pN = gN[first], fN[first], summary.eigenvalue[jn][first]
        rec = {"mode": jn + 1, "nastran_speed": None, "nastran_frequency_hz": None,
               "nastran_unstable_from_start": bool(gN[0] > 1e-9)}
        rec["nastran_speed"], rec["nastran_frequency_hz"] = _crossing(vN, gN, fN)
        s = None
        if root_near is not None:
            s = np.array([root_near(v, p) for v, p in zip(vN, pN)])
        elif roots is not None:
            idx = [int(np.argmin(abs(V - v))) for v in vN]
            if all(abs(V[i] - v) <= 1e-6 * max(v, 1.0) for i, v in zip(idx, vN)):
                s = np.array([roots[i][int(np.argmin(abs(roots[i] - p)))] for i, p in zip(idx, pN)])
        if s is not None:
            ga = nas.nastran_damping_g(s, vN, refc)
            fa = np.abs(s.imag) / (2 * np.pi)
            rec["aerotrim_unstable_from_start"] = bool(ga[0] > 1e-9)
            rec["aerotrim_speed"], rec["aerotrim_frequency_hz"] = _crossing(vN, ga, fa)
            rec["max_abs_g_difference"] = float(np.nanmax(abs(ga - gN)))
            rec["max_abs_frequency_difference_hz"] = float(np.nanmax(abs(fa - fN)))
        per_mode.append(rec)
    onsets = [r for r in per_mode if r["nastran_speed"] is not None]
    first = min(onsets, key=lambda r: r["nastran_speed"]) if onsets else None
    fl = {"nastran_speed": None if first is None else first["nastran_speed"],
          "nastran_frequency_hz": None if first is None else first["nastran_frequency_hz"],
          "nastran_mode": None if first is None else first["mode"],
          "aerotrim_speed": result.flutter_speed,
          "aerotrim_frequency_hz": None if result.flutter_frequency is None else result.flutter_frequency / (2 * np.pi),
          "aerotrim_mode": result.flutter_mode}
    if first is not None and result.flutter_speed is not None:
        fl["speed_difference"] = result.flutter_speed / first["nastran_speed"] - 1
        fl["frequency_difference"] = fl["aerotrim_frequency_hz"] / first["nastran_frequency_hz"] - 1
    return {"damping_measure": DAMPING_MEASURE, "mach": summary.mach, "subcase": summary.subcase,
            "method": f"Nastran {summary.method} vs aerotrim {result.method} ({result.aero})",
            "flutter": fl, "modes": per_mode}


def format_comparison(c):
    """The comparison dict of :func:`compare` as a printed table."""
    fl = c["flutter"]
    f = lambda v, fmt: "-" if v is None else format(v, fmt)

    def onset(r, side):
        if r.get(f"{side}_speed") is not None:
            return f"{r[f'{side}_speed']:.2f}", f"{r[f'{side}_frequency_hz']:.4f}"
        return ("unstable" if r.get(f"{side}_unstable_from_start") else "-"), "-"
    lines = [f"SOL 145 comparison (Mach {c['mach']:g}, subcase {c['subcase']}; {c['method']}; "
             f"damping {c['damping_measure']} on both sides)",
             "  mode   Nastran onset (m/s)  f (Hz)   aerotrim onset (m/s)  f (Hz)   max|dg|    max|df| (Hz)"]
    for r in c["modes"]:
        nv, nf = onset(r, "nastran")
        av, af = onset(r, "aerotrim")
        lines.append(f"  {r['mode']:4d}   {nv:>19s}  {nf:>7s}   {av:>20s}  {af:>7s}   "
                     f"{f(r.get('max_abs_g_difference'), '.2e'):>8s}   "
                     f"{f(r.get('max_abs_frequency_difference_hz'), '.2e'):>8s}")
    if "speed_difference" in fl:
        lines.append(f"  flutter: Nastran {fl['nastran_speed']:.2f} m/s {fl['nastran_frequency_hz']:.4f} Hz (mode "
                     f"{fl['nastran_mode']}), aerotrim {fl['aerotrim_speed']:.2f} m/s {fl['aerotrim_frequency_hz']:.4f} Hz"
                     f" ({fl['aerotrim_mode']}): speed {100 * fl['speed_difference']:+.3f} %, frequency "
                     f"{100 * fl['frequency_difference']:+.3f} %")
    else:
        lines.append(f"  flutter: Nastran {f(fl['nastran_speed'], '.2f')}, aerotrim {f(fl['aerotrim_speed'], '.2f')}"
                     " (no onset inside the velocities on at least one side)")
    lines.append("  (aerotrim roots matched to each Nastran root by nearest eigenvalue at its velocities; onsets"
                 " interpolated linearly in g; 'unstable': g > 0 at the first velocity)")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------ problem
def _file(data, key, base, required=True):
    if key not in data:
        if required:
            raise InputError(f"{data.get('name', '?')}: {key}", None, "a path (relative to the problem file)")
        return None
    v = data[key]
    if not isinstance(v, str):
        raise InputError(key, v, "a path string")
    p = Path(v).expanduser()
    p = p if p.is_absolute() else base / p
    if not p.is_file():
        raise InputError(key, str(p), "an existing file")
    return p


_KEYS = {"kind", "name", "_path", "deck", "op4", "op2", "f06", "mach", "modes", "density", "speeds",
         "matrix", "subcase", "lags", "k_max", "description"}


def from_problem(data):
    """Build a :class:`NastranModal` from a parsed ``kind = "nastran_modal"`` problem dict."""
    where = data.get("name", "nastran_modal")
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise InputError(f"{where}: keys", unknown, f"only {sorted(_KEYS - {'_path'})}")
    base = Path(data.get("_path", ".")).resolve().parent
    deck_path = _file(data, "deck", base)
    op4 = _file(data, "op4", base, required=False)
    op2 = _file(data, "op2", base, required=False)
    f06 = _file(data, "f06", base, required=False)
    if op4 is None:
        raise InputError(f"{where}: op4", None, "the OP4 file with QHH (OUTPUT4)")
    deck = nas.read_deck(deck_path)
    matrix = data.get("matrix", "QHH")
    if not isinstance(matrix, str):
        raise InputError("matrix", matrix, "a matrix name such as 'QHH'")
    mach = data.get("mach")
    if isinstance(mach, bool) or not isinstance(mach, (int, float)):
        raise InputError(f"{where}: mach", mach, f"a tabulated Mach number: {deck.machs}")
    gafs = nas.read_qhh(op4, deck, name=matrix)
    key = [m for m in gafs if abs(m - float(mach)) < 1e-6]
    if not key:
        raise InputError("mach", mach, f"a tabulated Mach number: {sorted(gafs)}")
    full = gafs[key[0]]
    n_all = full.Q.shape[1]
    modes = data.get("modes", "all")
    if modes == "all":
        modes = list(range(1, n_all + 1))
    if (not isinstance(modes, list) or not modes or any(isinstance(m, bool) or not isinstance(m, int) for m in modes)
            or any(not 1 <= m <= n_all for m in modes) or len(set(modes)) != len(modes)):
        raise InputError("modes", modes, f"\"all\" or distinct 1-based mode numbers 1..{n_all}")
    names = [f"mode{m}" for m in modes]
    idx = [m - 1 for m in modes]
    gaf = GAF(full.k, full.Q[:, idx][:, :, idx], full.semichord, full.mach,
              {"structural": list(range(len(idx)))}, names, names)
    gafs = {m: GAF(g.k, g.Q[:, idx][:, :, idx], g.semichord, g.mach, {"structural": list(range(len(idx)))},
                   names, names) for m, g in gafs.items()}
    # modal matrices
    if f06 is not None:
        tab = nas.read_f06_modes(f06)
        if tab["mode"].size < n_all:
            raise InputError(f"{f06.name}: real eigenvalue table", int(tab["mode"].size),
                             f"at least the {n_all} modes of {matrix}")
        Mfull, Kfull, wfull = np.diag(tab["mass"][:n_all]), np.diag(tab["stiffness"][:n_all]), tab["omega"][:n_all]
    elif op2 is not None:
        mod = nas.read_op2_modal(op2)
        if "mass" not in mod or "stiffness" not in mod:
            raise InputError(f"{op2.name}", sorted(mod), "MHH and KHH or a real eigenvalue table")
        Mfull, Kfull = mod["mass"][:n_all, :n_all], mod["stiffness"][:n_all, :n_all]
        wfull = np.sqrt(np.clip(np.diag(Kfull) / np.diag(Mfull), 0, None))
    else:
        raise InputError(f"{where}: f06 / op2", None, "the F06 (real eigenvalue table) or an OP2 with MHH/KHH")
    M, K = Mfull[np.ix_(idx, idx)], Kfull[np.ix_(idx, idx)]
    # flutter case of this Mach number
    sub = data.get("subcase")
    case = deck.case(subcase=sub) if sub is not None else deck.case(mach=float(mach))
    if sub is not None and case is None:
        raise InputError("subcase", sub, f"a subcase with FMETHOD: {[c.subcase for c in deck.flutter]}")
    B = np.zeros_like(M)
    if case is not None and case.sdamp is not None:
        if case.sdamp not in deck.damping_tables:
            raise InputError(f"subcase {case.subcase} SDAMP", case.sdamp, "a TABDMP1 id of the deck")
        fx, gy = deck.damping_tables[case.sdamp]
        w = wfull[idx]
        gi = np.interp(w / (2 * np.pi), fx, gy)
        if deck.damping_type.get(case.sdamp, "G").upper() == "CRIT":
            gi = 2 * gi
        B = np.diag(gi * w * np.diag(M))
    if "density" in data:
        from ..problems import number
        rho = number(data, "density", where, positive=True)
    elif case is not None and case.densities.size:
        rho = float(case.densities[0]) * deck.rhoref
    else:
        rho = deck.rhoref
    if "speeds" in data:
        sp = data["speeds"]
        if not (isinstance(sp, list) and len(sp) == 3 and all(isinstance(x, (int, float)) for x in sp)
                and float(sp[2]).is_integer() and 0 < sp[0] < sp[1] and sp[2] >= 2):
            raise InputError("speeds", sp, "[start, stop, count] in m/s with 0 < start < stop, count >= 2")
        speeds = np.linspace(float(sp[0]), float(sp[1]), int(sp[2]))
    elif case is not None and case.velocities.size >= 2:
        speeds = np.unique(case.velocities)
    else:
        raise InputError(f"{where}: speeds", None, "[start, stop, count] (the deck has no FLUTTER velocities at this Mach)")
    summary = None
    if f06 is not None:
        for s in nas.read_flutter_summary(f06):
            if abs(s.mach - float(mach)) < 1e-6 and (case is None or s.subcase == case.subcase):
                summary = s
                break
    lags = data.get("lags", 6)
    if isinstance(lags, bool) or not isinstance(lags, int) or lags < 1:
        raise InputError("lags", lags, "a positive integer")
    k_max = data.get("k_max")
    if k_max is not None and (isinstance(k_max, bool) or not isinstance(k_max, (int, float)) or not k_max > 0):
        raise InputError("k_max", k_max, "a positive reduced frequency")
    modal = ModalModel(M, B, K, names)
    sys_ = NastranModal(str(data["name"]), modal, gaf, gafs, deck, float(key[0]), rho, speeds, modes, summary,
                        lags, k_max, {"deck": str(deck_path), "op4": str(op4), "f06": str(f06) if f06 else None})
    sys_.gaf_name = matrix
    return sys_


def analyse(args):
    """``aerotrim analyse`` for a ``nastran_modal`` problem: modes, p-k flutter on the table, the
    state-space flutter of the default minimum-state fit, both compared with the SOL 145 summary."""
    from pathlib import Path as _P

    from .. import load
    from ..cli.common import atomic_path, check_directory
    system = load(args.problem)
    stem = _P(str(system.name)).name
    files = [f"{stem}_{method}_vg.png" for method in ("pk", "state-space")]
    out = check_directory(args.out or "aerotrim-out", "--out", files, getattr(args, "force", False))
    m = system.modal
    print(f"{system.name}: Nastran modal model, Mach {system.mach:g}, density {system.density:.4g} kg/m^3, "
          f"b = REFC/2 = {system.semichord:g} m, {system.gaf.k.size} k values {system.gaf.k[0]:g}..{system.gaf.k[-1]:g}")
    print("  mode      rad/s         Hz   generalised mass   stiffness")
    for j, name in enumerate(m.mode_names):
        w = np.sqrt(max(m.stiffness[j, j] / m.mass[j, j], 0.0))
        print(f"  {name:<7s} {w:9.4f} {w / (2 * np.pi):10.4f} {m.mass[j, j]:18.6g} {m.stiffness[j, j]:11.6g}")
    for method in ("pk", "state-space"):
        res = system.run_flutter(method)
        print(res)
        path = out / f"{stem}_{method}_vg.png"
        with atomic_path(path) as tmp:
            res.plot(str(tmp))
        print(f"V-g / V-f plot written to {path}")
    return 0
