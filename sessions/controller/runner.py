"""What runs a session's pipeline and studies for the controller, and the jobs it hands out.

The controller never solves itself: it is given a `Runner`. The designer's is
`sessions.runs.child.ChildProcessRunner` (every run and study in its own process); a test that
is not about the solve gives a fast one. A job is accepted on the caller's thread (checks and a
snapshot of the session) and executed, blocking, on a worker thread.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from sessions.runs.pipeline import EventCallback, PipelineOutcome, Stage
from sessions.runs.studies import StudyKind, StudyPoint, StudyResult
from sessions.spec import SessionSpec

PointCallback = Callable[[int, int, StudyPoint], None]
"""Called with (points done, points in all, the point) as each study point finishes."""


class Runner(Protocol):
    """Runs the pipeline and the studies (`sessions.runs.pipeline.run_pipeline`,
    `sessions.runs.studies.run_study`), storing them at `store_path` when given."""

    def run_pipeline(
        self,
        spec: SessionSpec,
        *,
        store_path: Path | None,
        skip: Collection[Stage],
        on_event: EventCallback,
        cancel: Callable[[], bool],
    ) -> PipelineOutcome:
        """Run every stage not in `skip`, reporting through `on_event`; stop when `cancel()`.

        Raises:
            CodesignError: Bad input (before any solve), or the solve could not go on.
        """
        ...

    def run_study(
        self,
        spec: SessionSpec,
        kind: StudyKind,
        *,
        values: Sequence[float] | None,
        store_path: Path | None,
        on_point: PointCallback,
        cancel: Callable[[], bool],
    ) -> StudyResult:
        """Run the study's points not already stored; stop when `cancel()`.

        Raises:
            CodesignError: Bad input (before any point), or the study could not go on.
        """
        ...


@dataclass(frozen=True, slots=True, eq=False)
class RunJob:
    """An accepted pipeline run of the session as it was when the run was asked for."""

    spec: SessionSpec
    store_path: Path | None
    skip: frozenset[Stage]
    warning: str
    """The size check's warning ("" when the run is comfortably small)."""
    runner: Runner
    session: int = 0
    """The `SessionController.opened` count it was accepted under (whose session it is)."""
    cancel: threading.Event = field(default_factory=threading.Event)
    done: threading.Event = field(default_factory=threading.Event)

    def execute(self, on_event: EventCallback) -> PipelineOutcome:
        """Run it (blocking; call it on a worker thread)."""
        try:
            return self.runner.run_pipeline(
                self.spec,
                store_path=self.store_path,
                skip=self.skip,
                on_event=on_event,
                cancel=self.cancel.is_set,
            )
        finally:
            self.done.set()


@dataclass(frozen=True, slots=True, eq=False)
class StudyJob:
    """An accepted study of the session as it was when the study was asked for."""

    spec: SessionSpec
    store_path: Path | None
    kind: StudyKind
    values: tuple[float, ...] | None
    """The values varied (None: the kind's defaults)."""
    total: int | None
    """Points the study solves (None for a single-task study: one per task)."""
    joint_names: tuple[str, ...]
    warning: str
    runner: Runner
    session: int = 0
    """The `SessionController.opened` count it was accepted under (whose session it is)."""
    cancel: threading.Event = field(default_factory=threading.Event)
    done: threading.Event = field(default_factory=threading.Event)

    def execute(self, on_point: PointCallback) -> StudyResult:
        """Run it (blocking; call it on a worker thread)."""
        try:
            return self.runner.run_study(
                self.spec,
                self.kind,
                values=self.values,
                store_path=self.store_path,
                on_point=on_point,
                cancel=self.cancel.is_set,
            )
        finally:
            self.done.set()


def is_running(job: RunJob | StudyJob | None) -> bool:
    """Whether `job` was accepted and has not returned yet."""
    return job is not None and not job.done.is_set()
