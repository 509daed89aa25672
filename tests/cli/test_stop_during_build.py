"""Ctrl-C during the fatrop solver build of a real `codesign-tui --batch` run ends it at once.

The build is one CasADi call that looks at no cancel (10 s idle for arm3 at 60 tasks x 30
points, measured); `app.hard_stop` ends the run from a thread instead. The solver cache is the
test's own (CODESIGN_CACHE_DIR), so the shape is built, not loaded; CODESIGN_NATIVE=0 skips the
C compile so that the phase seen is the build. A CPU-bound process runs beside it.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

from app.exit_codes import ExitCode
from sessions import RunStatus, open_store
from sessions.toml_io import DEFAULTS_DIR
from tests.cli.test_stop_signals import _end_group, batch_command, group_members, wait_until_gone

STOP_DEADLINE_S = 2.0
SIGNAL_AFTER_S = 2.0
"""Into the build: well inside it (10 s idle), and past the build's first Python steps."""
TIMEOUT_S = 180.0


@pytest.mark.numerical
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_ctrl_c_during_the_solver_build_stops_the_batch_run_within_2_s(tmp_path: Path) -> None:
    session = tmp_path / "build.toml"
    text = (DEFAULTS_DIR / "quick.toml").read_text()
    session.write_text(text.replace('codesign_method = "auto"', 'codesign_method = "monolithic"'))
    args, env = batch_command(
        "--batch", session, "--out", tmp_path / "out", "--tasks", "60", "--points", "30",
        "--skip", "compare,select,simulate",
    )  # fmt: skip
    env |= {"CODESIGN_CACHE_DIR": str(tmp_path / "cache"), "CODESIGN_NATIVE": "0"}
    hog = subprocess.Popen([shutil.which("yes") or "yes"], stdout=subprocess.DEVNULL)
    process = subprocess.Popen(
        args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
        start_new_session=True,
    )  # fmt: skip
    watchdog = threading.Timer(TIMEOUT_S, lambda: os.killpg(process.pid, signal.SIGKILL))
    watchdog.start()
    try:
        assert process.stderr is not None
        seen = _lines_until_building(process.stderr)
        assert len(group_members(process.pid)) >= 3, "no pool workers to leave behind"
        time.sleep(SIGNAL_AFTER_S)
        os.kill(process.pid, signal.SIGINT)
        sent = time.monotonic()
        rest = process.stderr.read()
        process.wait(timeout=TIMEOUT_S)
        latency = time.monotonic() - sent
        left = wait_until_gone(process.pid, STOP_DEADLINE_S)
    finally:
        watchdog.cancel()
        hog.kill()
        hog.wait()
        _end_group(process.pid)
    stderr = "".join(seen) + rest
    assert process.returncode == ExitCode.INTERRUPTED, stderr
    assert latency < STOP_DEADLINE_S, f"{latency:.2f} s after SIGINT:\n{stderr}"
    assert left == [], f"still running after SIGINT: {left}"
    assert "solving" not in stderr, "the build ended before the signal: make it larger"
    assert "Traceback" not in stderr and "leaked" not in stderr, stderr
    assert stderr.splitlines()[-1].startswith("interrupted: run 1 cancelled"), stderr
    with open_store(tmp_path / "build.sqlite") as store:
        (info,) = store.list_runs()
    assert info.status is RunStatus.CANCELLED


def _lines_until_building(stream: object) -> list[str]:
    """stderr lines up to the line that says the fatrop solver is being built."""
    lines = []
    for line in stream:  # type: ignore[attr-defined]
        lines.append(line)
        if "building or loading the fatrop solver" in line:
            return lines
    pytest.fail("the run ended before building its solver:\n" + "".join(lines))
