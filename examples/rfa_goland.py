"""Goland wing: minimum-state RFA, aeroservoelastic state space, flutter and gust response.

Pipeline (seed 004): strip-theory GAFs (structural, flap and gust columns) -> minimum-state fit with
physical weights, optimised lag roots and (the default when control or gust columns are fitted)
``Q~(0) = Q(0)`` on every column -> state-space flutter sweep vs p-k -> ASE model at 120 m/s with a
third-order flap actuator, a Dryden gust filter (with a 300 rad/s roll-off, so accelerations have a
finite variance), tip deflection and acceleration sensors and the root bending moment (mode
displacement) -> RMS and Rice's N0 from ``at.rms`` (Lyapunov), printed against the same responses
integrated over frequency on the strip GAFs themselves (no fit), also after static residualisation
of the two highest modes.

    python examples/rfa_goland.py --out OUTDIR
"""

import argparse
import json
from pathlib import Path

import numpy as np

import aerotrim as at
from aerotrim.aero.strip import gaf as strip_gaf
from aerotrim.aeroelastic.pk import pk_flutter
from aerotrim.ase.flutter import default_k, rfa_flutter


def tabulated_rms(wing, speed, rows, accel, gust, n=20001):
    """RMS of ``rows @ xi`` (times ``-omega^2`` where ``accel``) by direct integration over
    frequency on strip GAFs evaluated at every frequency, no fit: ``xi = C_s(i omega)^-1 q Q_hg
    H_g(i omega) / V`` with the filter's ``|H_g|^2`` the one-sided gust PSD per rad/s."""
    b, rho = wing.semichord, wing.density
    q = 0.5 * rho * speed ** 2
    M, B, K = wing.modal.mass, wing.modal.damping, wing.modal.stiffness
    w = np.concatenate([[0.0], np.geomspace(1e-4, 20 * wing.modal.frequencies.max(), n)])
    G = strip_gaf(wing, w * b / speed, gust=True)
    h, g = G.columns("structural"), G.columns("gust")[0]
    T = np.array([rows @ np.linalg.solve(-wl ** 2 * M + 1j * wl * B + K - q * Ql[:, h], q * Ql[:, g] / speed)
                  for wl, Ql in zip(w, G.Q)])
    T = np.where(np.asarray(accel)[None, :], -(w ** 2)[:, None] * T, T)
    f = np.abs(T) ** 2 * np.abs(gust.response(w, speed))[:, None] ** 2
    return np.sqrt(np.trapezoid(f, w, axis=0))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="aerotrim-out", help="output folder")
    out = Path(ap.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)

    wing = at.load("goland_wing", flap={"start": 4.0, "end": 6.0, "hinge": 0.75})
    speeds = (100.0, 200.0, 101)
    gaf = strip_gaf(wing, default_k(wing.modal, wing.semichord, speeds[0]), control=True, gust=True)
    pk = pk_flutter(wing.modal, gaf.select(("structural",)), wing.density, speeds)

    fit = at.rfa.minimum_state(gaf, lags=4, weighting="physical", structure=wing.modal,
                               speed=speeds[0], density=wing.density, optimise_roots=True)
    print(fit)
    fit.save(out / "goland_ms_fit.npz")
    fit.plot(term=(1, 1), path=out / "goland_fit_torsion.png")

    ss = rfa_flutter(wing, fit, speeds=speeds)
    print(f"p-k          V_F = {pk.flutter_speed:.2f} m/s, omega_F = {pk.flutter_frequency:.2f} rad/s")
    print(f"state space  V_F = {ss.flutter_speed:.2f} m/s, omega_F = {ss.flutter_frequency:.2f} rad/s "
          f"({fit.n_states} lag states)")
    ss.plot(out / "goland_vg.png")

    V = 120.0
    gust = at.ase.GustFilter("dryden", 762.0, 1.0, rolloff=300.0)
    tip = at.ase.Sensor.at("tip", wing, wing.semi_span)
    acc = at.ase.Sensor.at("tip_accel", wing, wing.semi_span, kind="acceleration")
    root = at.ase.SectionLoad.beam("root_bending", wing, 0.0, "bending")
    model = at.ase.ASEModel(wing, fit, actuators=[at.ase.Actuator.from_poles("flap", 100.0)],
                            gust=gust, sensors=[tip, acc], loads=[root])
    sys = model.statespace(V, wing.density)
    print(f"ASE model at {V:g} m/s: {sys.nstates} states, inputs {list(sys.input_labels)}, "
          f"outputs {list(sys.output_labels)}")
    names = ["tip", "tip_accel", "root_bending"]
    res = at.rms(sys, outputs=names)                 # gust_noise: one-sided unit PSD per rad/s
    red = at.ase.residualise(sys, wing.modal.mode_names[-2:], "static")
    res_red = at.rms(red, outputs=names)
    MK = np.linalg.solve(wing.modal.mass, wing.modal.stiffness)
    rows = np.vstack([tip.row, acc.row, np.array(root.mass_row) @ MK])
    ref = tabulated_rms(wing, V, rows, [False, True, False], gust)
    print(f"Dryden turbulence sigma {gust.sigma:g} m/s, L {gust.scale:g} m (RMS per m/s of gust RMS)")
    print(f"  {'output':<13s} {'unit':<6s} {'fit (Lyapunov)':>14s} {'no fit (freq.)':>14s} {'diff':>8s} "
          f"{'residualised':>12s} {'N0 1/s':>8s}")
    full, reduced, nofit = {}, {}, {}
    for i, name in enumerate(names):
        full[name], reduced[name], nofit[name] = res[name], res_red[name], float(ref[i])
        print(f"  {name:<13s} {res.units[name]:<6s} {res[name]:>14.5g} {ref[i]:>14.5g} "
              f"{100 * (res[name] / ref[i] - 1):>+7.2f}% {res_red[name]:>12.5g} {res.n0[i]:>8.3g}")
    # Karpel's Eq. 37 gust weights target accelerations (k^2 factor): a fit for the accelerometer
    acc_fit = at.rfa.minimum_state(gaf, lags=4, weighting="physical", structure=wing.modal,
                                   speed=speeds[0], density=wing.density, gust_sensor=acc.row)
    acc_model = at.ase.ASEModel(wing, acc_fit, actuators=[at.ase.Actuator.from_poles("flap", 100.0)],
                                gust=gust, sensors=[acc])
    acc_rms = at.rms(acc_model, outputs="tip_accel", speed=V, density=wing.density)["tip_accel"]
    print(f"  tip_accel with Eq. 37 acceleration gust weights: {acc_rms:.5g} m/s^2 "
          f"({100 * (acc_rms / nofit['tip_accel'] - 1):+.2f}% against no fit)")
    summary = {"pk_flutter_speed": pk.flutter_speed, "pk_flutter_frequency": pk.flutter_frequency,
               "ss_flutter_speed": ss.flutter_speed, "ss_flutter_frequency": ss.flutter_frequency,
               "fit": fit.to_dict(), "rms_full": full, "rms_residualised": reduced,
               "rms_no_fit": nofit, "n0": {k: (v if np.isfinite(v) else None) for k, v in zip(names, res.n0.tolist())},
               "rms_tip_accel_eq37": acc_rms,
               "n_states": sys.nstates, "n_states_residualised": red.nstates}
    (out / "goland_rfa.json").write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
