"""A solver process killed while deaf to the stop event leaves no semaphores behind: the
terminal shows no "leaked semaphore objects" when its caller exits (spawned real processes)."""

from __future__ import annotations

import multiprocessing
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from sessions.runs import child as child_runner

REPO = Path(__file__).resolve().parents[2]


def deaf_work(*, send: Callable[[object], None], cancel: Callable[[], bool]) -> None:
    """Make a queue and an event (a worker pool's semaphores), then never look at `cancel`."""
    context = multiprocessing.get_context("spawn")
    held = (context.Queue(), context.Event())
    send("ready")
    while held:
        time.sleep(0.05)


def polite_work(*, send: Callable[[object], None], cancel: Callable[[], bool]) -> str:
    """Make a queue and an event, and return once cancelled (they go as the process exits)."""
    context = multiprocessing.get_context("spawn")
    held = (context.Queue(), context.Event())
    send("ready")
    while not cancel():
        time.sleep(0.05)
    return f"stopped with {len(held)}"


def run_and_cancel(work_name: str) -> object:
    """Run `work_name` of this module in a child, cancel once it is ready, ending it at once."""
    ready: list[object] = []
    return child_runner.run_in_child(
        globals()[work_name],
        (),
        relay=ready.append,
        cancel=lambda: bool(ready),
        end_on_cancel=lambda waited: work_name == "deaf_work",
    )


def _stderr_of_a_caller(work_name: str) -> str:
    module = "tests.unit.test_child_semaphores"
    code = f"from {module} import run_and_cancel; run_and_cancel({work_name!r})"
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    return done.stderr


def test_a_killed_child_leaves_no_semaphores() -> None:
    assert "leaked semaphore" not in _stderr_of_a_caller("deaf_work")


def test_a_child_that_stops_leaves_no_semaphores() -> None:
    assert "leaked semaphore" not in _stderr_of_a_caller("polite_work")


def test_release_skips_what_the_process_removed(tmp_path: Path) -> None:
    names = tmp_path / "names.txt"
    names.write_text("/mp-not-there-any-more\n")
    assert child_runner.release_semaphores(names) == 0
    assert not names.exists()
