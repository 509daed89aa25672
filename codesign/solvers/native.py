"""Small CasADi functions compiled to C once per machine, with the SX originals as fallback.

The stage functions (`codesign.solvers.fatrop.stage_functions`) are evaluated tens of thousands
of times per co-design; CasADi's SX virtual machine runs them several times slower than the same
code compiled. The generated C source is hashed, so a shared library is built once per distinct
function set (robot, actuation model, smoothing) and reused by every later process from the
cache directory. No compiler, or `CODESIGN_NATIVE=0`, means the SX functions are used as they
are: same numbers, slower. A compile that fails is said once per process, as a warning on the
``codesign.solvers.native`` logger (`fallback_notices` turns it into a progress line).

Each compile works in its own scratch folder in the cache directory and renames the finished
library into place, so a reader never loads half a library. Processes that want the same
library at once (a pool's workers) take turns on ``<library>.lock``: one compiles, the others
wait and load what it built. A compile that was killed leaves
its scratch folder behind; the next compile removes it (`sweep_stale_scratch`). The folder is
bounded: a library used is touched, and after each compile the least recently used libraries
beyond `MAX_LIBRARIES` or `MAX_LIBRARY_BYTES` are removed (`prune_libraries`); one removed while
another process was about to load it costs that process the interpreted fallback for one run,
never a wrong result.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import shutil
import socket
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import casadi as ca

from codesign.liveness import process_alive

try:
    import fcntl
except ImportError:  # Windows: no flock, so concurrent compiles of one library each run
    fcntl = None  # type: ignore[assignment]

# -O1: the generated code is long straight-line arithmetic, which -O2 does not run faster
# (arm3 stage Hessian 5.6 ms per 875 stages either way) but compiles 1.5x (arm3, 0.9 MB of C:
# 4.4 s vs 6.4 s) to 4x (arm6, 4.7 MB: 16 s vs 68 s) slower.
COMPILE_FLAGS = ("-O1", "-shared", "-fPIC")
COMPILE_TIMEOUT_S = 300
SCRATCH_PREFIX = ".build-"
"""Scratch folders are ``.build-<host>-<pid>-<random>`` in the cache directory."""
STALE_AFTER_S = 2 * COMPILE_TIMEOUT_S
"""A scratch folder this old belongs to no running compile, whatever host made it."""
LOCK_SUFFIX = ".lock"
"""``<library>.lock`` is held (flock) by the process compiling that library."""
LOCK_POLL_S = 0.1
"""How often a process waiting for another's compile looks again, s."""
MAX_LIBRARIES = 512
"""Compiled libraries kept in the cache directory. The bound that matters is `MAX_LIBRARY_BYTES`:
the iteration probes are one 15 kB library per problem size, and with a count of 64 alone they
took 35 of the 64 places after a robot matrix, pushing out stage functions that cost a 6-joint
arm 28-60 s to compile again (docs/decisions.md, "The C cache bounded by its bytes")."""
MAX_LIBRARY_BYTES = 256 * 2**20
"""Bytes of compiled libraries kept (stage functions: 1-3 MB each for arm3, about 2-5 MB for a
6- or 7-joint arm, so some 60-100 robots' sets)."""
FALLBACK = "fell back to interpreted CasADi functions (same results, slower)"

_log = logging.getLogger(__name__)


def cache_directory() -> Path:
    """Where compiled libraries are kept: $CODESIGN_CACHE_DIR, else ~/.cache/codesign-tui."""
    configured = os.environ.get("CODESIGN_CACHE_DIR")
    if configured:
        return Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "codesign-tui"


def native_enabled() -> bool:
    """Whether compiling is allowed and a C compiler is on the PATH."""
    if os.environ.get("CODESIGN_NATIVE", "1") == "0":
        return False
    return _compiler() is not None


def _compiler() -> str | None:
    for candidate in (os.environ.get("CC"), "cc", "gcc"):
        if candidate and shutil.which(candidate):
            return candidate
    return None


def _library(functions: Sequence[ca.Function], label: str) -> tuple[Path, str]:
    """Where the library of `functions` is (or would be) cached, and its C source."""
    generator = ca.CodeGenerator(f"{label}.c", {"with_header": False})
    for function in functions:
        generator.add(function)
    source = generator.dump()
    return _source_library(source, label), source


def _source_library(source: str, label: str) -> Path:
    """Where the library built from C `source` is (or would be) cached."""
    digest = hashlib.sha256(
        "\n".join([ca.__version__, " ".join(COMPILE_FLAGS), source]).encode()
    ).hexdigest()[:20]
    return cache_directory() / f"{label}_{digest}.so"


def built_library(source: str, label: str, fallback: str = FALLBACK) -> Path | None:
    """The cached shared library of hand-written C `source`, compiled on first use.

    None when compiling is off or impossible, or failed (logged as a warning, as `compiled`,
    ending with `fallback`: what happens instead).
    """
    compiler = _compiler()
    if compiler is None or os.environ.get("CODESIGN_NATIVE", "1") == "0":
        return None
    library = _source_library(source, label)
    problem = _ensure_built(compiler, source, library)
    if problem is not None:
        _log.warning("compiling %s to C failed (%s); %s", label, problem, fallback)
        return None
    return library


def needs_compiling(functions: Sequence[ca.Function], label: str) -> bool:
    """Whether `compiled` would run the compiler for these functions (to say so first)."""
    return native_enabled() and not _library(functions, label)[0].exists()


def compiled(functions: Sequence[ca.Function], label: str) -> list[ca.Function]:
    """C versions of `functions` (same names and signatures), or the functions themselves.

    Falls back to the originals when no compiler is found or compiling fails; the result is
    the same either way, only slower. A failure is logged as a warning (see `fallback_notices`).
    """
    return compiled_library(functions, label)[0]


def compiled_library(
    functions: Sequence[ca.Function], label: str
) -> tuple[list[ca.Function], Path | None]:
    """`compiled(functions, label)` and the library they were loaded from (None: originals)."""
    compiler = _compiler()
    if compiler is None or os.environ.get("CODESIGN_NATIVE", "1") == "0":
        return list(functions), None
    library, source = _library(functions, label)
    problem = _ensure_built(compiler, source, library)
    if problem is not None:
        _log.warning("compiling %s to C failed (%s); %s", label, problem, FALLBACK)
        return list(functions), None
    try:
        return [ca.external(function.name(), str(library)) for function in functions], library
    except RuntimeError as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else "no detail"
        _log.warning("loading %s failed (%s); %s", library, first, FALLBACK)
        return list(functions), None


@contextmanager
def fallback_notices(report: Callable[[str], None]) -> Iterator[None]:
    """Pass every compile-failure warning made inside the block to `report`, not to stderr."""

    class _Forward(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            report(record.getMessage())

    handler = _Forward(logging.WARNING)
    _log.addHandler(handler)
    try:
        yield
    finally:
        _log.removeHandler(handler)


def _ensure_built(compiler: str, source: str, library: Path) -> str | None:
    """Reuse `library`, or compile it once for every process that wants it: the processes of
    a pool start together and want the same library; each compiling it beside the others made
    their compiles take N times as long on shared cores (a study's two workers on a fresh
    cache under load: no point within 120 s).

    Returns:
        None when the library is there, else what went wrong (`_build`).
    """
    if _reuse(library):
        return None
    with _compile_lock(library):
        if _reuse(library):  # built by the process that held the lock
            return None
        return _build(compiler, source, library)


@contextmanager
def _compile_lock(library: Path) -> Iterator[None]:
    """Hold the exclusive lock on ``<library>.lock`` (flock: released if its holder dies).

    The holder removes the file as it leaves (who waited on it then finds the library, or
    compiles it after a failure). A holder that outlasts `COMPILE_TIMEOUT_S` is not waited for
    any longer; where there is no flock, or no lock file can be made, nobody waits.
    """
    lock_path = Path(f"{library}{LOCK_SUFFIX}")
    descriptor, held = None, False
    if fcntl is not None:
        with contextlib.suppress(OSError):
            library.parent.mkdir(parents=True, exist_ok=True)
            descriptor = os.open(lock_path, os.O_CREAT | os.O_RDWR, 0o644)
    try:
        deadline = time.monotonic() + COMPILE_TIMEOUT_S
        while descriptor is not None and not held and time.monotonic() < deadline:
            try:
                fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
                held = True
            except BlockingIOError:
                time.sleep(LOCK_POLL_S)
            except OSError:  # e.g. a file system without locks
                break
        yield
    finally:
        if held:
            lock_path.unlink(missing_ok=True)
        if descriptor is not None:
            os.close(descriptor)  # releases the lock


def _build(compiler: str, source: str, library: Path) -> str | None:
    """Compile `source` into `library` atomically (parallel processes may race).

    Returns:
        None when built, else what went wrong, in a few words.
    """
    try:
        library.parent.mkdir(parents=True, exist_ok=True)
        sweep_stale_scratch(library.parent)
        prefix = f"{SCRATCH_PREFIX}{socket.gethostname()}-{os.getpid()}-"
        with tempfile.TemporaryDirectory(dir=library.parent, prefix=prefix) as scratch:
            c_file = Path(scratch) / "stage.c"
            c_file.write_text(source)
            output = Path(scratch) / library.name
            done = subprocess.run(
                [compiler, *COMPILE_FLAGS, str(c_file), "-o", str(output), "-lm"],
                capture_output=True,
                timeout=COMPILE_TIMEOUT_S,
                check=False,
            )
            if done.returncode != 0:
                return f"{compiler} exited with {done.returncode}{_first_line(done.stderr)}"
            os.replace(output, library)
        prune_libraries(library.parent)
    except subprocess.TimeoutExpired:
        return f"{compiler} took longer than {COMPILE_TIMEOUT_S} s"
    except (OSError, subprocess.SubprocessError) as error:
        return f"{compiler}: {getattr(error, 'strerror', None) or error}"
    return None


def _reuse(library: Path) -> bool:
    """Whether `library` is cached; touches it, so that pruning sees it as recently used (a
    read-only cache is used as it is)."""
    if not library.exists():
        return False
    with contextlib.suppress(OSError):
        os.utime(library)
    return True


def prune_libraries(
    cache: Path, keep: int | None = None, max_bytes: int | None = None
) -> list[Path]:
    """Remove the least recently used compiled libraries beyond `keep` of them or `max_bytes` in
    all (None: `MAX_LIBRARIES`, `MAX_LIBRARY_BYTES`); return those removed. The newest is kept
    whatever its size."""
    keep = MAX_LIBRARIES if keep is None else keep
    max_bytes = MAX_LIBRARY_BYTES if max_bytes is None else max_bytes
    found = []
    for path in cache.glob("*.so"):
        try:
            status = path.stat()
        except OSError:
            continue
        found.append((status.st_mtime, status.st_size, path))
    found.sort(reverse=True)  # newest first
    kept_bytes, removed = 0, []
    for index, (_, size, path) in enumerate(found):
        kept_bytes += size
        if index > 0 and (index >= keep or kept_bytes > max_bytes):
            path.unlink(missing_ok=True)
            removed.append(path)
    return removed


def _first_line(stderr: bytes) -> str:
    """``: <first line of the compiler's messages>``, or nothing when it printed none."""
    lines = stderr.decode(errors="replace").strip().splitlines()
    return f": {lines[0].strip()}" if lines else ""


def sweep_stale_scratch(cache: Path) -> tuple[Path, ...]:
    """Remove scratch folders of compiles that are no longer running; return those removed.

    A folder is stale when its process (on this host) is gone, or when it is older than
    `STALE_AFTER_S` (made on another host sharing the cache, or by a reused pid).
    """
    removed = []
    host = socket.gethostname()
    for folder in cache.glob(f"{SCRATCH_PREFIX}*"):
        owner, _, _random = folder.name.removeprefix(SCRATCH_PREFIX).rpartition("-")
        owner_host, _, pid_text = owner.rpartition("-")
        pid = int(pid_text) if pid_text.isdigit() else None
        try:
            age = time.time() - folder.stat().st_mtime
        except OSError:
            continue  # removed meanwhile by another process
        gone = owner_host == host and pid is not None and not process_alive(pid, None)
        if folder.is_dir() and (gone or age > STALE_AFTER_S):
            shutil.rmtree(folder, ignore_errors=True)
            removed.append(folder)
    return tuple(removed)
