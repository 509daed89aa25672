"""Independent work units on a local process pool (default) or an existing Dask cluster.

Each unit is a picklable top-level function and its picklable arguments; results come back in
submission order whatever order they finish in. `on_done(index, result)` is called as each one
finishes, so callers can stream results into the session store. No home-made scheduler: the
local path is `concurrent.futures.ProcessPoolExecutor` (spawned workers, safe beside the TUI's
threads), the cluster path is `dask.distributed.Client`.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, TypeVar

from codesign.errors import EnvironmentProblem

Result = TypeVar("Result")


def default_workers() -> int:
    """As many workers as this process may use cores."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


_UNIT_CANCEL: list[Callable[[], bool] | None] = [None]
"""The cancel check of the work unit running in this process (see `unit_cancel`)."""


def unit_cancel() -> Callable[[], bool] | None:
    """The cancel check a work unit passes to its solver.

    In a pool worker it is the pool's stop event, set by the parent as soon as its own cancel
    fires, so a unit in progress stops at its next solver iteration instead of running to the
    end; run inline it is the caller's cancel. None outside `run_units` (and on Dask).
    """
    return _UNIT_CANCEL[0]


def ignore_interrupts(stop: Any = None) -> None:
    """Pool initializer: Ctrl-C is the parent's to handle (it cancels and keeps results);
    `stop` (an Event) becomes this worker's `unit_cancel`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if stop is not None:
        _UNIT_CANCEL[0] = stop.is_set


def run_units(
    function: Callable[..., Result],
    arguments: Sequence[tuple[Any, ...]],
    *,
    workers: int | None = None,
    cluster: str | None = None,
    on_done: Callable[[int, Result], None] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> list[Result | None]:
    """Run `function(*args)` for each args tuple; a cancelled unit's slot stays None.

    Args:
        function: A module-level (picklable) function.
        arguments: One tuple of picklable arguments per unit.
        workers: Local worker processes; None = one per core; 1 = run in this process.
        cluster: A Dask scheduler address (`tcp://host:port`); None = local.
        on_done: Called in this process with (index, result) as each unit finishes.
        cancel: Polled between completions; True stops submitting and drops pending units.
    """
    if cluster is not None:
        return _run_on_dask(function, arguments, cluster, on_done, cancel)
    count = workers or default_workers()
    if count <= 1 or len(arguments) <= 1:
        return _run_inline(function, arguments, on_done, cancel)
    context = multiprocessing.get_context("spawn")
    stop = context.Event()
    results: list[Result | None] = [None] * len(arguments)
    try:
        with ProcessPoolExecutor(
            max_workers=min(count, len(arguments)),
            mp_context=context,
            initializer=ignore_interrupts,
            initargs=(stop,),
        ) as pool:
            futures = {
                pool.submit(_unit, function, *args): index for index, args in enumerate(arguments)
            }
            _collect(futures, results, on_done, cancel, stop)
    except BrokenProcessPool:
        raise EnvironmentProblem(
            "a worker process died before finishing its work unit",
            hint="rerun with --workers 1 to see the error here; a script that starts work "
            "must guard it with `if __name__ == '__main__':`",
        ) from None
    return results


def _collect(
    futures: dict[Future, int],
    results: list,
    on_done: Callable[[int, Any], None] | None,
    cancel: Callable[[], bool] | None,
    stop: Any,
) -> None:
    """Results as they finish; on cancel, pending units are dropped and running ones told to
    stop (they return their best point, which is kept like any other result)."""
    pending = set(futures)
    while pending:
        done, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
        for future in (f for f in done if not f.cancelled()):
            index = futures[future]
            results[index] = future.result()
            if on_done is not None and results[index] is not None:
                on_done(index, results[index])
        if cancel is not None and not stop.is_set() and cancel():
            stop.set()
            for future in pending:
                future.cancel()


def _unit(function: Callable[..., Result], *args: Any) -> Result | None:
    """Run one unit in a pool worker, or None if the pool was stopped before it began (the
    executor hands a few units to its queue ahead, and those cannot be cancelled)."""
    cancel = _UNIT_CANCEL[0]
    if cancel is not None and cancel():
        return None
    return function(*args)


def _run_inline(
    function: Callable[..., Result],
    arguments: Sequence[tuple[Any, ...]],
    on_done: Callable[[int, Result], None] | None,
    cancel: Callable[[], bool] | None,
) -> list[Result | None]:
    results: list[Result | None] = [None] * len(arguments)
    previous, _UNIT_CANCEL[0] = _UNIT_CANCEL[0], cancel
    try:
        for index, args in enumerate(arguments):
            if cancel is not None and cancel():
                break
            results[index] = function(*args)
            if on_done is not None:
                on_done(index, results[index])
    finally:
        _UNIT_CANCEL[0] = previous
    return results


def _run_on_dask(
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
            "--cluster needs dask.distributed, which is not installed",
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
