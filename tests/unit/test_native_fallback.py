"""Compiling stage functions to C: a failing compiler is reported, no scratch folder stays, and
the library cache stays bounded (least recently used libraries go first).

Real compilers run here (`cc`, `/bin/false`, a shell script that errors or hangs); the cache
directory is the test's own (`CODESIGN_CACHE_DIR`).
"""

from __future__ import annotations

import logging
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import pytest

from codesign.solvers import native

TIMEOUT_S = 30.0


def doubling() -> ca.Function:
    x = ca.SX.sym("x")
    return ca.Function("edges_double", [x], [2 * x])


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("CODESIGN_CACHE_DIR", str(folder))
    monkeypatch.delenv("CODESIGN_NATIVE", raising=False)
    return folder


def script(folder: Path, name: str, body: str) -> Path:
    """An executable shell script standing in for a C compiler."""
    path = folder / name
    path.write_text(f"#!/bin/sh\n{body}\n", encoding="utf-8")
    path.chmod(0o755)
    return path


def test_a_failing_compiler_falls_back_and_says_so(
    cache: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setenv("CC", "/bin/false")
    function = doubling()
    with caplog.at_level(logging.WARNING, logger="codesign.solvers.native"):
        (result,) = native.compiled([function], "edges_test")
    assert result is function  # the interpreted original, same numbers
    (record,) = caplog.records
    message = record.getMessage()
    assert message.startswith("compiling edges_test to C failed (/bin/false exited with 1)")
    assert message.endswith("fell back to interpreted CasADi functions (same results, slower)")
    assert list(cache.iterdir()) == []  # neither a library nor a scratch folder


def test_the_compiler_s_first_message_line_is_in_the_notice(
    cache: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    broken = script(
        tmp_path, "broken-cc", 'echo "fatal error: no space left" >&2\necho more >&2\nexit 4'
    )
    monkeypatch.setenv("CC", str(broken))
    notices: list[str] = []
    with native.fallback_notices(notices.append):
        native.compiled([doubling()], "edges_test")
    (notice,) = notices
    assert f"({broken} exited with 4: fatal error: no space left)" in notice
    assert list(cache.iterdir()) == []


def test_a_working_compiler_builds_one_library_and_no_scratch(
    cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        pytest.skip("no C compiler on this machine")
    monkeypatch.setenv("CC", compiler)
    notices: list[str] = []
    with native.fallback_notices(notices.append):
        (function,) = native.compiled([doubling()], "edges_test")
    assert float(function(3.0)) == 6.0
    assert notices == []
    assert [path.suffix for path in cache.iterdir()] == [".so"]


def test_a_killed_compile_leaves_a_scratch_folder_that_the_next_compile_removes(
    cache: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    hanging = script(tmp_path, "hanging-cc", "sleep 60")
    child = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import casadi as ca; from codesign.solvers import native; x = ca.SX.sym('x');"
            "native.compiled([ca.Function('edges_double', [x], [2 * x])], 'edges_test')",
        ],
        env={**os.environ, "CC": str(hanging)},
        start_new_session=True,  # so the kill takes the hanging "compiler" too
    )
    deadline = time.monotonic() + TIMEOUT_S
    try:
        while not list(cache.glob(f"{native.SCRATCH_PREFIX}*")):
            assert time.monotonic() < deadline, "the compile never started"
            assert child.poll() is None, "the compiling process ended early"
            time.sleep(0.05)
    finally:
        os.killpg(child.pid, signal.SIGKILL)
        child.wait(timeout=TIMEOUT_S)
    (left,) = cache.glob(f"{native.SCRATCH_PREFIX}*")
    assert f"-{child.pid}-" in left.name
    monkeypatch.setenv("CC", "/bin/false")
    native.compiled([doubling()], "edges_test")
    assert list(cache.iterdir()) == []


def test_a_running_compile_s_scratch_folder_is_kept(cache: Path) -> None:
    cache.mkdir()
    alive = cache / f"{native.SCRATCH_PREFIX}{socket.gethostname()}-{os.getpid()}-abc123"
    alive.mkdir()
    old_elsewhere = cache / f"{native.SCRATCH_PREFIX}otherhost-1-abc123"
    old_elsewhere.mkdir()
    long_ago = time.time() - native.STALE_AFTER_S - 60
    os.utime(old_elsewhere, (long_ago, long_ago))
    recent_elsewhere = cache / f"{native.SCRATCH_PREFIX}otherhost-2-abc123"
    recent_elsewhere.mkdir()
    assert native.sweep_stale_scratch(cache) == (old_elsewhere,)
    assert sorted(cache.iterdir()) == sorted([alive, recent_elsewhere])


def scaled(factor: float) -> ca.Function:
    x = ca.SX.sym("x")
    return ca.Function("bound_scale", [x], [factor * x])


def test_a_used_library_survives_and_the_oldest_goes(
    cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(native, "MAX_LIBRARIES", 2)
    libraries = []
    for step, factor in enumerate((2.0, 3.0)):
        functions, library = native.compiled_library([scaled(factor)], "bound")
        assert library is not None and float(functions[0](1.0)) == factor
        os.utime(library, (1_000_000 + step, 1_000_000 + step))  # an order the clock can't blur
        libraries.append(library)
    native.compiled_library([scaled(2.0)], "bound")  # the older one is used again
    assert os.stat(libraries[0]).st_mtime > os.stat(libraries[1]).st_mtime
    assert libraries[0].exists() and libraries[1].exists()
    functions, third = native.compiled_library([scaled(5.0)], "bound")  # a compile prunes
    assert third is not None and float(functions[0](1.0)) == 5.0
    assert sorted(p.name for p in cache.glob("*.so")) == sorted([libraries[0].name, third.name])


COMPILE_TOGETHER = """
import sys, time
from pathlib import Path
import casadi as ca
from codesign.solvers import native
ready, go = Path(sys.argv[1]), Path(sys.argv[2])
ready.touch()
while not go.exists():
    time.sleep(0.01)
x = ca.SX.sym('x')
(function,) = native.compiled([ca.Function('edges_double', [x], [2 * x])], 'edges_test')
print(float(function(3.0)))
"""


def test_processes_wanting_one_library_at_once_compile_it_once(cache: Path, tmp_path: Path) -> None:
    """Two processes ask for the same library at the same moment (a pool's workers on a fresh
    cache); a compiler that logs each run and takes a second shows it ran once."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        pytest.skip("no C compiler on this machine")
    runs = tmp_path / "runs.log"
    slow = script(tmp_path, "slow-cc", f'echo run >> "{runs}"; sleep 1; exec {compiler} "$@"')
    go = tmp_path / "go"
    children, ready = [], []
    for number in range(2):
        ready.append(tmp_path / f"ready{number}")
        command = [sys.executable, "-c", COMPILE_TOGETHER, str(ready[-1]), str(go)]
        children.append(
            subprocess.Popen(
                command, env={**os.environ, "CC": str(slow)}, stdout=subprocess.PIPE, text=True
            )
        )
    deadline = time.monotonic() + TIMEOUT_S
    while not all(path.exists() for path in ready):
        assert time.monotonic() < deadline, "the processes never started"
        time.sleep(0.05)
    go.touch()
    outputs = [child.communicate(timeout=TIMEOUT_S)[0].strip() for child in children]
    assert outputs == ["6.0", "6.0"], "both use the compiled function"
    assert runs.read_text().splitlines() == ["run"], "compiled once"
    assert [path.suffix for path in cache.iterdir()] == [".so"], "no lock file stays"


def test_the_cache_is_bounded_by_its_bytes_and_small_libraries_do_not_crowd_it(
    cache: Path,
) -> None:
    """Two large libraries and many small ones: the byte bound removes the oldest large one
    and keeps the small ones, which a count bound alone would have removed first."""
    sizes = [("old_large", 600), ("new_large", 600)] + [(f"probe{i}", 10) for i in range(20)]
    cache.mkdir()
    for step, (name, size) in enumerate(sizes):
        path = cache / f"codesign_{name}_0.so"
        path.write_bytes(b"\0" * size)
        os.utime(path, (1_000_000 + step, 1_000_000 + step))
    removed = native.prune_libraries(cache, keep=100, max_bytes=1000)
    assert [p.name for p in removed] == ["codesign_old_large_0.so"]
    left = sorted(p.name for p in cache.glob("*.so"))
    assert "codesign_new_large_0.so" in left and len(left) == 21


def test_the_newest_library_stays_whatever_its_size(cache: Path) -> None:
    cache.mkdir()
    path = cache / "codesign_huge_0.so"
    path.write_bytes(b"\0" * 5000)
    assert native.prune_libraries(cache, keep=10, max_bytes=1000) == []
    assert path.exists()
