"""Goland wing flutter suppression: balanced truncation and an H-infinity controller (seed 000).

Pipeline (seed 000, Hesse & Palacios; ASE model of seed 004, Karpel):

1. Goland wing with a trailing-edge flap (span 4-6 m, hinge at 75 % chord), strip-theory GAFs,
   minimum-state fit (4 lags, physical weights at 100 m/s, optimised roots), ASE state space with a
   third-order flap actuator (100 rad/s, zeta 0.7, real pole 200 rad/s) and the tip deflection
   (elastic axis, m, positive down) as the measurement. aerotrim's Goland wing flutters at
   137 m/s (Goland 1945: 137.2 m/s); at V = 180 m/s the model has one unstable pair.
2. Balanced truncation at 180 m/s to 10 states (the unstable pair kept exactly), H-infinity error
   of the stable part below 1 %.
3. H-infinity mixed-sensitivity design on the reduced model: ``W1`` (on S) a peak of 0.25 at the
   flutter frequency (65 rad/s) over a floor of 0.05, ``W2`` (on K S) 0.05 (s + 80)/(s + 0.08)
   (large at low frequency: no steady flap for a steady deflection, which would otherwise
   destabilise the wing quasi-statically at the lower speeds).
4. The controller closed around the FULL model by signal name (``tip`` -> ``flap_cmd``) at every
   speed from 100 to 190 m/s (V-g plot, open and closed loop) and a time simulation at 180 m/s from
   a 1 cm tip deflection in the first bending shape: the flap deflection and rate stay within
   5 deg and 100 deg/s and the motion decays.

    python examples/goland_flutter_suppression.py --out OUTDIR
"""

import argparse
import json
from pathlib import Path

import numpy as np

import aerotrim as at
from aerotrim.lti import balanced_truncation, save_statespace
from aerotrim.lti.synthesis import close_loop, mixed_sensitivity

FLAP = {"start": 4.0, "end": 6.0, "hinge": 0.75}
DESIGN_SPEED = 180.0                       # m/s
SPEEDS = np.arange(100.0, 190.0 + 1e-9, 5.0)
LIMITS = {"flap_delta": np.deg2rad(5.0), "flap_rate": np.deg2rad(100.0)}   # rad, rad/s
INITIAL_TIP = 0.01                         # m, first bending shape


def build():
    """``(wing, ase_model)``: the Goland wing with the flap and its ASE model (tip sensor)."""
    from aerotrim.aero.strip import gaf as strip_gaf
    from aerotrim.ase.flutter import default_k
    wing = at.load("goland_wing", flap=FLAP)
    gaf = strip_gaf(wing, default_k(wing.modal, wing.semichord, 100.0), control=True)
    fit = at.rfa.minimum_state(gaf, lags=4, weighting="physical", structure=wing.modal,
                               speed=100.0, density=wing.density, optimise_roots=True)
    tip = at.ase.Sensor.at("tip", wing, wing.semi_span)
    model = at.ase.ASEModel(wing, fit, actuators=[at.ase.Actuator.from_poles("flap", 100.0)],
                            sensors=[tip])
    return wing, model


def plant(wing, model, speed):
    """Flap command (rad) -> tip deflection (m) of the full ASE model at ``speed`` (m/s)."""
    return model.statespace(speed, wing.density)[["tip"], ["flap_cmd"]]


def design(rom):
    """H-infinity mixed-sensitivity controller ``flap_cmd = K tip`` on the reduced model."""
    import control
    s = control.tf("s")
    w, z_num, z_den = 65.0, 0.5, 0.1
    W1 = 0.05 * (s ** 2 + 2 * z_num * w * s + w ** 2) / (s ** 2 + 2 * z_den * w * s + w ** 2)
    W2 = 0.05 * (s + 80.0) / (s + 0.08)
    return mixed_sensitivity(rom.sys, W1, W2, measurement="tip", control_input="flap_cmd")


def sweep(wing, model, K, speeds=SPEEDS):
    """Open- and closed-loop eigenvalues (1/s) of the FULL model at each speed (m/s)."""
    out = []
    for V in speeds:
        P = plant(wing, model, V)
        cl = close_loop(P, K)
        out.append((float(V), np.linalg.eigvals(np.asarray(P.A)), np.linalg.eigvals(np.asarray(cl.A))))
    return out


def initial_response(wing, model, K, speed=DESIGN_SPEED, tip0=INITIAL_TIP, t_final=3.0):
    """Closed-loop response of the FULL model from a tip deflection ``tip0`` (m) in bending 1.

    Returns ``(t, tip, flap_delta, flap_rate)`` (s, m, rad, rad/s).
    """
    import control
    P = model.statespace(speed, wing.density)
    cl = close_loop(P, K, outputs=["tip", "flap_delta", "flap_rate"])
    names = list(cl.state_labels)
    x0 = np.zeros(cl.nstates)
    row = dict(zip(model.state_names, range(model.n_states)))
    phi = np.asarray(model.sensors[0].row)
    x0[names.index("plant_xi_bending1") if "plant_xi_bending1" in names
       else row["xi_bending1"]] = tip0 / phi[0]
    t = np.linspace(0.0, t_final, 3001)
    r = control.initial_response(cl, T=t, X0=x0)
    outs = list(cl.output_labels)
    y = np.atleast_2d(r.outputs)
    return t, y[outs.index("tip")], y[outs.index("flap_delta")], y[outs.index("flap_rate")]


def plot_vg(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for V, ev_open, ev_cl in results:
        for ev, style in ((ev_open, dict(c="0.6", marker="o", s=10)), (ev_cl, dict(c="C0", marker="x", s=14))):
            e = ev[(ev.imag > 1.0) & (ev.imag < 700.0)]
            ax1.scatter(np.full(e.size, V), -e.real / np.abs(e), **style)
            ax2.scatter(np.full(e.size, V), e.imag, **style)
    ax1.axhline(0.0, c="k", lw=0.8)
    ax1.set_ylabel("damping ratio zeta [-] (positive stable)")
    ax1.set_ylim(-0.25, 0.4)
    ax2.set_ylabel("frequency [rad/s]")
    ax2.set_xlabel("airspeed V [m/s]")
    ax1.scatter([], [], c="0.6", marker="o", label="open loop")
    ax1.scatter([], [], c="C0", marker="x", label="closed loop (H-inf on 10-state ROM)")
    ax1.legend(loc="upper left", fontsize=8)
    ax1.set_title("Goland wing with flap: V-g, open and closed loop (full ASE model)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(out, built=None):
    """The whole pipeline; ``built`` = ``(wing, model)`` from :func:`build` to skip the fit."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    wing, model = build() if built is None else built
    full = plant(wing, model, DESIGN_SPEED)
    rom = balanced_truncation(full, 10, reference={"speed": DESIGN_SPEED, "density": wing.density})
    print(rom)
    K = design(rom)
    print(f"H-infinity controller: {K.nstates} states, gamma = {K.gamma:.3f}")
    res = sweep(wing, model, K)
    worst_open = {V: float(np.max(eo.real)) for V, eo, _ in res}
    worst_cl = {V: float(np.max(ec.real)) for V, _, ec in res}
    t, tip, delta, rate = initial_response(wing, model, K)
    plot_vg(res, out / "goland_vg_closed_loop.png")
    rom.save(out / "goland_rom.npz")
    save_statespace(K, out / "goland_hinf.mat", reference={"speed": DESIGN_SPEED, "density": wing.density},
                    extra={"gamma": K.gamma})
    summary = {"n_states_full": full.nstates, "rom": rom.to_dict(), "gamma": K.gamma,
               "controller_states": K.nstates,
               "max_real_open": worst_open, "max_real_closed": worst_cl,
               "initial_tip": INITIAL_TIP, "max_flap_deg": float(np.rad2deg(np.max(np.abs(delta)))),
               "max_flap_rate_deg_s": float(np.rad2deg(np.max(np.abs(rate)))),
               "tip_last_half_second": float(np.max(np.abs(tip[t > t[-1] - 0.5])))}
    print(f"closed loop stable at every speed 100-190 m/s: {max(worst_cl.values()) < 0} "
          f"(largest real part {max(worst_cl.values()):.3f} 1/s; open loop up to "
          f"{max(worst_open.values()):.2f} 1/s)")
    print(f"from {100 * INITIAL_TIP:.0f} cm tip deflection at {DESIGN_SPEED:.0f} m/s: flap "
          f"{summary['max_flap_deg']:.2f} deg, rate {summary['max_flap_rate_deg_s']:.1f} deg/s, "
          f"tip after 2.5 s {summary['tip_last_half_second']:.2e} m")
    (out / "goland_flutter_suppression.json").write_text(json.dumps(summary, indent=1, default=float))
    return summary


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="aerotrim-out", help="output folder")
    run(ap.parse_args().out)


if __name__ == "__main__":
    main()
