"""Is the process that started a run still alive? (Used to mark crashed runs `interrupted`.)"""

from __future__ import annotations

import os
from pathlib import Path


def _process_stat(pid: int) -> list[str] | None:
    """Fields of /proc/<pid>/stat after the command name (state first), or None."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()


def start_marker(pid: int) -> str | None:
    """The process start time in clock ticks since boot (Linux), to tell reused pids apart."""
    fields = _process_stat(pid)
    return fields[19] if fields and len(fields) > 19 else None


def process_alive(pid: int, marker: str | None) -> bool:
    """Whether process `pid` on this host exists and is the one that recorded `marker`.

    Unknown is treated as alive (a run is only marked interrupted when its process is surely
    gone): on Windows, where signal 0 would terminate the process, it is never probed.
    """
    if os.name == "nt":
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # the pid exists but belongs to another user
    fields = _process_stat(pid)
    if fields is None:
        return True  # no /proc: trust os.kill
    if fields[0] == "Z":
        return False
    return marker is None or (len(fields) > 19 and fields[19] == marker)
