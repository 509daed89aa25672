"""The named semaphores of a solver process that was killed: found and released by its parent.

A spawned process's locks and queues (its worker pool's, say) are named POSIX semaphores that
it removes when it exits. A process killed in a native call (a solver build) cannot, and
multiprocessing's resource tracker, shared by the whole process tree, then reports them as
"leaked semaphore objects" on the terminal when the app exits. The child writes each name it
creates to a file; once it is gone, the parent unlinks those still there and tells the tracker.
"""

from __future__ import annotations

import _multiprocessing
from collections.abc import Iterator
from contextlib import contextmanager
from multiprocessing import resource_tracker
from pathlib import Path

SEMAPHORE = "semaphore"
"""The resource tracker's type for named semaphores."""


def record_semaphores(path: Path) -> None:
    """Append the name of every semaphore this process creates from now on to `path`."""
    register = resource_tracker.register

    def recording(name: str, rtype: str) -> None:
        if rtype == SEMAPHORE:
            with path.open("a", encoding="utf-8") as names:
                names.write(name + "\n")
        register(name, rtype)

    resource_tracker.register = recording


def release_semaphores(path: Path) -> int:
    """Remove the semaphores recorded in `path` that their process left behind, and the file.

    Call it once that process is gone. Returns how many were left behind.
    """
    try:
        names = path.read_text(encoding="utf-8").split()
    except FileNotFoundError:
        return 0
    released = unlink_semaphores(names)
    path.unlink(missing_ok=True)
    return released


@contextmanager
def recorded_semaphores(names: list[str]) -> Iterator[list[str]]:
    """Append to `names` the name of every semaphore this process creates inside the block.

    For a process that may end itself with os._exit (`app.hard_stop`): it then unlinks them
    (`unlink_semaphores`) so that the resource tracker has none to report as leaked.
    """
    register = resource_tracker.register

    def recording(name: str, rtype: str) -> None:
        if rtype == SEMAPHORE:
            names.append(name)
        register(name, rtype)

    resource_tracker.register = recording
    try:
        yield names
    finally:
        resource_tracker.register = register


def unlink_semaphores(names: list[str]) -> int:
    """Remove the named semaphores still there and tell the tracker; returns how many."""
    released = 0
    for name in names:
        try:
            _multiprocessing.sem_unlink(name)
        except FileNotFoundError:
            continue  # removed by its process as it exited
        resource_tracker.unregister(name, SEMAPHORE)
        released += 1
    return released
