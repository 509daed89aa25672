"""Writing a text file so that a reader, a crash or a power cut never leaves half of it.

Every file the project writes for a user (session TOML, summary.json, ranking.csv, bom.csv, study
CSVs) goes through `write_text_atomically` (`write_texts_atomically` for files that belong
together); each caller turns the `OSError` into its own one-line error naming the file.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Mapping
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
    return write_texts_atomically({Path(path): text})[0]


def write_texts_atomically(files: Mapping[Path, str]) -> tuple[Path, ...]:
    """Write several files so that they are replaced together or not at all.

    Every text goes to a temporary file beside its target first (written, flushed, fsynced);
    only when all are on disk are they renamed over their targets, one after another, and the
    folders fsynced. A full disk, a quota or ``ulimit -f`` therefore fails before any target is
    touched: the old files stay, as the consistent set they were. (A rename needs no new data
    blocks, so the renames do not fail for want of space.)

    Returns:
        The paths written, in the order given.

    Raises:
        OSError: A folder or a file cannot be written; its `filename` is the target that
            failed. Every temporary file is removed and no target has changed.
    """
    staged: list[tuple[Path, str]] = []
    try:
        for target, text in files.items():
            try:
                staged.append((target, _staged(target, text)))
            except OSError as error:
                error.filename = str(target)
                raise
        for target, temporary in staged:
            os.replace(temporary, target)
    except BaseException:
        for _, temporary in staged:
            Path(temporary).unlink(missing_ok=True)
        raise
    for folder in dict.fromkeys(target.parent for target in files):
        _sync_folder(folder)
    return tuple(files)


def _staged(target: Path, text: str) -> str:
    """`text` in a new temporary file beside `target`, on disk, with the target's permissions."""
    mode = target.stat().st_mode & 0o777 if target.exists() else NEW_FILE_MODE
    handle, temporary = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"
    )
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, mode)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return temporary


def _sync_folder(folder: Path) -> None:
    """Make a rename in `folder` durable (POSIX; Windows has no directory handles to sync)."""
    if not hasattr(os, "O_DIRECTORY"):
        return
    descriptor = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(descriptor)
    finally:
        os.close(descriptor)


class FileRefused(ValueError):
    """A path that is not a regular file of bounded size (the reason is the message)."""


def _kind(mode: int) -> str:
    """What a non-regular file is, for a message."""
    for test, name in (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def read_text_bounded(path: str | os.PathLike[str], max_bytes: int) -> str:
    """The UTF-8 text of `path`, refused unless it is a regular file of at most `max_bytes`.

    A FIFO is refused before it is opened (opening one waits for a writer) and a device such as
    /dev/zero is never read (it has no end); the size is checked again on the open file, and at
    most `max_bytes + 1` bytes are read, so a file replaced or growing meanwhile costs nothing.

    Raises:
        FileRefused: Not a regular file, or larger than `max_bytes`.
        OSError: Missing or unreadable.
        UnicodeDecodeError: Not UTF-8.
    """
    status = os.stat(path)
    if not stat.S_ISREG(status.st_mode):
        raise FileRefused(f"is {_kind(status.st_mode)}, not a regular file")
    descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    with os.fdopen(descriptor, "rb") as stream:
        opened = os.fstat(stream.fileno())
        if not stat.S_ISREG(opened.st_mode):
            raise FileRefused(f"is {_kind(opened.st_mode)}, not a regular file")
        data = stream.read(max_bytes + 1)
    if max(len(data), opened.st_size) > max_bytes:
        raise FileRefused(f"is larger than the {max_bytes / 1e6:g} MB limit")
    return data.decode("utf-8-sig")  # a byte-order mark, as some editors write, is dropped
