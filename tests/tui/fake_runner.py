"""Runners for the app tests that are not about the solve (`sessions.controller.Runner`).

`FakeRunner` solves nothing but checks the session the way the pipeline does
(`problem_inputs`: bad input raises the same error before any stage), reports each stage it
would run as started and finished, and returns a finished outcome without stage results;
`hold=True` keeps it "solving" until it is cancelled, for tests of the app during a run.
`ReplayRunner` replays a real run recorded once per test session (`recorded_run` in conftest):
its events, then its outcome.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from sessions import RunStatus, SessionSpec
from sessions.controller import PointCallback
from sessions.runs.inputs import problem_inputs
from sessions.runs.pipeline import (
    EventCallback,
    PipelineEvent,
    PipelineOutcome,
    Stage,
    StageFinished,
    StageReport,
    StageStarted,
    StageStatus,
)
from sessions.runs.studies import StudyKind, StudyResult

HOLD_POLL = 0.01
"""How often a holding fake checks its cancel, s."""


@dataclass
class FakeRunner:
    """Checks and reports like the pipeline, solves nothing; records what it was asked."""

    hold: bool = False
    """Keep the run or study going until cancelled (then its status is cancelled)."""
    runs: list[SessionSpec] = field(default_factory=list)
    studies: list[tuple[SessionSpec, StudyKind]] = field(default_factory=list)
    started: threading.Event = field(default_factory=threading.Event)
    """Set once a run or a study has begun (after the session passed its checks)."""

    def _held(self, cancel: Callable[[], bool]) -> bool:
        """Wait for `cancel` when holding; whether the job was cancelled."""
        self.started.set()
        while self.hold and not cancel():
            time.sleep(HOLD_POLL)
        return cancel()

    def run_pipeline(
        self,
        spec: SessionSpec,
        *,
        store_path: Path | None,
        skip: Collection[Stage],
        on_event: EventCallback,
        cancel: Callable[[], bool],
    ) -> PipelineOutcome:
        """Every stage not skipped starts and finishes at once (a hold keeps the first open)."""
        self.runs.append(spec)
        inputs = problem_inputs(spec)
        stages: list[StageReport] = []
        for stage in (stage for stage in Stage if stage not in skip):
            on_event(StageStarted(stage))
            if self._held(cancel):
                on_event(StageFinished(stage, StageStatus.CANCELLED, 0.0))
                return PipelineOutcome(RunStatus.CANCELLED, None, inputs)
            on_event(StageFinished(stage, StageStatus.FINISHED, 0.0))
            stages.append(StageReport(stage, StageStatus.FINISHED, 0, 0.0))
        return PipelineOutcome(RunStatus.FINISHED, None, inputs, stages=tuple(stages))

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
        """A study without points (a hold waits for its cancel first)."""
        self.studies.append((spec, kind))
        inputs = problem_inputs(spec)
        self._held(cancel)
        return StudyResult(kind, inputs.robot.joint_names, (), None)


@dataclass(frozen=True, eq=False)
class RecordedRun:
    """A real pipeline run: the session file it ran, its events and its outcome."""

    session: Path
    events: tuple[PipelineEvent, ...]
    outcome: PipelineOutcome


@dataclass
class ReplayRunner:
    """Replays a recorded real run for any session: its events, then its outcome."""

    recorded: RecordedRun

    def run_pipeline(
        self,
        spec: SessionSpec,
        *,
        store_path: Path | None,
        skip: Collection[Stage],
        on_event: EventCallback,
        cancel: Callable[[], bool],
    ) -> PipelineOutcome:
        """The recorded run; `spec` must be the recorded session (open its file)."""
        assert spec == self.recorded.outcome.inputs.spec, "replay the session that was run"
        assert not skip, "the recorded run ran every stage"
        for event in self.recorded.events:
            on_event(event)
        return self.recorded.outcome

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
        """Replays no study."""
        raise AssertionError("a ReplayRunner replays pipeline runs only")
