"""The worker pool: local processes kept while it is open, this process, or Dask."""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from types import TracebackType
from typing import Any

from codesign.parallel.batch import AheadFeeder, Batch
from codesign.parallel.beside import run_beside
from codesign.parallel.blas_threads import one_blas_thread
from codesign.parallel.parent_watch import spawned_from_main_thread
from codesign.parallel.units import Result, default_workers, ignore_interrupts, ready


class WorkerPool:
    """Where work units run: local processes kept while the pool is open, this process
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
        self._ahead: AheadFeeder | None = None
        self._blas_limit: Any = None  # this process's BLAS threads while local workers run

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
        """Start the local workers now, so they start while this process prepares the work
        (otherwise the first parallel `run` starts them); nothing to do inline or on Dask."""
        if self._executor is None and self.cluster is None and self.workers > 1:
            context = multiprocessing.get_context(start_method())
            self._stop = context.Event()
            parent = (os.getpid(), spawned_from_main_thread())  # workers end when this does
            self._executor = ProcessPoolExecutor(
                self.processes,
                mp_context=context,
                initializer=ignore_interrupts,
                initargs=(self._stop, self._preload, parent),
            )
            for _ in range(self.processes):  # a submit with no idle worker spawns one
                self._executor.submit(ready)
            self._blas_limit = one_blas_thread()
        return self

    def close(self) -> None:
        """Stop running units, drop queued ones and wait for the workers to exit."""
        if self._executor is not None:
            self._stop.set()
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None
        if self._blas_limit is not None:
            self._blas_limit.restore_original_limits()
            self._blas_limit = None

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
            return run_beside(self, function, arguments, on_done, cancel)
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
                    self._ahead = AheadFeeder(max(self.processes - 1, 1))
                self._ahead.add(batch)
            else:
                batch.send_rest()
        return batch

    def _local_executor(self, units: int) -> ProcessPoolExecutor | None:
        """The running executor when `units` units go to local workers, else None."""
        if self.cluster is not None or self.workers <= 1 or units <= 1:
            return None
        return self.start()._executor


def start_method() -> str:
    """How the local workers start: forked where that is safe, spawned elsewhere.

    A forked worker begins with this process's imports, problem and loaded solvers (a spawned
    one imports and loads them again: 0.8-1.3 s of a co-design's first outer iteration). Fork
    copies one thread only, so a lock another thread holds (a queue's feeder, the app's event
    loop, a solve's guard thread) would stay locked in the child: fork only on Linux from a
    process with no other thread (a benchmark's or a script's; the app's processes and the
    batch run, with its `hard-stop` watcher, have threads and spawn). The C libraries loaded
    here fork safely (OpenBLAS stops its threads around a fork).
    """
    if sys.platform.startswith("linux") and threading.active_count() == 1:
        return "fork"
    return "spawn"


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
