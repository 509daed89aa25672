"""Re-optimise every task for each catalogue design, its real actuators fixed.

Each design is one work unit on a `codesign.parallel.WorkerPool` (the run's own, when the caller
passes it, so its workers and their compiled solvers are reused), warm-started from the
co-design with motor torque and speed moved to the design's gear ratios.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from codesign.model.actuation import ActuatorParameters
from codesign.model.ratings import DriveRatings
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.ocp.setup import ProblemSetup
from codesign.parallel import WorkerPool, run_units, unit_cancel
from codesign.solvers.solve import optimise_trajectories

Job = tuple[ActuatorParameters, ...]
"""One design's actuators, per joint."""
Ratings = tuple[DriveRatings, ...]
"""One design's drive ratings, per joint (imposed as constraints)."""


@dataclass(frozen=True, slots=True, eq=False)
class SolveContext:
    """What every re-optimisation shares (about 70 kB pickled: it travels with each unit)."""

    robot: RobotModel
    tasks: tuple[TaskSpec, ...]
    setup: ProblemSetup
    warm_start: SolveResult


def reoptimise(context: SolveContext, job: Job, ratings: Ratings | None = None) -> SolveResult:
    """Re-optimise every task with the design's actuators (a picklable work unit).

    With `ratings` the gearhead torque ratings and the max motor speed are constraints, so the
    motion found is one the parts can deliver (`codesign.model.ratings`).
    """
    warm_start = rescaled_warm_start(context.warm_start, [float(a.gear_ratio) for a in job])
    return optimise_trajectories(
        context.robot, context.tasks, job, setup=context.setup, cancel=unit_cancel(),
        warm_start=warm_start, ratings=ratings,
    )  # fmt: skip


def rescaled_warm_start(result: SolveResult, ratios: Sequence[float]) -> SolveResult:
    """The co-design's motion with motor torque and speed moved to the new gear ratios.

    The joint torque ``n tau_m`` and joint speed are kept, so the guess still satisfies the
    co-design's dynamics up to the change in reflected inertia and friction.
    """
    scale = np.array([float(a.gear_ratio) for a in result.actuators]) / np.asarray(ratios)
    tasks = tuple(
        dataclasses.replace(t, tau_m=t.tau_m * scale, motor_speed=t.motor_speed / scale)
        for t in result.tasks
    )
    return dataclasses.replace(result, tasks=tasks, iteration_log=(), primal=None)


def reoptimise_all(
    context: SolveContext,
    jobs: Sequence[Job],
    *,
    ratings: Sequence[Ratings] | None = None,
    workers: int | None,
    pool: WorkerPool | None,
    on_progress: Callable[[int, int], None] | None,
    cancel: Callable[[], bool] | None,
) -> tuple[list[SolveResult | None], bool]:
    """One result per job (``None``: cancelled before it started), and whether it was cancelled.

    Args:
        context: What the solves share.
        jobs: One design per unit.
        ratings: Each design's drive ratings, imposed as constraints; None: none.
        workers: Processes when no pool is given (None: one per core; 1: this process).
        pool: The run's pool; its workers win over `workers`.
        on_progress: Called with (solves done, solves in total), first with (0, total).
        cancel: Polled while solving; True drops the remaining solves.
    """
    report = on_progress or (lambda done, total: None)
    report(0, len(jobs))
    finished = [0]

    def done(_index: int, _result: SolveResult) -> None:
        finished[0] += 1
        report(finished[0], len(jobs))

    results = run_units(
        reoptimise,
        [
            (context, job) if ratings is None else (context, job, rated)
            for job, rated in zip(jobs, ratings or [None] * len(jobs), strict=True)
        ],
        workers=workers,
        on_done=done,
        cancel=cancel,
        pool=pool,
    )
    cancelled = any(r is None or r.status is SolveStatus.CANCELLED for r in results)
    return results, cancelled
