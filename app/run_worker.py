"""What the run and study workers relay: the runner's events and points as UI messages.

The solve itself runs wherever the controller's `Runner` runs it (the designer's runs every
run and study in a child process, `sessions.runs.child`); the Textual worker threads only call
the job and post these messages, never touching a widget.
"""

from __future__ import annotations

from collections.abc import Callable

from textual.message import Message

from app.messages import RunIterated, RunStageChanged, RunStageProgressed, StudyPointFinished
from codesign.ocp.results import IterationReport
from sessions.runs.pipeline import PipelineEvent, Stage, StageIteration, StageProgress
from sessions.runs.studies import StudyPoint


class EventRelay:
    """Turns pipeline events into UI messages, keeping each stage's iteration log."""

    def __init__(self, post: Callable[[Message], object]) -> None:
        self._post = post
        self._logs: dict[Stage, list[IterationReport]] = {}

    def __call__(self, event: PipelineEvent) -> None:
        if isinstance(event, StageIteration):
            log = self._logs.setdefault(event.stage, [])
            log.append(event.report)
            self._post(RunIterated(event.stage, tuple(log)))
        elif isinstance(event, StageProgress):
            self._post(RunStageProgressed(event))
        else:
            self._post(RunStageChanged(event))


class PointRelay:
    """Turns finished study points into UI messages."""

    def __init__(self, post: Callable[[Message], object]) -> None:
        self._post = post

    def __call__(self, done: int, total: int, point: StudyPoint) -> None:
        self._post(StudyPointFinished(done, total, point))
