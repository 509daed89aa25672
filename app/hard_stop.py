"""Ending a batch run at once on a stop signal that its main thread cannot take now.

Python runs signal handlers in the main thread, between bytecodes. While the main thread is
inside one long native call that looks at no cancel (CasADi compiling the stage functions or
constructing a fatrop solver: a minute at 30 tasks x 35 points), the `InterruptFlag` handler
waits for it to return. The C-level handler still writes the signal number to the wakeup fd
(`signal.set_wakeup_fd`) at once, and CasADi releases the GIL during the build (a Python
thread kept ticking every 50 ms, largest gap 0.4 s), so a watcher thread can act on the byte:
when the run is in a phase that says it cannot take a cancel (`StagePhase.interruptible`), it
closes the run as cancelled, kills this process's children (pool workers, a running C
compiler), prints the interrupted line and exits 130. Nothing is lost: no stage has finished
inside such a phase. A second stop signal that the main thread has not acted on within
`SECOND_STOP_GRACE` ends the run the same way in any phase, so "a second one stops at once"
holds even inside a native call that does not announce itself. The same holds for the pool's
workers: a first stop reaches their units through the pool's stop event, which a unit inside a
native call (a one-task solver's build in the compare stage, seconds on 7 joints) sees only
once the call returns; when this process is still waiting for units it told to stop
(`stopped_units_wait`) `UNITS_GRACE` after the first stop signal, the watcher ends the run the
same way. The grace counts from the signal, not from each wait: a run that stops in order
waits for its units more than once (the stage's, then the ones handed out ahead).

Ending the process here rather than running the pipeline in a child (as the app does) costs
nothing on every run: no second spawn and import of the engine.
"""

from __future__ import annotations

import os
import select
import signal
import sys
import threading
import time
from multiprocessing import resource_tracker
from pathlib import Path
from types import TracebackType

from app.cli_render import report_line
from app.exit_codes import ExitCode
from app.stop_signals import STOP_SIGNALS, drop_terminal_output
from codesign.liveness import start_marker
from sessions.runs.pipeline import (
    EventCallback,
    PipelineEvent,
    StageFinished,
    StageIteration,
    StagePhase,
)
from sessions.runs.process_tree import descendants, kill_pids, stopped_units_wait
from sessions.runs.semaphores import recorded_semaphores, unlink_semaphores
from sessions.store import ResultStore
from sessions.store_records import RunStatus

SECOND_STOP_GRACE = 1.0
"""s the main thread has to act on a second stop signal (raise KeyboardInterrupt and unwind)
before the watcher ends the process itself."""
UNITS_GRACE = 1.0
"""s from a first stop signal within which the pool's workers are to end the units they were
told to stop, before the watcher ends the process itself (a unit answers at its solver's next
iteration, ms; one inside a solver build answers when the build returns)."""
UNITS_WAIT = 0.25
"""s this process must have waited for stopped units (past `UNITS_GRACE`) before the watcher
ends it: a wait that the units answer at once is never cut short."""
POLL_INTERVAL = 0.1
"""s between two looks at the workers' answer while a stop is pending."""


class HardStop:
    """Watches the stop signals from a thread; ends the process when the run cannot take them.

    Use as a context manager around `run_pipeline`, inside `InterruptFlag` (whose Python-level
    handlers make the C handler write the wakeup byte), and pass `watching(on_event)` as the
    pipeline's event callback. Only the main thread can set the wakeup fd: elsewhere this does
    nothing.
    """

    def __init__(self, store: ResultStore, kept: str = "finished stages") -> None:
        self._store = store
        self._kept = kept
        """What the store keeps of a run ended here, for the interrupted line."""
        self._lock = threading.Lock()
        self._ending = threading.Lock()
        self._deaf = False
        """The current phase cannot look at a cancel (until its next iteration or its end)."""
        self._stops = 0
        self._first_stop = 0.0
        """time.monotonic of the first stop signal."""
        self._signal = signal.SIGINT
        self._pipe: tuple[int, int] | None = None
        self._previous_fd = -1
        self._thread: threading.Thread | None = None
        self._semaphores: list[str] = []
        self._recording = recorded_semaphores(self._semaphores)

    def __enter__(self) -> HardStop:
        if threading.current_thread() is not threading.main_thread():
            return self
        read, write = os.pipe()
        os.set_blocking(write, False)  # set_wakeup_fd requires it; a full pipe drops bytes
        self._pipe = (read, write)
        self._previous_fd = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
        self._recording.__enter__()
        self._thread = threading.Thread(target=self._watch, name="hard-stop", daemon=True)
        self._thread.start()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        if self._pipe is None:
            return
        signal.set_wakeup_fd(self._previous_fd)
        self._recording.__exit__(None, None, None)
        read, write = self._pipe
        os.close(write)  # the watcher reads end of file and returns
        if self._thread is not None:
            self._thread.join(timeout=SECOND_STOP_GRACE + 1.0)
        os.close(read)
        self._pipe = None

    def watching(self, relay: EventCallback) -> EventCallback:
        """`relay`, after following whether the run can take a cancel now; a phase that cannot,
        entered with a stop already pending, ends the run at once."""

        def follow(event: PipelineEvent) -> None:
            with self._lock:
                if isinstance(event, StagePhase):
                    self._deaf = not event.interruptible
                elif isinstance(event, StageIteration | StageFinished):
                    self._deaf = False
                end = self._deaf and self._stops > 0
            if end:
                self._end()
            relay(event)

        return follow

    def _watch(self) -> None:
        """The thread: read signal numbers from the wakeup pipe until it is closed."""
        assert self._pipe is not None
        read = self._pipe[0]
        while True:
            if self._stops and not _readable_within(read, POLL_INTERVAL):
                if self._workers_deaf():
                    self._end()
                continue
            try:
                data = os.read(read, 64)
            except OSError:
                return
            if not data:
                return
            stops = [number for number in data if number in STOP_SIGNALS]
            if not stops:
                continue
            with self._lock:
                if not self._stops:
                    self._first_stop = time.monotonic()
                self._stops += len(stops)
                self._signal = signal.Signals(stops[-1])
                deaf, second = self._deaf, self._stops >= 2
            if deaf:
                self._end()
            if second and not _readable_within(read, SECOND_STOP_GRACE):
                self._end()  # still running: the main thread did not take it

    def _workers_deaf(self) -> bool:
        """A stop is pending and the pool's workers have not answered it in time: this process
        still waits for units it told to stop, `UNITS_GRACE` after the first signal."""
        waited = stopped_units_wait()
        late = time.monotonic() - self._first_stop > UNITS_GRACE
        return waited is not None and waited >= UNITS_WAIT and late

    def _end(self) -> None:
        """Close the run as cancelled, kill the children, say so, exit 130 (never returns)."""
        self._ending.acquire()  # once: a second caller waits here for the exit
        if self._signal == getattr(signal, "SIGHUP", None):
            drop_terminal_output()
        tracker = getattr(resource_tracker._resource_tracker, "_pid", None)
        kill_pids([pid for pid in descendants(os.getpid()) if pid != tracker])
        unlink_semaphores(self._semaphores)  # else the tracker reports them as leaked
        try:
            ids = self._store.close_runs_of(os.getpid(), start_marker(os.getpid()), CANCELLED)
        except Exception as error:  # a full disk: the next open marks the run interrupted
            ids = []
            report_line("error", f"{self._store.path}: {error}")
        where = Path(self._store.path).absolute()
        if ids:
            report_line("interrupted", f"run {ids[0]} cancelled; {self._kept} kept in {where}")
        else:
            report_line("interrupted", f"stopped; {self._kept} are kept in the store")
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(ExitCode.INTERRUPTED)


CANCELLED = RunStatus.CANCELLED


def _readable_within(descriptor: int, seconds: float) -> bool:
    """Whether `descriptor` has data (or end of file) within `seconds`."""
    ready, _, _ = select.select([descriptor], [], [], seconds)
    return bool(ready)
