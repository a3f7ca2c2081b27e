"""``at.Sweep``: run a design study (a grid of cases through a pipeline) into a resumable store.

::

    import aerotrim as at
    sw = at.Sweep("studies/navion_envelope")                 # built-in, a path, or a dict
    res = sw.run(store="envelope.sqlite", workers=2)           # or dask="local", scheduler="tcp://..."
    print(res.summary())
    res.plot("alpha", x="speed", by="altitude", path="alpha.png")

Rerunning the same study on the same store skips the finished cases (failed ones too, unless
``retry_failed``); Ctrl-C or a killed worker loses no committed case. In a script, run with workers
under ``if __name__ == "__main__":``: pool and Dask worker processes import the script.
"""

from __future__ import annotations

import collections
import json
import sys
import time
from pathlib import Path

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from ..errors import InputError, interrupt_guard, raise_if_interrupted
from .executors import Sequential, make_executor
from .pipeline import context_for, ship_functions
from .spec import expand_cases, plan, read_study, study_from_dict, study_hash
from .store import Store

__all__ = ["Sweep", "StudyResults", "RunStats"]


def _terminal():
    """Where the progress bar goes: stderr, or the stream under a line-filtering wrapper (the
    CLI's, which holds text until a newline; a bar redraws its line with carriage returns)."""
    stream = sys.stderr
    inner = getattr(stream, "stream", None)
    return inner if inner is not None and hasattr(inner, "write") else stream


def _one_blas_thread():
    """One BLAS thread while the study runs in this process (small dense cases: threads only
    oversubscribe the cores; a 12x12 solve goes from milliseconds to microseconds)."""
    import scipy.linalg  # noqa: F401 - load its BLAS first
    from threadpoolctl import threadpool_limits
    return threadpool_limits(1)


class RunStats:
    """Timing of one :meth:`Sweep.run`.

    Attributes
    ----------
    executor : str
        ``"sequential"``, ``"process pool"`` or ``"dask"``; ``workers`` their number.
    total, skipped, ran, failed : int
        Cases in the study, finished before (skipped), computed now, failed now.
    wall : float
        Wall time of the run (s), executor start-up included.
    startup : float
        Starting the workers (s): processes, imports, a Dask cluster.
    build_times : list of float
        One-off per worker: reading the problem, building its model and deserialising the
        shipped Functions (s).
    ship_time, shipped_bytes : float, int
        Building the base model's Functions in this process and serialising them (s), and their
        size (bytes), for executors other than in-process; ``installed``: Functions the workers
        deserialised instead of building them.
    batch_time : float
        Sum of the batch times on the workers (s): cases plus the per-batch work around them.
    case_time, case_cpu : float
        Sum of the case wall times and CPU times on the workers (s); their ratio shows how much
        of a core the workers really had (other load on the machine).
    """

    def __init__(self, executor, workers, total, skipped):
        self.executor, self.workers, self.total, self.skipped = executor, workers, total, skipped
        self.ran = self.failed = 0
        self.wall = self.startup = self.case_time = self.case_cpu = self.batch_time = 0.0
        self.ship_time, self.shipped_bytes, self.installed = 0.0, 0, 0
        self.build_times = []
        self.interrupted = False

    def to_dict(self):
        return {k: getattr(self, k) for k in ("executor", "workers", "total", "skipped", "ran",
                                               "failed", "wall", "startup", "batch_time", "case_time", "case_cpu",
                                               "ship_time", "shipped_bytes", "installed",
                                               "build_times", "interrupted")}

    def __str__(self):
        if not self.ran:
            return (f"nothing to compute: the {self.skipped} cases had finished before "
                    "(resumed store)")
        per = self.case_time / self.ran * 1e3
        build = f", model build {max(self.build_times):.3g} s per worker" if self.build_times else ""
        return (f"{self.ran} cases computed ({self.failed} failed), {self.skipped} finished before; "
                f"{self.wall:.3g} s wall on {self.workers} worker(s) ({self.executor}), "
                f"{per:.3g} ms per case on a worker, start-up {self.startup:.3g} s{build}")


class Sweep:
    """A design study: a problem, cases and a pipeline (see :mod:`aerotrim.studies.spec`).

    Parameters
    ----------
    study : str, Path or dict, optional
        A built-in study (``"studies/patil_sigma"`` or ``"patil_sigma"``), a path to a study
        ``.toml`` file, or the study as a dict.
    **fields
        Top-level study entries set or replaced (``problem=``, ``pipeline=``, ``grid=``,
        ``batch=``, ``continuation=``, step tables such as ``trim={...}``).
    """

    def __init__(self, study=None, **fields):
        if study is None:
            data = {"kind": "study", "name": fields.pop("name", "study")}
        elif isinstance(study, dict):
            data = dict(study)
        else:
            path = read_study(study)["_path"]
            with open(path, "rb") as fh:
                data = tomllib.load(fh)
            data["_path"] = path
        data.update(fields)
        self.spec = study_from_dict(data)
        self.name = self.spec["name"]
        self.hash = study_hash(self.spec)
        self.cases = expand_cases(self.spec)
        self.batches = plan(self.spec, self.cases)
        self._spec_json = json.dumps(self.spec)
        self._checked = False
        self._check_build = 0.0

    def check(self):
        """Build the problem once here and resolve every input (errors name the field).

        The context is the one the in-process executor uses (cached per process), so checking
        costs one model build per process and study, not one per run."""
        if not self._checked:
            ctx, built = context_for(self._spec_json)
            self._check_build = ctx.build_time if built else 0.0
            self._checked = True
        return self

    def default_store(self):
        """``./aerotrim-out/<name>.sqlite``."""
        return Path("aerotrim-out") / f"{self.name}.sqlite"

    def open_store(self, store=None, fresh=False):
        """The study's :class:`Store` (``fresh``: delete an existing one first)."""
        path = Path(store) if store is not None else self.default_store()
        if fresh:
            for suffix in ("", "-wal", "-shm"):
                p = Path(str(path) + suffix)
                if p.exists():
                    p.unlink()
        return Store(path, self.spec, self.hash)

    def todo(self, store, retry_failed=False):
        """The plan with the finished cases marked: ``(batches, n_todo)``; batches as tuples."""
        done = store.finished(retry_failed)
        out, n = [], 0
        for b in self.batches:
            entries = []
            for idx, cid, inputs in b.cases:
                st = done.get(cid)
                todo = st is None
                n += todo
                state = st[1] if st is not None and st[0] == "ok" else None
                entries.append((idx, cid, inputs, todo, state))
            if any(e[3] for e in entries):
                out.append((b.index, entries, b.warm))
        return out, n

    def run(self, store=None, workers=1, scheduler=None, dask=None, progress=None,
            retry_failed=False, fresh=False, on_row=None, executor=None):
        """Run the cases not yet in the store; return the :class:`StudyResults`.

        Parameters
        ----------
        store : str or Path, optional
            SQLite file (default :meth:`default_store`); rerunning resumes it.
        workers : int
            ``1``: in-process; ``N > 1``: a local process pool of N (or a Dask LocalCluster of N
            with ``dask="local"``).
        scheduler : str, optional
            Address of a running Dask scheduler (``"tcp://10.0.0.5:8786"``): the only change
            between a laptop and a cluster.
        dask : {"local"}, optional
            Start a Dask ``LocalCluster`` of ``workers`` processes for this run.
        progress : bool, optional
            A progress bar on stderr (tqdm: rate and ETA); default when stderr is a terminal.
        retry_failed : bool
            Run the failed cases again (new rows; the newest row of a case is its result).
        fresh : bool
            Delete the store first and start again.
        on_row : callable, optional
            Called with each committed row (tests, custom monitoring).
        executor : object, optional
            An executor of :mod:`aerotrim.studies.executors` to use (kept open), instead of one
            made from ``workers`` / ``scheduler`` / ``dask``.

        Raises
        ------
        KeyboardInterrupt
            On Ctrl-C, after the committed rows are safe and the workers stopped.
        """
        self.check()
        st = self.open_store(store, fresh)
        batches, n_todo = self.todo(st, retry_failed)
        own = executor is None
        ex = make_executor(workers, scheduler, dask) if own else executor
        stats = RunStats(ex.name, getattr(ex, "workers", 1), len(self.cases),
                         len(self.cases) - n_todo)
        if progress is None:
            progress = sys.stderr.isatty()
        bar = None
        written = set()
        t0 = time.perf_counter()

        def rows_done(rows):
            """Commit the rows that arrived together (one transaction), then count them."""
            new = []
            for row in rows:
                if row["case_id"] not in written:
                    written.add(row["case_id"])
                    new.append(row)
            if not new:
                return
            st.append_many(new)
            for row in new:
                stats.ran += 1
                stats.failed += row["status"] != "ok"
                stats.case_time += row.get("elapsed") or 0.0
                stats.case_cpu += row.get("cpu") or 0.0
                if on_row is not None:
                    on_row(row)
            if bar is not None:
                bar.update(len(new))
                if stats.failed:
                    bar.set_postfix(failed=stats.failed, refresh=False)

        def batch_done(res, rows_emitted=False):
            if not rows_emitted:
                rows_done(res["rows"])
            if res.get("build_time"):
                stats.build_times.append(res["build_time"])
            stats.batch_time += res.get("batch_time", 0.0)
            stats.installed += res.get("installed", 0)

        try:
            if n_todo:
                if progress:
                    from tqdm import tqdm
                    bar = tqdm(total=n_todo, unit="case", desc=self.name, file=_terminal(),
                               dynamic_ncols=True, mininterval=0.5, smoothing=0.1)
                if own and hasattr(ex, "start"):
                    ex.start()
                stats.workers = getattr(ex, "workers", 1)
                functions = None
                if isinstance(ex, Sequential) and self._check_build:
                    stats.build_times.append(self._check_build)     # this process's build
                    self._check_build = 0.0
                if not isinstance(ex, Sequential):
                    t1 = time.perf_counter()
                    functions = ship_functions(self._spec_json)
                    stats.ship_time = time.perf_counter() - t1
                    stats.shipped_bytes = sum(len(b) for b in (functions or {}).values())
                with interrupt_guard(), _one_blas_thread():
                    ex.run(self._spec_json, batches, rows_done, batch_done, functions)
                raise_if_interrupted()
        except KeyboardInterrupt:
            stats.interrupted = True
            if bar is not None:
                bar.leave = False            # the bar's line is cleared: Ctrl-C leaves one line
            raise
        finally:
            stats.startup = getattr(ex, "startup_time", 0.0)
            stats.wall = time.perf_counter() - t0
            if bar is not None:
                bar.close()
            if own:
                ex.close()
            self.last_run = stats
            st.close()
        return self.results(st.path, stats)

    def results(self, store=None, stats=None):
        """The :class:`StudyResults` in a store (default :meth:`default_store`)."""
        path = Path(store) if store is not None else self.default_store()
        if not path.is_file():
            raise InputError("store", str(path), "an existing study store (run the study first)")
        return StudyResults(self, None, stats, path)


#: units of the inputs and results aerotrim knows by name (SI; "-" dimensionless)
_UNITS = {"speed": "m/s", "altitude": "m", "climb_angle": "rad", "heading": "rad",
          "bank_angle": "rad", "load_factor": "-", "root_angle": "rad", "density": "kg/m^3",
          "airspeed": "m/s", "alpha": "rad", "beta": "rad", "gamma": "rad", "theta": "rad",
          "phi": "rad", "psi_dot": "rad/s", "elevator": "rad", "aileron": "rad", "rudder": "rad",
          "throttle": "-", "thrust": "N", "dynamic_pressure": "Pa", "CL": "-", "CD": "-",
          "flutter_speed": "m/s", "flutter_frequency": "rad/s", "divergence_speed": "m/s",
          "ase_flutter_speed": "m/s", "ase_flutter_frequency": "rad/s",
          "ase_divergence_speed": "m/s", "tip_vertical_displacement": "m", "tip_twist": "rad",
          "final_time": "s", "mass": "kg", "EI": "N m^2", "GJ": "N m^2", "payload": "kg",
          "tip_deflection": "m", "total_mass": "kg", "flap": "rad"}


def unit_of(name, spec=None):
    """The unit of an input or result by name ("" when unknown)."""
    if spec is not None and "unit" in spec.get("inputs", {}).get(name, {}):
        return spec["inputs"][name]["unit"]
    if name in _UNITS:
        return _UNITS[name]
    for suffix, unit in (("_omega_n", "rad/s"), ("_imag", "rad/s"), ("_real", "1/s"),
                         ("_zeta", "-")):
        if name.endswith(suffix):
            return unit
    return ""


def _label(name, spec):
    unit = unit_of(name, spec)
    return f"{name} ({unit})" if unit and unit != "-" else name


def _exact(v):
    """A CSV cell: floats in full precision (repr), None empty."""
    if v is None:
        return ""
    return repr(v) if isinstance(v, float) else str(v)


def _fmt(v):
    if v is None:
        return "-"
    if isinstance(v, str):
        return v
    return f"{v:.6g}"


class StudyResults:
    """The rows of a study store (the newest row of each case, in case order).

    Attributes
    ----------
    rows : list of dict
        ``inputs``, ``outputs``, ``arrays``, ``status``, ``message``, ``elapsed`` (s), ``worker``.
    inputs : list of str
        The study's input names.
    stats : RunStats or None
        Timing of the run that produced this (None when read back from a store).
    """

    def __init__(self, sweep, rows, stats=None, path=None):
        self.sweep, self._rows, self.stats, self.path = sweep, rows, stats, path
        self.inputs = list(sweep.cases[0]) if sweep.cases else []

    @property
    def rows(self):
        """The rows, read from the store on first use."""
        if self._rows is None:
            with Store(self.path) as st:
                self._rows = st.rows(arrays=True)
        return self._rows

    def __len__(self):
        return len(self.rows)

    @property
    def ok(self):
        return [r for r in self.rows if r["status"] == "ok"]

    @property
    def failed(self):
        return [r for r in self.rows if r["status"] != "ok"]

    @property
    def result_names(self):
        names = {}
        for r in self.rows:
            for k in r["outputs"] or {}:
                names.setdefault(k, None)
        return list(names)

    def column(self, name):
        """Values of an input or result over the rows (None where a case has none)."""
        out = []
        for r in self.rows:
            if name in r["inputs"]:
                out.append(r["inputs"][name])
            else:
                out.append((r["outputs"] or {}).get(name))
        return out

    def value(self, name, **inputs):
        """The result ``name`` of the case with these inputs (exact match)."""
        for r in self.rows:
            if all(r["inputs"].get(k) == v for k, v in inputs.items()):
                return r["outputs"].get(name)
        raise InputError("case", inputs, "the inputs of a case of the study")

    def by_case(self):
        """``{case_id: row}``."""
        return {r["case_id"]: r for r in self.rows}

    def summary(self, max_results=16):
        """The end-of-run table: counts, timing, range of each result, failure reasons."""
        n, ok = len(self.rows), len(self.ok)
        total = len(self.sweep.cases)
        lines = [f"study {self.sweep.name}: {total} cases, {ok} ok, {n - ok} failed"
                 + (f", {total - n} not run" if n < total else "")
                 + (f"; store {self.path}" if self.path else "")]
        if self.stats is not None:
            lines.append("  " + str(self.stats))
        names = [k for k in self.result_names
                 if any(isinstance((r["outputs"] or {}).get(k), float) for r in self.ok)]
        zero = [k for k in names if all(abs(r["outputs"][k]) < 1e-12 for r in self.ok
                                        if isinstance(r["outputs"].get(k), float))]
        names = [k for k in names if k not in zero]
        if names:
            w = max(12, max(len(k) for k in names[:max_results]))
            lines.append(f"  {'result':<{w}s} {'unit':<6s} {'min':>12s} {'max':>12s} {'mean':>12s}"
                         "  at min")
            for k in names[:max_results]:
                vals = [(r["outputs"][k], r) for r in self.ok
                        if isinstance((r["outputs"] or {}).get(k), float)]
                v = np.array([x for x, _ in vals])
                at = vals[int(np.argmin(v))][1]["inputs"]
                where = ", ".join(f"{a}={_fmt(b)}" for a, b in at.items())
                lines.append(f"  {k:<{w}s} {unit_of(k, self.sweep.spec):<6s} {v.min():12.6g} "
                             f"{v.max():12.6g} {v.mean():12.6g}  {where}")
            if len(names) > max_results:
                lines.append(f"  ... and {len(names) - max_results} more results in the store")
        if zero:
            lines.append(f"  zero to round-off (|value| < 1e-12) in every case: {', '.join(zero)}")
        reasons = collections.Counter(r["message"] for r in self.failed)
        if reasons:
            lines.append("  failures:")
            for msg, c in reasons.most_common(5):
                lines.append(f"  {c:5d}  {msg[:160]}")
        return "\n".join(lines)

    def __str__(self):
        return self.summary()

    def plot(self, y, x, by=None, path=None, contour=False):
        """A result against one input (lines per value of ``by``) or two (``contour``).

        Parameters
        ----------
        y : str
            Result name (``"flutter_speed"``, ``"alpha"``, ``"phugoid_zeta"``).
        x : str
            Input on the horizontal axis.
        by : str, optional
            Second input: one line per value, or the vertical axis with ``contour=True``.
        path : str or Path, optional
            Write the figure (PNG, PDF, ...) there; returns the matplotlib Figure.
        """
        import matplotlib
        if path is not None and matplotlib.get_backend().lower() not in ("agg", "pdf", "svg"):
            try:
                matplotlib.use("Agg")
            except Exception:  # pragma: no cover
                pass
        import matplotlib.pyplot as plt
        for name in (x, by):
            if name is not None and name not in self.inputs:
                raise InputError("plot input", name, f"one of the study inputs {self.inputs}")
        if y not in self.result_names:
            raise InputError("plot result", y, f"a result of the study ({', '.join(self.result_names[:20])})")
        rows = [r for r in self.ok if isinstance(r["outputs"].get(y), float)]
        spec = self.sweep.spec
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        if by is not None and contour:
            xs = sorted({r["inputs"][x] for r in rows})
            ys = sorted({r["inputs"][by] for r in rows})
            Z = np.full((len(ys), len(xs)), np.nan)
            for r in rows:
                Z[ys.index(r["inputs"][by]), xs.index(r["inputs"][x])] = r["outputs"][y]
            cs = ax.contourf(xs, ys, Z, levels=12)
            fig.colorbar(cs, ax=ax, label=_label(y, spec))
            ax.set_ylabel(_label(by, spec))
        else:
            groups = collections.OrderedDict()
            for r in rows:
                groups.setdefault(r["inputs"].get(by) if by else None, []).append(r)
            for key, rs in groups.items():
                rs = sorted(rs, key=lambda r: r["inputs"][x])
                ax.plot([r["inputs"][x] for r in rs], [r["outputs"][y] for r in rs], "o-", ms=3,
                        label=None if by is None else f"{by} = {_fmt(key)}")
            if by is not None:
                ax.legend(fontsize=8)
            ax.set_ylabel(_label(y, spec))
            failed = [r for r in self.failed if isinstance(r["inputs"].get(x), float)]
            if failed:                   # failed cases: marked on the axis
                ax.plot([r["inputs"][x] for r in failed], [0.0] * len(failed), "x", color="red",
                        transform=ax.get_xaxis_transform(), clip_on=False,
                        label=f"failed ({len(failed)})")
                ax.legend(fontsize=8)
        ax.set_xlabel(_label(x, spec))
        ax.set_title(f"{self.sweep.name}: {y}")
        ax.grid(True, alpha=0.3)
        return _finish(fig, path)

    def locus(self, mode, by=None, path=None):
        """Root locus of a flight mode over the cases: its eigenvalue (``<mode>_real``,
        ``<mode>_imag``, 1/s and rad/s) in the complex plane, coloured by the input ``by``.

        Parameters
        ----------
        mode : str
            Mode name as in the mode table (``"phugoid"``, ``"short period"``).
        by : str, optional
            Input that colours the points (default the first input).
        path : str or Path, optional
            Write the figure there; returns the matplotlib Figure.
        """
        import matplotlib
        if path is not None and matplotlib.get_backend().lower() not in ("agg", "pdf", "svg"):
            try:
                matplotlib.use("Agg")
            except Exception:  # pragma: no cover
                pass
        import matplotlib.pyplot as plt
        from .pipeline import _key
        base = _key(mode)
        by = by or (self.inputs[0] if self.inputs else None)
        if by not in self.inputs:
            raise InputError("locus by", by, f"one of the study inputs {self.inputs}")
        if f"{base}_real" not in self.result_names:
            modes = sorted({k[:-5] for k in self.result_names if k.endswith("_real")})
            raise InputError("locus mode", mode, f"a mode of the study ({', '.join(modes)})")
        rows = [r for r in self.ok if isinstance(r["outputs"].get(f"{base}_real"), float)]
        re = np.array([r["outputs"][f"{base}_real"] for r in rows])
        im = np.array([r["outputs"][f"{base}_imag"] for r in rows])
        c = np.array([r["inputs"][by] for r in rows], float)
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        sc = ax.scatter(np.concatenate([re, re]), np.concatenate([im, -im]),
                        c=np.concatenate([c, c]), s=14, cmap="viridis")
        fig.colorbar(sc, ax=ax, label=_label(by, self.sweep.spec))
        ax.axvline(0.0, color="k", lw=0.6)
        ax.set_xlabel("real part (1/s)")
        ax.set_ylabel("imaginary part (rad/s)")
        ax.set_title(f"{self.sweep.name}: {mode} root locus over {by}")
        ax.grid(True, alpha=0.3)
        return _finish(fig, path)

    def to_csv(self, path):
        """Write inputs, status, message, case time (s) and scalar results as CSV (one line per
        case, floats in full precision)."""
        import csv
        names = self.result_names
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.inputs + ["status", "message", "elapsed"] + names)
            for r in self.rows:
                w.writerow([r["inputs"].get(k) for k in self.inputs]
                           + [r["status"], r["message"] or "", r["elapsed"]]
                           + [_exact((r["outputs"] or {}).get(k)) for k in names])
        return path


def _finish(fig, path):
    """Lay out a study figure and, with ``path``, write it atomically and close it."""
    fig.tight_layout()
    if path is not None:
        import matplotlib.pyplot as plt
        from ..io.output import atomic_path
        with atomic_path(path) as tmp:
            fig.savefig(tmp)
        plt.close(fig)
    return fig
