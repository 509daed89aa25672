"""What the run and study workers relay: the runner's events and points as UI messages.

The solve itself runs wherever the controller's `Runner` runs it (the designer's runs every
run and study in a child process, `sessions.runs.child`); the Textual worker threads only call
the job and post these messages, never touching a widget.

Each relay posts its job's last message (the outcome) through the same queue as its events:
the panel's. Posted to the screen instead, it could be handled before the panel's queue had
drained, and a late point then added a row to the finished table (CI saw 5 rows for 3 points).
The panel has no handler for it, so it bubbles to the screen after every event before it.
"""

from __future__ import annotations

from collections.abc import Callable

from textual.message import Message

from app.messages import (
    RunFinished,
    RunIterated,
    RunPhaseChanged,
    RunStageChanged,
    RunStageProgressed,
    StudyFinished,
    StudyPointFinished,
)
from codesign.ocp.results import IterationReport
from sessions.controller import RunJob, StudyJob
from sessions.runs.pipeline import (
    PipelineEvent,
    PipelineOutcome,
    Stage,
    StageIteration,
    StagePhase,
    StageProgress,
)
from sessions.runs.studies import StudyPoint, StudyResult


class EventRelay:
    """Turns pipeline events into UI messages, keeping the co-design's iteration log (later
    stages' iterations are shown as progress, so only their latest report goes on)."""

    def __init__(self, post: Callable[[Message], object]) -> None:
        self._post = post
        self._logs: dict[Stage, list[IterationReport]] = {}

    def __call__(self, event: PipelineEvent) -> None:
        if isinstance(event, StageIteration):
            if event.stage is not Stage.CODESIGN:
                self._post(RunIterated(event.stage, (event.report,)))
                return
            log = self._logs.setdefault(event.stage, [])
            log.append(event.report)
            self._post(RunIterated(event.stage, tuple(log)))
        elif isinstance(event, StageProgress):
            self._post(RunStageProgressed(event))
        elif isinstance(event, StagePhase):
            self._post(RunPhaseChanged(event))
        else:
            self._post(RunStageChanged(event))

    def finished(self, outcome: PipelineOutcome, job: RunJob) -> None:
        """The run returned: after every event it relayed."""
        self._post(RunFinished(outcome, job))


class PointRelay:
    """Turns finished study points into UI messages."""

    def __init__(self, post: Callable[[Message], object]) -> None:
        self._post = post

    def __call__(self, done: int, total: int, point: StudyPoint) -> None:
        self._post(StudyPointFinished(done, total, point))

    def finished(self, result: StudyResult, job: StudyJob) -> None:
        """The study returned: after every point it relayed."""
        self._post(StudyFinished(result, job))
