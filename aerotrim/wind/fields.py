"""Gust fields: uniform 1-cos, seed 001's non-uniform discrete gust, and turbulence time series.

Every field implements :meth:`GustField.velocity` ``(t, north, east, down) -> (w_n, w_e, w_d)``
(m/s, Earth axes) for numbers or CasADi symbols.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InputError

__all__ = ["GustField", "OneMinusCosine", "NonUniformGust", "Turbulence", "WindPoint"]


@dataclass(frozen=True)
class WindPoint:
    """Where a model samples the wind: its three wind disturbances and the point's position.

    ``disturbances`` are the names of the wind disturbances (north, east, down; m/s);
    ``position`` the names of three signals (states or outputs) giving the point's Earth position
    (m); ``signs`` multiply those signals to get north, east, down (``altitude`` is ``-down``).
    """

    name: str
    disturbances: tuple
    position: tuple
    signs: tuple = (1.0, 1.0, 1.0)


def _positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise InputError(name, value, "a positive finite number")
    return float(value)


def _finite(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise InputError(name, value, "a finite number")
    return float(value)


class GustField:
    """Base class: a wind field ``w(t, position)`` in Earth axes (m/s)."""

    def velocity(self, t, north, east, down):
        """``(w_north, w_east, w_down)`` (m/s) at time t (s) and the Earth position (m)."""
        raise NotImplementedError

    def __add__(self, other):
        return _Sum(self, other)

    def sample(self, t, north=0.0, east=0.0, down=0.0):
        """Numeric velocity (3,) at one time and position."""
        return np.array([float(ca.DM(c)) for c in self.velocity(t, north, east, down)])


class _Sum(GustField):
    def __init__(self, a, b):
        self.a, self.b = a, b

    def velocity(self, t, north, east, down):
        return tuple(x + y for x, y in zip(self.a.velocity(t, north, east, down),
                                           self.b.velocity(t, north, east, down)))


def _one_minus_cos(t, start, duration):
    s = (t - start) / duration
    return ca.if_else(ca.logic_and(s >= 0, s <= 1), 0.5 * (1 - ca.cos(2 * ca.pi * s)), 0.0)


class OneMinusCosine(GustField):
    """Uniform discrete gust ``A/2 [1 - cos(2 pi (t - start)/duration)]`` for ``start <= t <= start + duration``.

    Parameters
    ----------
    amplitude : float
        Peak gust velocity (m/s); positive up for the default vertical direction.
    duration : float
        Gust duration t_g (s); for a gust of length H flown at V, ``duration = 2 H / V`` with H the
        gust gradient distance.
    start : float
        Time the gust starts (s).
    direction : 3 floats
        Earth-axis direction of a positive gust (default up, ``(0, 0, -1)``).
    """

    def __init__(self, amplitude, duration, start=0.0, direction=(0.0, 0.0, -1.0)):
        self.amplitude = _finite("gust amplitude", amplitude)
        self.duration = _positive("gust duration", duration)
        self.start = _finite("gust start", start)
        d = np.asarray(direction, float)
        if d.shape != (3,) or not np.linalg.norm(d) > 0:
            raise InputError("gust direction", direction, "a non-zero 3-vector (Earth axes)")
        self.direction = d / np.linalg.norm(d)

    def velocity(self, t, north, east, down):
        a = self.amplitude * _one_minus_cos(t, self.start, self.duration)
        return tuple(a * float(c) for c in self.direction)


class NonUniformGust(GustField):
    """Seed 001's discrete non-uniform gust, fixed in the Earth frame (vertical, positive up).

    ``A(r, eta, t) = 1/2 A_c [1 - cos(2 pi t / t_g)] sqrt((A_E cos eta)^2 + (A_N sin eta)^2)``,
    ``A_E(r) = sin(pi/2 [1 - (r/r0)^n_E])``, ``A_N(r) = sin(pi/2 [1 - (r/r0)^n_N])`` for
    ``0 < r <= r0`` and zero outside, with r the horizontal distance from the centre and eta its
    angle from East (towards North). ``t`` counts from ``start`` over ``[0, t_g]``.

    Parameters
    ----------
    center : (north, east)
        Centre of the gust region (m).
    radius : float
        r0 (m).
    amplitude : float
        A_c, the centre amplitude (m/s).
    duration : float
        t_g (s).
    n_east, n_north : float
        Shape exponents of the East and North distributions (larger: flatter top).
    start : float
        Start time (s).
    """

    def __init__(self, center, radius, amplitude, duration, n_east=2.0, n_north=2.0, start=0.0):
        if len(tuple(center)) != 2:
            raise InputError("gust center", center, "(north, east) in m")
        self.center = tuple(_finite("gust center", float(c)) for c in center)
        self.radius = _positive("gust radius", radius)
        self.amplitude = _finite("gust amplitude", amplitude)
        self.duration = _positive("gust duration", duration)
        self.n_east = _positive("n_east", n_east)
        self.n_north = _positive("n_north", n_north)
        self.start = _finite("gust start", start)

    def amplitude_at(self, t, north, east):
        """Upward gust velocity A (m/s) at time t and horizontal position."""
        dn, de = north - self.center[0], east - self.center[1]
        r2 = dn**2 + de**2
        rr = ca.sqrt(r2 + 1e-300) / self.radius
        a_e = ca.sin(ca.pi / 2 * (1 - rr ** self.n_east))
        a_n = ca.sin(ca.pi / 2 * (1 - rr ** self.n_north))
        # cos(eta) = de / r, sin(eta) = dn / r, written without the angle (smooth away from r = 0)
        shape = ca.sqrt((a_e**2 * de**2 + a_n**2 * dn**2) / (r2 + 1e-300))
        shape = ca.if_else(r2 < 1e-24, 1.0, shape)
        inside = ca.if_else(rr <= 1, shape, 0.0)
        return self.amplitude * _one_minus_cos(t, self.start, self.duration) * inside

    def velocity(self, t, north, east, down):
        return (0.0, 0.0, -self.amplitude_at(t, north, east))


class Turbulence(GustField):
    """A seeded turbulence time series from a Dryden or von Karman shaping filter.

    The filter (:class:`aerotrim.ase.gust.GustFilter`, one-sided PSD per rad/s
    ``Phi(omega) = |H(i omega)|^2`` for unit one-sided white noise) is discretised exactly (zero-order
    hold of the state transition with the Van Loan noise covariance of intensity pi), so the
    samples have the filter's exact covariance; between samples the series is interpolated
    linearly. The series is uniform in space (sampled at each wind point as a function of time).

    Parameters
    ----------
    kind : {"dryden", "von_karman"}
    sigma : float
        RMS gust velocity (m/s).
    scale : float
        Scale length L (m).
    speed : float
        Flight speed V (m/s) that turns the spatial spectrum into a temporal one.
    duration : float
        Length of the series (s); zero afterwards.
    dt : float
        Sample step (s); choose well below ``L / V`` and the periods of interest.
    seed : int
        Random seed (the series is reproducible).
    direction : 3 floats
        Earth-axis direction of a positive gust (default up).
    """

    def __init__(self, kind="dryden", sigma=1.0, scale=762.0, speed=50.0, duration=60.0, dt=0.01,
                 seed=0, direction=(0.0, 0.0, -1.0)):
        from ..ase.gust import GustFilter
        self.filter = GustFilter(kind, _positive("turbulence scale", scale),
                                 _positive("turbulence sigma", sigma))
        self.speed = _positive("turbulence speed", speed)
        self.duration = _positive("turbulence duration", duration)
        self.dt = _positive("turbulence dt", dt)
        n = int(round(self.duration / self.dt))
        if n > 10_000_000:
            raise InputError("turbulence duration/dt", n, "at most 1e7 samples")
        d = np.asarray(direction, float)
        self.direction = d / np.linalg.norm(d)
        self.times, self.values = self._series(n, int(seed))
        self._interp = ca.interpolant("turbulence", "linear", [self.times], self.values)

    def _series(self, n, seed):
        from scipy.linalg import expm
        A, B, C = (np.array(m, float) for m in self.filter.matrices(self.speed))
        B = B.reshape(-1, 1)
        nx = A.shape[0]
        q = np.pi                                  # intensity of unit one-sided white noise
        M = np.zeros((2 * nx, 2 * nx))
        M[:nx, :nx] = -A
        M[:nx, nx:] = q * B @ B.T
        M[nx:, nx:] = A.T
        E = expm(M * self.dt)
        Ad = E[nx:, nx:].T
        Qd = Ad @ E[:nx, nx:]
        Qd = 0.5 * (Qd + Qd.T)
        L = np.linalg.cholesky(Qd + 1e-300 * np.eye(nx))
        rng = np.random.default_rng(seed)
        # start in the stationary distribution: solve A P + P A^T + q B B^T = 0
        from scipy.linalg import solve_continuous_lyapunov
        P = solve_continuous_lyapunov(A, -q * B @ B.T)
        x = np.linalg.cholesky(0.5 * (P + P.T)) @ rng.standard_normal(nx)
        out = np.empty(n + 1)
        noise = rng.standard_normal((n, nx)) @ L.T
        for k in range(n + 1):
            out[k] = C @ x
            if k < n:
                x = Ad @ x + noise[k]
        return np.arange(n + 1) * self.dt, out

    def velocity(self, t, north, east, down):
        inside = ca.logic_and(t >= 0, t <= self.duration)
        a = ca.if_else(inside, self._interp(ca.fmin(ca.fmax(t, 0), self.duration)), 0.0)
        return tuple(a * float(c) for c in self.direction)
