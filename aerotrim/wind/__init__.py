"""Wind and gust fields ``w(t, position)`` that drive a model's wind disturbances in simulation.

A field gives the wind velocity (m/s, Earth axes north-east-down) at time t (s) and an Earth
position (m), as CasADi expressions, so a simulation integrates it exactly. Fields add with ``+``.
Models declare where they sample the wind (:attr:`aerotrim.Model.wind_points`): a rigid aircraft at
its reference point, a model with strips at each strip.

Vertical gusts are given positive UP (the usual gust-response sign: an up-gust raises the angle of
attack), i.e. ``wind_down = -amplitude``.
"""

from .fields import GustField, NonUniformGust, OneMinusCosine, Turbulence, WindPoint

__all__ = ["GustField", "OneMinusCosine", "NonUniformGust", "Turbulence", "WindPoint"]
