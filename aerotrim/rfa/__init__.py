"""Rational function approximation of tabulated generalised aerodynamic forces (seed 004).

``Q~(p) = A0 + A1 p + A2 p^2 + D (pI - R)^-1 E p``, ``p = s b / V`` (``p = ik`` on the imaginary axis).

>>> import aerotrim as at
>>> fit = at.rfa.minimum_state(gaf, lags=4, weighting="physical", structure=wing.modal,
...                            speed=120.0, density=1.225, optimise_roots=True)
>>> fit.relative_error, fit.max_term_error, fit.n_states
>>> fit.save("fit.npz")          # arrays A0, A1, A2, D, E, R

* :func:`roger` - Roger's per-term least squares, ``n_lags x n_cols`` states.
* :func:`minimum_state` - Karpel's minimum-state fit, ``n_lags`` states, 0-3 constraints per column
  (default: ``Q~(0) = Q(0)`` on every column when control or gust columns are fitted), weights,
  lag-root optimisation by variable projection (:mod:`aerotrim.rfa.varpro`).
* :func:`weights` - none / normalised / physical weights (Eqs. 33, 35, 37).
"""

from .fit import RationalFit, lag_basis
from .minimum_state import default_roots, minimum_state
from .roger import roger
from .weighting import weights

__all__ = ["RationalFit", "roger", "minimum_state", "weights", "default_roots", "lag_basis"]
