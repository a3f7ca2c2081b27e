"""Executors of a study: in-process, a local process pool, Dask distributed.

Each executor runs the batches of the plan with :func:`aerotrim.studies.pipeline.run_batch` and
hands the finished rows to ``on_rows`` (a list: the rows that arrived together) in the calling
(main) thread, which writes them to the store in one transaction:

- :class:`Sequential`: in this process; a row is committed as soon as its case finishes.
- :class:`ProcessPool`: ``concurrent.futures.ProcessPoolExecutor`` with N workers (forkserver
  start on Linux with aerotrim preloaded, so a worker starts in milliseconds); workers ignore
  SIGINT (the parent handles Ctrl-C) and use one BLAS thread. Each row is sent to the parent
  through a queue as its case finishes (rows of cases finishing within 50 ms of the last one sent
  come with the batch's result instead); the parent commits whatever has arrived each time it
  wakes up (a batch finished, or every 50 ms), in one transaction. A worker that dies (killed, out of
  memory) breaks the pool: the rows already sent are kept, the pool is restarted and the
  unfinished cases of the batches in flight run again (a batch resumes after its last committed
  case, from that case's stored state, so the numbers are the same); a batch that kills its
  worker three times is recorded as failed.
- :class:`Dask`: ``distributed.Client`` on a scheduler address (``tcp://host:8786``) or on a
  ``LocalCluster`` started here; each finished case's row comes to the client as a worker event
  (``log_event`` on a topic of the run; as in the pool, rows of cases finishing within 50 ms of
  the last one sent come with the batch's result instead, see :func:`_send_now`) and is committed
  at once (the batch's result carries the rows again; duplicates are dropped), and Dask
  reschedules the tasks of a lost worker by itself.

A case's computation depends only on the study and its batch, never on the executor, so the
three give the same numbers.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import multiprocessing as mp
import os
import signal
import sys
import time
import uuid

from ..errors import InputError
from .pipeline import run_batch

__all__ = ["Sequential", "ProcessPool", "Dask", "make_executor"]

#: times a batch may be resubmitted after its worker died
MAX_BATCH_RETRIES = 3


def _failed_rows(batch, message):
    index, entries, _ = batch
    return [{"idx": idx, "case_id": cid, "inputs": inputs, "state": None, "batch": index,
             "outputs": {}, "arrays": None, "status": "failed", "message": message,
             "elapsed": 0.0, "worker": None}
            for idx, cid, inputs, todo, _ in entries if todo]


class Sequential:
    """Run every batch in this process, in plan order (rows committed case by case)."""

    name = "sequential"
    workers = 1

    def __init__(self):
        self.startup_time = 0.0

    def run(self, spec_json, batches, on_rows, on_batch, functions=None):
        for b in batches:                      # same process: the parent's Functions are cached
            res = run_batch(spec_json, b, emit=lambda row: on_rows([row]))
            on_batch(res, rows_emitted=True)

    def close(self):
        pass


_ROWS = {"queue": None}     # in a pool worker: where each finished case's row goes at once


def _pool_init(queue=None):
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _ROWS["queue"] = queue
    from .pipeline import _limit_threads
    _limit_threads()


def _noop():
    return os.getpid()


#: a finished case's row goes to the parent at once unless one went less than this long ago (s)
ROW_INTERVAL = 0.05


def _send_now():
    """On a worker (pool or Dask): whether a finished case's row goes to the parent now, i.e. no
    row went from this process in the last :data:`ROW_INTERVAL` s. The others are not sent on
    their own: the batch's result, which carries every row, brings them (cases of a few ms each
    would otherwise cost the parent two receptions per case, and on Dask a trip through the
    scheduler each); a case longer than the interval is still written as it finishes, and a
    killed worker's unsent rows are computed again when its batch reruns."""
    now = time.monotonic()
    if now - _ROWS.get("last", -float("inf")) < ROW_INTERVAL:
        return False
    _ROWS["last"] = now
    return True


def _pool_batch(spec_json, batch, functions, token=None):
    """A pool task: :func:`run_batch`, each row also sent to the parent as its case finishes,
    tagged ``(token, row)`` with the run's token (a pool kept open for another run must not take a
    late row of an earlier one); rows within :data:`ROW_INTERVAL` of the last one sent come with
    the result (:func:`_send_now`)."""
    q = _ROWS["queue"]

    def emit(row):
        if _send_now():
            q.put((token, row))
    return run_batch(spec_json, batch, None if q is None else emit, functions)


class ProcessPool:
    """A local pool of ``workers`` processes (see the module docstring)."""

    name = "process pool"

    def __init__(self, workers):
        self.workers = int(workers)
        self.pool = None
        self.startup_time = 0.0
        self.restarts = 0
        self._token = None          # this run's tag on the rows the workers send

    def _context(self):
        if sys.platform.startswith("linux"):
            ctx = mp.get_context("forkserver")
            ctx.set_forkserver_preload(["aerotrim", "aerotrim.studies.pipeline", "casadi",
                                        "numpy", "scipy.linalg"])
            return ctx
        return mp.get_context("spawn")

    def start(self):
        t0 = time.perf_counter()
        ctx = self._context()
        self.queue = ctx.Queue()
        self.pool = cf.ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_pool_init,
                                           initargs=(self.queue,))
        # start every worker now (not on the first batches), so the start-up is not per case
        list(cf.wait([self.pool.submit(_noop) for _ in range(self.workers)])[0])
        self.startup_time += time.perf_counter() - t0

    def _kill(self):
        pool, self.pool = self.pool, None
        queue, self.queue = getattr(self, "queue", None), None
        if queue is not None:
            queue.close()               # a killed writer may have left it unusable: a new one
            queue.cancel_join_thread()
        if pool is None:
            return
        procs = list(getattr(pool, "_processes", {}) .values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:              # our own workers only (still running a batch)
            try:
                p.terminate()
            except Exception:  # pragma: no cover
                pass
        for p in procs:
            try:
                p.join(5)
            except Exception:  # pragma: no cover
                pass

    def run(self, spec_json, batches, on_rows, on_batch, functions=None):
        if self.pool is None:
            self.start()
        path = None
        if functions:
            # shipped once per worker: a pickle file the workers read on their first batch
            import pickle
            import tempfile
            fd, path = tempfile.mkstemp(prefix="aerotrim-functions-", suffix=".pkl")
            with os.fdopen(fd, "wb") as fh:
                pickle.dump(functions, fh)
        try:
            self._run(spec_json, batches, on_rows, on_batch, path)
        finally:
            if path is not None:
                os.unlink(path)

    def _drain(self, on_rows):
        """Write the rows the workers sent so far in this run (each case as it finished), all
        that have arrived in one go; rows of an earlier run that arrived late are dropped (its
        batch results carried them)."""
        q = getattr(self, "queue", None)
        rows = []
        while q is not None:
            try:
                token, row = q.get_nowait()
            except Exception:  # noqa: BLE001 - queue.Empty, or a queue broken by a killed worker
                break
            if token == self._token:
                rows.append(row)
        if rows:
            on_rows(rows)

    def _run(self, spec_json, batches, on_rows, on_batch, path):
        self._token = uuid.uuid4().hex
        tries = {}
        queue = list(batches)
        pending = {}
        got = {}

        def row_sent(rows):
            for row in rows:
                got[row["case_id"]] = row
            on_rows(rows)

        def resume(b):
            """The batch without the cases already received (their state warm-starts the rest)."""
            index, entries, warm = b
            out = []
            for idx, cid, inputs, todo, state in entries:
                r = got.get(cid)
                if todo and r is not None:
                    state = r["state"] if r["status"] == "ok" else None
                    out.append((idx, cid, inputs, False,
                                json.loads(state) if isinstance(state, str) else state))
                else:
                    out.append((idx, cid, inputs, todo, state))
            return (index, out, warm)
        try:
            while queue or pending:
                for b in queue:
                    pending[self.pool.submit(_pool_batch, spec_json, b, path, self._token)] = b
                queue = []
                done, _ = cf.wait(list(pending), timeout=0.05, return_when=cf.FIRST_COMPLETED)
                self._drain(row_sent)
                broken = False
                for f in done:
                    b = pending.pop(f)
                    try:
                        res = f.result()
                    except cf.process.BrokenProcessPool:
                        broken = True
                        queue.append(b)
                        continue
                    on_batch(res)
                if broken:
                    self._drain(row_sent)   # the cases the dead pool finished are kept
                    # every other batch in flight fails with the pool too: collect and requeue
                    for f in list(pending):
                        b = pending.pop(f)
                        try:
                            on_batch(f.result(timeout=0))
                        except Exception:  # noqa: BLE001 - BrokenProcessPool or not finished
                            queue.append(b)
                    self._kill()
                    self.restarts += 1
                    # which batch killed its worker is unknown: every batch in flight counts a
                    # try; one in flight at MAX_BATCH_RETRIES + 1 deaths is recorded as failed
                    again = []
                    for b in (resume(b) for b in queue):
                        if not any(e[3] for e in b[1]):
                            continue
                        tries[b[0]] = tries.get(b[0], 0) + 1
                        if tries[b[0]] > MAX_BATCH_RETRIES:
                            on_batch({"rows": _failed_rows(
                                b, f"worker process died {tries[b[0]]} times running this batch "
                                   "(killed, or out of memory)"), "build_time": 0.0,
                                "worker": None})
                        else:
                            again.append(b)
                    queue = again
                    self.start()
        except BaseException:
            # Ctrl-C: keep every case that had finished, then stop the workers
            self._drain(row_sent)
            for f, b in pending.items():
                if f.done() and not f.cancelled() and f.exception() is None:
                    on_batch(f.result())
            self._kill()
            raise

    def close(self):
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
            self.pool = None
        if getattr(self, "queue", None) is not None:
            self.queue.close()
            self.queue = None


class Dask:
    """Dask distributed: a running scheduler (``address``) or a ``LocalCluster`` of ``workers``."""

    name = "dask"

    def __init__(self, address=None, workers=2, local=False):
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise InputError("--scheduler" if address else "--dask", address or "local",
                             "Dask distributed installed: pip install 'aerotrim[dask]'") from None
        self.address, self.local, self.n = address, local, int(workers)
        self.client = self.cluster = None
        self.startup_time = 0.0
        self.workers = self.n

    def start(self):
        import logging

        import dask
        from distributed import Client, LocalCluster
        t0 = time.perf_counter()
        if self.local:
            # the worker processes inherit an ignored SIGINT: a Ctrl-C at the terminal reaches
            # the whole process group, and only this process should handle it
            old = _ignore_sigint()
            try:
                # tasks go to the workers as soon as they are submitted (no scheduler-side
                # queue): a worker never waits a round trip for its next batch
                with dask.config.set({"distributed.scheduler.worker-saturation": float("inf")}):
                    self.cluster = LocalCluster(n_workers=self.n, threads_per_worker=1,
                                                processes=True, dashboard_address=":0",
                                                silence_logs=logging.CRITICAL)
            finally:
                _restore_sigint(old)
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(self.address, timeout=30)
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError("--scheduler", self.address,
                                 f"the address of a running Dask scheduler ({exc})") from None
        self.workers = max(1, sum(self.client.nthreads().values()))
        self.client.run(_limit_threads_remote)
        self.startup_time += time.perf_counter() - t0

    def run(self, spec_json, batches, on_rows, on_batch, functions=None):
        if self.client is None:
            self.start()
        futs = {}
        # the study and the serialised Functions go to every worker once; tasks refer to them
        spec = self.client.scatter(spec_json, broadcast=True, hash=False)
        shipped = self.client.scatter(functions, broadcast=True, hash=False) if functions else None
        # each finished case is also sent as a worker event on a topic of this run
        import functools
        import queue as queue_module
        import uuid
        topic = f"aerotrim-sweep-{uuid.uuid4().hex}"
        self._events = queue_module.SimpleQueue()
        emit = None
        try:
            self.client.subscribe_topic(topic, lambda event: self._events.put(event[1]))
            emit = functools.partial(_dask_emit, topic)
        except Exception:  # noqa: BLE001 - an old scheduler without topics: rows per batch
            topic = None
        for b in batches:
            f = self.client.submit(run_batch, spec, b, emit, shipped, pure=False, priority=-b[0])
            futs[f] = b
        try:
            self._collect(futs, on_rows, on_batch)
        finally:
            if topic is not None:
                try:
                    self.client.unsubscribe_topic(topic)
                except Exception:  # noqa: BLE001
                    pass

    def _drain(self, on_rows):
        """Write the rows the workers sent as events so far (in one go)."""
        q = getattr(self, "_events", None)
        rows = []
        while q is not None and not q.empty():
            rows.append(q.get())
        if rows:
            on_rows(rows)

    def _collect(self, futs, on_rows, on_batch):
        from distributed import as_completed
        try:
            # results gathered in the background as tasks finish (no round trip per result);
            # rows streamed case by case as worker events are written in between
            # (this client's loop: with several clients in one process the default one may be
            # another, and the results would never arrive)
            ac = as_completed(list(futs), loop=self.client.loop, with_results=True,
                              raise_errors=False)
            while not ac.is_empty():
                for f, res in ac.next_batch(block=False):
                    b = futs.pop(f)
                    if isinstance(res, BaseException):  # KilledWorker after repeated deaths
                        if isinstance(res, KeyboardInterrupt):
                            raise res
                        res = {"rows": _failed_rows(b, f"{type(res).__name__}: {res}"),
                               "build_time": 0.0, "worker": None}
                    self._drain(on_rows)
                    on_batch(res)
                self._drain(on_rows)
                time.sleep(0.02)
            self._drain(on_rows)
        except BaseException:
            self._drain(on_rows)
            done = [f for f in futs if f.status == "finished"]
            for f in done:
                try:
                    on_batch(f.result(timeout=1))
                except Exception:  # noqa: BLE001
                    pass
            self.client.cancel(list(futs))
            raise

    def close(self):
        if self.client is not None:
            try:
                self.client.close()
            except Exception:  # pragma: no cover
                pass
            self.client = None
        if self.cluster is not None:
            try:
                self.cluster.close()
            except Exception:  # pragma: no cover
                pass
            self.cluster = None


def _dask_emit(topic, row):
    """On a Dask worker: send a finished case's row to the client (a worker event), unless one
    went less than :data:`ROW_INTERVAL` ago (:func:`_send_now`)."""
    if _send_now():
        from distributed import get_worker
        get_worker().log_event(topic, row)


def _ignore_sigint():
    import threading
    if threading.current_thread() is not threading.main_thread():
        return None
    try:
        return signal.signal(signal.SIGINT, signal.SIG_IGN)
    except (ValueError, OSError):  # pragma: no cover
        return None


def _restore_sigint(old):
    if old is not None:
        signal.signal(signal.SIGINT, old)


def _limit_threads_remote():
    from .pipeline import _limit_threads
    _limit_threads()
    return os.getpid()


def make_executor(workers=1, scheduler=None, dask=None):
    """The executor for these options: ``scheduler`` address -> Dask; ``dask="local"`` -> a Dask
    LocalCluster of ``workers`` (at least 2 unless given); ``workers > 1`` -> process pool; else
    in-process."""
    if scheduler is not None and dask is not None:
        raise InputError("--scheduler", scheduler, "either --scheduler ADDRESS or --dask local, not both")
    if dask is not None and dask != "local":
        raise InputError("--dask", dask, '"local" (or give --scheduler ADDRESS)')
    if workers is None:
        workers = 2 if dask else 1
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise InputError("workers", workers, "a positive integer")
    if scheduler is not None:
        return Dask(address=scheduler)
    if dask:
        return Dask(workers=workers, local=True)
    if workers > 1:
        return ProcessPool(workers)
    return Sequential()
