"""Copying a session's result store, for "Save as": the runs go with the session.

A session's runs live next to its file (`store_path_for`), so saving it under another name
would otherwise leave them behind and the History view empty. SQLite's online backup copies a
consistent state even while a run writes into the source; the copy is made under a temporary
name and renamed, so a half copy is never taken for a store.
"""

from __future__ import annotations

import os
import sqlite3
import tempfile
from pathlib import Path

from codesign.files import NEW_FILE_MODE
from sessions.errors import StoreError
from sessions.store import open_store


def copy_store(source: Path, target: Path) -> int:
    """Copy the store at `source` to `target` (which must not exist); returns its run count.

    Raises:
        StoreError: `source` is not a usable store, or `target` cannot be written.
    """
    with open_store(source) as store:  # checks the source and marks dead runs interrupted
        runs = len(store.list_runs())
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.")
    os.close(handle)
    try:
        with sqlite3.connect(source) as reading, sqlite3.connect(temporary) as writing:
            reading.backup(writing)
        reading.close()
        writing.close()
        os.chmod(temporary, NEW_FILE_MODE)
        os.replace(temporary, target)
    except (OSError, sqlite3.Error) as error:
        Path(temporary).unlink(missing_ok=True)
        raise StoreError(
            f"{target}: cannot copy the result store from {source}: {error}",
            hint="check that the folder is writable; the session itself was saved",
        ) from None
    return runs
