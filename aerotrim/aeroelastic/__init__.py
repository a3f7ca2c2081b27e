"""Flutter and divergence of sections and wings: p-k, k and state-space eigenvalue methods.

    import aerotrim as at
    wing = at.load("goland_wing")
    res = at.flutter(wing, method="pk", aero="theodorsen", speeds=(50, 250, 201))
    print(res)                     # flutter speed (m/s), frequency (rad/s), mode, divergence
    res.plot("vg.png")

``method``: ``"pk"`` (any ``aero`` of :data:`aerotrim.aero.strip.AERO_KINDS`), ``"k"`` (V-g
method) or ``"state-space"`` (eigenvalues of the time-domain model with ``aero`` = ``"peters"``,
``"jones"``, ``"quasi-steady"`` or ``"steady"``). The divergence speed comes from the
zero-frequency problem and is the same for every method.
"""

from __future__ import annotations

import sys

import numpy as np

from ..errors import InputError
from .divergence import divergence_speed as _divergence_speed
from .pk import pk_flutter
from .result import FlutterResult

__all__ = ["flutter", "divergence", "pk_flutter", "aeroelastic_model", "FlutterResult", "METHODS"]

METHODS = ("pk", "k", "state-space")


def __getattr__(name):
    # the time-domain model builder (CasADi, Peters, Jones) loads on first use: p-k needs none of it
    if name == "aeroelastic_model":
        from .statespace import aeroelastic_model
        return aeroelastic_model
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _speeds(system, speeds):
    if speeds is None:
        speeds = getattr(system, "speeds", None)
    if speeds is None:
        raise InputError("speeds", None, "(start, stop, count) airspeeds in m/s")
    if isinstance(speeds, list) and len(speeds) == 3:
        speeds = tuple(speeds)
    return speeds


def divergence(system, density=None, max_speed=None):
    """Static divergence speed (m/s) of a section or clamped wing, None if none (below ``max_speed``).

    Parameters
    ----------
    system : TypicalSection or ClampedWing
    density : float, optional
        Air density (kg/m^3); default the system's.
    max_speed : float, optional
        Upper end of the speed range of interest (m/s).
    """
    rho = system.density if density is None else density
    sa = system.aero_matrices
    _, _, Ka, E0, _ = sa.structural()
    return _divergence_speed(system.modal.stiffness, -Ka + E0, rho, max_speed)


def flutter(system, method=None, aero=None, speeds=None, density=None, n_inflow=None,
            **kw) -> FlutterResult:
    """Flutter (and divergence) analysis of a typical section, a clamped wing or a free-flying
    flexible aircraft.

    Parameters
    ----------
    system : TypicalSection, ClampedWing or FlexibleAircraft
        From :func:`aerotrim.load` (``kind = "typical_section"`` / ``"clamped_wing"`` /
        ``"flexible_aircraft"``). A flexible aircraft is trimmed in level flight at every speed
        and its exact linearisation analysed with the rigid-body degrees of freedom
        ``constrain`` held (:func:`aerotrim.aircraft.flexible_flutter.flexible_flutter`: keywords
        ``constrain``, ``altitude``, ``parameters``, ...; its aerodynamics are the model's own, so
        ``method`` may only be ``"state-space"`` and ``aero``, ``density``, ``n_inflow`` are not
        taken).
    method : {"pk", "k", "state-space"}
        Default ``"pk"``.
    aero : str
        ``"theodorsen"`` (default), ``"peters"``, ``"jones"``, ``"quasi-steady"`` or ``"steady"``.
    speeds : (start, stop, count) or array
        Airspeeds (m/s).
    density : float, optional
        Air density (kg/m^3), default the system's.
    n_inflow : int
        Peters inflow states (default 6).
    **kw
        Passed to the method's sweep (``tol``, ``maxiter``, ``refine``; ``n_k`` for the k method).

    Returns
    -------
    FlutterResult
        ``damping`` is ``g`` (negative stable) for every method; ``flutter_speed`` None when
        no flutter occurs in the range (a result, not an error).
    """
    # a FlexibleAircraft exists only once its module is loaded: no import for the other systems
    flexible = sys.modules.get("aerotrim.aircraft.flexible")
    if flexible is not None and isinstance(system, flexible.FlexibleAircraft):
        from ..aircraft.flexible_flutter import flexible_flutter
        if method not in (None, "state-space"):
            raise InputError("method", method, "'state-space' (or none) for a flexible aircraft")
        for name, value in (("aero", aero), ("density", density), ("n_inflow", n_inflow)):
            if value is not None:
                raise InputError(name, value, "none for a flexible aircraft (its aerodynamics and "
                                 "the ISA density of the trim altitude are the model's own)")
        return flexible_flutter(system, speeds=speeds, **kw)
    method = "pk" if method is None else method
    aero = "theodorsen" if aero is None else aero
    n_inflow = 6 if n_inflow is None else n_inflow
    from ..aero.strip import AERO_KINDS
    if method not in METHODS:
        raise InputError("method", method, f"one of {METHODS}")
    if aero not in AERO_KINDS:
        raise InputError("aero", aero, f"one of {AERO_KINDS}")
    speeds = _speeds(system, speeds)
    rho = system.density if density is None else density
    modal, sa = system.modal, system.aero_matrices
    n = modal.n_modes
    cols = list(range(n))
    qfun = lambda k: sa.Q(k, aero, n_inflow, columns=cols)[0]
    if method == "pk":
        from .pk import pk_sweep
        out = pk_sweep(modal.mass, modal.damping, modal.stiffness, qfun, sa.semichord, rho, speeds,
                       modal.mode_names, **kw)
    elif method == "k":
        from .kmethod import k_sweep
        out = k_sweep(modal.mass, modal.stiffness, qfun, sa.semichord, rho, speeds,
                      modal.mode_names, **kw)
    else:
        from .statespace import statespace_sweep
        out = statespace_sweep(system, aero, speeds, rho, n_inflow, **kw)
    V = out["speeds"]
    vf = out["flutter_speed"]
    if vf is not None and not V[0] <= vf <= V[-1]:
        out.update(flutter_speed=None, flutter_frequency=None, flutter_mode=None)
    vd = divergence(system, rho, max_speed=V[-1])
    label = f"peters-{n_inflow}" if aero == "peters" else aero
    return FlutterResult(V, out["damping"], out["frequency"], out["mode_names"],
                         out["flutter_speed"], out["flutter_frequency"], out["flutter_mode"], vd,
                         method, label, "g", dict(system.reference))
