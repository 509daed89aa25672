"""Where the decomposed co-design's task shares run: this process, the run's pool, or Dask.

Every backend answers `evaluate(gamma)` with one `TaskOutcome` per task (task order; fewer
when cancelled), telling `on_done(count)` as tasks finish (one by one inline, a share at a
time from the pool's workers or the actors), and `commit()` keeps the last evaluation's
solutions as the warm starts.

- `InlineShares`: one share of all tasks in this process.
- `PoolShares`: `UNITS_PER_WORKER` shares per pool worker, as `WorkerPool.run` units (the local
  process pool or Dask without actors); this process keeps the warm starts and sends each share
  its own with gamma (a few kB per task), since a process pool cannot pin a unit to a worker.
- `ActorShares`: one `TaskShare` per Dask worker as a Dask actor (pinned to its worker, warm
  starts kept there): per outer iteration only gamma goes out and the values come back.
"""

from __future__ import annotations

import pickle
import uuid
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from codesign.errors import EnvironmentProblem
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult
from codesign.parallel import WorkerPool, unit_cancel
from codesign.solvers.decomposed.inner import TaskOutcome, TaskShare, split_tasks

CancelCheck = Callable[[], bool]
TasksDone = Callable[[int], None]
"""Called with the number of tasks that just finished."""


class Shares(Protocol):
    """The backend of the outer step (see the module)."""

    def evaluate(
        self, gamma: np.ndarray, cancel: CancelCheck | None, on_done: TasksDone | None = None
    ) -> list[TaskOutcome]: ...

    def commit(self) -> None: ...

    def results(self) -> list[SolveResult]: ...

    def close(self) -> None: ...


class InlineShares:
    """All tasks in this process."""

    def __init__(self, problem: CodesignProblem) -> None:
        self.share = TaskShare(problem, range(len(problem.tasks)))

    def evaluate(
        self, gamma: np.ndarray, cancel: CancelCheck | None, on_done: TasksDone | None = None
    ) -> list[TaskOutcome]:
        on_task = None if on_done is None else lambda: on_done(1)
        return self.share.evaluate(gamma, cancel=cancel, on_task=on_task)

    def commit(self) -> None:
        self.share.commit()

    def results(self) -> list[SolveResult]:
        return [self.share.warm[i] for i in self.share.indices if i in self.share.warm]

    def close(self) -> None:
        return None


_WORKER_SHARES: dict[tuple[str, int], TaskShare] = {}
"""A pool worker's shares by (co-design token, share number): their compiled sensitivity
functions and per-task set-up survive from one outer iteration to the next."""


def evaluate_share(
    token: str,
    number: int,
    problem: bytes,
    indices: Sequence[int],
    warm: dict[int, SolveResult],
    gamma: np.ndarray,
) -> list[TaskOutcome]:
    """A pool unit: one share at gamma from the warm starts it is sent; `problem` is the
    co-design's problem pickled (once per co-design by the caller, read here only by the
    first unit of each share: 1.7 ms to pickle and 1.3 ms to read at arm3 50 x 35, per unit)."""
    key = (token, number)
    share = _WORKER_SHARES.get(key)
    if share is None:
        # A worker may be handed any share of the co-design it serves: keep each one it built
        # (their sensitivities are the set-up), drop those of earlier co-designs.
        for older in [k for k in _WORKER_SHARES if k[0] != token]:
            del _WORKER_SHARES[older]
        share = _WORKER_SHARES[key] = TaskShare(pickle.loads(problem), indices)
    share.warm = dict(warm)
    return share.evaluate(gamma, cancel=unit_cancel())


UNITS_PER_WORKER = 4
"""Shares per pool worker, taken from one queue, so a worker that starts late (the first
iteration pays its start-up) or draws slower tasks takes fewer. Idle machine, bench_codesign,
median of 3: arm3 50 tasks 6.2 s with four against 6.5 s with one, 200 tasks 21.8 s (9 outer
iterations) against 25.4 s (11); an in-process timing at 50 tasks read the other way (6.54
against 5.92 s): the difference at 50 tasks is within the noise."""


class PoolShares:
    """`UNITS_PER_WORKER` shares per worker of a `WorkerPool` (local processes, or Dask
    units)."""

    def __init__(self, problem: CodesignProblem, pool: WorkerPool) -> None:
        self.problem, self.pool = problem, pool
        self.token = uuid.uuid4().hex
        self.parcel = pickle.dumps(problem)
        self.shares = split_tasks(len(problem.tasks), UNITS_PER_WORKER * pool.workers)
        self.warm: dict[int, SolveResult] = {}
        self._last: list[TaskOutcome] = []

    def evaluate(
        self, gamma: np.ndarray, cancel: CancelCheck | None, on_done: TasksDone | None = None
    ) -> list[TaskOutcome]:
        arguments = [
            (
                self.token,
                number,
                self.parcel,
                indices,
                {i: self.warm[i] for i in indices if i in self.warm},
                gamma,
            )
            for number, indices in enumerate(self.shares)
        ]
        finished = None if on_done is None else lambda _, reply: on_done(len(reply or ()))
        replies = self.pool.run(evaluate_share, arguments, on_done=finished, cancel=cancel)
        outcomes = [o for reply in replies if reply is not None for o in reply]
        self._last = sorted(outcomes, key=lambda outcome: outcome.index)
        return self._last

    def commit(self) -> None:
        for outcome in self._last:
            if outcome.usable and outcome.result is not None:
                self.warm[outcome.index] = outcome.result

    def results(self) -> list[SolveResult]:
        return [self.warm[i] for i in range(len(self.problem.tasks)) if i in self.warm]

    def close(self) -> None:
        return None


class ActorShares:
    """One `TaskShare` actor per Dask worker of the cluster at `address`."""

    def __init__(self, problem: CodesignProblem, address: str) -> None:
        self.client = _dask_client(address)
        workers = sorted(self.client.scheduler_info()["workers"])
        if not workers:
            self.client.close()
            raise EnvironmentProblem(
                f"the Dask cluster at {address} has no workers",
                hint="start workers (dask worker ADDRESS) and run again",
            )
        shares = split_tasks(len(problem.tasks), len(workers))
        scattered = self.client.scatter(problem, broadcast=True)
        # The futures are kept: an actor lives on its worker only while its future is held.
        self._futures = [
            self.client.submit(
                TaskShare, scattered, indices, actor=True, workers=[worker], pure=False
            )
            for worker, indices in zip(workers, shares, strict=False)
        ]
        self.actors: list[Any] = [future.result() for future in self._futures]
        self.count = len(problem.tasks)

    def evaluate(
        self, gamma: np.ndarray, cancel: CancelCheck | None, on_done: TasksDone | None = None
    ) -> list[TaskOutcome]:
        pending = [actor.evaluate_light(gamma) for actor in self.actors]
        replies = self._gathered(pending, on_done)
        outcomes = [o for reply in replies for o in reply]
        return sorted(outcomes, key=lambda outcome: outcome.index)

    def commit(self) -> None:
        self._gathered([actor.commit() for actor in self.actors])

    def results(self) -> list[SolveResult]:
        replies = self._gathered([actor.accepted_results() for actor in self.actors])
        by_index = {i: r for reply in replies for i, r in reply}
        return [by_index[i] for i in range(self.count) if i in by_index]

    def _gathered(self, pending: list[Any], on_done: TasksDone | None = None) -> list[Any]:
        """The actors' replies (`on_done` told each reply's length as it is collected); a
        worker lost or failing mid-run is an environment problem (one line to the user), not a
        Dask traceback."""
        replies = []
        try:
            for future in pending:
                replies.append(future.result())
                if on_done is not None:
                    on_done(len(replies[-1]))
            return replies
        except Exception as error:  # Dask re-raises the worker's error or its own
            raise EnvironmentProblem(
                f"a Dask worker of the co-design failed ({type(error).__name__}: {error})",
                hint="check the cluster's workers, or run without WorkerPool(cluster=...)",
            ) from None

    def close(self) -> None:
        self.client.close()


def _dask_client(address: str) -> Any:
    try:
        from dask.distributed import Client
    except ImportError:
        raise EnvironmentProblem(
            "WorkerPool(cluster=...) needs dask.distributed, which is not installed",
            hint="pip install 'codesign-tui[cluster]'",
        ) from None
    try:
        return Client(address, timeout=10)
    except (OSError, TimeoutError) as error:
        raise EnvironmentProblem(
            f"cannot reach the Dask scheduler at {address} ({error})",
            hint="check the address and that the scheduler is running",
        ) from None


def shares_for(problem: CodesignProblem, pool: WorkerPool | None) -> Shares:
    """Actors on a pool's Dask cluster, units on its local workers, or this process."""
    if pool is not None and pool.cluster is not None:
        return ActorShares(problem, pool.cluster)
    if pool is not None and pool.workers > 1 and len(problem.tasks) > 1:
        return PoolShares(problem, pool)
    return InlineShares(problem)
