"""Shared helpers for the benchmark scripts: medians of repeats and the BLAS thread setting.

Every benchmark prints :func:`thread_report` first, so that figures measured on a loaded machine can
be told apart from those of an idle one, and times with :func:`median_time` (median of at least 3
repeats; never the best or the last repeat).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import platform
import statistics
import time

__all__ = ["median_time", "thread_report", "header", "ParallelReference"]


def median_time(fn, repeats=5, setup=None):
    """Median wall time (s) of ``repeats`` calls of ``fn()`` and the last result.

    ``setup()``, when given, runs before each call and is not timed (e.g. to drop a cache).
    """
    repeats = max(int(repeats), 3)
    times, out = [], None
    for _ in range(repeats):
        if setup is not None:
            setup()
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def thread_report():
    """One line: CPU count, load average and the BLAS/OpenMP thread pools in use."""
    try:
        from threadpoolctl import threadpool_info
        pools = ", ".join(f"{p.get('internal_api')}:{p.get('num_threads')}" for p in threadpool_info())
    except ImportError:  # threadpoolctl is a core dependency; keep the benchmark usable without it
        pools = "threadpoolctl not installed"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"machine: {os.cpu_count()} cpus, load {load:.2f}, python {platform.python_version()}, "
            f"threads [{pools or 'none'}]")


def header(title):
    """Print the benchmark title and the thread report."""
    print(title)
    print(thread_report())


def _spin(n):
    """Pure-Python CPU work (no memory traffic, no BLAS): ``n`` loop turns."""
    acc = 0
    for i in range(n):
        acc += i * i % 7
    return acc


class ParallelReference:
    """What the machine gives two processes at the moment: the speed-up of 2 processes running one
    unit of pure-Python CPU work each over 1 process running both units in turn.

    On a dedicated 2-core machine this is 2.0; on a virtual machine whose cores the host shares
    (this project's 2-vCPU machine: 1.5-2.2 from one second to the next) it is the ceiling of any
    2-worker speed-up measured at the same moment. Benchmarks measure it in the same rounds as
    their own 1- and 2-worker runs and print both (:meth:`measure` returns one round's ratio).
    """

    def __init__(self, unit_time=0.1):
        # one process each (not a 2-process pool): the parallel units surely run on both
        self.pools = [cf.ProcessPoolExecutor(1, mp_context=mp.get_context("fork")) for _ in range(2)]
        [p.submit(_spin, 1000).result() for p in self.pools]
        t0 = time.perf_counter()
        _spin(200_000)
        self.n = max(int(200_000 * unit_time / (time.perf_counter() - t0)), 1000)

    def measure(self):
        """One round: ``(1 process, 2 units) / (2 processes, 1 unit each)`` wall time."""
        a, b = self.pools
        t0 = time.perf_counter()
        a.submit(_spin, self.n).result()
        a.submit(_spin, self.n).result()
        one = time.perf_counter() - t0
        t0 = time.perf_counter()
        fa, fb = a.submit(_spin, self.n), b.submit(_spin, self.n)
        fa.result(), fb.result()
        return one / (time.perf_counter() - t0)

    def close(self):
        for p in self.pools:
            p.shutdown()
