"""A first Ctrl-C while the compare stage waits for pool workers inside a solver build ends the
run within 2 s.

The comparison's trajectory optimisations and single-task co-designs run in the pool's
workers; a worker building a one-task fatrop solver (one native call, no callback) sees the
pool's stop only when the build returns (5.6 s after SIGINT here before `app.hard_stop` also
watched the workers). The quick session at 600 points makes each one-task build take seconds;
the solver cache is the test's own and CODESIGN_NATIVE=0 skips the C compile, so the builds are
built, not loaded. The co-design is skipped so that the compare stage starts at once. A
CPU-bound process runs beside it.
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
from tests.cli.test_stop_signals import _end_group, batch_command, group_members, wait_until_gone

STOP_DEADLINE_S = 2.0
SIGNAL_AFTER_S = 0.3
"""After the comparison's trajectory optimisations are handed to the workers."""
TIMEOUT_S = 120.0
WAITING_LINE = "Baseline design + TO, tasks (0/"


@pytest.mark.numerical
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_ctrl_c_while_compare_waits_for_workers_in_a_build_stops_within_2_s(
    tmp_path: Path,
) -> None:
    args, env = batch_command(
        "--batch", "quick", "--out", tmp_path, "--points", "600",
        "--skip", "codesign,select,simulate,bom",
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
        seen = _lines_until(process.stderr, WAITING_LINE)
        assert len(group_members(process.pid)) >= 3, "no pool workers to leave behind"
        time.sleep(SIGNAL_AFTER_S)
        os.kill(process.pid, signal.SIGINT)
        sent = time.monotonic()
        rest = process.stderr.read()  # to end of file: the resource tracker's last words too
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
    assert "compare: finished" not in stderr, "the comparison ended before the signal"
    assert "Traceback" not in stderr and "leaked" not in stderr, stderr
    assert stderr.splitlines()[-1].startswith("interrupted: run 1 cancelled"), stderr
    with open_store(tmp_path / "quick.sqlite") as store:
        (info,) = store.list_runs()
    assert info.status is RunStatus.CANCELLED


def _lines_until(stream: object, text: str) -> list[str]:
    """stderr lines up to the first that contains `text`."""
    lines = []
    for line in stream:  # type: ignore[attr-defined]
        lines.append(line)
        if text in line:
            return lines
    pytest.fail(f"the run ended before {text!r}:\n" + "".join(lines))
