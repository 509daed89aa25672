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
import os
import queue as queue_module
import tempfile
import time
import traceback
from collections.abc import Callable, Collection, Sequence
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from codesign import errors
from codesign.liveness import start_marker
from codesign.parallel.parent_watch import die_with_parent, spawned_from_main_thread
from sessions import errors as session_errors
from sessions.crash_reports import where_saved
from sessions.engine_names import session_terms
from sessions.runs.inputs import problem_inputs
from sessions.runs.pipeline import (
    EventCallback,
    PipelineEvent,
    PipelineOutcome,
    Stage,
    StageFinished,
    StageIteration,
    StagePhase,
    run_pipeline,
)
from sessions.runs.process_tree import kill_tree
from sessions.runs.semaphores import record_semaphores, release_semaphores
from sessions.runs.studies import (
    StudyKind,
    StudyPoint,
    StudyResult,
    run_study,
    stopped_study,
    study_workers,
)
from sessions.spec import SessionSpec
from sessions.store import open_store
from sessions.store_records import RunStatus

POLL_PERIOD = 0.1
"""How often the parent checks for cancellation and a dead child, s."""
EXIT_DRAIN_S = 1.0
"""How long to wait, once the child is gone, for what it sent last (its result or error), s."""
CANCEL_GRACE = 1.5
"""How long a cancelled co-design may take to stop and store its best point, s; then its
process is ended (`SolveWatch.end_now`)."""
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
        watch = SolveWatch(on_event)
        outcome = run_in_child(
            pipeline_work,
            (spec, store_path, tuple(skip)),
            relay=watch,
            cancel=cancel,
            end_on_cancel=watch.end_now,
            store_path=store_path,
        )
        if isinstance(outcome, Ended):  # cancelled before the co-design's first iteration
            return PipelineOutcome(RunStatus.CANCELLED, outcome.run_id, problem_inputs(spec))
        assert isinstance(outcome, PipelineOutcome)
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
        received: list[StudyPoint] = []

        def point_done(done: int, total: int, point: StudyPoint) -> None:
            received.append(point)
            on_point(done, total, point)

        result = run_in_child(
            study_work,
            arguments,
            relay=lambda item: point_done(*item),
            cancel=cancel,
            end_on_cancel=lambda waited: True,  # the point in progress is dropped
            store_path=store_path,
        )
        if isinstance(result, Ended):
            return stopped_study(spec, kind, values, store_path, received, result.run_id)
        assert isinstance(result, StudyResult)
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
    """The study (runs in the child): one point per core at a time on the child's worker
    processes when they fit in memory together, else one after another here (the size check
    before the child allowed one)."""

    def point_done(done: int, total: int, point: StudyPoint) -> None:
        send((done, total, point))

    with open_store(store_path) if store_path is not None else nullcontext() as store:
        return run_study(
            spec,
            kind,
            values=values,
            store=store,
            workers=study_workers(spec, kind, values),
            solve_here=False,  # each point is sent on as it finishes, none held back
            on_point=point_done,
            cancel=cancel,
        )


@dataclass(frozen=True, slots=True)
class Ended:
    """What `run_in_child` returns when it ended the child on a cancel."""

    run_ids: tuple[int, ...]
    """The runs the child had opened in the store, now closed as cancelled."""

    @property
    def run_id(self) -> int | None:
        return self.run_ids[0] if self.run_ids else None


class SolveWatch:
    """Relays a pipeline child's events, following whether its solve would see a cancel now.

    It would not before its first stage (spawning, imports, the worker pool) nor in a phase
    that says so (`StagePhase.interruptible`), until the next iteration or the stage's end.
    """

    def __init__(self, relay: EventCallback) -> None:
        self._relay = relay
        self.deaf = True
        self.in_codesign = True
        """No stage has finished yet: ending the child loses only the co-design in progress."""

    def __call__(self, event: PipelineEvent) -> None:
        if isinstance(event, StagePhase):
            self.deaf = not event.interruptible
        elif isinstance(event, StageIteration | StageFinished):
            self.deaf = False
        if isinstance(event, StageFinished):
            self.in_codesign = False
        self._relay(event)

    def end_now(self, waited: float) -> bool:
        """Whether to end the child `waited` s after a cancel: at once while it cannot see the
        cancel; after CANCEL_GRACE in the co-design (it stops at its next iteration and keeps
        its best point, unless checking and storing that point takes longer, as at 50 tasks
        on a loaded machine); never in later stages (their finished results would go)."""
        return self.deaf or (self.in_codesign and waited > CANCEL_GRACE)


def run_in_child(
    work: Callable[..., Any],
    arguments: tuple[Any, ...],
    *,
    relay: Callable[[Any], object],
    cancel: Callable[[], bool],
    end_on_cancel: Callable[[float], bool] = lambda waited: False,
    store_path: Path | None = None,
) -> Any:
    """`work(*arguments, send=..., cancel=...)` in a spawned child; what it sends goes to
    `relay` here, its return value is returned and its CodesignError raised here.

    A cancel sets the child's stop event (its solve stops at the next iteration); once
    `end_on_cancel(seconds since the cancel)` holds, the child and the processes it started are
    killed, the runs it opened in the store at `store_path` are closed as cancelled, and
    `Ended` says which.

    Raises:
        CodesignError: The child's (rebuilt), or EnvironmentProblem when it died.
    """
    context = multiprocessing.get_context("spawn")
    channel: Any = context.Queue()
    stop = context.Event()
    handle, name = tempfile.mkstemp(prefix="codesign-semaphores-", suffix=".txt")
    os.close(handle)
    semaphores = Path(name)
    # Not a daemon: the pipeline starts pool workers, which a daemonic process may not have.
    parent = (os.getpid(), spawned_from_main_thread())  # the child ends when this process does
    child = context.Process(
        target=child_main,
        args=(work, arguments, channel, stop, semaphores, parent),
        daemon=False,
    )
    child.start()
    marker = start_marker(child.pid) if child.pid is not None else None
    cancelled_at: float | None = None
    try:
        while True:
            if cancel():
                stop.set()
                cancelled_at = cancelled_at or time.monotonic()
                if end_on_cancel(time.monotonic() - cancelled_at):
                    return Ended(_end(child, marker, store_path))
            item = _next_item(channel, child)
            if item is None:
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
        if not child.is_alive():  # killed or terminated: its semaphores are still there
            release_semaphores(semaphores)


def _next_item(channel: Any, child: Any) -> Any:
    """The child's next message, None when there is none yet.

    Raises:
        EnvironmentProblem: The child is gone without a last word.
    """
    try:
        return channel.get(timeout=POLL_PERIOD)
    except queue_module.Empty:
        if child.is_alive():
            return None
    # Gone: what it sent just before exiting may still be on its way through the pipe (a
    # loaded machine showed "stopped unexpectedly" instead of the child's own error).
    try:
        return channel.get(timeout=EXIT_DRAIN_S)
    except queue_module.Empty:
        raise errors.EnvironmentProblem(
            f"the solver process stopped unexpectedly (exit code {child.exitcode})",
            hint="out of memory or killed; run with fewer tasks or points",
        ) from None


def _end(child: Any, marker: str | None, store_path: Path | None) -> tuple[int, ...]:
    """Kill the child and its workers; close the runs it left open as cancelled."""
    if child.pid is None:
        return ()
    kill_tree(child.pid)
    child.join(timeout=STOP_GRACE)  # reaped before the store checks whose runs are alive
    if store_path is None:
        return ()
    with open_store(store_path) as store:
        return tuple(store.close_runs_of(child.pid, marker, RunStatus.CANCELLED))


def child_main(
    work: Callable[..., Any],
    arguments: tuple[Any, ...],
    queue: Any,
    stop: Any,
    semaphores: Path,
    parent: tuple[int, bool] | None = None,
) -> None:
    """Run `work` and report through `queue` (runs in the child process); end at once if the
    `parent` (its pid, and whether the kernel may signal its death) is gone. The semaphores it
    creates are named in the file `semaphores`, for the parent to release if it is killed."""
    if parent is not None:
        die_with_parent(parent[0], kernel_signal=parent[1])
    record_semaphores(semaphores)

    def send(item: object) -> None:
        queue.put(("progress", item))

    try:
        result = work(*arguments, send=send, cancel=stop.is_set)
    except errors.CodesignError as error:
        error = session_terms(error)
        queue.put(("error", type(error).__name__, error.message, error.hint))
        return
    except Exception as error:  # report any failure to the parent instead of dying silently
        detail = "".join(traceback.format_exception_only(error)).strip()
        hint = (
            f"this is a bug in codesign-tui: {where_saved(error)}; please report it with that file"
        )
        queue.put(("error", "", detail, hint))
        return
    queue.put(("result", result))


def _error(kind: str, message: str, hint: str) -> Exception:
    """Rebuild the child's error (a CodesignError subclass when it was one)."""
    for module in (errors, session_errors):
        cls = getattr(module, kind, None) if kind else None
        if isinstance(cls, type) and issubclass(cls, errors.CodesignError):
            return cls(message, hint=hint)
    return errors.EnvironmentProblem(message, hint=hint)
