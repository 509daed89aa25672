"""How a pool's workers start: forked from a process with no other thread (they begin with its
imports and state), spawned beside threads; forked workers end with their parent, SIGKILL
included, and leave no resource tracker."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

from codesign.parallel import WorkerPool
from codesign.parallel.pool import start_method

MARKS: list[str] = []
"""Set in the parent before its pool starts: a forked worker has it, a spawned one does not."""
GONE_WITHIN_S = 3.0


def marks_seen() -> list[str]:
    return list(MARKS)


def test_a_process_without_other_threads_forks_and_one_with_threads_spawns() -> None:
    script = textwrap.dedent(
        """
        import threading
        from codesign.parallel.pool import start_method
        alone = start_method()
        release = threading.Event()
        beside = threading.Thread(target=release.wait)
        beside.start()
        print(alone, start_method())
        release.set()
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.stdout.split() == ["fork", "spawn"], done.stderr


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork only on Linux")
def test_forked_workers_start_with_the_parents_state_and_spawned_ones_without() -> None:
    MARKS.append("set before the pool")
    try:
        if threading.active_count() == 1:
            assert start_method() == "fork"
            with WorkerPool(2) as forked:
                assert forked.run(marks_seen, [(), ()]) == [["set before the pool"]] * 2
        release = threading.Event()
        beside = threading.Thread(target=release.wait)
        beside.start()
        try:
            with WorkerPool(2) as spawned:
                assert spawned.run(marks_seen, [(), ()]) == [[], []]
        finally:
            release.set()
            beside.join()
    finally:
        MARKS.clear()


PARENT = textwrap.dedent(
    """
    import os, sys, time
    from codesign.parallel import WorkerPool
    from codesign.parallel.pool import start_method

    def pid():
        time.sleep(0.2)
        return os.getpid()

    if __name__ == "__main__":
        method = start_method()
        pool = WorkerPool(2).start()
        print(method, *sorted(set(pool.run(pid, [()] * 4))), flush=True)
        time.sleep(60)
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork only on Linux")
def test_forked_workers_end_within_3_s_of_a_sigkill_of_their_parent(tmp_path) -> None:
    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        method, *workers = (parent.stdout.readline() if parent.stdout else "").split()
        assert method == "fork" and len(workers) == 2
        children = _children(parent.pid)
        assert {int(pid) for pid in workers} == children  # no resource tracker beside them
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        deadline = time.monotonic() + GONE_WITHIN_S
        while time.monotonic() < deadline and any(_alive(pid) for pid in children):
            time.sleep(0.05)
        assert not [pid for pid in children if _alive(pid)]
    finally:
        parent.kill()
        parent.wait()


def _children(pid: int) -> set[int]:
    found = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stat:
                    fields = stat.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.add(int(entry))
    return found


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False
