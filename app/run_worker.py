"""The body of the run worker: runs the engine's pipeline and relays its events as messages.

The pipeline runs in a child process (`app.run_child`), so a crash or an out-of-memory kill in
the native solver ends the run with an error dialog instead of taking the UI down, and quitting
stops the solve. This function runs in a Textual worker thread; it only posts messages and never
touches a widget. (Responsiveness measured the same with the pipeline in the thread itself.)
"""

from __future__ import annotations

import multiprocessing
import queue as queue_module
from collections.abc import Callable, Collection
from pathlib import Path
from typing import Any

from textual.message import Message

from app.messages import RunFinished, RunIterated, RunStageChanged, RunStageProgressed
from app.run_child import child_main
from codesign import errors
from codesign.ocp.results import IterationReport
from sessions import SessionSpec
from sessions import errors as session_errors
from sessions.runs.pipeline import (
    PipelineEvent,
    PipelineOutcome,
    Stage,
    StageIteration,
    StageProgress,
)

POLL_PERIOD = 0.1
"""How often the worker checks for cancellation and a dead child, s."""
STOP_GRACE = 5.0
"""How long a cancelled child may take to stop its solve and store the run, s; then it is
terminated (the store marks a run whose process is gone as interrupted)."""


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


def _error(kind: str, message: str, hint: str) -> Exception:
    """Rebuild the child's error (a CodesignError subclass when it was one)."""
    for module in (errors, session_errors):
        cls = getattr(module, kind, None) if kind else None
        if isinstance(cls, type) and issubclass(cls, errors.CodesignError):
            return cls(message, hint=hint)
    return errors.EnvironmentProblem(message, hint=hint)


def run_session(
    spec: SessionSpec,
    *,
    store_path: Path | None,
    skip: Collection[Stage],
    cancel: Callable[[], bool],
    post: Callable[[Message], object],
) -> PipelineOutcome:
    """Run the pipeline on `spec` in a child process, storing the run at `store_path`.

    Raises:
        CodesignError: Bad input (reported before any solve), or the child died.
    """
    context = multiprocessing.get_context("spawn")
    channel: Any = context.Queue()
    stop = context.Event()
    child = context.Process(
        target=child_main, args=(spec, store_path, tuple(skip), channel, stop), daemon=False
    )
    child.start()
    relay = EventRelay(post)
    try:
        while True:
            if cancel():
                stop.set()
            try:
                item = channel.get(timeout=POLL_PERIOD)
            except queue_module.Empty:
                if not child.is_alive():
                    raise errors.EnvironmentProblem(
                        f"the solver process stopped unexpectedly (exit code {child.exitcode})",
                        hint="out of memory or killed; run with fewer tasks or points",
                    ) from None
                continue
            if item[0] == "event":
                relay(item[1])
            elif item[0] == "error":
                raise _error(*item[1:])
            else:
                outcome: PipelineOutcome = item[1]
                break
    finally:
        stop.set()
        child.join(timeout=STOP_GRACE)
        if child.is_alive():  # a solve deaf to the stop event must not keep the app open
            child.terminate()
            child.join(timeout=STOP_GRACE)
    post(RunFinished(outcome))
    return outcome
