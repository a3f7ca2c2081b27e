"""The results store of a study: an append-only SQLite table, one row per finished case.

Why SQLite and not Parquet: a study writes one small row every time a case finishes, from one
writer, while someone may watch it (``sqlite3 study.sqlite "select count(*) from cases"``). SQLite
(Python's standard library, no new dependency) commits each row, or each burst of rows that
arrived together from the workers, as its own ACID transaction; in
WAL mode a commit is one append to the write-ahead log, readers never block the writer, and a
committed row survives Ctrl-C, a killed process or a crash of the interpreter (with
``synchronous = NORMAL`` only a power cut can lose the last commits). Parquet files are immutable
column chunks written whole: appending a row per case means either one file per case or rows
buffered in memory until a chunk is flushed (lost on a kill), and it needs pyarrow. Parquet is the
better archive for analysis of millions of rows; :meth:`Store.rows` gives plain dicts to write
it from if wanted.

Schema::

    meta(key TEXT PRIMARY KEY, value TEXT)           study name, hash, spec (JSON), created
    cases(row INTEGER PRIMARY KEY AUTOINCREMENT,
          case_id TEXT, idx INTEGER, batch INTEGER,
          inputs TEXT, outputs TEXT, arrays TEXT, state TEXT,   -- JSON (floats exact: repr)
          status TEXT, message TEXT,                 -- "ok" / "failed", the failure reason
          elapsed REAL, worker TEXT, finished REAL)  -- s on the worker, host:pid, unix time

Rows are never updated or deleted; retrying failed cases appends new rows and the newest row of
a case is its result (:meth:`Store.latest`).
"""

from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path

from ..errors import InputError

__all__ = ["Store"]

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS cases (
    row INTEGER PRIMARY KEY AUTOINCREMENT,
    case_id TEXT NOT NULL, idx INTEGER NOT NULL, batch INTEGER,
    inputs TEXT NOT NULL, outputs TEXT, arrays TEXT, state TEXT,
    status TEXT NOT NULL, message TEXT,
    elapsed REAL, worker TEXT, finished REAL);
CREATE INDEX IF NOT EXISTS cases_case_id ON cases (case_id);
"""


def _dumps(obj):
    if obj is None or isinstance(obj, str):       # already JSON text (rows from run_batch)
        return obj
    return json.dumps(obj, separators=(",", ":"), allow_nan=False)


def _loads(text):
    return None if text is None else json.loads(text)


class Store:
    """An open results store (SQLite file, WAL mode, one transaction per row).

    Parameters
    ----------
    path : str or Path
        The ``.sqlite`` file (created with its folder if missing).
    study : dict, optional
        The study spec; a new store records its name and hash, an existing one must hold the same
        study hash (else :class:`~aerotrim.errors.InputError`: a store holds one study).
    """

    def __init__(self, path, study=None, study_hash=None):
        self.path = Path(path)
        if self.path.is_dir():
            raise InputError("store", str(path), "a .sqlite file path (this is a folder)")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self.db = sqlite3.connect(str(self.path), timeout=30.0, isolation_level=None)
            # NORMAL first: in WAL mode a commit (the schema's too) then appends to the log with
            # no fsync; only checkpoints sync (see the module docstring)
            self.db.execute("PRAGMA synchronous=NORMAL")
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.executescript(_SCHEMA)
        except sqlite3.DatabaseError as exc:
            raise InputError("store", str(path), f"an aerotrim study store (SQLite: {exc})") from None
        if study is not None:
            self._claim(study, study_hash)

    def _claim(self, study, study_hash):
        meta = dict(self.db.execute("SELECT key, value FROM meta").fetchall())
        if "study_hash" in meta and meta["study_hash"] != study_hash:
            raise InputError("store", str(self.path),
                             f"the store of study {meta.get('name')!r} with the same settings (this "
                             "file holds a study whose problem, pipeline, options or batching "
                             "differ: give another --store, or --fresh to start it again)")
        if "study_hash" not in meta:
            spec = {k: v for k, v in study.items() if not k.startswith("_")}
            with self.db:
                self.db.execute("BEGIN")
                for k, v in (("name", study.get("name", "study")), ("study_hash", study_hash),
                             ("spec", json.dumps(spec, default=str)),
                             ("created", repr(time.time()))):
                    self.db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (k, v))

    def meta(self):
        """The ``meta`` table as a dict."""
        return dict(self.db.execute("SELECT key, value FROM meta").fetchall())

    _INSERT = ("INSERT INTO cases (case_id, idx, batch, inputs, outputs, arrays, state, status, "
               "message, elapsed, worker, finished) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)")

    @staticmethod
    def _record(row, now):
        return (row["case_id"], int(row["idx"]), row.get("batch"), _dumps(row["inputs"]),
                _dumps(row.get("outputs")), _dumps(row.get("arrays")), _dumps(row.get("state")),
                row["status"], row.get("message"), row.get("elapsed"), row.get("worker"), now)

    def append(self, row):
        """Append one finished case (a row of :func:`aerotrim.studies.pipeline.run_batch`: its
        ``inputs``, ``outputs``, ``arrays`` and ``state`` as JSON text or as dicts) as one
        committed transaction."""
        self.db.execute(self._INSERT, self._record(row, time.time()))

    def append_many(self, rows):
        """Append the finished cases ``rows`` (that have arrived together) in one committed
        transaction: all or none of them is stored, at the cost of one commit instead of one per
        row (a pool's parent receives rows in bursts; each burst is written as it arrives)."""
        rows = list(rows)
        if len(rows) == 1:
            return self.append(rows[0])
        if not rows:
            return
        now = time.time()
        with self.db:
            self.db.execute("BEGIN")
            self.db.executemany(self._INSERT, [self._record(r, now) for r in rows])

    def finished(self, retry_failed=False):
        """``{case_id: (status, state)}`` of the newest row of every finished case.

        With ``retry_failed`` the failed cases are left out (they run again).
        """
        out = {}
        for cid, status, state in self.db.execute(
                "SELECT case_id, status, state FROM cases ORDER BY row"):
            out[cid] = (status, _loads(state))
        if retry_failed:
            out = {k: v for k, v in out.items() if v[0] == "ok"}
        return out

    def count(self):
        """Number of rows (finished case runs, retries included)."""
        return self.db.execute("SELECT COUNT(*) FROM cases").fetchone()[0]

    def rows(self, latest=True, arrays=False):
        """The rows as dicts (``inputs``, ``outputs`` decoded), in case order; ``latest`` keeps
        the newest row of each case."""
        cols = ("row", "case_id", "idx", "batch", "inputs", "outputs", "arrays", "state", "status",
                "message", "elapsed", "worker", "finished")
        out = {}
        allrows = []
        for rec in self.db.execute(f"SELECT {', '.join(cols)} FROM cases ORDER BY row"):
            d = dict(zip(cols, rec))
            for k in ("inputs", "outputs", "state"):
                d[k] = _loads(d[k])
            d["arrays"] = _loads(d["arrays"]) if arrays else None
            if latest:
                out[d["case_id"]] = d
            else:
                allrows.append(d)
        rows = list(out.values()) if latest else allrows
        return sorted(rows, key=lambda d: (d["idx"], d["row"]))

    latest = rows

    def close(self):
        try:
            self.db.close()
        except sqlite3.Error:  # pragma: no cover
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
