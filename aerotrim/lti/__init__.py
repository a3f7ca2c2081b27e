"""Linear time-invariant systems: stationary random response (covariance, RMS, PSD, Rice's N0).

>>> import aerotrim as at
>>> res = at.rms(sys, outputs=["tip", "root_bending"])     # sys: StateSpace with a gust_noise input
>>> res["tip"], res.n0
"""

from .random import (NOISE_CONVENTIONS, Covariance, OutputPSD, RMSResult, covariance,
                     noise_intensity, output_psd, rms)

__all__ = ["rms", "covariance", "output_psd", "noise_intensity", "NOISE_CONVENTIONS", "RMSResult",
           "Covariance", "OutputPSD"]
from .reduce import (BalancedTruncation, ReducedModel, balanced_truncation, hinf_error, hinf_norm, krylov,  # issue 12
                     modal_truncation, stable_unstable_split)
from .export import load_statespace, save_statespace  # issue 12
