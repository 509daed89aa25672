"""The batch run's output folder: created, checked writable, and claimed by one run at a time.

A batch run holds an exclusive lock on ``<out>/.codesign-tui.lock`` (`claimed_output_folder`)
from before its first stage until its files are written, so two runs cannot mix their files in
one folder: the second fails at once, naming the folder and the pid of the run holding it. Runs
one after another overwrite the files, as the folder holds the latest run. The lock file stays
(deleting it would let a third run lock a fresh file while the second still holds the old one).
"""

from __future__ import annotations

import errno
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from codesign.errors import CodesignError

try:
    import fcntl
except ImportError:  # Windows: no flock, so no guard against a second run
    fcntl = None  # type: ignore[assignment]

LOCK_FILE = ".codesign-tui.lock"
"""Held (flock) by the batch run writing into the folder; its text is that run's pid."""
OUT_HINT = "choose a writable folder with --out"
FULL_DISK = frozenset(
    getattr(errno, name) for name in ("ENOSPC", "EDQUOT", "EFBIG") if hasattr(errno, name)
)
"""Errors that mean the file system (or a quota, or ``ulimit -f``) has no room."""


def out_hint(error: OSError) -> str:
    """What to do when the output folder cannot take a file."""
    if error.errno in FULL_DISK:
        return "free space on its file system, or choose a folder elsewhere with --out"
    return OUT_HINT


def ensure_folder(folder: Path) -> None:
    """Create `folder` (and its parents) if missing.

    Raises:
        CodesignError: It cannot be created, or exists and is not a folder.
    """
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise CodesignError(
            f"{folder}: cannot create the output folder ({error.strerror or error})",
            hint=OUT_HINT,
        ) from None


@contextmanager
def claimed_output_folder(folder: Path | None) -> Iterator[None]:
    """Make sure `folder` can take the run's files, and keep other runs out until exit.

    Checked before the first stage, so a bad ``--out`` costs nothing and stores nothing.
    ``None`` (no ``--out``) claims nothing.

    Raises:
        CodesignError: The folder cannot be created or written, or another run holds it.
    """
    if folder is None:
        yield
        return
    ensure_folder(folder)
    check_writable(folder)
    with _folder_lock(folder):
        yield


PROBE_BYTES = 4096
"""Written (and synced) into the probe file: a file system with not even one block free is
refused before the run, not after it."""


def check_writable(folder: Path) -> None:
    """Write, sync and remove a probe file in `folder` (permission bits do not stop root; this
    does; and an empty file would still be created on a full disk, `PROBE_BYTES` are not).

    Raises:
        CodesignError: The probe cannot be created or written.
    """
    probe = None
    try:
        handle, probe = tempfile.mkstemp(dir=folder, prefix=".codesign-tui-probe.")
        with os.fdopen(handle, "wb") as stream:
            stream.write(b"\0" * PROBE_BYTES)
            stream.flush()
            os.fsync(stream.fileno())
    except OSError as error:
        raise CodesignError(
            f"{folder}: the output folder is not writable ({error.strerror or error})",
            hint=out_hint(error),
        ) from None
    finally:
        if probe is not None:
            Path(probe).unlink(missing_ok=True)


@contextmanager
def _folder_lock(folder: Path) -> Iterator[None]:
    """Hold an exclusive flock on the folder's `LOCK_FILE`; fail at once if another run has it."""
    path = folder / LOCK_FILE
    try:
        descriptor = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as error:
        message = f"{path}: cannot create the run lock ({error.strerror or error})"
        raise CodesignError(message, hint=out_hint(error)) from None
    try:
        if fcntl is not None:
            try:
                fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise CodesignError(
                    f"{folder}: another batch run ({_holder(descriptor)}) is writing into this "
                    "output folder",
                    hint="wait for it to finish, or choose another folder with --out",
                ) from None
        try:
            os.ftruncate(descriptor, 0)
            os.write(descriptor, f"{os.getpid()}\n".encode())
        except OSError as error:  # e.g. the disk filled since the probe
            message = f"{path}: cannot write the run lock ({error.strerror or error})"
            raise CodesignError(message, hint=out_hint(error)) from None
        yield
    finally:
        os.close(descriptor)  # releases the flock


def _holder(descriptor: int) -> str:
    """``pid 1234``, as the holding run wrote it into the lock file."""
    text = os.pread(descriptor, 32, 0).decode(errors="replace").strip()
    return f"pid {text}" if text.isdigit() else "pid unknown"
