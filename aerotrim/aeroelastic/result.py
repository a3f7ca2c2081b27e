"""The result of a flutter / divergence analysis."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from ..results import Record

__all__ = ["FlutterResult"]


@dataclass
class FlutterResult(Record):
    """Flutter and divergence of an aeroelastic system over a speed sweep.

    Attributes
    ----------
    speeds : array (n_V,)
        Airspeeds of the sweep (m/s).
    damping : array (n_V, n_modes)
        Damping of each tracked branch: ``g`` (structural damping needed) for the k method,
        ``2 * Re(p) / |Im(p)|``-style ``g`` for p-k, or ``-Re(s)/|s|`` (damping ratio) for
        state-space sweeps; negative is stable in every case except where ``damping_kind`` says.
    frequency : array (n_V, n_modes)
        Frequencies of the branches (rad/s).
    mode_names : list of str
        Name of each branch (the structural mode it starts from at the lowest speed).
    flutter_speed, flutter_frequency : float or None
        First crossing to instability (m/s, rad/s); None if no flutter in the range.
    flutter_mode : str or None
        The branch that goes unstable.
    divergence_speed : float or None
        Static divergence speed (m/s); None if none in the range.
    method, aero : str
        ``"pk"``, ``"k"`` or ``"state-space"``; ``"theodorsen"``, ``"peters"``, ``"quasi-steady"``,
        ``"steady"``, ``"rfa-ms"``, ...
    damping_kind : str
        ``"g"`` or ``"zeta"``: what the damping column holds.
    reference : dict
        Extra scalars for nondimensional results (e.g. ``semichord``, ``omega_theta``).
    """

    record_kind = "flutter"

    speeds: np.ndarray
    damping: np.ndarray
    frequency: np.ndarray
    mode_names: list
    flutter_speed: float | None
    flutter_frequency: float | None
    flutter_mode: str | None
    divergence_speed: float | None
    method: str
    aero: str
    damping_kind: str = "g"
    reference: dict = field(default_factory=dict)

    @property
    def has_flutter(self):
        return self.flutter_speed is not None

    def to_dict(self):
        """JSON-ready dict with the keys of ``aerotrim flutter --json``."""
        d = {
            "flutter_speed": self.flutter_speed,
            "flutter_frequency": self.flutter_frequency,
            "flutter_mode": self.flutter_mode,
            "divergence_speed": self.divergence_speed,
            "method": self.method,
            "aero": self.aero,
        }
        b, wt = self.reference.get("semichord"), self.reference.get("omega_theta")
        if b and wt:
            d["flutter_speed_nondim"] = (None if self.flutter_speed is None
                                         else self.flutter_speed / (b * wt))
            d["flutter_frequency_ratio"] = (None if self.flutter_frequency is None
                                            else self.flutter_frequency / wt)
            d["divergence_speed_nondim"] = (None if self.divergence_speed is None
                                            else self.divergence_speed / (b * wt))
        d["speeds"] = np.asarray(self.speeds).tolist()
        d["damping"] = np.asarray(self.damping).tolist()
        d["frequency"] = np.asarray(self.frequency).tolist()
        d["mode_names"] = list(self.mode_names)
        return d

    def to_json(self):
        return json.dumps(self.to_dict())

    def __str__(self):
        f = lambda v, unit: "none in range" if v is None else f"{v:.4g} {unit}"
        lines = [f"Flutter analysis ({self.method}, {self.aero} aerodynamics)",
                 f"  flutter speed      {f(self.flutter_speed, 'm/s')}",
                 f"  flutter frequency  {f(self.flutter_frequency, 'rad/s')}",
                 f"  flutter mode       {self.flutter_mode or '-'}",
                 f"  divergence speed   {f(self.divergence_speed, 'm/s')}"]
        d = self.to_dict()
        if "flutter_speed_nondim" in d and d["flutter_speed_nondim"] is not None:
            lines.append(f"  U_F/(b omega_theta) {d['flutter_speed_nondim']:.4f}, "
                         f"omega_F/omega_theta {d['flutter_frequency_ratio']:.4f}")
        return "\n".join(lines)

    def plot(self, path=None):
        """V-g and V-f diagrams; saved to ``path`` if given. Returns the matplotlib figure.

        With a ``path`` the figure is drawn by the Agg canvas without pyplot (no GUI backend to
        load, nothing left open); without one it is a pyplot figure, for ``plt.show()``.
        """
        if path is None:
            import matplotlib.pyplot as plt
            fig = plt.figure(figsize=(7, 7))
        else:
            from matplotlib.figure import Figure
            fig = Figure(figsize=(7, 7))
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        for j, name in enumerate(self.mode_names):
            ax1.plot(self.speeds, self.damping[:, j], label=name)
            ax2.plot(self.speeds, self.frequency[:, j], label=name)
        ax1.axhline(0.0, color="k", lw=0.8)
        if self.flutter_speed is not None:
            for ax in (ax1, ax2):
                ax.axvline(self.flutter_speed, color="r", ls="--", lw=0.8)
        ax1.set_ylabel("damping " + self.damping_kind)
        ax2.set_ylabel("frequency (rad/s)")
        ax2.set_xlabel("airspeed (m/s)")
        ax1.legend(fontsize=8)
        ax1.set_title(f"{self.method} / {self.aero}")
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig
