"""Ending a solver process together with the processes it started (pool workers, a C compiler).

A cancel that comes while a solve sits inside one long native call (building a solver) cannot
be seen by the solve, so the caller ends its process instead; the process's own workers would
otherwise outlive it. The descendants are read from /proc before anything is signalled (their
parent links break once it is gone); where /proc is missing only the process itself is ended.
`stopped_units_wait` (from the worker pool) says how long this process has waited for units it
told to stop: workers inside a native call do not answer, and the caller may end them too.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

from codesign.parallel import stopped_units_wait

__all__ = ["descendants", "kill_pids", "kill_tree", "stopped_units_wait"]


def _parents() -> dict[int, int]:
    """pid -> parent pid of every process /proc shows (empty without /proc)."""
    parents = {}
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue  # it ended while we looked
        fields = stat.rsplit(")", 1)[1].split()
        parents[int(entry.name)] = int(fields[1])
    return parents


def descendants(pid: int) -> list[int]:
    """The processes `pid` started, and theirs, parents first."""
    children: dict[int, list[int]] = {}
    for child, parent in _parents().items():
        children.setdefault(parent, []).append(child)
    found, frontier = [], [pid]
    while frontier:
        below = [child for parent in frontier for child in children.get(parent, [])]
        found += below
        frontier = below
    return found


def kill_tree(pid: int) -> None:
    """SIGKILL `pid` and every process below it (a process already gone is skipped).

    SIGKILL, not SIGTERM: pool workers and the solver may sit in native code, and nothing of
    theirs needs tidying (the result store's transactions are atomic).
    """
    kill_pids([pid, *descendants(pid)])


def kill_pids(pids: list[int]) -> None:
    """SIGKILL each of `pids` in turn (one already gone is skipped)."""
    for target in pids:
        try:
            os.kill(target, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            continue
