"""What the run and study workers relay: the runner's events and points as UI messages.

The solve itself runs wherever the controller's `Runner` runs it (the designer's runs every
run and study in a child process, `sessions.runs.child`); the Textual worker threads only call
the job and post these messages, never touching a widget.

Each relay hands its job's last message (the outcome) to the screen only once the panel has
handled every event it relayed before: posted straight to the screen, it could be handled
while the panel's queue still held points, which then added rows to the finished table (CI saw
5 rows for 3 points).
"""

from __future__ import annotations

from textual.message import Message
from textual.message_pump import MessagePump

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


def post_after(panel: MessagePump, screen: MessagePump, message: Message) -> None:
    """Post `message` to `screen` once `panel` has handled every message queued before it."""
    if not panel.call_later(screen.post_message, message):  # the panel is closing
        screen.post_message(message)


class _Relay:
    """Posts a job's events to `panel` and its outcome to `screen`, after them."""

    def __init__(self, panel: MessagePump, screen: MessagePump) -> None:
        self._panel, self._screen = panel, screen
        self._post = panel.post_message

    def _finish(self, message: Message) -> None:
        post_after(self._panel, self._screen, message)


class EventRelay(_Relay):
    """Turns pipeline events into UI messages for `panel`, keeping the co-design's iteration log
    (later stages' iterations are shown as progress, so only their latest report goes on)."""

    def __init__(self, panel: MessagePump, screen: MessagePump) -> None:
        super().__init__(panel, screen)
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
        """The run returned: tell the screen, after every event relayed."""
        self._finish(RunFinished(outcome, job))


class PointRelay(_Relay):
    """Turns finished study points into UI messages for `panel`."""

    def __call__(self, done: int, total: int, point: StudyPoint) -> None:
        self._post(StudyPointFinished(done, total, point))

    def finished(self, result: StudyResult, job: StudyJob) -> None:
        """The study returned: tell the screen, after every point relayed."""
        self._finish(StudyFinished(result, job))
