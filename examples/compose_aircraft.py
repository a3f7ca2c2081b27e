"""Build an aircraft from parts, trim it, fly it through a gust.

The stability-derivative Navion assembled by hand from the three parts that ``at.load("navion")``
uses: a rigid body (6-DoF equations, flight outputs), linear aerodynamics and an engine, joined by
signal name. The part inputs ``airspeed, alpha, ..., p, q, r`` connect to the body's signals of the
same name automatically; the body's force and moment inputs are the sums given below. Then: trim,
linearise (with the wind-disturbance matrix), and a nonlinear simulation through a 1-cos up-gust.

Run:  python examples/compose_aircraft.py [--out DIR]
"""

import argparse
from pathlib import Path

import aerotrim as at
from aerotrim.aircraft.propulsion import engine
from aerotrim.aircraft.stability_derivatives import stability_derivative_aero

NAVION = dict(CL0=0.41, CL_alpha=4.44, CL_q=3.8, CL_de=0.355, CD0=0.034764, CD_k=0.090638,
              CY_beta=-0.564, CY_dr=0.157, Cl_beta=-0.074, Cl_p=-0.41, Cl_r=0.107, Cl_da=-0.134,
              Cl_dr=0.107, Cm_alpha=-0.683, Cm_q=-9.96, Cm_alphadot=-4.36, Cm_de=-0.923,
              Cn_beta=0.071, Cn_p=-0.0575, Cn_r=-0.125, Cn_da=-0.0035, Cn_dr=-0.072)


def build():
    body = at.rigid_body("body", mass=1246.5, Ixx=1420.9, Iyy=4067.5, Izz=4786.0)
    aero = stability_derivative_aero("aero", S=17.1, cbar=1.74, b=10.18, coefficients=NAVION)
    prop = engine("engine", thrust_max=4000.0)
    sums = {f"{kind}_{ax}": [f"aero_{kind}_{ax}", f"engine_{kind}_{ax}"]
            for kind in ("force", "moment") for ax in "xyz"}
    return at.connect([body, aero, prop], connections=sums, name="navion_from_parts")


def main(out):
    ac = build()
    print(ac)
    print("controls left open by the composition:", ac.unconnected)
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=1000.0))
    print(op)
    lin = at.linearize(ac, op)
    print(lin.modes)
    gust = at.wind.OneMinusCosine(amplitude=3.0, duration=1.0, start=1.0)
    sim = at.simulate(ac, op, 20.0, disturbances=gust, points=401)
    print(f"peak load factor in the gust: {sim['load_factor'].max():.3f} "
          f"(trim {op.outputs['load_factor']:.3f})")
    out.mkdir(parents=True, exist_ok=True)
    sim.plot(["wind_down", "alpha", "q", "load_factor"], out / "navion_gust.png")
    print(f"wrote {out / 'navion_gust.png'}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("aerotrim-out"))
    main(ap.parse_args().out)
