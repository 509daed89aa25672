"""The result store's SQLite schema (version `STORE_VERSION`, kept in `PRAGMA user_version`),
and the migrations that bring an older store up to it (`MIGRATIONS`)."""

from __future__ import annotations

import sqlite3

STORE_VERSION = 2
"""Layout version written to `PRAGMA user_version`; a newer store is refused, never rewritten,
an older one is migrated on open (`MIGRATIONS`). 2: `iterations.solver`."""

APPLICATION_ID = 0x43445455
"""`PRAGMA application_id` of a codesign-tui store ("CDTU"), to tell it from other databases."""

RUN_STATUSES = ("running", "finished", "failed", "cancelled", "interrupted")

SCHEMA_SQL = (
    f"""CREATE TABLE IF NOT EXISTS runs (
        id INTEGER PRIMARY KEY,
        session_name TEXT NOT NULL,
        spec_toml TEXT NOT NULL,
        started_at TEXT NOT NULL,
        finished_at TEXT,
        status TEXT NOT NULL CHECK (status IN {RUN_STATUSES!r}),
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
        elapsed REAL,
        solver TEXT NOT NULL DEFAULT ''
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

MIGRATIONS: dict[int, tuple[str, ...]] = {
    1: ("ALTER TABLE iterations ADD COLUMN solver TEXT NOT NULL DEFAULT ''",),
}
"""The statements that take a store from version v to v + 1. Version 1 logged an iteration's
numbers only: its rows read back with `solver` "" (not known)."""


def create_schema(db: sqlite3.Connection) -> None:
    """Lay out the current schema in an empty file (inside the caller's transaction)."""
    for statement in SCHEMA_SQL:
        db.execute(statement)
    db.execute(f"PRAGMA application_id = {APPLICATION_ID}")
    db.execute(f"PRAGMA user_version = {STORE_VERSION}")


def migrate(db: sqlite3.Connection) -> None:
    """Bring an older store up to `STORE_VERSION` (inside the caller's write transaction); the
    version is read again here, under the write lock, as another process may have done it."""
    version = db.execute("PRAGMA user_version").fetchone()[0]
    for step in range(version, STORE_VERSION):
        for statement in MIGRATIONS[step]:
            db.execute(statement)
    db.execute(f"PRAGMA user_version = {STORE_VERSION}")
