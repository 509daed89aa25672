"""Built fatrop solvers kept on disk, one per problem shape, so a later process loads, not builds.

CasADi's fatrop interface sets itself up in time quadratic in the number of stages (it writes
each stage block into a sparse pattern one slice at a time: 7 s of CPU at 50 tasks, 26 s at
100). A solver saved with `Function.serialize` loads without repeating it. The file holds the
whole MX graph with its index vectors (1.4 MB per task at N_p 35), so it is compressed (zlib,
about 16x) and the folder is bounded: at most `MAX_FILES` files and `MAX_BYTES` in all, the
least recently used removed first.

A solver is saved only when everything in it is compiled C (stage functions and the probe):
those are loaded from their libraries in the cache directory, whose names (content hashes) are
part of the saved graph and of the key. The key also covers the layout, the solver options,
CasADi's version and the source of the modules that assemble the NLP, so a change to any of
them builds afresh. A file that cannot be read or loaded is removed and the solver is built.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import tempfile
import time
import zlib
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

from codesign.solvers.native import cache_directory

FOLDER = "solvers"
"""Sub-folder of the cache directory."""
MAX_FILES = 32
"""Saved shapes kept: an N_t study alone makes 7, and the default run's 50-task solver (6 MB)
should survive a few studies; `MAX_BYTES` is the bound that matters for large shapes."""
MAX_BYTES = 400_000_000
SCRATCH_STALE_S = 3600.0
"""A scratch file this old belongs to a process killed while saving or loading; removed."""
SUFFIX = ".casadi.z"
FORMAT = "serialize-1"
"""What a file holds, part of the key: zlib of `Function.serialize()` text (before: of the file
`Function.save` wrote, which a full disk truncated without an error)."""
COMPRESSION = 1
"""zlib level: 1 compressed the 95 MB of a 50-task solver (dense stage blocks then; 71 MB now)
to 6 MB in about 0.4 s; 6 to 5.4 MB in three times that."""

_log = logging.getLogger(__name__)


def solver_key(parts: Sequence[object], sources: Sequence[Path]) -> str:
    """A file-name-safe key from the shape's description and the assembling modules' source."""
    digest = hashlib.sha256(f"{ca.__version__} {FORMAT}".encode())
    for part in parts:
        digest.update(repr(part).encode())
    for source in sources:
        digest.update(source.read_bytes())
    return digest.hexdigest()[:24]


def _path(key: str) -> Path:
    return cache_directory() / FOLDER / f"fatrop_{key}{SUFFIX}"


def load(key: str) -> ca.Function | None:
    """The solver saved under `key`, or None (not saved, or unreadable: then removed).

    Read and deserialised in memory: a full disk cannot make a good file look bad.
    """
    path = _path(key)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as error:  # unreadable now (permissions, I/O): kept, built this once
        _log.debug("cannot read saved solver %s: %s", path, error)
        return None
    try:
        solver = ca.Function.deserialize(zlib.decompress(data).decode("ascii"))
    except (zlib.error, UnicodeDecodeError, RuntimeError) as error:  # damaged, or a library
        _log.debug("dropping saved solver %s that does not load: %s", path, error)  # it names
        path.unlink(missing_ok=True)  # is gone
        return None
    # Recently used; another process bounding the shared folder may have removed the file
    # since it was read (seen in the test suite run beside other sessions), and the solver
    # loaded is good anyway.
    with contextlib.suppress(OSError):
        os.utime(path)
    return solver


def save(key: str, solver: ca.Function) -> None:
    """Save `solver` under `key` (atomically), then bound the folder. Failures are ignored:
    the cache only saves time.

    Serialised in memory and written by Python (temporary file, fsync, rename), so a full disk
    raises and leaves the folder as it was: CasADi's own `Function.save` writes through a C++
    stream that fails silently, and its truncated file would be renamed into place.
    """
    path = _path(key)
    try:
        data = zlib.compress(solver.serialize().encode("ascii"), COMPRESSION)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_bytes_atomically(path, data)
    except (OSError, RuntimeError, UnicodeEncodeError) as error:
        _log.debug("could not save solver %s: %s", path, error)
        return
    prune(path.parent)


def write_bytes_atomically(path: Path, data: bytes) -> None:
    """`data` in `path`, whole or not at all (the temporary file is removed on failure)."""
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=".scratch-")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def prune(folder: Path, max_files: int = MAX_FILES, max_bytes: int = MAX_BYTES) -> list[Path]:
    """Remove the least recently used saved solvers beyond the bounds; return those removed."""
    now = time.time()
    for scratch in folder.glob(".scratch-*"):
        with contextlib.suppress(OSError):
            if now - scratch.stat().st_mtime > SCRATCH_STALE_S:
                scratch.unlink()
    entries = []
    for path in folder.glob(f"*{SUFFIX}"):
        try:
            status = path.stat()
        except OSError:
            continue
        entries.append((status.st_mtime, status.st_size, path))
    entries.sort(reverse=True)  # newest first
    kept_bytes, removed = 0, []
    for index, (_, size, path) in enumerate(entries):
        kept_bytes += size
        if index >= max_files or kept_bytes > max_bytes:
            path.unlink(missing_ok=True)
            removed.append(path)
    return removed
