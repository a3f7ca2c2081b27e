"""``aerotrim sweep SPEC.toml``: run a design study into a resumable SQLite store.

The same command on a laptop and on a cluster; only the executor flags change::

    aerotrim sweep studies/navion_envelope                    # in-process
    aerotrim sweep studies/navion_envelope --workers 2        # local process pool
    aerotrim sweep studies/patil_sigma --dask local --workers 4
    aerotrim sweep my_study.toml --scheduler tcp://10.0.0.5:8786

Rerunning resumes (finished cases are skipped); Ctrl-C exits with 130 and keeps every finished
case. At the end: a summary table on stdout (or one JSON object with ``--json``), and with
``--plot`` the study's ``[[plot]]`` figures in ``--out``.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..io.output import check_destination
from .common import add_force, atomic_path, check_directory, count
from .overrides import add_set, refuse_set

__all__ = ["register", "sweep_command"]

_EPILOG = """examples:
  aerotrim sweep studies/navion_envelope --workers 2 --plot
  aerotrim sweep studies/patil_sigma --dask local --workers 2
  aerotrim sweep my_study.toml --scheduler tcp://10.0.0.5:8786 --store results/my_study.sqlite
  aerotrim sweep studies/navion_envelope --retry-failed       # run the failed cases again

The store (default OUT/NAME.sqlite) is resumed when the command runs again: finished cases are
skipped. Ctrl-C stops the study (exit status 130) without losing a finished case.
--set is refused here: a study's fixed problem fields are its [overrides] table and its varied
ones its [grid], so that the store records what every case was computed with."""


def register(subparsers):
    """Add the ``sweep`` sub-command."""
    p = subparsers.add_parser(
        "sweep", help="run a design study (grid of cases x pipeline) into a resumable store",
        description="Run a study: a problem, a grid or list of cases and a pipeline per case "
                    "(trim, linearize, modes, flutter, divergence, equilibrium, rfa, "
                    "ase_flutter, manoeuvre), in-process, on a local process pool or on Dask. "
                    "One row per finished case goes to an SQLite store as it finishes.",
        epilog=_EPILOG)
    p.add_argument("spec", metavar="SPEC",
                   help="study .toml file or a built-in study (studies/navion_envelope, "
                        "studies/patil_sigma)")
    p.add_argument("--workers", type=count, default=None, metavar="N",
                   help="worker processes (default 1: in-process; N > 1: a local process pool, or "
                        "the LocalCluster size with --dask local, default 2 there)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on a Dask cluster: the scheduler address (tcp://host:8786)")
    g.add_argument("--dask", default=None, choices=["local"],
                   help="start a Dask LocalCluster of --workers processes for this run")
    p.add_argument("--out", default="aerotrim-out", metavar="DIR",
                   help="folder of the store and the plots (default ./aerotrim-out)")
    p.add_argument("--store", default=None, metavar="FILE",
                   help="SQLite store (default OUT/NAME.sqlite); an existing one is resumed")
    p.add_argument("--fresh", action="store_true",
                   help="delete the store first and compute every case again")
    p.add_argument("--retry-failed", action="store_true",
                   help="compute the failed cases again (finished ones are still skipped)")
    p.add_argument("--plot", action="store_true",
                   help="write the study's [[plot]] figures into OUT (NAME_Y_vs_X.png, "
                        "NAME_MODE_locus.png)")
    p.add_argument("--csv", default=None, metavar="FILE",
                   help="also write the results as CSV (one line per case)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: name, store, total, ok, failed, ran, skipped, "
                        "wall (s), case_time (s), failures [{inputs, message}]")
    add_force(p)
    add_set(p, "refused for a study (put fixed problem fields in the spec's [overrides] table and "
               "varied ones in its [grid]: the store keeps cases by their spec, and a resumed store "
               "would mix cases computed with and without the override)")
    p.set_defaults(func=sweep_command)


def _plot_name(sweep, pl):
    if "file" in pl:
        return pl["file"]
    by = f"_by_{pl['by']}" if pl.get("by") else ""
    if "locus" in pl:
        return f"{sweep.name}_{pl['locus'].replace(' ', '_')}_locus{by}.png"
    return f"{sweep.name}_{pl['y']}_vs_{pl['x']}{by}.png"


def sweep_command(args):
    """Run ``aerotrim sweep``."""
    from . import emit_json
    from ..studies import Sweep
    refuse_set(args, "a study's fixed problem fields go in its [overrides] table and its varied "
                     "ones in its [grid] (the store keeps cases by their spec; a resumed store would "
                     "mix cases computed with and without the override)")
    sweep = Sweep(args.spec)
    plots = sweep.spec.get("plot", []) if args.plot else []
    if args.plot and not plots:
        raise InputError("--plot", args.spec, "a study with [[plot]] tables (y, x, optional by)")
    files = [_plot_name(sweep, pl) for pl in plots]
    for name in files:
        if "/" in name or "\\" in name:
            raise InputError("[[plot]].file", name, "a file name (written inside --out)")
    out = check_directory(args.out, "--out", files=files, force=args.force)
    csv = None
    if args.csv:
        csv = check_destination(args.csv, "--csv", force=args.force, suffixes=(".csv",))
    store = Path(args.store) if args.store else out / f"{sweep.name}.sqlite"
    if store.exists() and store.is_dir():
        raise InputError("--store", str(store), "a .sqlite file path (this is a folder)")
    res = sweep.run(store=store, workers=args.workers, scheduler=args.scheduler, dask=args.dask,
                    progress=False if args.no_progress or args.json else None,
                    retry_failed=args.retry_failed, fresh=args.fresh)
    written = []
    for pl, name in zip(plots, files):
        path = out / name
        if "locus" in pl:
            res.locus(pl["locus"], by=pl.get("by"), path=path)
        else:
            res.plot(pl["y"], pl["x"], by=pl.get("by"), contour=bool(pl.get("contour", False)),
                     path=path)
        written.append(str(path))
    if csv is not None:
        with atomic_path(csv) as tmp:
            res.to_csv(tmp)
        written.append(str(csv))
    if args.json:
        st = res.stats
        emit_json({"name": sweep.name, "store": str(store), "total": len(sweep.cases),
                   "ok": len(res.ok), "failed": len(res.failed),
                   "ran": st.ran if st else 0, "skipped": st.skipped if st else len(res),
                   "wall": st.wall if st else 0.0, "case_time": st.case_time if st else 0.0,
                   "workers": st.workers if st else 0, "executor": st.executor if st else None,
                   "failures": [{"inputs": r["inputs"], "message": r["message"]}
                                for r in res.failed], "plots": written})
        return 0
    print(res.summary())
    for w in written:
        print(f"  wrote {w}")
    return 0
