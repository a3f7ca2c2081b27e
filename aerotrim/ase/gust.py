"""Continuous-turbulence gust filters (seed 004, Eq. 23): Dryden and a von Karman approximation.

A filter turns unit white noise ``w`` into the vertical gust velocity ``w_g`` (m/s) with
``Phi_wg(omega) = |H(i omega)|^2`` the ONE-SIDED power spectral density per rad/s
(``integral_0^inf Phi d omega = sigma^2``) when ``w`` has unit one-sided PSD per rad/s, i.e.
``E[w(t) w(t + tau)] = pi delta(tau)`` (Lyapunov intensity pi). This convention is stated as
:attr:`GustFilter.NOISE_PSD` and attached to the state spaces built here and by
:class:`~aerotrim.ase.ASEModel` (``sys.noise_psd``), so :func:`aerotrim.rms` uses the right
intensity without being told.

* Dryden (MIL-F-8785C): ``Phi(omega) = sigma^2 L/(pi V) (1 + 3 (L omega/V)^2) / (1 + (L omega/V)^2)^2``,
  ``H(s) = sigma sqrt(L/(pi V)) (1 + sqrt(3) tau s) / (1 + tau s)^2``, ``tau = L / V``. Exact.
* von Karman: ``Phi(omega) = sigma^2 L/(pi V) (1 + 8/3 (1.339 L omega/V)^2) / (1 + (1.339 L omega/V)^2)^(11/6)``,
  approximated (MIL-HDBK-1797) by ``H(s) = sigma sqrt(L/(pi V)) (1 + 2.7478 tau s + 0.3398 (tau s)^2)
  / (1 + 2.9958 tau s + 1.9754 (tau s)^2 + 0.1539 (tau s)^3)`` (within 5 % for ``L omega / V <= 10``).

Matrices are built from the speed symbolically (numbers or CasADi expressions), so the gust part of
the ASE model is a function of speed like the rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["GustFilter", "dryden", "von_karman"]


def _ccf(num, den, tau, gain):
    """Controllable canonical form of ``gain * N(tau s) / D(tau s)`` (coefficients ascending)."""
    n = len(den) - 1
    lead = den[-1] * tau ** n
    a = [den[i] * tau ** i / lead for i in range(n)]             # monic denominator, ascending
    c = [gain * (num[i] * tau ** i if i < len(num) else 0.0) / lead for i in range(n)]
    A = [[0.0] * n for _ in range(n)]
    for i in range(n - 1):
        A[i][i + 1] = 1.0
    A[n - 1] = [-ai for ai in a]
    B = [0.0] * (n - 1) + [1.0]
    return A, B, c


@dataclass(frozen=True)
class GustFilter:
    """A rational gust filter ``sigma sqrt(L/(pi V)) N(tau s)/D(tau s)`` with ``tau = L/V``.

    Parameters
    ----------
    kind : str
        ``"dryden"`` or ``"von_karman"``.
    scale : float
        Turbulence scale length L (m).
    sigma : float
        RMS gust velocity (m/s).
    rolloff : float, optional
        Break frequency (rad/s) of an extra first-order low-pass ``1 / (1 + s / rolloff)``. Both
        spectra above have relative degree 1, so ``w_g'`` carries white noise and accelerations
        have infinite variance; the roll-off makes ``[w_g, w_g'] = C_g x_g`` as in Eq. 23. Choose it
        well above the structural frequencies of interest.
    """

    kind: str
    scale: float
    sigma: float = 1.0
    rolloff: float | None = None

    #: the PSD convention of the unit white noise ``gust_noise`` that drives the filter
    NOISE_PSD = "one-sided per rad/s"

    _POLY = {"dryden": ((1.0, np.sqrt(3.0)), (1.0, 2.0, 1.0)),
             "von_karman": ((1.0, 2.7478, 0.3398), (1.0, 2.9958, 1.9754, 0.1539))}

    def __post_init__(self):
        if self.kind not in self._POLY:
            raise InputError("gust filter kind", self.kind, "'dryden' or 'von_karman'")
        if not (self.scale > 0 and self.sigma >= 0):
            raise InputError("gust scale/sigma", (self.scale, self.sigma), "L > 0 m, sigma >= 0 m/s")
        if self.rolloff is not None and not self.rolloff > 0:
            raise InputError("gust rolloff", self.rolloff, "a positive break frequency in rad/s")

    @property
    def order(self):
        return len(self._POLY[self.kind][1]) - 1 + (self.rolloff is not None)

    def matrices(self, speed):
        """``(A, B, C)`` (nested lists; entries numbers or CasADi expressions of ``speed``)."""
        num, den = self._POLY[self.kind]
        tau = self.scale / speed
        if self.rolloff is not None:                      # times (1 + c tau s), c = V / (L w_r)
            c = speed / (self.scale * self.rolloff)
            den = [den[0]] + [den[i] + c * den[i - 1] for i in range(1, len(den))] + [c * den[-1]]
        gain = self.sigma * (self.scale / (np.pi * speed)) ** 0.5
        return _ccf(num, den, tau, gain)

    def statespace(self, speed):
        """The filter alone as a python-control ``StateSpace`` (input ``gust_noise``, output
        ``gust_velocity`` in m/s) at airspeed ``speed`` (m/s); ``sys.noise_psd`` states the noise
        convention (:attr:`NOISE_PSD`, unit level)."""
        import control
        A, B, C = (np.array(m, float) for m in self.matrices(float(speed)))
        sys = control.ss(A, B.reshape(-1, 1), C.reshape(1, -1), np.zeros((1, 1)),
                         inputs=["gust_noise"], outputs=["gust_velocity"],
                         states=[f"gust{i + 1}" for i in range(self.order)], name=f"{self.kind}_filter")
        sys.noise_psd = {"gust_noise": self.NOISE_PSD}
        sys.output_units = {"gust_velocity": "m/s"}
        return sys

    def psd(self, omega, speed):
        """Analytic one-sided PSD ``Phi_wg(omega)`` ((m/s)^2 per rad/s) of the turbulence model."""
        x = self.scale * np.asarray(omega, float) / speed
        c = self.sigma ** 2 * self.scale / (np.pi * speed)
        if self.kind == "dryden":
            return c * (1 + 3 * x ** 2) / (1 + x ** 2) ** 2
        return c * (1 + 8.0 / 3.0 * (1.339 * x) ** 2) / (1 + (1.339 * x) ** 2) ** (11.0 / 6.0)

    def response(self, omega, speed):
        """Filter frequency response ``H(i omega)``."""
        A, B, C = (np.array(m, float) for m in self.matrices(float(speed)))
        s = 1j * np.atleast_1d(np.asarray(omega, float))
        return np.array([C @ np.linalg.solve(si * np.eye(self.order) - A, B) for si in s])


def dryden(scale=762.0, sigma=1.0):
    """Dryden vertical-gust filter (second order); ``scale`` L in m (default 2500 ft)."""
    return GustFilter("dryden", scale, sigma)


def von_karman(scale=762.0, sigma=1.0):
    """Third-order rational approximation of the von Karman vertical-gust spectrum."""
    return GustFilter("von_karman", scale, sigma)
