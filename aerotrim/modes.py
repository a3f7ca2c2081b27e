"""Modal analysis of a linear model: eigenvalues, frequencies, damping, eigenvector tables, names.

For an eigenvalue ``lambda = sigma + i omega_d``: natural frequency ``omega_n = |lambda|`` (rad/s),
damping ratio ``zeta = -sigma / |lambda|``, period ``2 pi / omega_d`` (s), time to half amplitude
``ln 2 / -sigma`` (stable) or to double amplitude ``ln 2 / sigma`` (unstable). Complex pairs are
reported once (``omega_d > 0``).

Eigenvector components are normalised to the largest component after scaling each state to a
comparable, dimensionless measure (velocities by the airspeed, angular rates by ``|lambda|``,
positions by ``V / |lambda|``), with phases in degrees relative to that component.

Flight-mode names (models with ``mode_groups``, e.g. the rigid aircraft): a mode is longitudinal or
lateral by where its scaled eigenvector has most of its energy. Longitudinal: *phugoid* when the
speed change dominates the incidence (w) change, else *short period*; an altitude-dominated slow
real mode is the *height* mode. Lateral: the complex pair with the most sideslip is the *dutch
roll*; of the real lateral modes the fastest is *roll subsidence*, the slowest *spiral*; a second
lateral complex pair is a coupled *roll-spiral* (lateral phugoid). Exactly neutral modes of states nothing
depends on (position, heading) are named after their state (``neutral north``, ``heading``). The rule uses eigenvector shape, not eigenvalue size, so it
still works when modes couple or turn real.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Mode", "ModeTable", "modal_analysis", "NOISE", "SCALING_LEGEND"]

#: printed values smaller than this (relative to the mode's |lambda|, or absolute for neutral
#: modes) are numerical noise and print as 0
NOISE = 1e-10
#: a root oscillates when |Im s| exceeds this fraction of |s|: repeated real roots (the left and
#: right wings' bending of a flexible aircraft) come back from the eigensolver as a pair with an
#: imaginary part of order 1e-10 |s|; counted as oscillatory they got a period, and in a flutter
#: sweep g = +-2, so a real root crossing zero (divergence) was reported as a flutter of 0 Hz
OSCILLATORY = 1e-6

#: how the eigenvector magnitudes of :meth:`Mode.table` are scaled (one line)
SCALING_LEGEND = ("magnitudes: velocities / V, rates / |lambda|, positions |lambda| / V, angles "
                  "and other states as they are; largest = 1, phase relative to it")


def _clean(v, scale=1.0):
    """``v`` with numerical noise (``|v| < NOISE * scale``) and negative zero printed as 0."""
    return 0.0 if abs(v) < NOISE * max(scale, 1.0) else v


@dataclass
class Mode:
    """One eigenvalue (or complex pair) of a linear model with its eigenvector."""

    name: str
    eigenvalue: complex
    eigenvector: np.ndarray       # scaled, normalised (largest component 1, phase 0)
    state_names: list

    @property
    def natural_frequency(self):
        """Undamped natural frequency |lambda| (rad/s)."""
        return abs(self.eigenvalue)

    @property
    def damping_ratio(self):
        """-Re(lambda)/|lambda| (1 for a stable real root, -1 unstable real, nan at 0)."""
        w = abs(self.eigenvalue)
        return -self.eigenvalue.real / w if w > 0 else math.nan

    @property
    def neutral(self):
        """True for a neutral mode (lambda = 0 to numerical noise): no frequency or damping."""
        return abs(self.eigenvalue) < NOISE

    @property
    def is_oscillatory(self):
        """True when the root oscillates: |Im s| > OSCILLATORY |s| (plus 1e-12 rad/s of noise)."""
        s = self.eigenvalue
        return abs(s.imag) > OSCILLATORY * abs(s) + 1e-12

    @property
    def period(self):
        """Damped period 2 pi / Im(lambda) (s); inf for a real root."""
        return 2 * math.pi / abs(self.eigenvalue.imag) if self.is_oscillatory else math.inf

    @property
    def time_to_half(self):
        """Time to half amplitude (s); inf if not stable."""
        s = self.eigenvalue.real
        return math.log(2) / -s if s < 0 else math.inf

    @property
    def time_to_double(self):
        """Time to double amplitude (s); inf if not unstable."""
        s = self.eigenvalue.real
        return math.log(2) / s if s > 0 else math.inf

    @property
    def stable(self):
        return self.eigenvalue.real < 0

    def components(self):
        """``[(state, magnitude, phase_deg)]`` of the normalised eigenvector, largest first."""
        rows = [(n, abs(c), math.degrees(np.angle(c))) for n, c in
                zip(self.state_names, self.eigenvector)]
        return sorted(rows, key=lambda r: -r[1])

    def to_dict(self):
        return {"name": self.name, "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
                "natural_frequency": self.natural_frequency, "damping_ratio": self.damping_ratio,
                "period": self.period, "time_to_half": self.time_to_half,
                "time_to_double": self.time_to_double,
                "eigenvector": {n: [m, ph] for n, m, ph in self.components()}}

    def table(self, threshold=0.0, legend=False):
        """Eigenvector table: state, normalised magnitude, phase (deg).

        Components below ``threshold`` are left out; ``legend=True`` adds the line saying how
        the magnitudes are scaled (:data:`SCALING_LEGEND`).
        """
        w = abs(self.eigenvalue)
        re, im = _clean(self.eigenvalue.real, w), _clean(self.eigenvalue.imag, w)
        lines = [f"{self.name}: lambda = {re:.5g} {im:+.5g}i"]
        if legend:
            lines.append(f"  ({SCALING_LEGEND})")
        for n, mag, ph in self.components():
            if mag >= threshold:
                ph = _clean(ph) if mag > NOISE else 0.0
                lines.append(f"  {n:<10s} {mag:8.4f} {ph:9.2f} deg")
        return "\n".join(lines)


class ModeTable(list):
    """A list of :class:`Mode` that prints as a table and finds modes by name."""

    def by_name(self, name):
        """The first mode whose name is ``name`` (KeyError if none)."""
        for m in self:
            if m.name == name:
                return m
        raise KeyError(f"no mode named {name!r}; modes: {[m.name for m in self]}")

    def names(self):
        return [m.name for m in self]

    def to_list(self):
        return [m.to_dict() for m in self]

    def __str__(self):
        wn = max([18] + [len(m.name) for m in self])      # the name column fits the longest name
        head = (f"{'mode':<{wn}s} {'eigenvalue':>24s} {'omega_n rad/s':>13s} {'zeta':>8s} "
                f"{'period s':>9s} {'t_half s':>9s} {'t_double s':>10s}")
        lines = [head, "-" * len(head)]
        f = lambda v: "-" if not math.isfinite(v) else f"{v:.3f}"
        for m in self:
            w = abs(m.eigenvalue)
            ev = f"{_clean(m.eigenvalue.real, w):.5f} {_clean(m.eigenvalue.imag, w):+.5f}i"
            zeta = "-" if m.neutral or not math.isfinite(m.damping_ratio) else f"{m.damping_ratio:.4f}"
            lines.append(f"{m.name:<{wn}s} {ev:>24s} {_clean(w):13.4f} "
                         f"{zeta:>8s} {f(m.period):>9s} {f(m.time_to_half):>9s} "
                         f"{f(m.time_to_double):>10s}")
        lines.append(f"(zeta: damping ratio, - for a neutral mode; t_half / t_double: time to half / "
                     f"double amplitude, - if never; |values| < {NOISE:g} |lambda| shown as 0)")
        return "\n".join(lines)


def upper_root(lam, tol=1e-12):
    """One root per conjugate pair: ``None`` for the lower member (Im < 0, relative to ``tol``),
    else the root with a round-off imaginary part set to 0 (a real mode)."""
    l = complex(lam)
    if l.imag < -tol * max(1.0, abs(l)):
        return None
    if abs(l.imag) <= tol * max(1.0, abs(l)):
        return complex(l.real, 0.0)
    return l


def _scaling(units, lam, speed):
    """Per-state factors that make eigenvector components comparable (dimensionless)."""
    w = max(abs(lam), 1e-9)
    V = speed or 1.0
    table = {"m/s": 1.0 / V, "rad/s": 1.0 / w, "m": w / V}
    return np.array([table.get(u, 1.0) for u in units])


def modal_analysis(A, state_names, units, groups=None, speed=None, neutral_tol=1e-9):
    """Modes of ``x' = A x``.

    Parameters
    ----------
    A : (n, n) array
        System matrix (1/s).
    state_names, units : list of str
        Names and units of the states (units drive the eigenvector scaling).
    groups : dict, optional
        The model's ``mode_groups`` (see :mod:`aerotrim.modes`); without it, modes are named
        ``mode1, mode2, ...`` by increasing natural frequency.
    speed : float, optional
        Reference airspeed (m/s) to scale velocity components.
    neutral_tol : float
        |lambda| below which a root is neutral (1/s).
    """
    A = np.asarray(A, float)
    n = A.shape[0]
    # states nothing depends on (zero column: position, heading) are exactly neutral, with the unit
    # vector as eigenvector; the others' modes come from the remaining block (A is block triangular)
    ignorable, rest = [], list(range(n))
    while True:   # peel off states whose column vanishes within the remaining block
        zero = [j for j in rest if not np.any(A[rest, j])]
        if not zero:
            break
        ignorable += zero
        rest = [j for j in rest if j not in zero]
    modes = ModeTable()
    for j in ignorable:
        v = np.zeros(n, complex)
        v[j] = 1.0
        modes.append(Mode(f"neutral {state_names[j]}", 0j, v, list(state_names)))
    lam, vec_r = np.linalg.eig(A[np.ix_(rest, rest)]) if rest else (np.zeros(0), np.zeros((0, 0)))
    for i in np.argsort(np.abs(lam)):
        l = upper_root(lam[i])
        if l is None:
            continue
        vfull = np.zeros(n, complex)
        vfull[rest] = vec_r[:, i]
        if ignorable and abs(l) > neutral_tol:   # (l I - A_ii) v_i = A_ir v_r
            A_ii = A[np.ix_(ignorable, ignorable)]
            vfull[ignorable] = np.linalg.solve(l * np.eye(len(ignorable)) - A_ii,
                                               A[np.ix_(ignorable, rest)] @ vec_r[:, i])
        # neutral roots keep the raw vector (the scaling would zero their position components)
        v = vfull * _scaling(units, l, speed) if abs(l) > neutral_tol else vfull
        k = int(np.argmax(np.abs(v)))
        v = v / v[k] if abs(v[k]) > 0 else v
        modes.append(Mode("", l, v, list(state_names)))
    if groups:
        _name_flight_modes(modes, groups, neutral_tol)
    else:
        for j, m in enumerate(sorted(modes, key=lambda m: m.natural_frequency)):
            m.name = f"mode{j + 1}"
    return modes


def _share(mode, names):
    idx = [i for i, n in enumerate(mode.state_names) if n in names]
    e = np.abs(mode.eigenvector) ** 2
    return float(e[idx].sum() / e.sum()) if idx and e.sum() > 0 else 0.0


def _mag(mode, names):
    idx = [i for i, n in enumerate(mode.state_names) if n in names]
    return float(np.abs(mode.eigenvector[idx]).max()) if idx else 0.0


def _name_flight_modes(modes, groups, neutral_tol):
    long_ = set(groups.get("longitudinal", ()))
    lat = set(groups.get("lateral", ()))
    longitudinal, lateral = [], []
    for m in modes:
        if m.natural_frequency < neutral_tol:
            raw = np.abs(m.eigenvector)
            m.eigenvalue = 0j
            state = m.state_names[int(np.argmax(raw))] if raw.max() > 0 else ""
            m.name = "neutral " + state
            for gname in ("heading", "altitude"):
                if state in groups.get(gname, ()):
                    m.name = gname
            continue
        (longitudinal if _share(m, long_) >= _share(m, lat) else lateral).append(m)
    speed, inc = groups.get("speed", ()), groups.get("incidence", ())
    for m in longitudinal:
        if not m.is_oscillatory and _share(m, groups.get("altitude", ())) > 0.5:
            m.name = "height"
        elif _mag(m, speed) > _mag(m, inc):
            m.name = "phugoid"
        else:
            m.name = "short period"
    osc = [m for m in lateral if m.is_oscillatory]
    side = groups.get("sideslip", ())
    osc.sort(key=lambda m: -_mag(m, side) / max(_mag(m, lat - set(side)), 1e-300))
    for j, m in enumerate(osc):
        m.name = "dutch roll" if j == 0 else "roll-spiral"
    real = sorted([m for m in lateral if not m.is_oscillatory], key=lambda m: -m.natural_frequency)
    for j, m in enumerate(real):
        if j == 0 and len(real) >= 1 and (len(real) > 1 or _share(m, groups.get("roll", ())) > 0.3):
            m.name = "roll subsidence"
        elif j == len(real) - 1:
            m.name = "spiral"
        else:
            m.name = "lateral (real)"
