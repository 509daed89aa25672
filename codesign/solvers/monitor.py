"""What every iteration monitor does with a report: log it, pass it on, ask whether to stop.

IPOPT calls back once per iteration (`codesign.solvers.ipopt.monitor.IterationRelay`); fatrop
does not, and a probe in its Hessian stands in (`codesign.solvers.fatrop.probe`). Each hands its
reports to one `IterationMonitor`. A report callback that raises stops the solve; its exception
is kept for the solve template to re-raise once the solver has unwound.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager

from codesign.ocp.results import IterationReport
from codesign.ocp.setup import CancelCheck, IterationCallback


class IterationMonitor:
    """The iteration log, report callback and cancel request of the running solve."""

    def __init__(self) -> None:
        self.reset(None, None, time.perf_counter())

    def reset(
        self, on_iteration: IterationCallback | None, cancel: CancelCheck | None, started: float
    ) -> None:
        """Listen for the next solve (compiled solvers, and their monitors, are reused)."""
        self._on_iteration, self._cancel, self._started = on_iteration, cancel, started
        self.reports: list[IterationReport] = []
        self.callback_error: BaseException | None = None
        self.cancelled = False

    @contextmanager
    def muted(self) -> Iterator[None]:
        """Solver functions evaluated inside the block are no iterations: nothing is recorded."""
        self.reset(None, None, self._started)
        self.cancelled = True
        try:
            yield
        finally:
            self.cancelled = False

    @property
    def stopping(self) -> bool:
        """Whether the solve must stop (cancel requested or the report callback failed)."""
        return self.cancelled or self.callback_error is not None

    @property
    def log(self) -> tuple[IterationReport, ...]:
        """Every iteration seen so far."""
        return tuple(self.reports)

    def elapsed(self) -> float:
        """Wall time since the solve started, s."""
        return time.perf_counter() - self._started

    def record(self, report: IterationReport) -> bool:
        """Log and forward one iteration; returns whether the solve must stop."""
        self.reports.append(report)
        if self._on_iteration is not None:
            try:
                self._on_iteration(report)
            except Exception as error:  # re-raised by the solve template after unwinding
                self.callback_error = error
                return True
        return self.cancel_requested()

    def cancel_requested(self) -> bool:
        """Ask the cancel check; returns whether the solve must stop."""
        if self._cancel is not None and self._cancel():
            self.cancelled = True
        return self.stopping
