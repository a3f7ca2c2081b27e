"""Shared helpers for the benchmark scripts: medians of repeats and the BLAS thread setting.

Every benchmark prints :func:`thread_report` first, so that figures measured on a loaded machine can
be told apart from those of an idle one, and times with :func:`median_time` (median of at least 3
repeats; never the best or the last repeat).
"""

from __future__ import annotations

import os
import platform
import statistics
import time

__all__ = ["median_time", "thread_report", "header"]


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
