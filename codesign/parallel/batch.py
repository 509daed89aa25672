"""Units handed to a pool now and collected later (`WorkerPool.submit`), and the feeder that
keeps ahead batches to every worker but one."""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING, Generic

from codesign.errors import EnvironmentProblem
from codesign.parallel.units import (
    POLL_INTERVAL,
    Result,
    collect_units,
    run_inline,
    run_on_dask,
    run_unit,
    wait_stopped,
)

if TYPE_CHECKING:
    from codesign.parallel.pool import WorkerPool


class Batch(Generic[Result]):
    """Work units handed to a pool (`WorkerPool.submit`); end each with `collect` or `cancel`."""

    def __init__(
        self, pool: WorkerPool, function: Callable[..., Result], arguments: Sequence[tuple]
    ) -> None:
        self._pool, self._function, self._arguments = pool, function, list(arguments)
        self._futures: dict[Future, int] = {}
        self._lock = threading.Lock()
        self._executor = pool._local_executor(len(self._arguments))
        self.local = self._executor is not None
        """Whether the units go to local worker processes."""
        if self.local:
            pool._stop.clear()  # a stop left by an earlier run (which waited for its units)

    def send_next(self) -> Future | None:
        """Submit the next unsent unit; None when all are sent (or the pool is gone)."""
        with self._lock:
            index = len(self._futures)
            if index >= len(self._arguments) or self._executor is None:
                return None
            try:
                future = self._executor.submit(run_unit, self._function, *self._arguments[index])
            except (BrokenProcessPool, RuntimeError):  # dead or shut down: collect says so
                self._executor = None
                return None
            self._futures[future] = index
            return future

    def send_rest(self) -> None:
        while self.send_next() is not None:
            pass

    def collect(
        self,
        *,
        on_done: Callable[[int, Result], None] | None = None,
        cancel: Callable[[], bool] | None = None,
    ) -> list[Result | None]:
        """Every unit's result in submission order, as `WorkerPool.run` returns them; units
        that finished before the call are passed to `on_done` first."""
        pool = self._pool
        if pool.cluster is not None:
            return run_on_dask(self._function, self._arguments, pool.cluster, on_done, cancel)
        if not self.local:
            return run_inline(self._function, self._arguments, on_done, cancel)
        self.send_rest()
        results: list[Result | None] = [None] * len(self._arguments)
        try:
            if len(self._futures) < len(self._arguments):
                raise BrokenProcessPool
            collect_units(self._futures, results, on_done, cancel, pool._stop)
        except BrokenProcessPool:
            raise EnvironmentProblem(
                "a worker process died before finishing its work unit",
                hint="rerun with WorkerPool(workers=1) to see the error here; a script that starts "
                "work must guard it with `if __name__ == '__main__':`",
            ) from None
        return results

    def cancel(self) -> None:
        """Stop the batch's running units and drop the rest."""
        with self._lock:
            self._executor = None  # nothing more is sent
        pending = {future for future in self._futures if not future.done()}
        if pending:
            wait_stopped(self._pool._stop, pending)


class AheadFeeder:
    """Sends the units of ahead batches, in submission order, `width` at a time (a thread)."""

    def __init__(self, width: int) -> None:
        self.width = width
        self._queue: list[Batch] = []
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None

    def add(self, batch: Batch) -> None:
        with self._lock:
            self._queue.append(batch)
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._feed, name="ahead", daemon=True)
                self._thread.start()

    def _feed(self) -> None:
        running: set[Future] = set()
        while True:
            running = {future for future in running if not future.done()}
            if len(running) >= self.width:
                wait(running, timeout=POLL_INTERVAL, return_when=FIRST_COMPLETED)
                continue
            with self._lock:
                if not self._queue:
                    self._thread = None
                    return
                batch = self._queue[0]
            future = batch.send_next()  # None: collected, cancelled or all sent
            if future is None:
                with self._lock:
                    self._queue.remove(batch)
            else:
                running.add(future)
