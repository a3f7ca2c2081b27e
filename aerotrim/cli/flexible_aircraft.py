"""The command line of free-flying flexible aircraft (``kind = "flexible_aircraft"``, e.g. helios):
the trim table and JSON record used by ``aerotrim trim``/``linearize``, the named mode table, and
``aerotrim analyse`` (trim, modes, deformed shape, phugoid root locus against payload)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from .common import atomic_path, check_directory, clean_noise

__all__ = ["flexible_record", "trim_table", "mode_table", "plot_deformed", "analyse",
           "DEFAULT_PAYLOADS", "DEFAULT_MAX_FREQUENCY", "payload_list"]

#: payloads (kg) of the phugoid root locus of ``aerotrim analyse`` (Helios: empty to 227 kg)
DEFAULT_PAYLOADS = (0.0, 50.0, 100.0, 150.0, 200.0, 227.0)
#: modes faster than this (rad/s) are counted, not listed, by ``aerotrim analyse``
DEFAULT_MAX_FREQUENCY = 100.0

#: the outputs of the flexible trim table (when the model has them), in this order
_OUTPUTS = ("airspeed", "alpha", "beta", "gamma", "load_factor", "tip_deflection", "tip_x", "tip_y",
            "tip_z", "root_bending", "thrust", "total_mass")


def _elastic_prefixes():
    from ..aircraft.flexible import _ELASTIC_NAMES
    return tuple(_ELASTIC_NAMES.values())


def flexible_record(model, op):
    """The keys ``aerotrim trim --json`` adds for a flexible aircraft (SI units, radians).

    ``tip_displacement`` is the model output ``tip_deflection``: the upward displacement (m) of the
    tip node of ``tip_member`` from the undeformed shape, in body axes; ``tip_position`` the tip
    node ``[x, y, z]`` (m, body axes: x forward, y right, z down).
    """
    y = op.outputs
    d = {"tip_displacement": y["tip_deflection"],
         "tip_position": [y["tip_x"], y["tip_y"], y["tip_z"]],
         "root_bending": y.get("root_bending"), "total_mass": y.get("total_mass"),
         "thrust": y.get("thrust"), "model_parameters": dict(op.parameters)}
    for c in ("flap", "throttle"):
        if c in op.controls:
            d[c] = op.controls[c]
    return d


def _row(kind, sig, value):
    extra = f"  ({math.degrees(value):.3f} deg)" if sig.unit == "rad" else ""
    return f"  {kind:<9s} {sig.name:<16s} {value:13.6g} {sig.unit:<6s}{extra}"


def trim_table(model, op, overrides=None):
    """A readable trim of a flexible aircraft: rigid-body states, controls, the main outputs, the
    model parameters and one line summarising the (steady) elastic states."""
    elastic = set(model.elastic_states)
    lines = [f"Trim of '{model.name}' ({type(op.condition).__name__}): {op.status}, "
             f"{op.iterations} iterations, max residual {op.max_residual:.2e}"]
    if overrides is not None and overrides.applied:
        lines.append("  --set " + ", ".join(f"{k}={v}" for k, v in overrides.applied.items()))
    for i, s in enumerate(model.states):
        if s.name not in elastic:
            lines.append(_row("state", s, op.x[i]))
    for i, s in enumerate(model.controls):
        lines.append(_row("control", s, op.u[i]))
    for name in _OUTPUTS:
        if name in op.outputs:
            lines.append(_row("output", model.signal(name), op.outputs[name]))
    for name in ("payload", "stiffness_scale"):
        if name in model.parameter_names:
            lines.append(_row("parameter", model.signal(name), op.parameters[name]))
    strains = list(model.strain_names)
    if strains:
        vals = np.array([op.states[s] for s in strains])
        k = int(np.argmax(np.abs(vals)))
        lines.append(f"  ({len(elastic)} elastic states held steady: {len(strains)} strains, their "
                     f"rates and inflow; largest |strain| {abs(vals[k]):.4g} "
                     f"{model.signal(strains[k]).unit} at {strains[k]}; --json lists them all)")
    lines.append("  tip_deflection: upward tip displacement from the undeformed shape (body axes)")
    return clean_noise("\n".join(lines))


def mode_table(modes, max_frequency=None):
    """The named modes as a table: rigid-body modes by flight-mode name, elastic modes by their
    dominant strain; natural frequency (rad/s and Hz), damping ratio, period. Modes faster than
    ``max_frequency`` (rad/s) are counted in a last line."""
    elastic = _elastic_prefixes()
    shown = [m for m in modes if max_frequency is None or m.natural_frequency <= max_frequency]
    w = max([len(m.name) for m in shown] + [4])
    head = (f"{'mode':<{w}s}  {'kind':<7s} {'eigenvalue 1/s':>24s} {'omega_n rad/s':>13s} "
            f"{'f_n Hz':>9s} {'zeta':>8s} {'period s':>9s}")
    lines = [head, "-" * len(head)]
    for m in shown:
        lam = complex(m.eigenvalue)
        kind = "elastic" if m.name.startswith(elastic) else "rigid"
        if m.neutral:
            lines.append(f"{m.name:<{w}s}  {kind:<7s} {'0 (neutral)':>24s} {0.0:13.4f} {0.0:9.4f} "
                         f"{'-':>8s} {'-':>9s}")
            continue
        per = f"{m.period:.3f}" if math.isfinite(m.period) else "-"
        lines.append(f"{m.name:<{w}s}  {kind:<7s} {lam.real:11.5f} {lam.imag:+11.5f}i "
                     f"{m.natural_frequency:13.4f} {m.natural_frequency / (2 * math.pi):9.4f} "
                     f"{m.damping_ratio:8.4f} {per:>9s}")
    hidden = len(modes) - len(shown)
    if hidden:
        lines.append(f"({hidden} faster elastic modes above {max_frequency:g} rad/s not listed; "
                     "--max-frequency changes the limit)")
    lines.append("(rigid: flight-mode names; elastic: named by the strain holding most of the "
                 "mode's strain energy, numbered by frequency)")
    return "\n".join(lines)


def _undeformed_state(model, x):
    x0 = np.array(x, float)
    eps0 = np.asarray(model.structure.initial_strain, float).ravel()
    for i, s in enumerate(model.strain_names):
        x0[model.state_index(s)] = eps0[i] if eps0.size == len(model.strain_names) else 0.0
    return x0


def plot_deformed(model, op, path, title=""):
    """Front and top views (body axes, m) of the trimmed deformed aircraft, the undeformed shape
    dashed, the rigid parts (pods) drawn from their nodes along their undeformed span direction;
    saved to ``path``."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    deformed = model.deformed_shape(op.x)
    undeformed = model.deformed_shape(_undeformed_state(model, op.x))
    fig, (front, top) = plt.subplots(2, 1, figsize=(10, 6.5))
    for k, m in enumerate(model.structure.members):
        d, u = deformed[m.name], undeformed[m.name]
        for ax, (i, j, s) in ((front, (1, 2, -1.0)), (top, (1, 0, 1.0))):
            ax.plot(u[:, i], s * u[:, j], "--", color="0.6", lw=1,
                    label="undeformed" if k == 0 else None)
            ax.plot(d[:, i], s * d[:, j], "o-", color="C0", ms=2.5, lw=1.6,
                    label="trimmed (deformed)" if k == 0 else None)
    for n, part in enumerate(getattr(model, "rigid_parts", [])):
        a = deformed[part.member][part.node]
        b = a + float(part.length) * np.asarray(part.span_direction, float)  # undeformed direction
        front.plot([a[1], b[1]], [-a[2], -b[2]], "-", color="C3", lw=2.5,
                   label="rigid parts (pods)" if n == 0 else None)
        top.plot(a[1], a[0], "s", color="C3", ms=5)
    front.set_ylabel("height -z (m)")
    front.set_title(title or f"{model.name}: trimmed shape (front view, body axes)")
    top.set_xlabel("y, right (m)")
    top.set_ylabel("x, forward (m)")
    top.set_title("top view")
    for ax in (front, top):
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    front.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def payload_list(text, field="--payloads"):
    """``"0,50,100"`` -> ``[0.0, 50.0, 100.0]`` (kg): 2 to 50 finite, non-negative, increasing."""
    try:
        vals = [float(s) for s in str(text).split(",") if s.strip()]
    except ValueError:
        raise InputError(field, text, "comma-separated payloads in kg, e.g. 0,50,100,150,200,227") from None
    if not 2 <= len(vals) <= 50 or not all(math.isfinite(v) and v >= 0 for v in vals) \
            or any(b <= a for a, b in zip(vals, vals[1:])):
        raise InputError(field, text, "2 to 50 increasing, non-negative payloads in kg")
    return vals


def analyse(args):
    """``aerotrim analyse FLEXIBLE_AIRCRAFT``: trim at the problem's [trim] condition (with the
    ``--set`` overrides), the named mode table, the deformed aircraft and the phugoid root locus
    against payload (flexible and effectively rigid, ``stiffness_scale = 1e4``)."""
    import aerotrim as at
    from ..aircraft import flexible_studies as fs
    from ..aircraft.flexible import aircraft_modes
    from .flight import _default_speed, aircraft_setup
    from .overrides import Overrides
    name = Overrides([], args.problem).data["name"]
    payloads = payload_list(args.payloads) if args.payloads is not None else list(DEFAULT_PAYLOADS)
    files = (f"{name}_deformed.png", f"{name}_phugoid_locus.png", f"{name}_linear.npz")
    out = check_directory(args.out or "aerotrim-out", "--out", files, getattr(args, "force", False))
    model, ov, params = aircraft_setup(args, command="analyse")
    tr = ov.data.get("trim", {}) if isinstance(ov.data.get("trim"), dict) else {}
    speed = float(tr.get("speed", 0.0)) or _default_speed(ov.data)
    cond = at.LevelFlight(speed=speed, altitude=float(tr.get("altitude", 0.0)))
    op = at.trim(model, cond, parameters=params)
    lin = at.linearize(model, op)
    modes = aircraft_modes(model, lin)
    print(trim_table(model, op, ov))
    print()
    limit = DEFAULT_MAX_FREQUENCY if args.max_frequency is None else args.max_frequency
    print(mode_table(modes, limit))
    shape = out / files[0]
    pl = op.parameters.get("payload", 0.0)
    with atomic_path(shape) as tmp:
        plot_deformed(model, op, tmp, f"{model.name} trimmed at {speed:g} m/s, payload {pl:g} kg: "
                                      f"tip displacement {op.outputs['tip_deflection']:.3g} m "
                                      "(front view, body axes)")
    with atomic_path(out / files[2]) as tmp:
        lin.save(tmp)
    base = {k: v for k, v in params.items() if k != "payload"}
    flex = fs.phugoid_locus(model, cond, payloads, parameters=base)
    rigid = fs.phugoid_locus(model, cond, payloads, rigid=True, parameters=base)
    print(f"\nphugoid against payload at {speed:g} m/s (rigid: stiffness_scale = 1e4)")
    print(f"  {'payload kg':>10s} {'flexible 1/s':>24s} {'rigid 1/s':>24s}")
    for m, a, b in zip(payloads, flex.eigenvalues, rigid.eigenvalues):
        print(f"  {m:10.1f} {a.real:11.5f} {a.imag:+11.5f}i {b.real:11.5f} {b.imag:+11.5f}i")
    for label, loc in (("flexible", flex), ("rigid", rigid)):
        iv = loc.onset_interval()
        print(f"  {label}: " + (f"phugoid unstable between {iv[0]:g} and {iv[1]:g} kg" if iv else
                                "no change of phugoid stability over these payloads"))
    locus = out / files[1]
    with atomic_path(locus) as tmp:
        fs.plot_root_locus(flex, rigid, tmp)
    print(f"\nwrote {shape}, {locus} and {out / files[2]}")
    return 0
