"""Studies of a free-flying flexible aircraft (seed 001, Helios): phugoid root locus against the
payload, flexible and rigid, and the non-uniform gust response with deformed shapes.

::

    import aerotrim as at
    from aerotrim.aircraft import flexible_studies as fs
    ac = at.load("helios", elements=2)
    cond = at.LevelFlight(speed=12.192, altitude=0.0)
    flex = fs.phugoid_locus(ac, cond, range(0, 228, 25))
    rigid = fs.phugoid_locus(ac, cond, range(0, 228, 25), rigid=True)
    fs.plot_root_locus(flex, rigid, "helios_phugoid.png")
    op = flex.trims[-1]
    sims = fs.gust_study(ac, op, durations=(2.0, 4.0, 8.0), t_final=30.0)
    fs.plot_gust(ac, sims, "helios_gust.png")

Units: payload kg, eigenvalues 1/s, time s, positions m (Earth: north, east, altitude).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import frames
from .flexible import phugoid, trim_payload

__all__ = ["PhugoidLocus", "phugoid_locus", "plot_root_locus", "seed001_gust", "gust_study",
           "gust_summary", "earth_shape", "plot_gust"]


@dataclass
class PhugoidLocus:
    """Phugoid eigenvalue (1/s) per payload (kg), with the trims it was linearised about."""

    payloads: np.ndarray
    eigenvalues: np.ndarray
    trims: list
    rigid: bool

    def onset_interval(self):
        """``(last stable, first unstable)`` payloads of the sweep, or None when no change."""
        s = self.eigenvalues.real
        for i in range(1, len(s)):
            if s[i - 1] < 0 <= s[i]:
                return float(self.payloads[i - 1]), float(self.payloads[i])
        return None


def phugoid_locus(aircraft, condition, payloads, rigid=False, parameters=None):
    """Trim along ``payloads`` (continuation) and linearise each trim; ``rigid`` multiplies the
    beam stiffness by 1e4 (parameter ``stiffness_scale``)."""
    params = dict(parameters or {})
    if rigid:
        params["stiffness_scale"] = 1e4
    payloads = [float(m) for m in payloads]
    ops = trim_payload(aircraft, condition, payloads, parameters=params)
    lam = np.array([phugoid(aircraft, op).eigenvalue for op in ops])
    return PhugoidLocus(np.array(payloads), lam, ops, rigid)


def plot_root_locus(flexible, rigid, path):
    """Phugoid root locus against payload, flexible (left) and rigid (right), to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    for ax, loc, title in ((axes[0], flexible, "flexible"), (axes[1], rigid, "rigid")):
        sc = ax.scatter(loc.eigenvalues.real, loc.eigenvalues.imag, c=loc.payloads, cmap="viridis")
        ax.plot(loc.eigenvalues.real, loc.eigenvalues.imag, "k-", lw=0.5)
        ax.axvline(0.0, color="grey", lw=0.8)
        ax.set_title(f"phugoid, {title}")
        ax.set_xlabel("real part (1/s)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("imaginary part (rad/s)")
    fig.colorbar(sc, ax=axes, label="payload (kg)")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def seed001_gust(duration, center=(20.0, 20.0), start=0.0):
    """Seed 001's non-symmetric gust: radius 40 m, centre amplitude 10 m/s (upward), centred
    ``center = (north, east)`` m, i.e. mainly on the right wing of an aircraft flying north from
    the origin; ``duration`` the 1-cosine time t_g (s)."""
    from ..wind import NonUniformGust
    return NonUniformGust(center=center, radius=40.0, amplitude=10.0, duration=duration,
                          start=start)


def gust_study(aircraft, op, durations=(2.0, 4.0, 8.0), t_final=30.0, dt=0.05, points=None):
    """Nonlinear simulations (implicit mid-point rule, step ``dt`` s; a step whose Newton solve
    fails is split, see :func:`aerotrim.simulate`) from the trim ``op`` through
    :func:`seed001_gust` of each duration; dict duration -> :class:`aerotrim.simulate` result.

    No stall model is active unless the aerofoils set ``alpha_stall``, so an unstable phugoid that
    ends in a whip stall or a loop (Helios at 227 kg after the 2 s gust: 87 deg nose up at
    2.9 m/s near 27 s) is only qualitative there."""
    from ..simulate import simulate
    points = points or int(round(t_final / dt)) // 5 + 1
    return {float(d): simulate(aircraft, op, t_final, points=points, method="midpoint", dt=dt,
                               disturbances=seed001_gust(d)) for d in durations}


def gust_summary(sims, until=None):
    """Per gust duration (s), over ``0 <= t <= until`` (s; default the whole run): the peak roll
    angle (rad, signed: negative = left wing down) and when it occurs (s), the largest altitude
    gain and loss (m), the lateral drift (m) and the tip deflection range (m), as a dict of dicts.

    The roll angle is the Euler angle phi: past theta = +-90 deg (a whip stall or a loop) it jumps
    by pi, so choose ``until`` before that to get the gust's own roll response."""
    out = {}
    for d, sim in sims.items():
        sel = sim.t <= (np.inf if until is None else until)
        t = sim.t[sel]
        phi, h = sim["phi"][sel], sim["altitude"][sel] - sim["altitude"][0]
        tip = sim["tip_deflection"][sel]
        k = int(np.argmax(np.abs(phi)))
        out[d] = {"peak_roll": float(phi[k]), "peak_roll_time": float(t[k]),
                  "max_climb": float(h.max()), "max_descent": float(h.min()),
                  "east_drift": float(sim["east"][sel][-1] - sim["east"][0]),
                  "tip_deflection_min": float(tip.min()), "tip_deflection_max": float(tip.max()),
                  "t_end": float(t[-1])}
    return out


def earth_shape(aircraft, x):
    """Node positions of every member in Earth axes (north, east, altitude; m) at the state ``x``."""
    import casadi as ca
    x = np.asarray(x, float).ravel()
    if aircraft.attitude == "quaternion":
        R = frames.quat_to_dcm(*[x[aircraft.state_index(f"q{i}")] for i in range(4)])
    else:
        R = frames.dcm_earth_to_body(*[x[aircraft.state_index(s)] for s in ("phi", "theta", "psi")])
    R = np.asarray(ca.DM(R), float)
    P = np.array([x[aircraft.state_index(s)] for s in ("north", "east")] +
                 [-x[aircraft.state_index("altitude")]])
    out = {}
    for name, pts in aircraft.deformed_shape(x).items():
        e = P + pts @ R                     # R is Earth-to-body: body vector b -> R^T b
        out[name] = np.column_stack([e[:, 0], e[:, 1], -e[:, 2]])
    return out


def plot_gust(aircraft, sims, path, times=(0.0, 5.0, 12.0, 18.0, 24.0, 30.0)):
    """Trajectories (altitude against north, and east) of each gust simulation and the deformed
    aircraft (front view, Earth axes) at ``times`` (s), to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(sims)
    fig, axes = plt.subplots(2, n, figsize=(4.5 * n, 7.5), squeeze=False)
    for j, (dur, sim) in enumerate(sims.items()):
        ax = axes[0, j]
        ax.plot(sim["north"], sim["altitude"], label="altitude")
        ax.plot(sim["north"], sim["east"], label="east")
        ax.set_title(f"gust duration {dur:g} s")
        ax.set_xlabel("north (m)")
        ax.set_ylabel("m")
        ax.legend()
        ax.grid(alpha=0.3)
        ax = axes[1, j]
        for t in times:
            k = int(np.argmin(np.abs(sim.t - t)))
            xk = np.array([sim[s][k] for s in aircraft.state_names])
            for name, pts in earth_shape(aircraft, xk).items():
                ax.plot(pts[:, 1], pts[:, 2], "-", color=plt.cm.plasma(t / max(max(times), 1e-9)),
                        label=f"t = {sim.t[k]:.0f} s" if name == aircraft.structure.members[0].name
                        else None)
        ax.set_xlabel("east (m)")
        ax.set_ylabel("altitude (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
