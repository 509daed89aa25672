"""The real `Runner`: every pipeline run and every study in its own spawned process.

A solve holding the GIL cannot then freeze the caller (the TUI), a crash or an out-of-memory
kill in the native solver ends the run with an error instead of taking the caller down, and the
caller's quitting stops the solve. The child imports only the engine and sessions. It sends
("progress", item) for each pipeline event or finished study point, then one of
("result", outcome) or ("error", kind, message, hint) through a multiprocessing queue, and stops
its solve when the parent sets `stop`.
"""

from __future__ import annotations

import multiprocessing
import queue as queue_module
import traceback
from collections.abc import Callable, Collection, Sequence
from contextlib import nullcontext
from pathlib import Path
from typing import Any

from codesign import errors
from sessions import errors as session_errors
from sessions.runs.pipeline import EventCallback, PipelineOutcome, Stage, run_pipeline
from sessions.runs.studies import (
    StudyKind,
    StudyPoint,
    StudyResult,
    run_study,
    study_workers,
)
from sessions.spec import SessionSpec
from sessions.store import open_store

POLL_PERIOD = 0.1
"""How often the parent checks for cancellation and a dead child, s."""
STOP_GRACE = 5.0
"""How long a cancelled child may take to stop its solve and store the run, s; then it is
terminated (the store marks a run whose process is gone as interrupted)."""

Send = Callable[[object], None]


class ChildProcessRunner:
    """Runs the pipeline and the studies in a child process each (the designer's `Runner`)."""

    def run_pipeline(
        self,
        spec: SessionSpec,
        *,
        store_path: Path | None,
        skip: Collection[Stage],
        on_event: EventCallback,
        cancel: Callable[[], bool],
    ) -> PipelineOutcome:
        """`run_pipeline` on `spec` in a child; its events reach `on_event` in this process.

        Raises:
            CodesignError: Bad input (reported before any solve), or the child died.
        """
        outcome: PipelineOutcome = run_in_child(
            pipeline_work, (spec, store_path, tuple(skip)), relay=on_event, cancel=cancel
        )
        return outcome

    def run_study(
        self,
        spec: SessionSpec,
        kind: StudyKind,
        *,
        values: Sequence[float] | None,
        store_path: Path | None,
        on_point: Callable[[int, int, StudyPoint], None],
        cancel: Callable[[], bool],
    ) -> StudyResult:
        """`run_study` on `spec` in a child (the points stream into the store when given; a
        rerun skips them); each finished point reaches `on_point`.

        Raises:
            CodesignError: Bad input (reported before any point), or the child died.
        """
        arguments = (spec, kind, tuple(values) if values is not None else None, store_path)
        result: StudyResult = run_in_child(
            study_work, arguments, relay=lambda item: on_point(*item), cancel=cancel
        )
        return result


def pipeline_work(
    spec: SessionSpec,
    store_path: Path | None,
    skip: tuple[Stage, ...],
    *,
    send: Send,
    cancel: Callable[[], bool],
) -> PipelineOutcome:
    """The pipeline (runs in the child), stored at `store_path` when given."""
    with open_store(store_path) if store_path is not None else nullcontext() as store:
        return run_pipeline(spec, store=store, skip=skip, on_event=send, cancel=cancel)


def study_work(
    spec: SessionSpec,
    kind: StudyKind,
    values: tuple[float, ...] | None,
    store_path: Path | None,
    *,
    send: Send,
    cancel: Callable[[], bool],
) -> StudyResult:
    """The study (runs in the child): one point per core at a time when they fit in memory
    together, else one after another (the size check before the child allowed one)."""

    def point_done(done: int, total: int, point: StudyPoint) -> None:
        send((done, total, point))

    with open_store(store_path) if store_path is not None else nullcontext() as store:
        return run_study(
            spec,
            kind,
            values=values,
            store=store,
            workers=study_workers(spec, kind, values),
            on_point=point_done,
            cancel=cancel,
        )


def run_in_child(
    work: Callable[..., Any],
    arguments: tuple[Any, ...],
    *,
    relay: Callable[[Any], object],
    cancel: Callable[[], bool],
) -> Any:
    """`work(*arguments, send=..., cancel=...)` in a spawned child; what it sends goes to
    `relay` here, its return value is returned and its CodesignError raised here.

    Raises:
        CodesignError: The child's (rebuilt), or EnvironmentProblem when it died.
    """
    context = multiprocessing.get_context("spawn")
    channel: Any = context.Queue()
    stop = context.Event()
    # Not a daemon: the pipeline starts pool workers, which a daemonic process may not have.
    child = context.Process(target=child_main, args=(work, arguments, channel, stop), daemon=False)
    child.start()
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
            if item[0] == "progress":
                relay(item[1])
            elif item[0] == "error":
                raise _error(*item[1:])
            else:
                return item[1]
    finally:
        stop.set()
        child.join(timeout=STOP_GRACE)
        if child.is_alive():  # a solve deaf to the stop event must not keep the caller open
            child.terminate()
            child.join(timeout=STOP_GRACE)


def child_main(work: Callable[..., Any], arguments: tuple[Any, ...], queue: Any, stop: Any) -> None:
    """Run `work` and report through `queue` (runs in the child process)."""

    def send(item: object) -> None:
        queue.put(("progress", item))

    try:
        result = work(*arguments, send=send, cancel=stop.is_set)
    except errors.CodesignError as error:
        queue.put(("error", type(error).__name__, error.message, error.hint))
        return
    except Exception as error:  # report any failure to the parent instead of dying silently
        detail = "".join(traceback.format_exception_only(error)).strip()
        queue.put(("error", "", detail, "this is a bug in codesign-tui; please report it"))
        return
    queue.put(("result", result))


def _error(kind: str, message: str, hint: str) -> Exception:
    """Rebuild the child's error (a CodesignError subclass when it was one)."""
    for module in (errors, session_errors):
        cls = getattr(module, kind, None) if kind else None
        if isinstance(cls, type) and issubclass(cls, errors.CodesignError):
            return cls(message, hint=hint)
    return errors.EnvironmentProblem(message, hint=hint)
