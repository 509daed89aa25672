"""Killing a real `codesign-tui --batch` run (the quick session, 3 tasks x 12 points, two pool
workers): SIGTERM and SIGHUP stop it like Ctrl-C, and after any kill, SIGKILL included, no
process of the run (pool workers, the multiprocessing resource tracker) is left within 3 s.

The run gets its own process group, so its processes are found in /proc by group id even once
they are re-parented to init. Its named semaphores (/dev/shm/sem.mp-*: the pool's locks and
queues) are found by the inodes its processes map, just before the kill: a run stopped by a
signal it can handle removes them itself; what a SIGKILL leaves (nothing can remove them) the
test removes, only those, so repeated runs do not fill /dev/shm.
"""

from __future__ import annotations

import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from app.exit_codes import ExitCode
from sessions import RunStatus, open_store
from sessions.toml_io import DEFAULTS_DIR

ROOT = Path(__file__).resolve().parents[2]
ORPHAN_DEADLINE_S = 3.0
TIMEOUT_S = 120.0


def batch_command(*args: str | Path) -> tuple[list[str], dict[str, str]]:
    """`python -m app` of this checkout (not whatever is installed) and its environment."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return [sys.executable, "-m", "app", *(str(arg) for arg in args)], env


def group_members(group: int) -> list[int]:
    """Live (not zombie) processes of process group `group`, from /proc."""
    members = []
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue  # ended while we looked
        if int(fields[2]) == group and fields[0] != "Z":
            members.append(int(entry.name))
    return members


SHM = Path("/dev/shm")


def semaphores_of(pids: list[int]) -> set[str]:
    """The /dev/shm/sem.mp-* files that processes `pids` have mapped. glibc maps a semaphore
    under a temporary name (shown deleted) and links it to its real name, so they are matched
    by inode."""
    inodes = set()
    for pid in pids:
        try:
            maps = Path(f"/proc/{pid}/maps").read_text()
        except OSError:
            continue  # ended while we looked
        for line in maps.splitlines():
            fields = line.split()
            if len(fields) >= 6 and fields[5].startswith(f"{SHM}/sem."):
                inodes.add(int(fields[4]))
    found = set()
    for path in SHM.glob("sem.mp-*"):
        try:
            if path.stat().st_ino in inodes:
                found.add(path.name)
        except FileNotFoundError:
            continue
    return found


def remove_semaphores(names: set[str]) -> list[str]:
    """Unlink those of `names` still in /dev/shm; returns the ones that were there."""
    left = []
    for name in sorted(names):
        try:
            (SHM / name).unlink()
        except FileNotFoundError:
            continue
        left.append(name)
    return left


def wait_until_gone(group: int, deadline: float) -> list[int]:
    """The group's processes still alive after `deadline` s (empty as soon as none is)."""
    start = time.monotonic()
    while (left := group_members(group)) and time.monotonic() - start < deadline:
        time.sleep(0.05)
    return left


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM, signal.SIGHUP], ids=str)
def test_a_killed_batch_run_leaves_no_process_and_a_sound_store(
    tmp_path: Path, signum: signal.Signals
) -> None:
    session = tmp_path / "quick.toml"
    shutil.copy(DEFAULTS_DIR / "quick.toml", session)
    original = session.read_bytes()
    before = {path.name for path in SHM.glob("sem.mp-*")}
    args, env = batch_command(
        "--batch", session, "--out", tmp_path / "out", "--workers", "2", "--skip", "select"
    )
    process = subprocess.Popen(
        args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        start_new_session=True,
    )  # fmt: skip
    watchdog = threading.Timer(TIMEOUT_S, lambda: os.killpg(process.pid, signal.SIGKILL))
    watchdog.start()
    semaphores: set[str] = set()
    try:
        assert process.stderr is not None
        seen = _lines_until_iterating(process.stderr)
        members = group_members(process.pid)
        assert len(members) >= 3, "no pool workers to orphan"  # + tracker
        semaphores = semaphores_of(members) - before
        os.kill(process.pid, signum)
        left = wait_until_gone(process.pid, ORPHAN_DEADLINE_S)
        if left:  # an orphan holds stderr open: end it before reading to the end
            _end_group(process.pid)
        _, rest = process.communicate(timeout=TIMEOUT_S)
    finally:
        watchdog.cancel()
        _end_group(process.pid)
        wait_until_gone(process.pid, ORPHAN_DEADLINE_S)
        leaked = remove_semaphores(semaphores)
    assert left == [], f"still running {ORPHAN_DEADLINE_S} s after {signum.name}: {left}"
    assert semaphores, "no semaphore of the run found in /dev/shm (the pool has locks)"
    assert not any((SHM / name).exists() for name in semaphores)
    if signum is signal.SIGKILL:
        return
    assert leaked == [], f"{signum.name}: the run left {len(leaked)} semaphores: {leaked}"
    stderr = "".join(seen) + rest
    assert process.returncode == ExitCode.INTERRUPTED, stderr
    assert "Traceback" not in stderr
    assert stderr.splitlines()[-1].startswith("interrupted: run 1 cancelled")
    store_path = tmp_path / "quick.sqlite"
    with sqlite3.connect(store_path) as db:
        assert db.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
    with open_store(store_path) as store:
        (info,) = store.list_runs()
    assert info.status is RunStatus.CANCELLED
    assert session.read_bytes() == original


def _end_group(group: int) -> None:
    """SIGKILL whatever of the test's process group is left (a failed test leaves nothing)."""
    try:
        os.killpg(group, signal.SIGKILL)
    except ProcessLookupError:
        pass


def _lines_until_iterating(stream: object) -> list[str]:
    """stderr lines up to the co-design's first iteration header (the workers are up)."""
    lines = []
    for line in stream:  # type: ignore[attr-defined]
        lines.append(line)
        if "iter " in line:
            return lines
    pytest.fail("the run ended before iterating:\n" + "".join(lines))


APP_CHILD_SCRIPT = """
import sys, threading
from sessions import default_session
from sessions.runs.child import ChildProcessRunner
from sessions.runs.pipeline import Stage, StageIteration

def on_event(event):
    if isinstance(event, StageIteration):
        print("iter ", flush=True)

def run():
    ChildProcessRunner().run_pipeline(
        default_session("quick"), store_path=None, skip=(Stage.SELECT,),
        on_event=on_event, cancel=lambda: False,
    )

# From a thread, as the app's run worker does: the child then has only the polling guard.
thread = threading.Thread(target=run, daemon=True)
thread.start()
thread.join()
"""


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
@pytest.mark.parametrize("victim", ["app", "run child"])
def test_a_killed_app_or_run_child_leaves_no_process(victim: str) -> None:
    """SIGKILL of the process that runs the app's solver child, or of that child itself:
    the child and its pool workers are gone within 3 s."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    before = {path.name for path in SHM.glob("sem.mp-*")}
    process = subprocess.Popen(
        [sys.executable, "-c", APP_CHILD_SCRIPT], stdout=subprocess.PIPE, text=True, env=env,
        start_new_session=True,
    )  # fmt: skip
    watchdog = threading.Timer(TIMEOUT_S, lambda: os.killpg(process.pid, signal.SIGKILL))
    watchdog.start()
    semaphores: set[str] = set()
    try:
        assert process.stdout is not None
        _lines_until_iterating(process.stdout)
        members = group_members(process.pid)
        assert len(members) >= 4, "no child with pool workers"  # + the resource tracker(s)
        semaphores = semaphores_of(members) - before
        child = next(
            pid for pid in members
            if _parent_of(pid) == process.pid and "resource_tracker" not in _command(pid)
        )  # fmt: skip
        os.kill(process.pid if victim == "app" else child, signal.SIGKILL)
        if victim == "app":
            left = wait_until_gone(process.pid, ORPHAN_DEADLINE_S)
            process.wait(timeout=TIMEOUT_S)
        else:
            left = wait_until_gone_except(process.pid, ORPHAN_DEADLINE_S)
            process.kill()
            process.wait(timeout=TIMEOUT_S)
    finally:
        watchdog.cancel()
        _end_group(process.pid)
        wait_until_gone(process.pid, ORPHAN_DEADLINE_S)
        remove_semaphores(semaphores)  # a SIGKILL may leave them; only the run's
    assert left == [], f"still running {ORPHAN_DEADLINE_S} s after SIGKILL of the {victim}: " + (
        "; ".join(_command(pid) for pid in left)
    )
    assert semaphores, "no semaphore of the run found in /dev/shm (the pool has locks)"
    assert not any((SHM / name).exists() for name in semaphores)


def _command(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return f"{pid} (gone)"


def _parent_of(pid: int) -> int:
    return int((Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split())[1])


def wait_until_gone_except(group: int, deadline: float) -> list[int]:
    """The group's processes other than its leader (and its resource tracker) still alive
    after `deadline` s."""
    start = time.monotonic()

    def others() -> list[int]:
        return [
            pid for pid in group_members(group)
            if pid != group and _parent_of(pid) != group
        ]  # fmt: skip

    while (left := others()) and time.monotonic() - start < deadline:
        time.sleep(0.05)
    return left
