"""`WorkerPool.run` on a participating pool: this process solves units beside the workers."""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from typing import TYPE_CHECKING, Any

from codesign.parallel.units import (
    POLL_INTERVAL,
    UNIT_CANCEL,
    Result,
    collect_units,
    run_unit,
    wait_stopped,
)

if TYPE_CHECKING:
    from codesign.parallel.pool import WorkerPool


def run_beside(
    pool: WorkerPool,
    function: Callable[..., Result],
    arguments: Sequence[tuple[Any, ...]],
    on_done: Callable[[int, Result], None] | None,
    cancel: Callable[[], bool] | None,
) -> list[Result | None]:
    """`WorkerPool.run` with this process solving units beside the worker processes: both
    take the next unit from one counter; `on_done` is called in this thread only (the workers'
    results between this process's units)."""
    executor, stop = pool._executor, pool._stop
    assert executor is not None
    stop.clear()
    claims, lock, halt = iter(range(len(arguments))), threading.Lock(), threading.Event()
    futures: dict[Future, int] = {}

    def claim() -> int | None:
        with lock:
            return None if halt.is_set() else next(claims, None)

    def feed() -> None:  # keeps every worker process busy (a thread)
        running: set[Future] = set()
        while not halt.is_set():  # halted: leaves at once, not when its units end
            running = {future for future in running if not future.done()}
            if len(running) >= pool.processes:
                wait(running, timeout=POLL_INTERVAL, return_when=FIRST_COMPLETED)
                continue
            index = claim()
            if index is None:
                return
            try:
                future = executor.submit(run_unit, function, *arguments[index])
            except RuntimeError:  # the pool was closed
                return
            with lock:
                futures[future] = index
            running.add(future)

    results: list[Result | None] = [None] * len(arguments)
    failure: list[BaseException] = []

    def stopping() -> bool:
        """The unit's cancel check (called at every solver iteration): passes the workers'
        finished results on, and the caller's cancel to the workers as it fires."""
        try:
            _deliver_finished(futures, lock, results, on_done)
            if cancel is not None and not stop.is_set() and cancel():
                halt.set()
                stop.set()
        except BaseException as error:  # raised below, once the solve has unwound
            failure.append(error)
            halt.set()
            stop.set()
        return stop.is_set()

    feeder = threading.Thread(target=feed, name="beside", daemon=True)
    feeder.start()
    previous, UNIT_CANCEL[0] = UNIT_CANCEL[0], stopping
    try:
        while not stopping() and (index := claim()) is not None:
            results[index] = function(*arguments[index])
            if failure:
                raise failure[0]
            if on_done is not None:
                on_done(index, results[index])
        if failure:
            raise failure[0]
        halt.set()
        feeder.join()
        collect_units(_undelivered(futures, lock), results, on_done, cancel, stop)
    except BaseException:
        halt.set()
        feeder.join()
        wait_stopped(stop, set(_undelivered(futures, lock)))
        raise
    finally:
        UNIT_CANCEL[0] = previous
    return results


def _undelivered(futures: dict[Future, int], lock: threading.Lock) -> dict[Future, int]:
    with lock:
        return dict(futures)


def _deliver_finished(
    futures: dict[Future, int],
    lock: threading.Lock,
    results: list,
    on_done: Callable[[int, Any], None] | None,
) -> None:
    """Pass the workers' finished results on (and forget them)."""
    with lock:
        finished = [(f, i) for f, i in futures.items() if f.done()]
        for future, _ in finished:
            del futures[future]
    for future, index in finished:
        if future.cancelled():
            continue
        results[index] = future.result()
        if on_done is not None and results[index] is not None:
            on_done(index, results[index])
