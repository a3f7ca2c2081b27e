"""Aeroservoelastic state-space models (seed 004, Karpel, Eqs. 20-26 and 38-40).

>>> import aerotrim as at
>>> model = at.ase.ASEModel(wing, fit, actuators=[at.ase.Actuator.from_poles("flap", 60.0)],
...                         gust=at.ase.dryden(762.0), sensors=[at.ase.Sensor.at("tip", wing, 6.0)])
>>> sys = model.statespace(150.0, 1.225)        # python-control StateSpace, named signals
>>> dA, dB, dC, dD = model.sensitivity(150.0, 1.225, wrt="speed")
>>> red = at.ase.residualise(sys, ["bending3"], method="static")

``aerotrim.ase.flutter.rfa_flutter`` sweeps the state-space eigenvalues over speed;
``aerotrim.rms(model, speed=..., density=...)`` gives the RMS gust response and Rice's N0 per
output (the gust filters' unit noise has a one-sided PSD per rad/s, stated in ``sys.noise_psd``).
"""

from .actuators import Actuator
from .gust import GustFilter, dryden, von_karman
from .model import ASEModel, statespace
from .residualise import residualise
from .sensors import SectionLoad, Sensor, beam_load_mass, load_mass

__all__ = ["ASEModel", "statespace", "Actuator", "GustFilter", "dryden", "von_karman",
           "Sensor", "SectionLoad", "load_mass", "beam_load_mass", "residualise"]
