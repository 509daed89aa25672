"""What runs inside a pool's work units, and the loops every pool shares: a unit's cancel check,
the worker initializer, collecting futures as they finish, and the inline and Dask runners."""

from __future__ import annotations

import importlib
import os
import signal
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from typing import Any, TypeVar

from codesign.errors import EnvironmentProblem
from codesign.parallel.blas_threads import one_blas_thread
from codesign.parallel.parent_watch import die_with_parent

Result = TypeVar("Result")

POLL_INTERVAL = 0.2
"""How often a pool run checks its caller's `cancel`, s."""


def default_workers() -> int:
    """As many workers as this process may use cores."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


UNIT_CANCEL: list[Callable[[], bool] | None] = [None]
"""The cancel check of the work unit running in this process (see `unit_cancel`)."""


def unit_cancel() -> Callable[[], bool] | None:
    """The cancel check a work unit passes to its solver.

    In a pool worker it is the pool's stop event, set by the parent as soon as its own cancel
    fires, so a unit in progress stops at its next solver iteration instead of running to the
    end; run inline it is the caller's cancel. None outside `run_units` (and on Dask).
    """
    return UNIT_CANCEL[0]


PARENT_STOP_SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)
"""Signals a worker leaves to its parent: a terminal's Ctrl-C or hang-up, or `timeout`, reach
the whole process group, and the parent stops the run in order and keeps what finished."""


def ignore_interrupts(
    stop: Any = None,
    preload: Sequence[str] = (),
    parent: tuple[int, bool] | None = None,
) -> None:
    """Pool initializer: stop signals are the parent's to handle (it cancels and keeps
    results); `stop` (an Event) becomes this worker's `unit_cancel`; `preload` names modules to
    import now, while the parent is still preparing the work; `parent` (its pid, and whether
    the kernel may signal its death, see `die_with_parent`) ends this worker once it is gone;
    the worker's BLAS libraries run one thread each (`one_blas_thread`)."""
    if parent is not None:
        die_with_parent(parent[0], kernel_signal=parent[1])
    for signum in PARENT_STOP_SIGNALS:
        signal.signal(signum, signal.SIG_IGN)
    if stop is not None:
        UNIT_CANCEL[0] = stop.is_set
    for module in preload:
        importlib.import_module(module)
    one_blas_thread()  # for the worker's life: one process per core already


STOPPED_WAIT: list[float | None] = [None]
"""When this process began waiting for work units it had told to stop (time.monotonic, s);
None while it waits for none (see `stopped_units_wait`)."""


def stopped_units_wait() -> float | None:
    """How long this process has been waiting for work units it told to stop, s (None: it is
    not waiting for any). A unit inside one native call (a one-task solver's build) does not
    see the stop until the call returns, seconds later: a caller that can end the process
    (`app.hard_stop`) does so once this passes its grace."""
    since = STOPPED_WAIT[0]
    return None if since is None else time.monotonic() - since


def wait_stopped(stop: Any, pending: set[Future]) -> None:
    """Tell `pending` units to stop and wait until each has ended (the wait timed, see
    `stopped_units_wait`)."""
    stop_units(stop, pending)
    outer = STOPPED_WAIT[0]
    if outer is None and pending:
        STOPPED_WAIT[0] = time.monotonic()
    try:
        wait(pending)
    finally:
        STOPPED_WAIT[0] = outer


def collect_units(
    futures: dict[Future, int],
    results: list,
    on_done: Callable[[int, Any], None] | None,
    cancel: Callable[[], bool] | None,
    stop: Any,
) -> None:
    """Results as they finish; on cancel, pending units are dropped and running ones told to
    stop. Returns only when every unit has ended, so the pool's next run starts clean."""
    pending = set(futures)
    outer = STOPPED_WAIT[0]
    try:
        while pending:
            if stop.is_set() and STOPPED_WAIT[0] is None:  # told to stop: the wait is timed
                STOPPED_WAIT[0] = time.monotonic()
            done, pending = wait(pending, timeout=POLL_INTERVAL, return_when=FIRST_COMPLETED)
            for future in (f for f in done if not f.cancelled()):
                index = futures[future]
                results[index] = future.result()
                if on_done is not None and results[index] is not None:
                    on_done(index, results[index])
            if cancel is not None and not stop.is_set() and cancel():
                stop_units(stop, pending)
    except BaseException:  # Ctrl-C, a failed unit, a failing on_done: stop the rest first
        wait_stopped(stop, pending)
        raise
    finally:
        STOPPED_WAIT[0] = outer


def stop_units(stop: Any, pending: set[Future]) -> None:
    stop.set()
    for future in pending:
        future.cancel()


def ready() -> None:
    """A no-op unit: submitting one per worker makes the executor spawn them all."""


def run_unit(function: Callable[..., Result], *args: Any) -> Result | None:
    """Run one unit in a pool worker, or None if the pool was stopped before it began (the
    executor hands a few units to its queue ahead, and those cannot be cancelled)."""
    cancel = UNIT_CANCEL[0]
    if cancel is not None and cancel():
        return None
    return function(*args)


def run_inline(
    function: Callable[..., Result],
    arguments: Sequence[tuple[Any, ...]],
    on_done: Callable[[int, Result], None] | None,
    cancel: Callable[[], bool] | None,
) -> list[Result | None]:
    results: list[Result | None] = [None] * len(arguments)
    previous, UNIT_CANCEL[0] = UNIT_CANCEL[0], cancel
    try:
        for index, args in enumerate(arguments):
            if cancel is not None and cancel():
                break
            results[index] = function(*args)
            if on_done is not None:
                on_done(index, results[index])
    finally:
        UNIT_CANCEL[0] = previous
    return results


def run_on_dask(
    function: Callable[..., Result],
    arguments: Sequence[tuple[Any, ...]],
    address: str,
    on_done: Callable[[int, Result], None] | None,
    cancel: Callable[[], bool] | None,
) -> list[Result | None]:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise EnvironmentProblem(
            "WorkerPool(cluster=...) needs dask.distributed, which is not installed",
            hint="pip install 'codesign-tui[cluster]'",
        ) from None
    try:
        client = Client(address, timeout=10)
    except (OSError, TimeoutError) as error:
        raise EnvironmentProblem(
            f"cannot reach the Dask scheduler at {address} ({error})",
            hint="check the address and that the scheduler is running",
        ) from None
    results: list[Result | None] = [None] * len(arguments)
    with client:
        futures = [client.submit(function, *args, pure=False) for args in arguments]
        index_of = {future.key: index for index, future in enumerate(futures)}
        for future in as_completed(futures):
            index = index_of[future.key]
            results[index] = future.result()
            if on_done is not None:
                on_done(index, results[index])
            if cancel is not None and cancel():
                client.cancel(futures)
                break
    return results
