"""A result store written by the version 1 schema (before `iterations.solver`) still opens:
it is migrated in place, keeps its runs and logs, and logs the solver from then on."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from codesign.ocp.results import IterationReport
from sessions import RunStatus, open_store
from sessions.store_schema import APPLICATION_ID, STORE_VERSION

# The version 1 statements verbatim (sessions/store_schema.py at 56722fd; the status CHECK
# spelled out and wrapped), not today's schema with a column dropped: the file must look
# exactly like one an old release wrote.
VERSION_1_SCHEMA = (
    """CREATE TABLE IF NOT EXISTS runs (
        id INTEGER PRIMARY KEY,
        session_name TEXT NOT NULL,
        spec_toml TEXT NOT NULL,
        started_at TEXT NOT NULL,
        finished_at TEXT,
        status TEXT NOT NULL
            CHECK (status IN ('running', 'finished', 'failed', 'cancelled', 'interrupted')),
        versions_json TEXT NOT NULL,
        note TEXT NOT NULL DEFAULT '',
        hostname TEXT NOT NULL,
        pid INTEGER NOT NULL,
        pid_started TEXT
    )""",
    """CREATE TABLE IF NOT EXISTS stages (
        run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
        stage TEXT NOT NULL,
        status TEXT NOT NULL,
        started_at TEXT NOT NULL,
        finished_at TEXT NOT NULL,
        wall_s REAL NOT NULL,
        iterations INTEGER NOT NULL,
        summary_json TEXT NOT NULL,
        PRIMARY KEY (run_id, stage)
    )""",
    """CREATE TABLE IF NOT EXISTS iterations (
        run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
        stage TEXT NOT NULL,
        k INTEGER NOT NULL,
        objective REAL,
        inf_pr REAL,
        inf_du REAL,
        mu REAL,
        alpha_pr REAL,
        elapsed REAL
    )""",
    "CREATE INDEX IF NOT EXISTS iterations_by_stage ON iterations (run_id, stage)",
    """CREATE TABLE IF NOT EXISTS arrays (
        run_id INTEGER NOT NULL,
        stage TEXT NOT NULL,
        key TEXT NOT NULL,
        dtype TEXT NOT NULL,
        shape_json TEXT NOT NULL,
        data BLOB NOT NULL,
        PRIMARY KEY (run_id, stage, key),
        FOREIGN KEY (run_id, stage) REFERENCES stages (run_id, stage) ON DELETE CASCADE
    )""",
    """CREATE TABLE IF NOT EXISTS files (
        run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
        name TEXT NOT NULL,
        text TEXT NOT NULL,
        PRIMARY KEY (run_id, name)
    )""",
)

TABLES = ("runs", "stages", "iterations", "arrays", "files")


def write_version_1_store(path: Path) -> None:
    """A finished run with a two-iteration log, written the way version 1 wrote it."""
    with sqlite3.connect(path, isolation_level=None) as db:
        for statement in VERSION_1_SCHEMA:
            db.execute(statement)
        db.execute(f"PRAGMA application_id = {APPLICATION_ID}")
        db.execute("PRAGMA user_version = 1")
        db.execute(
            "INSERT INTO runs (session_name, spec_toml, started_at, finished_at, status,"
            " versions_json, hostname, pid, pid_started) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
            ("old", 'name = "old"\n', "2026-01-01T00:00:00.000+00:00",
             "2026-01-01T00:00:09.000+00:00", "finished", "{}", "elsewhere", 1, None),
        )  # fmt: skip
        db.executemany(
            "INSERT INTO iterations (run_id, stage, k, objective, inf_pr, inf_du, mu,"
            " alpha_pr, elapsed) VALUES (1, 'codesign', ?, ?, ?, ?, ?, ?, ?)",
            [(0, 3.0, 0.1, 0.2, 0.1, 0.0, 0.01), (1, 2.0, 0.01, 0.02, 0.01, 1.0, 0.02)],
        )
    db.close()


def iteration_columns(path: Path) -> list[str]:
    with sqlite3.connect(path) as db:
        columns = [row[1] for row in db.execute("PRAGMA table_info(iterations)")]
    db.close()
    return columns


def test_a_version_1_store_opens_and_is_migrated(tmp_path: Path) -> None:
    path = tmp_path / "old.sqlite"
    write_version_1_store(path)
    assert "solver" not in iteration_columns(path)
    with open_store(path) as store:
        (info,) = store.list_runs()
        old = store.load_run(info.run_id).iterations["codesign"]
        store.record_iterations(
            info.run_id, "simulate", [IterationReport(0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.5, "ipopt")]
        )
        assert store.integrity_check() == "ok"
    assert info.status is RunStatus.FINISHED and info.session_name == "old"
    assert old == (  # the numbers kept; who made them was never written: ""
        IterationReport(0, 3.0, 0.1, 0.2, 0.1, 0.0, 0.01),
        IterationReport(1, 2.0, 0.01, 0.02, 0.01, 1.0, 0.02),
    )
    assert iteration_columns(path)[-1] == "solver"
    with sqlite3.connect(path) as db:
        assert db.execute("PRAGMA user_version").fetchone()[0] == STORE_VERSION
    db.close()
    with open_store(path) as store:  # opened again: already migrated, nothing to do
        (logged,) = store.load_run(info.run_id).iterations["simulate"]
    assert logged.solver == "ipopt"
