"""Trajectory optimisations with the actuators fixed, one task per work unit on a worker pool.

With the design fixed the tasks do not interact (`optimise_trajectories` already solves them one
by one), so each (design, task) pair is a work unit: the comparison's baseline TO, the selection's
re-optimisation of every catalogue design and the finer-grid check all spread over the run's
`codesign.parallel.WorkerPool` (its workers keep their compiled solvers between units). Each
unit solves exactly what the serial loop would, so the combined results are the same; only
their order of completion differs. Selection warm-starts each design from the co-design, or from
a solved design one joint's parts away (`codesign.selection.search.neighbour`), with motor
torque and speed moved to the design's gear ratios (`rescaled_warm_start`).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass

import numpy as np

from codesign.model.actuation import ActuatorParameters
from codesign.model.design import Design
from codesign.model.ratings import DriveRatings
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.assembly import combine_task_results
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.ocp.setup import IterationCallback, ProblemSetup
from codesign.parallel import Batch, WorkerPool, default_workers, unit_cancel
from codesign.solvers.solve import fixed_design_trajectories, prepare_tasks

Job = tuple[ActuatorParameters, ...]
"""One design's actuators, per joint."""
Ratings = tuple[DriveRatings, ...]
"""One design's drive ratings, per joint (imposed as constraints)."""


@dataclass(frozen=True, slots=True, eq=False)
class SolveContext:
    """What every re-optimisation of one selection shares."""

    robot: RobotModel
    tasks: tuple[TaskSpec, ...]
    setup: ProblemSetup
    warm_start: SolveResult


@dataclass(frozen=True, slots=True, eq=False)
class FixedDesign:
    """One design whose tasks are to be optimised: its actuators, and optionally its continuous
    design (carried into the result), a warm start with one trajectory per task and its drive
    ratings as constraints (`codesign.model.ratings`)."""

    actuators: Job
    design: Design | None = None
    warm_start: SolveResult | None = None
    ratings: Ratings | None = None


@dataclass(frozen=True, slots=True, eq=False)
class _Unit:
    """One work unit (a few kB pickled): some tasks of one design, usually one."""

    robot: RobotModel
    tasks: tuple[TaskSpec, ...]
    setup: ProblemSetup
    design: FixedDesign


def _solve_unit(unit: _Unit) -> SolveResult:
    """Optimise the unit's tasks (a picklable work unit)."""
    fixed = unit.design
    return fixed_design_trajectories(
        unit.robot, unit.tasks, fixed.actuators, design=fixed.design, setup=unit.setup,
        warm_start=fixed.warm_start, ratings=fixed.ratings, cancel=unit_cancel(),
    )  # fmt: skip


class FixedDesignSolves:
    """Every task of each design as work units (one per (design, task) pair, or one per design
    with `decompose_tasks` off), and the per-design results assembled from them.

    Raises:
        TaskError: a task, the weights or the transcription is invalid (before any solve).
    """

    def __init__(
        self,
        robot: RobotModel,
        tasks: Sequence[TaskSpec],
        designs: Sequence[FixedDesign],
        setup: ProblemSetup,
    ) -> None:
        self.tasks = prepare_tasks(robot, tasks, setup)
        split = setup.solver.decompose_tasks and len(self.tasks) > 1
        count = len(self.tasks)
        self.groups = [(i,) for i in range(count)] if split else [tuple(range(count))]
        self.units = [
            (_Unit(robot, tuple(self.tasks[i] for i in group), setup, _slice(design, group)),)
            for design in designs
            for group in self.groups
        ]
        self.designs = len(designs)
        self.started = time.perf_counter()

    def submit(self, pool: WorkerPool, *, ahead: bool = False) -> Batch[SolveResult]:
        """Hand the units to `pool` (see `WorkerPool.submit`)."""
        return pool.submit(_solve_unit, self.units, ahead=ahead)

    def collect(
        self,
        batch: Batch[SolveResult],
        *,
        on_design_done: Callable[[int, SolveResult], None] | None = None,
        on_iteration: IterationCallback | None = None,
        on_progress: Callable[[int, int], None] | None = None,
        cancel: Callable[[], bool] | None = None,
    ) -> list[SolveResult | None]:
        """One result per design, as `optimise_fixed_designs` returns them; `on_progress` is
        called with (units done, units in all), first with (0, units in all)."""
        per_design = len(self.groups)
        parts: list[list[SolveResult | None]] = [[None] * per_design for _ in range(self.designs)]
        relay = _IterationRelay(on_iteration)
        total, done = len(self.units), [0]
        if on_progress is not None:
            on_progress(0, total)

        def finished(index: int, result: SolveResult) -> None:
            design, group = divmod(index, per_design)
            parts[design][group] = result
            relay.replay(result)
            done[0] += 1
            if on_progress is not None:
                on_progress(done[0], total)
            if on_design_done is not None and all(p is not None for p in parts[design]):
                on_design_done(design, _combined(parts[design], self.tasks, self.started))

        batch.collect(on_done=finished, cancel=cancel)
        return [_combined(design_parts, self.tasks, self.started) for design_parts in parts]


def optimise_fixed_designs(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    designs: Sequence[FixedDesign],
    *,
    setup: ProblemSetup,
    workers: int | None = None,
    pool: WorkerPool | None = None,
    on_design_done: Callable[[int, SolveResult], None] | None = None,
    on_iteration: IterationCallback | None = None,
    cancel: Callable[[], bool] | None = None,
) -> list[SolveResult | None]:
    """Every task optimised for each design, one (design, task) pair per work unit.

    Each result is what `optimise_trajectories` returns for the design (same solves, same
    iterations); a design cancelled before any of its tasks ran gives None, one cancelled part
    way a result with status CANCELLED holding the tasks before the first one missing.

    Args:
        robot: The robot.
        tasks: Every design's tasks.
        designs: The designs; a warm start must have one trajectory per task.
        setup: Points, weights, payload and solver options.
        workers: Processes when no pool is given (None: one per core; 1: this process).
        pool: The run's pool; its workers win over `workers`.
        on_design_done: Called in this process with (design index, result) as each design's
            last task finishes.
        on_iteration: Every solver iteration, forwarded as each unit finishes (numbered on
            across units, as the serial loop numbers them).
        cancel: Polled while solving; True stops the running units and drops the rest.

    Raises:
        TaskError: a task, the weights or the transcription is invalid (before any solve).
    """
    solves = FixedDesignSolves(robot, tasks, designs, setup)
    with ExitStack() as closing:
        if pool is None:
            count = min(workers or default_workers(), max(len(solves.units), 1))
            pool = closing.enter_context(WorkerPool(count))
        return solves.collect(
            solves.submit(pool), on_design_done=on_design_done, on_iteration=on_iteration,
            cancel=cancel,
        )  # fmt: skip


def _slice(design: FixedDesign, group: tuple[int, ...]) -> FixedDesign:
    """The design with its warm start cut to the tasks of one unit."""
    warm = design.warm_start
    if warm is None or len(group) == len(warm.tasks):
        return design
    tasks = tuple(warm.tasks[i] for i in group)
    return dataclasses.replace(
        design, warm_start=dataclasses.replace(warm, tasks=tasks, iteration_log=())
    )


def _combined(
    parts: Sequence[SolveResult | None], tasks: tuple[TaskSpec, ...], started: float
) -> SolveResult | None:
    """One design's result from its units, like the serial loop's: the finished tasks before the
    first missing or cancelled one (status CANCELLED if any is)."""
    done: list[SolveResult] = []
    for part in parts:
        if part is None:
            break
        done.append(part)
        if part.status is SolveStatus.CANCELLED:
            break
    if not done:
        return None
    if len(parts) == 1:
        return done[0]
    return combine_task_results(done, tasks, time.perf_counter() - started)


class _IterationRelay:
    """Forwards each finished unit's iterations numbered on from the previous unit's."""

    def __init__(self, target: IterationCallback | None) -> None:
        self.target, self.offset = target, 0

    def replay(self, result: SolveResult) -> None:
        if self.target is not None:
            for report in result.iteration_log:
                iteration = report.iteration + self.offset
                self.target(dataclasses.replace(report, iteration=iteration))
        self.offset += result.iterations + 1


def reoptimise(context: SolveContext, job: Job, ratings: Ratings | None = None) -> SolveResult:
    """Re-optimise every task with one design's actuators in this process, warm-started from
    the co-design (what `reoptimise_all` does for each design on a pool).

    With `ratings` the gearhead torque ratings and the max motor speed are constraints, so the
    motion found is one the parts can deliver (`codesign.model.ratings`).
    """
    warm_start = rescaled_warm_start(context.warm_start, [float(a.gear_ratio) for a in job])
    return fixed_design_trajectories(
        context.robot, context.tasks, job, setup=context.setup, cancel=unit_cancel(),
        warm_start=warm_start, ratings=ratings,
    )  # fmt: skip


def rescaled_warm_start(result: SolveResult, ratios: Sequence[float]) -> SolveResult:
    """A solved motion (the co-design's, or another design's) with motor torque and speed moved
    to the new gear ratios.

    The joint torque ``n tau_m`` and joint speed are kept, so the guess still satisfies the
    solved dynamics up to the change in reflected inertia and friction.
    """
    scale = np.array([float(a.gear_ratio) for a in result.actuators]) / np.asarray(ratios)
    tasks = tuple(
        dataclasses.replace(t, tau_m=t.tau_m * scale, motor_speed=t.motor_speed / scale)
        for t in result.tasks
    )
    return dataclasses.replace(result, tasks=tasks, iteration_log=())


def reoptimise_all(
    context: SolveContext,
    jobs: Sequence[Job],
    *,
    ratings: Sequence[Ratings] | None = None,
    warm_starts: Sequence[SolveResult | None] | None = None,
    workers: int | None,
    pool: WorkerPool | None,
    on_progress: Callable[[int, int], None] | None,
    cancel: Callable[[], bool] | None,
) -> tuple[list[SolveResult | None], bool]:
    """One result per catalogue design (``None``: cancelled before it started), and whether the
    selection was cancelled; every design warm-started from the co-design, or from its entry of
    `warm_starts` (another design's solution) where that is given.

    Args:
        context: What the solves share.
        jobs: One design's actuators each.
        ratings: Each design's drive ratings, imposed as constraints; None: none.
        warm_starts: Per design a solved design's result to start from (None: the co-design).
        workers: Processes when no pool is given (None: one per core; 1: this process).
        pool: The run's pool; its workers win over `workers`.
        on_progress: Called with (designs done, designs in total), first with (0, total).
        cancel: Polled while solving; True drops the remaining solves.
    """
    report = on_progress or (lambda done, total: None)
    report(0, len(jobs))
    finished = [0]

    def done(_index: int, _result: SolveResult) -> None:
        finished[0] += 1
        report(finished[0], len(jobs))

    starts = warm_starts or [None] * len(jobs)
    designs = [
        FixedDesign(
            job,
            warm_start=rescaled_warm_start(
                start or context.warm_start, [float(a.gear_ratio) for a in job]
            ),
            ratings=rated,
        )
        for job, rated, start in zip(jobs, ratings or [None] * len(jobs), starts, strict=True)
    ]
    results = optimise_fixed_designs(
        context.robot, context.tasks, designs, setup=context.setup, workers=workers, pool=pool,
        on_design_done=done, cancel=cancel,
    )  # fmt: skip
    cancelled = any(r is None or r.status is SolveStatus.CANCELLED for r in results)
    return results, cancelled
