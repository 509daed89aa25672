"""The signals that stop a batch run: Ctrl-C (SIGINT), SIGTERM (`kill`, `timeout`, `docker stop`,
a cancelled CI job) and SIGHUP (the terminal or SSH connection dropped).

Each is taken like the first Ctrl-C: the run stops at the solver's next iteration and is stored
as cancelled with the stages that finished; a second signal stops at once (KeyboardInterrupt).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable
from types import FrameType, TracebackType
from typing import Any

SignalHandler = Callable[[int, FrameType | None], Any] | int | signal.Handlers | None
"""What `signal.signal` returns (and accepts back)."""

STOP_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)
"""The signals a batch run takes as a request to stop (SIGHUP does not exist on Windows)."""


class InterruptFlag:
    """A cancel check set by the first stop signal (`STOP_SIGNALS`); the second raises
    KeyboardInterrupt.

    Installs its handlers only in the main thread; elsewhere it is never set.
    """

    def __init__(self, on_first_check: Callable[[], None]) -> None:
        self.requested = False
        self.signal: signal.Signals | None = None
        """The signal that asked for the stop."""
        self._announced = False
        self._on_first_check = on_first_check
        self._previous: dict[signal.Signals, SignalHandler] = {}

    def __enter__(self) -> InterruptFlag:
        if threading.current_thread() is threading.main_thread():
            for signum in STOP_SIGNALS:
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        for signum, previous in self._previous.items():
            signal.signal(signum, previous)
        self._previous.clear()

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if signum == getattr(signal, "SIGHUP", None):
            drop_terminal_output()
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        self.signal = signal.Signals(signum)

    def __call__(self) -> bool:
        """True once a stop signal came (polled by the solver at every iteration)."""
        if self.requested and not self._announced:
            self._announced = True
            self._on_first_check()
        return self.requested


def drop_terminal_output() -> None:
    """After a hang-up, point stdout and stderr at /dev/null where they were the terminal.

    A write to a hung-up terminal fails (EIO), which would turn the orderly stop into a crash;
    a pipe or a file keeps receiving the output.
    """
    for stream in (sys.stdout, sys.stderr):
        try:
            descriptor = stream.fileno()
            if not os.isatty(descriptor):
                continue
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, descriptor)
            os.close(null)
        except (OSError, ValueError, AttributeError):
            continue  # no descriptor (a captured stream) or already closed
