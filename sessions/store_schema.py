"""The result store's SQLite schema (version `STORE_VERSION`, kept in `PRAGMA user_version`)."""

from __future__ import annotations

STORE_VERSION = 1
"""Layout version written to `PRAGMA user_version`; a newer store is refused, never rewritten."""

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
