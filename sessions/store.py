"""The result store: one SQLite file per session holding its runs, stages, logs and arrays.

The store lives next to the session (`store_path_for`). It runs in WAL mode with a busy timeout
so several processes can write to it at once; every stage is written in one transaction, so a
crash loses at most the stage in progress. Arrays are stored as raw bytes plus dtype and shape
(`numpy.tobytes` / `numpy.frombuffer`), never pickled.

Interrupted runs: a run stays `running` until `finish_run`. On open, a run still `running` that
was started on this host by a process that no longer exists (`os.kill(pid, 0)` fails, the
process is a zombie, or the pid now belongs to a process with another start time) is marked
`interrupted`. Runs started on other hosts are left alone: their liveness cannot be checked.
An older store is migrated on open (`sessions.store_schema.MIGRATIONS`).
"""

from __future__ import annotations

import json
import os
import platform
import socket
import sqlite3
import threading
from collections.abc import Iterable, Iterator, Mapping
from contextlib import AbstractContextManager, contextmanager
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy.typing as npt

from codesign.liveness import process_alive, start_marker
from codesign.ocp.results import IterationReport
from sessions.errors import StoreError
from sessions.store_errors import check_header, sqlite_errors
from sessions.store_records import (
    IterationBuffer,
    RunInfo,
    RunStatus,
    StageRecord,
    StoredRun,
    decode_array,
    encode_array,
    iteration_from_values,
    iteration_values,
    json_default,
)
from sessions.store_schema import STORE_VERSION, create_schema, migrate

BUSY_TIMEOUT_S = 5.0
"""How long a write waits for another process's transaction before giving up, s."""


def store_path_for(session_path: str | os.PathLike[str]) -> Path:
    """The result store that belongs to a session file: `arm.toml` -> `arm.sqlite`."""
    return Path(session_path).with_suffix(".sqlite")


def software_versions() -> dict[str, str]:
    """Versions of Python and the packages that decide a run's numbers."""
    versions = {"python": platform.python_version()}
    for package in ("codesign-tui", "casadi", "pin", "numpy"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = "not installed"
    return versions


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def open_store(
    path: str | os.PathLike[str], *, busy_timeout: float = BUSY_TIMEOUT_S
) -> ResultStore:
    """Open (creating if absent) the result store at `path`; see `ResultStore`."""
    return ResultStore(path, busy_timeout=busy_timeout)


class ResultStore:
    """A session's run history in SQLite. Use as a context manager; safe across threads.

    Raises:
        StoreError: On open, the file is not a database, was written by a newer codesign-tui,
            misses tables, or is locked; later, a write found the store locked beyond
            `busy_timeout` or the store is damaged.
    """

    def __init__(self, path: str | os.PathLike[str], *, busy_timeout: float = BUSY_TIMEOUT_S):
        self.path = Path(path).expanduser().absolute()
        self._lock = threading.RLock()
        self._hostname = socket.gethostname()
        try:
            self._db = sqlite3.connect(
                self.path, timeout=busy_timeout, isolation_level=None, check_same_thread=False
            )
        except sqlite3.Error as error:
            raise StoreError(
                f"{self.path}: cannot open result store: {error}",
                hint="check that the folder exists and is writable",
            ) from None
        try:
            with self._errors():
                self._db.execute(f"PRAGMA busy_timeout = {int(busy_timeout * 1000)}")
                self._check_or_create()
                self._db.execute("PRAGMA journal_mode = WAL")
                self._db.execute("PRAGMA synchronous = NORMAL")
                self._db.execute("PRAGMA foreign_keys = ON")
                self._mark_interrupted()
        except BaseException:
            self._db.close()
            raise

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection (idempotent)."""
        with self._lock:
            self._db.close()

    def _errors(self) -> AbstractContextManager[None]:
        return sqlite_errors(self.path)

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        """One write transaction, taking the write lock up front (BEGIN IMMEDIATE)."""
        with self._lock, self._errors():
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield self._db
            except BaseException:
                self._db.execute("ROLLBACK")
                raise
            self._db.execute("COMMIT")

    def _header(self) -> tuple[int, int, set[str]]:
        application_id = self._db.execute("PRAGMA application_id").fetchone()[0]
        version = self._db.execute("PRAGMA user_version").fetchone()[0]
        rows = self._db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
        return application_id, version, {row[0] for row in rows}

    def _check_or_create(self) -> None:
        """Validate an existing store (migrating an older one), or lay out the schema in a new,
        empty file."""
        application_id, version, tables = self._header()
        if version == 0 and not tables:
            with self._transaction() as db:
                application_id, version, tables = self._header()
                if version == 0 and not tables:
                    create_schema(db)
                    return
        check_header(self.path, application_id, version, tables)
        if version < STORE_VERSION:
            with self._transaction() as db:
                migrate(db)

    def _mark_interrupted(self) -> None:
        """Mark `interrupted` the runs whose process on this host has died (see module doc)."""
        sql = "SELECT id, pid, pid_started FROM runs WHERE status = 'running' AND hostname = ?"
        with self._lock:
            rows = self._db.execute(sql, (self._hostname,)).fetchall()
        dead = [(run_id,) for run_id, pid, marker in rows if not process_alive(pid, marker)]
        if dead:
            with self._transaction() as db:
                db.executemany(
                    "UPDATE runs SET status = 'interrupted' WHERE id = ? AND status = 'running'",
                    dead,
                )

    def start_run(
        self, spec_text: str, session_name: str, versions: Mapping[str, str] | None = None
    ) -> int:
        """Record a new run in state `running` and return its id.

        Args:
            spec_text: The session's TOML text as run (a snapshot, so reruns are reproducible).
            session_name: The session's `name`.
            versions: Software versions (default: `software_versions()`).
        """
        pid = os.getpid()
        values = (
            session_name,
            spec_text,
            _now(),
            json.dumps(dict(versions or software_versions())),
            self._hostname,
            pid,
            start_marker(pid),
        )
        with self._transaction() as db:
            cursor = db.execute(
                "INSERT INTO runs (session_name, spec_toml, started_at, status, versions_json,"
                " hostname, pid, pid_started) VALUES (?, ?, ?, 'running', ?, ?, ?, ?)",
                values,
            )
            return int(cursor.lastrowid or 0)

    def record_iterations(
        self, run_id: int, stage: str, reports: Iterable[IterationReport]
    ) -> None:
        """Append a batch of solver iterations to a stage's log, in one transaction.

        Args:
            run_id: The run.
            stage: Stage name (e.g. "codesign").
            reports: The solver's iteration reports, in order.
        """
        values = [(run_id, stage, *iteration_values(report)) for report in reports]
        if not values:
            return
        with self._transaction() as db:
            db.executemany(
                "INSERT INTO iterations (run_id, stage, k, objective, inf_pr, inf_du, mu,"
                " alpha_pr, elapsed, solver) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                values,
            )

    def iteration_buffer(self, run_id: int, stage: str, *, batch_size: int = 50) -> IterationBuffer:
        """A solver callback that logs iterations to this stage in batches (see IterationBuffer)."""
        return IterationBuffer(
            lambda rows: self.record_iterations(run_id, stage, rows), batch_size=batch_size
        )

    def finish_stage(
        self,
        run_id: int,
        stage: str,
        status: str,
        wall_s: float,
        iterations: int,
        summary: Mapping[str, Any],
        arrays: Mapping[str, npt.ArrayLike] | None = None,
    ) -> None:
        """Store a finished stage with its summary and arrays, all in one transaction.

        Args:
            run_id: The run.
            stage: Stage name, unique within the run (codesign, compare, select, simulate, bom).
            status: The stage's outcome in the engine's words (e.g. "converged", "max_iter").
            wall_s: Wall time the stage took, s.
            iterations: Solver iterations the stage took.
            summary: JSON-serialisable numbers and text (numpy scalars and arrays are converted).
            arrays: Numeric arrays by key (any shape, numeric or boolean dtype).
        """
        finished = datetime.now(UTC)
        started = datetime.fromtimestamp(finished.timestamp() - float(wall_s), UTC)
        times = [moment.isoformat(timespec="milliseconds") for moment in (started, finished)]
        summary_json = json.dumps(dict(summary), default=json_default)
        row = (run_id, stage, str(status), *times, float(wall_s), int(iterations), summary_json)
        blobs = [encode_array(run_id, stage, key, value) for key, value in (arrays or {}).items()]
        with self._transaction() as db:
            self._require_run(db, run_id)
            sql = "SELECT 1 FROM stages WHERE run_id = ? AND stage = ?"
            if db.execute(sql, (run_id, stage)).fetchone():
                raise StoreError(f"{self.path}: run {run_id} already has a stage {stage!r}")
            db.execute(
                "INSERT INTO stages (run_id, stage, status, started_at, finished_at, wall_s,"
                " iterations, summary_json) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                row,
            )
            db.executemany(
                "INSERT INTO arrays (run_id, stage, key, dtype, shape_json, data)"
                " VALUES (?, ?, ?, ?, ?, ?)",
                blobs,
            )

    def add_file(self, run_id: int, name: str, text: str) -> None:
        """Attach a text file (e.g. `bom.csv`) to a run, replacing one of the same name."""
        with self._transaction() as db:
            self._require_run(db, run_id)
            db.execute(
                "INSERT INTO files (run_id, name, text) VALUES (?, ?, ?)"
                " ON CONFLICT (run_id, name) DO UPDATE SET text = excluded.text",
                (run_id, name, text),
            )

    def set_note(self, run_id: int, note: str) -> None:
        """Replace a run's free-text note."""
        with self._transaction() as db:
            self._require_run(db, run_id)
            db.execute("UPDATE runs SET note = ? WHERE id = ?", (note, run_id))

    def finish_run(self, run_id: int, status: RunStatus | str) -> None:
        """Close a run as finished, failed, cancelled or interrupted."""
        final = RunStatus(status)
        if final is RunStatus.RUNNING:
            raise ValueError("finish_run needs a final status, not 'running'")
        with self._transaction() as db:
            self._require_run(db, run_id)
            db.execute(
                "UPDATE runs SET status = ?, finished_at = ? WHERE id = ?",
                (final.value, _now(), run_id),
            )

    def close_runs_of(self, pid: int, marker: str | None, status: RunStatus) -> list[int]:
        """Close as `status` the open runs that process `pid` (start time `marker`) of this host
        started and that it could not close itself (it was ended); returns their ids."""
        sql = (
            "SELECT id FROM runs WHERE status IN ('running', 'interrupted') AND hostname = ?"
            " AND pid = ? AND pid_started IS ?"
        )
        ids = [int(row[0]) for row in self._query(sql, (self._hostname, pid, marker))]
        for run_id in ids:
            self.finish_run(run_id, status)
        return ids

    def delete_run(self, run_id: int) -> None:
        """Remove a run and everything recorded for it."""
        with self._transaction() as db:
            db.execute("DELETE FROM runs WHERE id = ?", (run_id,))

    def _require_run(self, db: sqlite3.Connection, run_id: int) -> None:
        if db.execute("SELECT 1 FROM runs WHERE id = ?", (run_id,)).fetchone() is None:
            raise StoreError(f"{self.path}: no run with id {run_id}")

    def _query(self, sql: str, parameters: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
        with self._lock, self._errors():
            return self._db.execute(sql, parameters).fetchall()

    def list_runs(self) -> list[RunInfo]:
        """Every run, oldest first."""
        rows = self._query(f"SELECT {RunInfo.COLUMNS} FROM runs ORDER BY id")
        return [RunInfo.from_row(row) for row in rows]

    def session_texts(self) -> dict[int, str]:
        """The session TOML text every run was started with, by run id."""
        return {int(i): text for i, text in self._query("SELECT id, spec_toml FROM runs")}

    @contextmanager
    def _snapshot(self) -> Iterator[None]:
        """A read transaction, so several queries see one consistent state."""
        with self._lock, self._errors():
            self._db.execute("BEGIN")
            try:
                yield
            finally:
                self._db.execute("COMMIT")

    def load_run(self, run_id: int, *, arrays: bool = True) -> StoredRun:
        """Everything recorded for one run.

        Args:
            run_id: The run.
            arrays: Load the stages' arrays too (False: `StageRecord.arrays` is empty; fetch
                single arrays with `load_array`).
        """
        with self._snapshot():
            sql = f"SELECT {RunInfo.COLUMNS}, spec_toml FROM runs WHERE id = ?"
            found = self._query(sql, (run_id,))
            if not found:
                raise StoreError(f"{self.path}: no run with id {run_id}")
            files = self._query(
                "SELECT name, text FROM files WHERE run_id = ? ORDER BY name", (run_id,)
            )
            return StoredRun(
                info=RunInfo.from_row(found[0][:-1]),
                spec_toml=found[0][-1],
                stages=self._stages(run_id, arrays),
                files=dict(files),
                iterations=self._iterations(run_id),
            )

    def _stages(self, run_id: int, arrays: bool) -> tuple[StageRecord, ...]:
        rows = self._query(
            "SELECT stage, status, started_at, finished_at, wall_s, iterations, summary_json"
            " FROM stages WHERE run_id = ? ORDER BY rowid",
            (run_id,),
        )
        loaded: dict[str, dict[str, npt.NDArray[Any]]] = {row[0]: {} for row in rows}
        if arrays:
            sql = "SELECT stage, key, dtype, shape_json, data FROM arrays WHERE run_id = ?"
            for stage, key, dtype, shape, data in self._query(sql, (run_id,)):
                loaded[stage][key] = decode_array(dtype, shape, data)
        return tuple(StageRecord.from_row(row, loaded[row[0]]) for row in rows)

    def _iterations(self, run_id: int) -> dict[str, tuple[IterationReport, ...]]:
        log: dict[str, list[IterationReport]] = {}
        for stage, *values in self._query(
            "SELECT stage, k, objective, inf_pr, inf_du, mu, alpha_pr, elapsed, solver"
            " FROM iterations WHERE run_id = ? ORDER BY rowid",
            (run_id,),
        ):
            log.setdefault(stage, []).append(iteration_from_values(values))
        return {stage: tuple(rows) for stage, rows in log.items()}

    def load_array(self, run_id: int, stage: str, key: str) -> npt.NDArray[Any]:
        """One stored array."""
        found = self._query(
            "SELECT dtype, shape_json, data FROM arrays WHERE run_id = ? AND stage = ? AND key = ?",
            (run_id, stage, key),
        )
        if not found:
            raise StoreError(f"{self.path}: run {run_id} has no array {stage}/{key}")
        return decode_array(*found[0])

    def integrity_check(self) -> str:
        """SQLite's own consistency check: "ok" when the file is sound."""
        return "; ".join(row[0] for row in self._query("PRAGMA integrity_check"))
