"""Unsteady aerodynamics: thin-aerofoil theory, finite-state inflow, strip theory and GAFs.

Modules (import what you need; nothing heavy loads with the package):

* :mod:`~aerotrim.aero.theodorsen`: C(k) from Hankel functions, R.T. Jones' approximation;
* :mod:`~aerotrim.aero.indicial`: Wagner, Kussner, Sears; Jones / Kussner lag states (CasADi);
* :mod:`~aerotrim.aero.peters`: Peters' N-state inflow matrices and Model helpers;
* :mod:`~aerotrim.aero.section`: Theodorsen section forces with plunge, pitch and flap;
* :mod:`~aerotrim.aero.sections`: strip section data (:class:`~aerotrim.aero.sections.Aerofoil`) and
  the corrections every strip model shares (Prandtl-Glauert, tip loss, force direction);
* :mod:`~aerotrim.aero.strip`: strip theory on beam modes, ``strip.gaf(wing, k, control, gust)``;
* :mod:`~aerotrim.aero.strip_nonlinear`: nonlinear time-domain strips in the local air velocity
  (coupled to strain-based beams by :mod:`aerotrim.aeroelastic.strips`);
* :mod:`~aerotrim.aero.gaf`: the tabulated ``GAF`` container.

Conventions: k = omega b / V with b the semichord; plunge positive down, pitch nose up.
"""
