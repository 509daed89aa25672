"""The result store's errors: sqlite3's exceptions as one-line `StoreError`s naming the file,
and the header check that refuses a file which is not a (readable) codesign-tui store."""

from __future__ import annotations

import shutil
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from sessions.errors import StoreError
from sessions.store_schema import APPLICATION_ID, STORE_VERSION, TABLES


@contextmanager
def sqlite_errors(path: Path) -> Iterator[None]:
    """Turn sqlite3 errors into one-line `StoreError`s naming the file."""
    try:
        yield
    except sqlite3.OperationalError as error:
        text = str(error)
        if "locked" in text or "busy" in text:
            raise StoreError(
                f"{path}: store is locked by another process; wait or close it"
            ) from None
        raise StoreError(f"{path}: result store error: {text}", hint=_space_hint(path)) from None
    except sqlite3.IntegrityError as error:
        raise StoreError(f"{path}: rejected by the store: {error}") from None
    except sqlite3.DatabaseError as error:
        text = str(error)
        if "not a database" in text:
            raise StoreError(
                f"{path}: file is not a database",
                hint="it is not a codesign-tui result store; move it away",
            ) from None
        raise StoreError(
            f"{path}: result store is damaged: {text}",
            hint="move the file away; codesign-tui will start a new store",
        ) from None


LOW_SPACE_BYTES = 1_000_000
"""Free space below which a failed store write is put down to a full file system (SQLite says
"database or disk is full", or only "disk I/O error" when its shared-memory file cannot grow)."""


def _space_hint(path: Path) -> str:
    """What to do when a store write failed on a (nearly) full file system; else nothing."""
    try:
        free = shutil.disk_usage(path.parent).free
    except OSError:
        return ""
    if free >= LOW_SPACE_BYTES:
        return ""
    return (
        f"its file system has {free // 1024} kB free: free some space; the runs stored "
        "before are kept"
    )


def check_header(path: Path, application_id: int, version: int, tables: set[str]) -> None:
    """Refuse a file that is not a codesign-tui store, is newer, or misses tables."""
    if application_id != APPLICATION_ID:
        raise StoreError(
            f"{path}: not a codesign-tui result store (another program's database)",
            hint="move it away or choose another file",
        )
    if version > STORE_VERSION:
        raise StoreError(
            f"{path}: store version {version} was written by a newer codesign-tui "
            f"(this one reads up to {STORE_VERSION}); upgrade",
            hint="upgrade codesign-tui to read this store",
        )
    missing = sorted(set(TABLES) - tables)
    if missing:
        raise StoreError(
            f"{path}: result store is corrupt: missing tables {', '.join(missing)}",
            hint="move the file away; codesign-tui will not rewrite it",
        )
