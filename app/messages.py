"""Messages the run and study workers post to the UI (workers never touch widgets)."""

from __future__ import annotations

from dataclasses import dataclass

from textual.message import Message

from codesign.ocp.results import IterationReport
from sessions.controller import RunJob, StudyJob
from sessions.runs.pipeline import (
    PipelineOutcome,
    Stage,
    StageFinished,
    StagePhase,
    StageProgress,
    StageStarted,
)
from sessions.runs.studies import StudyPoint, StudyResult


@dataclass
class RunIterated(Message):
    """A solver took an iteration: the co-design's whole log so far (only the newest message
    matters), or a later stage's latest report."""

    stage: Stage
    log: tuple[IterationReport, ...]

    def can_replace(self, message: Message) -> bool:
        """A newer log of the same stage supersedes an older one still in the queue."""
        return isinstance(message, RunIterated) and message.stage == self.stage


@dataclass
class RunStageProgressed(Message):
    """A stage finished some of its independent units (cases, candidates, tasks)."""

    event: StageProgress

    def can_replace(self, message: Message) -> bool:
        """Only the newest progress of a stage matters."""
        return isinstance(message, RunStageProgressed) and message.event.stage == self.event.stage


@dataclass
class RunStageChanged(Message):
    """A stage started or finished."""

    event: StageStarted | StageFinished


@dataclass
class RunPhaseChanged(Message):
    """A stage says what it does before its first iteration (building, compiling, solving)."""

    event: StagePhase


@dataclass
class RunFinished(Message):
    """The pipeline returned (finished, cancelled or failed)."""

    outcome: PipelineOutcome
    job: RunJob
    """The job that ran it (whose session it was: `SessionController.owns`)."""


@dataclass
class StudyPointFinished(Message):
    """A point of the running study finished (`done` of `total`, reused points included)."""

    done: int
    total: int
    point: StudyPoint


@dataclass
class StudyFinished(Message):
    """The study returned (finished or cancelled)."""

    result: StudyResult
    job: StudyJob
    """The job that ran it (whose session it was: `SessionController.owns`)."""
