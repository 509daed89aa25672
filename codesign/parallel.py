"""Independent work units on a local process pool (default) or an existing Dask cluster.

Each unit is a picklable top-level function and its picklable arguments; results come back in
submission order whatever order they finish in. `on_done(index, result)` is called as each one
finishes, so callers can stream results into the session store. No home-made scheduler: the
local path is `concurrent.futures.ProcessPoolExecutor` (spawned workers, safe beside the TUI's
threads), the cluster path is `dask.distributed.Client`.

A `WorkerPool` keeps its worker processes for as long as it is open, so a whole pipeline run or
study starts them (and each builds its compiled solvers) once, not once per stage. `run_units`
without a pool opens one for the call. `WorkerPool.submit` starts units whose results are
collected later: a run hands its workers the work that does not need its own solve (`ahead`)
while this process solves.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
import signal
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from types import TracebackType
from typing import Any, Generic, TypeVar

from codesign.errors import EnvironmentProblem

Result = TypeVar("Result")

POLL_INTERVAL = 0.2
"""How often a pool run checks its caller's `cancel`, s."""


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


def ignore_interrupts(stop: Any = None, preload: Sequence[str] = ()) -> None:
    """Pool initializer: Ctrl-C is the parent's to handle (it cancels and keeps results);
    `stop` (an Event) becomes this worker's `unit_cancel`; `preload` names modules to import
    now, while the parent is still preparing the work."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if stop is not None:
        _UNIT_CANCEL[0] = stop.is_set
    for module in preload:
        importlib.import_module(module)


class WorkerPool:
    """Where work units run: spawned local processes kept while the pool is open, this process
    (one worker), or a Dask cluster.

    Use it as a context manager; closing it stops running units and ends the workers.

    Args:
        workers: Local worker processes; None = one per core; 1 = run in this process.
        cluster: A Dask scheduler address (`tcp://host:port`); None = local.
        preload: Modules each worker imports as it starts (its units' modules, say).
        participate: This process is one of the `workers` in `run` (it solves units itself
            while the others run in `workers - 1` processes): for a caller with nothing else to
            do meanwhile, it saves a process start and keeps this process's compiled solvers.
    """

    def __init__(
        self,
        workers: int | None = None,
        *,
        cluster: str | None = None,
        preload: Sequence[str] = (),
        participate: bool = False,
    ) -> None:
        self.workers = workers or default_workers()
        self.cluster = cluster
        self.participate = participate
        self._preload = tuple(preload)
        self._executor: ProcessPoolExecutor | None = None
        self._stop: Any = None  # a multiprocessing Event, shared with the workers
        self._ahead: _AheadFeeder | None = None

    @property
    def inline(self) -> bool:
        """Whether units run in this process."""
        return self.cluster is None and self.workers <= 1

    @property
    def processes(self) -> int:
        """Local worker processes the pool spawns (one less than `workers` if this process
        participates)."""
        return self.workers - 1 if self.participate else self.workers

    def start(self) -> WorkerPool:
        """Spawn the local workers now, so they start while this process prepares the work
        (otherwise the first parallel `run` spawns them); nothing to do inline or on Dask."""
        if self._executor is None and self.cluster is None and self.workers > 1:
            context = multiprocessing.get_context("spawn")
            self._stop = context.Event()
            self._executor = ProcessPoolExecutor(
                self.processes,
                mp_context=context,
                initializer=ignore_interrupts,
                initargs=(self._stop, self._preload),
            )
            for _ in range(self.processes):  # a submit with no idle worker spawns one
                self._executor.submit(_ready)
        return self

    def close(self) -> None:
        """Stop running units, drop queued ones and wait for the workers to exit."""
        if self._executor is not None:
            self._stop.set()
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

    def run(
        self,
        function: Callable[..., Result],
        arguments: Sequence[tuple[Any, ...]],
        *,
        on_done: Callable[[int, Result], None] | None = None,
        cancel: Callable[[], bool] | None = None,
    ) -> list[Result | None]:
        """Run `function(*args)` for each args tuple; a cancelled unit's slot stays None.

        Args:
            function: A module-level (picklable) function.
            arguments: One tuple of picklable arguments per unit.
            on_done: Called in this process with (index, result) as each unit finishes.
            cancel: Polled between completions; True drops pending units and tells running
                ones to stop (they return their best point, kept like any other result).
        """
        if self.participate and self._local_executor(len(arguments)) is not None:
            return _run_beside(self, function, arguments, on_done, cancel)
        return self.submit(function, arguments).collect(on_done=on_done, cancel=cancel)

    def submit(
        self,
        function: Callable[..., Result],
        arguments: Sequence[tuple[Any, ...]],
        *,
        ahead: bool = False,
    ) -> Batch[Result]:
        """Start units now and collect their results later (`Batch.collect`).

        `ahead` is for work that does not wait for this process's own solve: such batches run
        one after another on every worker but one (the core left to this process), until
        `collect` sends the rest at once. Inline and on Dask the units run at `collect`.
        """
        batch = Batch(self, function, arguments)
        if batch.local:
            if ahead:
                if self._ahead is None:
                    self._ahead = _AheadFeeder(max(self.processes - 1, 1))
                self._ahead.add(batch)
            else:
                batch.send_rest()
        return batch

    def _local_executor(self, units: int) -> ProcessPoolExecutor | None:
        """The running executor when `units` units go to local workers, else None."""
        if self.cluster is not None or self.workers <= 1 or units <= 1:
            return None
        return self.start()._executor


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
                future = self._executor.submit(_unit, self._function, *self._arguments[index])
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
            return _run_on_dask(self._function, self._arguments, pool.cluster, on_done, cancel)
        if not self.local:
            return _run_inline(self._function, self._arguments, on_done, cancel)
        self.send_rest()
        results: list[Result | None] = [None] * len(self._arguments)
        try:
            if len(self._futures) < len(self._arguments):
                raise BrokenProcessPool
            _collect(self._futures, results, on_done, cancel, pool._stop)
        except BrokenProcessPool:
            raise EnvironmentProblem(
                "a worker process died before finishing its work unit",
                hint="rerun with --workers 1 to see the error here; a script that starts work "
                "must guard it with `if __name__ == '__main__':`",
            ) from None
        return results

    def cancel(self) -> None:
        """Stop the batch's running units and drop the rest."""
        with self._lock:
            self._executor = None  # nothing more is sent
        pending = {future for future in self._futures if not future.done()}
        if pending:
            _stop_units(self._pool._stop, pending)
            wait(pending)


class _AheadFeeder:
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


def run_units(
    function: Callable[..., Result],
    arguments: Sequence[tuple[Any, ...]],
    *,
    workers: int | None = None,
    cluster: str | None = None,
    on_done: Callable[[int, Result], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    pool: WorkerPool | None = None,
) -> list[Result | None]:
    """`WorkerPool.run` on `pool`, or on a pool of `workers` opened for this call only.

    Args:
        function: A module-level (picklable) function.
        arguments: One tuple of picklable arguments per unit.
        workers: Local worker processes without a pool; None = one per core; 1 = inline.
        cluster: A Dask scheduler address without a pool; None = local.
        on_done: Called in this process with (index, result) as each unit finishes.
        cancel: Polled between completions; True stops submitting and drops pending units.
        pool: An open pool to run on (its workers and cluster win over the arguments).
    """
    if pool is not None:
        return pool.run(function, arguments, on_done=on_done, cancel=cancel)
    count = min(workers or default_workers(), max(len(arguments), 1))
    with WorkerPool(count, cluster=cluster) as own:
        return own.run(function, arguments, on_done=on_done, cancel=cancel)


def _collect(
    futures: dict[Future, int],
    results: list,
    on_done: Callable[[int, Any], None] | None,
    cancel: Callable[[], bool] | None,
    stop: Any,
) -> None:
    """Results as they finish; on cancel, pending units are dropped and running ones told to
    stop. Returns only when every unit has ended, so the pool's next run starts clean."""
    pending = set(futures)
    try:
        while pending:
            done, pending = wait(pending, timeout=POLL_INTERVAL, return_when=FIRST_COMPLETED)
            for future in (f for f in done if not f.cancelled()):
                index = futures[future]
                results[index] = future.result()
                if on_done is not None and results[index] is not None:
                    on_done(index, results[index])
            if cancel is not None and not stop.is_set() and cancel():
                _stop_units(stop, pending)
    except BaseException:  # Ctrl-C, a failed unit, a failing on_done: stop the rest first
        _stop_units(stop, pending)
        wait(pending)
        raise


def _stop_units(stop: Any, pending: set[Future]) -> None:
    stop.set()
    for future in pending:
        future.cancel()


def _ready() -> None:
    """A no-op unit: submitting one per worker makes the executor spawn them all."""


def _unit(function: Callable[..., Result], *args: Any) -> Result | None:
    """Run one unit in a pool worker, or None if the pool was stopped before it began (the
    executor hands a few units to its queue ahead, and those cannot be cancelled)."""
    cancel = _UNIT_CANCEL[0]
    if cancel is not None and cancel():
        return None
    return function(*args)


def _run_beside(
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
        while True:
            running = {future for future in running if not future.done()}
            if len(running) >= pool.processes:
                wait(running, timeout=POLL_INTERVAL, return_when=FIRST_COMPLETED)
                continue
            index = claim()
            if index is None:
                return
            try:
                future = executor.submit(_unit, function, *arguments[index])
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
    previous, _UNIT_CANCEL[0] = _UNIT_CANCEL[0], stopping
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
        _collect(_undelivered(futures, lock), results, on_done, cancel, stop)
    except BaseException:
        halt.set()
        feeder.join()
        pending = set(_undelivered(futures, lock))
        _stop_units(stop, pending)
        wait(pending)
        raise
    finally:
        _UNIT_CANCEL[0] = previous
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
