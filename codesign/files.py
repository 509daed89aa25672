"""Writing a text file so that a reader, a crash or a power cut never leaves half of it.

Every file the project writes for a user (session TOML, summary.json, ranking.csv, bom.csv, study
CSVs) goes through `write_text_atomically`; each caller turns the `OSError` into its own
one-line error naming the file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

NEW_FILE_MODE = 0o644
"""Permissions of a file that did not exist before (an existing one keeps its own)."""


def write_text_atomically(path: str | os.PathLike[str], text: str) -> Path:
    """Write `text` (UTF-8, newlines as given) to `path`: old file or new one, never half.

    A temporary file in the same folder is written, flushed and fsynced, then renamed over
    `path`, and the folder is fsynced so the rename itself survives a power cut.

    Returns:
        The path written.

    Raises:
        OSError: The folder or the file cannot be written (the temporary file is removed).
    """
    target = Path(path)
    mode = target.stat().st_mode & 0o777 if target.exists() else NEW_FILE_MODE
    folder = target.parent
    handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, mode)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    _sync_folder(folder)
    return target


def _sync_folder(folder: Path) -> None:
    """Make a rename in `folder` durable (POSIX; Windows has no directory handles to sync)."""
    if not hasattr(os, "O_DIRECTORY"):
        return
    descriptor = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(descriptor)
    finally:
        os.close(descriptor)
