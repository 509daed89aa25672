"""A spawned process that ends when the process that started it is gone.

A pool worker or a solver child holds both ends of its own queue pipes, so it never sees EOF
when its parent is killed (SIGKILL, the OOM killer): it would idle for ever, re-parented to
init, and keep the multiprocessing resource tracker alive with it. Two guards, because each
misses a case: on Linux the kernel sends SIGKILL when the spawning thread ends
(`PR_SET_PDEATHSIG`; that thread must live as long as the process, so only a main thread's
children ask for it), and everywhere a daemon thread polls the parent pid (it needs the GIL, which
a long native call may hold).
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

PARENT_POLL_S = 0.5
"""How often the watching thread checks the parent pid, s."""
PR_SET_PDEATHSIG = 1
"""prctl(2) option: the signal this process gets when its parent thread ends."""
ORPHAN_EXIT_CODE = 70
"""The exit status of a process that ended because its parent was gone."""


def spawned_from_main_thread() -> bool:
    """Whether a process spawned now may ask for the kernel's parent-death signal."""
    return threading.current_thread() is threading.main_thread()


def die_with_parent(parent_pid: int, *, kernel_signal: bool) -> None:
    """End this process (at once, no clean-up) once `parent_pid` is no longer its parent.

    Args:
        parent_pid: The pid of the process that spawned this one (taken by the parent, since
            the parent may already be gone when this runs).
        kernel_signal: Also ask Linux for SIGKILL when the spawning thread ends; only when it
            was a main thread (see `spawned_from_main_thread`).
    """
    if kernel_signal and sys.platform.startswith("linux"):
        _ask_kernel(signal.SIGKILL)
    if os.getppid() != parent_pid:  # gone before the guards were in place
        os._exit(ORPHAN_EXIT_CODE)
    threading.Thread(target=_watch, args=(parent_pid,), name="parent-watch", daemon=True).start()


def _ask_kernel(signum: int) -> None:
    """prctl(PR_SET_PDEATHSIG, signum); silently nothing where libc has no prctl."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, int(signum), 0, 0, 0)
    except (OSError, AttributeError):
        pass  # the polling thread still guards


def _watch(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(PARENT_POLL_S)
    os._exit(ORPHAN_EXIT_CODE)
