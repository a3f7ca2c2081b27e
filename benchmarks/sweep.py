"""Design studies: 200 Navion trim + linearise cases in-process, on a local process pool and on a Dask
LocalCluster; speed-up of 2 workers over 1, per-case overhead of each executor against in-process,
and the one-off costs (worker start-up, model build, building vs shipping serialised Functions).

The study: speed 40-78 m/s (20 values) x altitude 0-4500 m (10 values), level-flight trim by
continuation along speed (batches of 10 cases = half a chain), exact linearisation; every case
committed to an SQLite store.

Timings (medians of ``repeats`` rounds, each run on a fresh store; in a round every executor runs
once, in an order rotated from round to round, so that a change of the machine's load hits them
alike):

* ``warm``: the executor is started and every worker has built the study's model before the timing
  (a run on a throw-away store), so the time is the study alone: what a long study pays per case;
* ``cold``: start the workers, build, run: what a 200-case study costs end to end.

``CPU bound`` = 2 w / (w + p) with w the workers' and p the parent's CPU time of the 2-worker run:
the speed-up two free cores would allow (the parent commits rows and unpickles results).

``overhead per case`` = (warm time on 1 worker - warm in-process time) / 200: the cost of a task
round trip (pickling the batch and its rows, scheduling) spread over its cases, with the same store
writes on both sides. ``speed-up`` = warm time on 1 worker / warm time on 2 workers of the same
executor, the median of the per-round ratios (the two runs of a round are seconds apart).

The 2-vCPU virtual machine this project is developed on does not give two processes a constant
2x: the host shares its cores, and the speed-up of two processes of pure-Python CPU work over one
(:class:`_common.ParallelReference`, measured in every round next to the study) ranges 1.1-2.1x
from one round to the next. Both medians are printed: a low study speed-up with a low machine
figure is the machine, not the pool. On a machine shared with other work the speed-up is bounded by
the cores actually free: the load average is printed before and after, and each line gives the CPU
time of a case and the share of the wall time the workers spent in cases and really ran on a CPU (a
worker that gets half a core shows 50 %).

Run: python benchmarks/sweep.py [repeats] [--no-dask | --dask-only]
"""

import statistics
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca

import aerotrim as at
from aerotrim.studies import Store, Sweep
from aerotrim.studies.executors import Dask, ProcessPool, Sequential

from _common import ParallelReference, header, thread_report

N_CASES = 200


def study():
    return {"kind": "study", "name": "bench_sweep", "problem": "navion",
            "pipeline": ["trim", "linearize"], "continuation": "speed", "batch": 10,
            "grid": {"speed": {"start": 40.0, "stop": 78.0, "count": 20},
                     "altitude": {"start": 0.0, "stop": 4500.0, "count": 10}}}


def _busy(stats, wall):
    """Case CPU time per case, and the CPU the workers got: case CPU / (wall x workers)."""
    return (f"[case cpu {stats.case_cpu / N_CASES * 1e3:.2f} ms, cases on the workers "
            f"{stats.case_time / (wall * stats.workers) * 100:3.0f} % of the wall, "
            f"{stats.case_cpu / (wall * stats.workers) * 100:3.0f} % of it on a cpu]")


def timed_run(executor, tmp):
    """One run of the study on a fresh store (executor kept open): ``(wall s, parent CPU s, stats)``."""
    sw = Sweep(study())
    store = Path(tmp) / f"run_{id(executor)}_{time.time_ns()}.sqlite"
    t0, c0 = time.perf_counter(), time.process_time()
    res = sw.run(store=store, executor=executor, progress=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    assert len(res.ok) == N_CASES, res.summary()
    return wall, cpu, res.stats


def median_run(runs):
    """The run of median wall time (its own CPU figures go with it)."""
    return sorted(runs, key=lambda r: r[0])[len(runs) // 2]


def cold_run(make_executor, tmp):
    ex = make_executor()
    try:
        t0 = time.perf_counter()
        ex.start() if hasattr(ex, "start") else None
        res = Sweep(study()).run(store=Path(tmp) / f"cold_{time.time_ns()}.sqlite", executor=ex,
                                 progress=False)
        wall = time.perf_counter() - t0
        return wall, ex.startup_time, res.stats
    finally:
        ex.close()


def warm_executor(ex, tmp):
    """Start ``ex`` and let every worker build the study's model (throw-away store)."""
    if hasattr(ex, "start"):
        ex.start()
    # every worker builds the model (a tiny study of the same settings on a throw-away store)
    warm = study()
    warm["grid"] = {"speed": [50.0, 51.0], "altitude": [100.0 * i for i in range(4 * ex.workers)]}
    Sweep(warm).run(store=Path(tmp) / f"warm_{time.time_ns()}.sqlite", executor=ex,
                    progress=False)


def shipping_costs():
    """Build the Navion model and its trim/linearisation Functions once; compare rebuilding them with
    serialising and deserialising them (what shipping built Functions to a worker would cost)."""
    t0 = time.perf_counter()
    ac = at.load("navion")
    t_load = time.perf_counter() - t0
    t0 = time.perf_counter()
    op = at.trim(ac, at.LevelFlight(speed=50.0, altitude=0.0))
    t_trim = time.perf_counter() - t0
    t0 = time.perf_counter()
    at.linearize(ac, op)
    t_lin = time.perf_counter() - t0
    fns = {"residual": ac.residual, "outputs": ac.outputs_implicit}
    from aerotrim.linearize import jacobians
    fns["jacobians"] = jacobians(ac)
    comp = next(iter(ac._cache["trim_problems"].values()))
    fns["trim_residuals"] = comp.post
    t0 = time.perf_counter()
    blobs = {k: f.serialize() for k, f in fns.items()}
    t_ser = time.perf_counter() - t0
    t0 = time.perf_counter()
    for b in blobs.values():
        ca.Function.deserialize(b)
    t_de = time.perf_counter() - t0
    size = sum(len(b) for b in blobs.values())
    return t_load, t_trim, t_lin, t_ser, t_de, size


def store_cost(tmp, n=500):
    row = {"case_id": "x", "idx": 0, "batch": 0, "inputs": {"speed": 50.0, "altitude": 0.0},
           "outputs": {f"r{i}": 0.1 * i for i in range(20)}, "state": {"x": [0.0] * 12},
           "status": "ok", "message": None, "elapsed": 1e-3, "worker": "w"}
    with Store(Path(tmp) / "store_cost.sqlite") as st:
        t0 = time.perf_counter()
        for i in range(n):
            st.append(dict(row, case_id=str(i), idx=i))
        one = (time.perf_counter() - t0) / n
        t0 = time.perf_counter()
        for i in range(0, n, 10):
            st.append_many([dict(row, case_id=f"b{j}", idx=j) for j in range(i, i + 10)])
        return one, (time.perf_counter() - t0) / n


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    repeats = int(args[0]) if args else 15
    use_dask = "--no-dask" not in sys.argv
    header(f"Sweep: {N_CASES} Navion trim + linearise cases (batches of 10, continuation along speed)")
    with tempfile.TemporaryDirectory() as tmp:
        t_load, t_trim, t_lin, t_ser, t_de, size = shipping_costs()
        print(f"one-off, per worker: load the problem {t_load * 1e3:.1f} ms, first trim (builds and "
              f"caches the trim problem) {t_trim * 1e3:.1f} ms, first linearisation (builds the "
              f"Jacobian Function) {t_lin * 1e3:.1f} ms; total build {1e3 * (t_load + t_trim + t_lin):.0f} ms")
        print(f"shipping instead: serialise the 4 Functions {t_ser * 1e3:.2f} ms ({size / 1024:.0f} kB), "
              f"deserialise {t_de * 1e3:.2f} ms per worker (+ the model's own symbols, not shippable "
              "without them: aerotrim builds once per worker and caches)")
        per_row, per_burst_row = store_cost(tmp)
        print(f"store: {per_row * 1e6:.0f} us per row committed alone (SQLite WAL), "
              f"{per_burst_row * 1e6:.0f} us per row in bursts of 10 (one transaction: how a pool's "
              "parent writes the rows that arrived together)")

        # every executor started and warmed first, then their runs interleaved (round robin, the
        # order rotated each round), so a change of the machine's load hits all of them alike
        names = ["in-process", "process pool 1", "process pool 2"]
        makers = {"in-process": Sequential, "process pool 1": lambda: ProcessPool(1),
                  "process pool 2": lambda: ProcessPool(2)}
        if use_dask:
            names += ["dask local 1", "dask local 2"]
            makers["dask local 1"] = lambda: Dask(workers=1, local=True)
            makers["dask local 2"] = lambda: Dask(workers=2, local=True)
        if "--dask-only" in sys.argv:
            names = [n for n in names if not n.startswith("process")]
        executors = {}
        ref = ParallelReference(unit_time=0.1)
        ceiling = []
        try:
            for n in names:
                executors[n] = makers[n]()
                warm_executor(executors[n], tmp)
            runs = {n: [] for n in names}
            for rep in range(repeats):
                order = names[rep % len(names):] + names[:rep % len(names)]
                for n in order:
                    runs[n].append(timed_run(executors[n], tmp))
                ceiling.append(ref.measure())
        finally:
            ref.close()
            for ex in executors.values():
                ex.close()
        med = {n: median_run(v) for n, v in runs.items()}
        t_seq = med["in-process"][0]
        print()
        for n in names:
            t, cpu, st = med[n]
            parent = cpu if n != "in-process" else cpu - st.case_cpu
            print(f"{n:<16s} warm {t:7.3f} s  {t / N_CASES * 1e3:6.2f} ms/case  {_busy(st, t)} "
                  f"parent cpu {parent / N_CASES * 1e3:.2f} ms/case")
        c = statistics.median(ceiling)
        print(f"machine: 2 processes of pure CPU work over 1, in the same {repeats} rounds: median "
              f"{c:.2f}x (range {min(ceiling):.2f}-{max(ceiling):.2f}x; 2.0x on two free cores)")
        for kind in ("process pool", "dask local"):
            if f"{kind} 1" not in med:
                continue
            (t1, _, _), (t2, p2, st2) = med[f"{kind} 1"], med[f"{kind} 2"]
            # paired: the 1- and 2-worker runs of the same round (seconds apart) share the
            # machine's state; the median of the per-round ratios
            paired = [a[0] / b[0] for a, b in zip(runs[f"{kind} 1"], runs[f"{kind} 2"])]
            sp = statistics.median(paired)
            over = (t1 - t_seq) / N_CASES
            w = st2.case_cpu
            bound = 2 * w / (w + p2)      # 2 workers and the parent on 2 free cores
            print(f"{kind:<13s} speed-up 2 workers / 1: {sp:.2f}x, median of {repeats} paired rounds "
                  f"(range {min(paired):.2f}-{max(paired):.2f}x; pure CPU work {c:.2f}x; CPU bound on 2 "
                  f"free cores {bound:.2f}x); overhead per case vs "
                  f"in-process {over * 1e3:+.3f} ms ({over / (t_seq / N_CASES) * 100:+.0f} %)")
        for kind, make in (("process pool", lambda: ProcessPool(2)),
                           ("dask local", lambda: Dask(workers=2, local=True))):
            if f"{kind} 2" not in med:
                continue
            wall, startup, st = cold_run(make, tmp)
            build = max(st.build_times) if st.build_times else float("nan")
            print(f"{kind:<13s} 2 workers cold {wall:7.3f} s  (start-up {startup:.2f} s, model build "
                  f"and Functions {build:.2f} s per worker, in parallel; shipped "
                  f"{st.shipped_bytes / 1024:.0f} kB, serialised in {st.ship_time * 1e3:.0f} ms)")
    print(thread_report().replace("machine:", "after:  "))


if __name__ == "__main__":
    main()
