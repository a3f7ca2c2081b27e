"""Stationary random response of linear systems driven by white noise: covariance, RMS, PSD, N0.

A stable system ``x' = A x + B w``, ``y = C x + D w`` driven by independent white noises ``w_k``
has the stationary state covariance ``P`` solving the Lyapunov equation

    A P + P A^T + B W B^T = 0,        W = diag(intensity_k),  E[w_k(t) w_k(t + tau)] = W_k delta(tau),

and output covariance ``C P C^T`` (finite only without white-noise feedthrough, ``D = 0`` for the
noise inputs). The INTENSITY ``W_k`` follows from the PSD level ``S_k`` of the noise in its stated
convention (:data:`NOISE_CONVENTIONS`):

=========================  =======================================  =================
convention                 normalisation                            intensity W
=========================  =======================================  =================
``one-sided per rad/s``    ``sigma^2 = int_0^inf Phi(omega) d omega``    ``pi S``
``two-sided per rad/s``    ``sigma^2 = int_-inf^inf S(omega) d omega``   ``2 pi S``
``one-sided per Hz``       ``sigma^2 = int_0^inf G(f) df``               ``S / 2``
``two-sided per Hz``       ``sigma^2 = int_-inf^inf S(f) df``            ``S``
=========================  =======================================  =================

aerotrim's gust filters (:mod:`aerotrim.ase.gust`) are driven by unit noise with a ONE-SIDED PSD per
rad/s (intensity pi); the state spaces they and :class:`aerotrim.ase.ASEModel` build say so in
``sys.noise_psd``, which :func:`covariance` and :func:`rms` read, so the gust RMS of a filter alone
is exactly its ``sigma``. Any other system must name the convention (``psd=``).

Output PSDs (:func:`output_psd`) are one-sided per rad/s, ``Phi_y = sum_k |H_yk(i omega)|^2 W_k /
pi``; the RMS is ``sqrt(int_0^inf Phi_y d omega)``. The zero up-crossing rate of a stationary
Gaussian output is Rice's ``N0 = (1 / 2 pi) sigma_ydot / sigma_y`` (1/s), ``sigma_ydot^2 = (C A) P
(C A)^T`` (S. O. Rice, Mathematical analysis of random noise, Bell Syst. Tech. J. 24, 1945, Eq.
3.3-5); the rate of up-crossings of a level ``a`` is ``N0 exp(-a^2 / 2 sigma_y^2)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

__all__ = ["NOISE_CONVENTIONS", "Covariance", "RMSResult", "OutputPSD", "covariance", "rms",
           "output_psd", "noise_intensity"]

#: Lyapunov intensity per unit PSD level of white noise, by PSD convention
NOISE_CONVENTIONS = {
    "one-sided per rad/s": np.pi,
    "two-sided per rad/s": 2.0 * np.pi,
    "one-sided per Hz": 0.5,
    "two-sided per Hz": 1.0,
}
_ALIASES = {"one-sided": "one-sided per rad/s", "two-sided": "two-sided per rad/s"}


def noise_intensity(convention, level=1.0):
    """Lyapunov intensity ``W`` of white noise with PSD ``level`` in ``convention``.

    ``convention`` is a key of :data:`NOISE_CONVENTIONS` (or ``"one-sided"`` / ``"two-sided"``,
    per rad/s); ``level`` the constant PSD value ((unit of w)^2 per rad/s or per Hz).
    """
    key = _ALIASES.get(convention, convention)
    if key not in NOISE_CONVENTIONS:
        raise InputError("noise PSD convention", convention, f"one of {sorted(NOISE_CONVENTIONS)}")
    level = float(level)
    if not (np.isfinite(level) and level >= 0):
        raise InputError("noise PSD level", level, "a non-negative number")
    return key, NOISE_CONVENTIONS[key] * level


def _spec(spec, name):
    if isinstance(spec, str):
        return noise_intensity(spec)
    if isinstance(spec, (tuple, list)) and len(spec) == 2 and isinstance(spec[0], str):
        return noise_intensity(spec[0], spec[1])
    raise InputError(f"psd of input {name}", spec,
                     "a convention name (e.g. 'one-sided per rad/s') or (convention, level)")


def _as_statespace(sys, speed, density, params):
    """``(A, B, C, D, input names, output names, noise_psd, units)`` of a system or ASE model."""
    if hasattr(sys, "statespace") and hasattr(sys, "fit"):        # aerotrim.ase.ASEModel
        if speed is None or density is None:
            raise InputError("speed/density", (speed, density),
                             "the airspeed (m/s) and density (kg/m^3) of the ASE model's condition")
        sys = sys.statespace(speed, density, **params)
    elif params or speed is not None or density is not None:
        raise InputError("speed/density/parameters", (speed, density, sorted(params)),
                         "to be given only with an ASE model (a StateSpace is already numeric)")
    try:
        A, B, C, D = (np.atleast_2d(np.asarray(getattr(sys, m), float)) for m in "ABCD")
    except (AttributeError, TypeError, ValueError):
        raise InputError("system", type(sys).__name__,
                         "a python-control StateSpace (named signals) or an aerotrim ASEModel") from None
    n = A.shape[0]
    if A.shape != (n, n) or B.shape[0] != n or C.shape[1] != n or D.shape != (C.shape[0], B.shape[1]):
        raise InputError("system matrices", (A.shape, B.shape, C.shape, D.shape), "consistent A, B, C, D")
    ins = list(getattr(sys, "input_labels", [f"u[{i}]" for i in range(B.shape[1])]))
    outs = list(getattr(sys, "output_labels", [f"y[{i}]" for i in range(C.shape[0])]))
    noise = dict(getattr(sys, "noise_psd", None) or {})
    units = dict(getattr(sys, "output_units", None) or {})
    return A, B, C, D, ins, outs, noise, units


def _noise_inputs(ins, declared, inputs, psd):
    if inputs is None:
        inputs = [k for k in declared if k in ins] or (["gust_noise"] if "gust_noise" in ins else [])
        if not inputs:
            raise InputError("inputs", None, f"the white-noise inputs (some of {ins})")
    elif isinstance(inputs, str):
        inputs = [inputs]
    inputs = list(inputs)
    for name in inputs:
        if name not in ins:
            raise InputError("input", name, f"one of {ins}")
    conv, W = {}, []
    for name in inputs:
        if isinstance(psd, dict):
            spec = psd.get(name)
        else:
            spec = psd
        if spec is None:
            spec = declared.get(name)
        if spec is None and name == "gust_noise":
            from ..ase.gust import GustFilter
            spec = GustFilter.NOISE_PSD
        if spec is None:
            raise InputError(f"psd of input {name}", None,
                             f"its PSD convention, one of {sorted(NOISE_CONVENTIONS)} (psd=...)")
        key, w = _spec(spec, name)
        conv[name] = key
        W.append(w)
    return [ins.index(n) for n in inputs], np.array(W), conv


def _select_outputs(outs, outputs):
    if outputs is None:
        return None
    if isinstance(outputs, str):
        outputs = [o.strip() for o in outputs.split(",") if o.strip()]
    for o in outputs:
        if o not in outs:
            raise InputError("output", o, f"one of {outs}")
    return list(outputs)


@dataclass
class Covariance:
    """Stationary covariances of a white-noise-driven linear system.

    Attributes
    ----------
    outputs : list of str
        Output names, the order of ``matrix`` (outputs with white-noise feedthrough are left out
        when outputs were not named; see ``omitted``).
    matrix : array (n_y, n_y)
        Output covariance ``C P C^T`` (units: products of ``units``).
    rate : array (n_y, n_y)
        Covariance of the output rates ``(C A) P (C A)^T``; ``inf`` on the rows of outputs whose rate
        carries white noise (``C B != 0``).
    state : array (n_x, n_x)
        State covariance ``P``.
    units : dict
        ``{output: unit}`` (empty string where unknown).
    inputs : dict
        ``{noise input: PSD convention}``; ``intensity`` the Lyapunov intensities ``W``.
    """

    outputs: list
    matrix: np.ndarray
    rate: np.ndarray
    state: np.ndarray
    units: dict
    inputs: dict
    intensity: np.ndarray
    omitted: list = field(default_factory=list)


def covariance(sys, outputs=None, inputs=None, psd=None, speed=None, density=None, **params):
    """Stationary output covariance of a stable linear system driven by white noise.

    Parameters
    ----------
    sys : control.StateSpace or aerotrim.ase.ASEModel
        With named signals; an ASE model needs ``speed`` (m/s) and ``density`` (kg/m^3) (and takes
        its design parameters by name).
    outputs : list of str, comma-separated str, or None
        Default: every output without white-noise feedthrough.
    inputs : str, list of str, or None
        The white-noise inputs (independent). Default: those named in ``sys.noise_psd``, else
        ``gust_noise``.
    psd : str, (str, level), dict of those, or None
        PSD convention (and level, default 1) of the noise inputs; default ``sys.noise_psd``, and
        for ``gust_noise`` the gust filters' ``"one-sided per rad/s"`` (see the module docstring).

    Raises
    ------
    InputError
        Unstable system (no stationary response: above flutter or divergence), an unknown signal,
        no stated PSD convention, or a named output with white-noise feedthrough (infinite variance:
        e.g. an acceleration without a gust roll-off).
    """
    from scipy.linalg import solve_continuous_lyapunov
    A, B, C, D, ins, outs, declared, units = _as_statespace(sys, speed, density, params)
    idx, W, conv = _noise_inputs(ins, declared, inputs, psd)
    named = _select_outputs(outs, outputs)
    ev = np.linalg.eigvals(A) if A.size else np.zeros(0)
    if ev.size and ev.real.max() >= 0:
        worst = ev[np.argmax(ev.real)]
        raise InputError("system stability", f"eigenvalue {worst.real:.4g}{worst.imag:+.4g}j 1/s",
                         "a stable system (all Re < 0): a stationary random response exists only "
                         "below the flutter and divergence speeds")
    Bn = B[:, idx]
    Dn = D[:, idx]
    scale = np.abs(C).max(axis=1, initial=0.0) * max(np.abs(Bn).max(initial=0.0), 1e-300)
    feed = np.any(np.abs(Dn) > 1e-12 * np.maximum(scale, 1e-300)[:, None] + 1e-300, axis=1)
    if named is None:
        chosen = [o for i, o in enumerate(outs) if not feed[i]]
        omitted = [o for i, o in enumerate(outs) if feed[i]]
    else:
        bad = [o for o in named if feed[outs.index(o)]]
        if bad:
            raise InputError("output", bad[0], "an output without white-noise feedthrough (D = 0 for "
                                               "the noise inputs; its variance is infinite: give the "
                                               "gust filter a roll-off for accelerations)")
        chosen, omitted = named, []
    oi = [outs.index(o) for o in chosen]
    P = solve_continuous_lyapunov(A, -(Bn * W) @ Bn.T)
    P = 0.5 * (P + P.T)
    Cy = C[oi]
    Y = Cy @ P @ Cy.T
    CA, CB = Cy @ A, Cy @ Bn
    rate = CA @ P @ CA.T
    white = np.any(np.abs(CB) > 1e-12 * np.maximum(scale[oi], 1e-300)[:, None] + 1e-300, axis=1)
    rate[white, :] = np.inf
    rate[:, white] = np.inf
    return Covariance(chosen, 0.5 * (Y + Y.T), rate, P, {o: units.get(o, "") for o in chosen}, conv,
                      W, omitted)


@dataclass
class RMSResult:
    """RMS responses and Rice zero up-crossing rates per output.

    Attributes
    ----------
    outputs : list of str
    rms : array (n_y,)
        Standard deviations (the outputs' units, ``units``).
    rate_rms : array (n_y,)
        RMS of the output rates (unit/s; ``inf`` if the rate carries white noise).
    n0 : array (n_y,)
        Rice's zero up-crossing rate ``sigma_ydot / (2 pi sigma_y)`` (1/s).
    covariance : Covariance
    """

    outputs: list
    rms: np.ndarray
    rate_rms: np.ndarray
    n0: np.ndarray
    units: dict
    covariance: Covariance

    def __getitem__(self, name):
        """RMS of output ``name``."""
        if name not in self.outputs:
            raise InputError("output", name, f"one of {self.outputs}")
        return float(self.rms[self.outputs.index(name)])

    def exceedance_rate(self, name, level):
        """Rate (1/s) of up-crossings of ``level`` by output ``name``: ``N0 exp(-a^2 / 2 sigma^2)``."""
        self[name]                                           # checks the name
        i = self.outputs.index(name)
        return float(self.n0[i] * np.exp(-0.5 * (float(level) / self.rms[i]) ** 2))

    def to_dict(self):
        """``{"outputs": {name: {"rms", "unit", "rate_rms", "n0"}}, "inputs": {name: convention}}``."""
        return {"outputs": {o: {"rms": float(self.rms[i]), "unit": self.units.get(o, ""),
                                "rate_rms": float(self.rate_rms[i]), "n0": float(self.n0[i])}
                            for i, o in enumerate(self.outputs)},
                "inputs": dict(self.covariance.inputs)}

    def __str__(self):
        w = max([len(o) for o in self.outputs] + [6])
        lines = [f"{'output':<{w}s}  {'RMS':>12s}  {'unit':<8s}  {'N0 (1/s)':>10s}"]
        for i, o in enumerate(self.outputs):
            lines.append(f"{o:<{w}s}  {self.rms[i]:>12.5g}  {self.units.get(o, ''):<8s}  "
                         f"{self.n0[i]:>10.4g}")
        lines.append("noise: " + ", ".join(f"{k} ({v}, W = {w_:.4g})" for (k, v), w_ in
                                           zip(self.covariance.inputs.items(), self.covariance.intensity)))
        return "\n".join(lines)


def rms(sys, outputs=None, inputs=None, psd=None, speed=None, density=None, **params):
    """RMS response, rate RMS and Rice's ``N0`` per output (arguments as :func:`covariance`).

    >>> res = at.rms(ase_model, outputs=["tip", "root_bending"], speed=90.0, density=1.225)
    >>> res["tip"], res.n0, res.units
    """
    cov = covariance(sys, outputs, inputs, psd, speed, density, **params)
    s = np.sqrt(np.clip(np.diag(cov.matrix), 0.0, None))
    sd = np.sqrt(np.clip(np.diag(cov.rate), 0.0, None))
    with np.errstate(divide="ignore", invalid="ignore"):
        n0 = np.where(s > 0, sd / (2 * np.pi * s), np.nan)
    return RMSResult(cov.outputs, s, sd, n0, cov.units, cov)


@dataclass
class OutputPSD:
    """One-sided output PSDs per rad/s on a frequency grid.

    ``values[l, i]`` is ``Phi_y_i(omega_l)`` in (unit of output i)^2 per rad/s.
    """

    omega: np.ndarray
    values: np.ndarray
    outputs: list
    units: dict

    def __getitem__(self, name):
        return self.values[:, self.outputs.index(name)]


def output_psd(sys, omega, outputs=None, inputs=None, psd=None, speed=None, density=None, **params):
    """One-sided output PSDs ``Phi_y(omega) = sum_k |H_yk(i omega)|^2 W_k / pi`` (per rad/s).

    ``omega`` in rad/s; other arguments as :func:`covariance` (outputs with feedthrough are allowed
    here: their PSD is finite at every frequency). ``int_0^inf Phi_y d omega`` is the variance.
    """
    A, B, C, D, ins, outs, declared, units = _as_statespace(sys, speed, density, params)
    idx, W, _ = _noise_inputs(ins, declared, inputs, psd)
    named = _select_outputs(outs, outputs) or outs
    oi = [outs.index(o) for o in named]
    w = np.atleast_1d(np.asarray(omega, float))
    Bn, Cy, Dn = B[:, idx], C[oi], D[np.ix_(oi, idx)]
    n = A.shape[0]
    vals = np.empty((w.size, len(oi)))
    for l, wl in enumerate(w):
        H = Cy @ np.linalg.solve(1j * wl * np.eye(n) - A, Bn) + Dn
        vals[l] = (np.abs(H) ** 2 @ W) / np.pi
    return OutputPSD(w, vals, named, {o: units.get(o, "") for o in named})
