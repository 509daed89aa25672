"""A real `codesign-tui --batch` run stopped with SIGINT at a phase it shows, with a CPU-bound
process beside it: what the stop tests of native phases share."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from app.exit_codes import ExitCode
from sessions import RunStatus, open_store
from tests.cli.test_stop_signals import _end_group, group_members, wait_until_gone

STOP_DEADLINE_S = 2.0


@dataclass(frozen=True, slots=True)
class Stopped:
    """What a run did after its SIGINT."""

    stderr: str
    latency: float
    """Seconds from the signal to the exit."""
    left: list[int]
    """Processes of its group still running `STOP_DEADLINE_S` after the exit."""
    returncode: int


def interrupt_at(
    args: list[str], env: dict[str, str], phase: str, after: float, timeout: float
) -> Stopped:
    """Run the batch in its own process group with `yes` beside it; SIGINT `after` seconds
    once a stderr line contains `phase` (with pool workers running); stderr read to its end
    (the resource tracker's last words too)."""
    hog = subprocess.Popen([shutil.which("yes") or "yes"], stdout=subprocess.DEVNULL)
    process = subprocess.Popen(
        args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
        start_new_session=True,
    )  # fmt: skip
    watchdog = threading.Timer(timeout, lambda: os.killpg(process.pid, signal.SIGKILL))
    watchdog.start()
    try:
        assert process.stderr is not None
        seen = _lines_until(process.stderr, phase)
        assert len(group_members(process.pid)) >= 3, "no pool workers to leave behind"
        time.sleep(after)
        os.kill(process.pid, signal.SIGINT)
        sent = time.monotonic()
        rest = process.stderr.read()
        process.wait(timeout=timeout)
        latency = time.monotonic() - sent
        left = wait_until_gone(process.pid, STOP_DEADLINE_S)
    finally:
        watchdog.cancel()
        hog.kill()
        hog.wait()
        _end_group(process.pid)
    return Stopped("".join(seen) + rest, latency, left, process.returncode)


def assert_stopped_cleanly(stopped: Stopped, store: Path) -> None:
    """Exit 130 within the deadline, nothing left, no traceback or leak, stored cancelled."""
    stderr = stopped.stderr
    assert stopped.returncode == ExitCode.INTERRUPTED, stderr
    assert stopped.latency < STOP_DEADLINE_S, f"{stopped.latency:.2f} s after SIGINT:\n{stderr}"
    assert stopped.left == [], f"still running after SIGINT: {stopped.left}"
    assert "Traceback" not in stderr and "leaked" not in stderr, stderr
    assert stderr.splitlines()[-1].startswith("interrupted: run 1 cancelled"), stderr
    with open_store(store) as opened:
        (info,) = opened.list_runs()
    assert info.status is RunStatus.CANCELLED


def _lines_until(stream: object, text: str) -> list[str]:
    """stderr lines up to the first that contains `text`."""
    lines = []
    for line in stream:  # type: ignore[attr-defined]
        lines.append(line)
        if text in line:
            return lines
    pytest.fail(f"the run ended before {text!r}:\n" + "".join(lines))
