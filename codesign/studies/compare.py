"""The paper's four-case comparison (Table I) and the multi-task design (Table II).

1. baseline: the initial design and the trapezoidal initial trajectories, evaluated;
2. baseline_to: the initial design, trajectories optimised (design fixed);
3. codesign: one design shared by all tasks, optimised with every trajectory;
4. single_task: a separate co-design for each task alone (N_t independent solves, in parallel).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
import numpy.typing as npt

from codesign.model.design import Design
from codesign.ocp.assembly import UNUSABLE_MARK, unusable_line
from codesign.ocp.energy_split import EnergySplit, energy_split, mean_split
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.parallel import Batch, WorkerPool, unit_cancel
from codesign.selection.reoptimise import FixedDesign, FixedDesignSolves
from codesign.solvers.branches import cheapest_solve
from codesign.solvers.solve import (
    IterationCallback,
    evaluate_baseline,
    prepare_tasks,
    solve_problem,
)
from codesign.studies.flags import TaskMiss, task_misses
from codesign.studies.validation import (
    VALIDATION_PROGRESS,
    HeldOutTasks,
    ValidationResult,
    validate_designs,
)


class Case(StrEnum):
    """The four rows of Table I."""

    BASELINE = "baseline"
    BASELINE_TO = "baseline_to"
    CODESIGN = "codesign"
    SINGLE_TASK = "single_task"


CASE_TITLES = {
    Case.BASELINE: "Baseline design + trajectory",
    Case.BASELINE_TO: "Baseline design + TO",
    Case.CODESIGN: "Co-design, all tasks",
    Case.SINGLE_TASK: "Co-design, single task",
}


@dataclass(frozen=True, slots=True, eq=False)
class CaseResult:
    """Per-task metrics of one case."""

    case: Case
    energy: npt.NDArray[np.float64]
    """Energy per task, J, shape (N_t,)."""
    duration: npt.NDArray[np.float64]
    """Duration per task, s, shape (N_t,)."""
    cost: npt.NDArray[np.float64]
    """Cost per task, shape (N_t,)."""
    statuses: tuple[SolveStatus, ...]
    """One per solve (one for cases 1-3, N_t for case 4)."""
    designs: tuple[Design, ...]
    """The design(s) of the case: one, or one per task for case 4."""
    iterations: int
    wall_time: float
    solves: tuple[SolveResult, ...] = ()
    """The underlying solves (trajectories for plots): one, or one per task for case 4."""
    energy_splits: tuple[EnergySplit, ...] = ()
    """Each task's energy by cause (`codesign.ocp.energy_split`), in task order; sums to
    `energy` task by task."""

    @property
    def mean_energy(self) -> float:
        """Mean task energy, J."""
        return float(np.mean(self.energy))

    @property
    def mean_duration(self) -> float:
        """Mean task duration, s."""
        return float(np.mean(self.duration))

    @property
    def mean_cost(self) -> float:
        """Mean task cost."""
        return float(np.mean(self.cost))

    @property
    def mean_energy_split(self) -> EnergySplit | None:
        """The mean over tasks of each cause, J (sums to `mean_energy`); None when not split."""
        return mean_split(self.energy_splits) if self.energy_splits else None

    @property
    def all_usable(self) -> bool:
        """Whether every solve of the case reached a usable point."""
        return all(status.usable for status in self.statuses)

    @property
    def misses(self) -> tuple[TaskMiss, ...]:
        """The tasks whose payload ended away from the target (`flags.MISS_TOLERANCE`)."""
        tasks = [task for solve in self.solves for task in solve.tasks]
        return task_misses(tasks)

    @property
    def mean_cost_on_target(self) -> float:
        """Mean cost over the tasks that reached their target (NaN when none did)."""
        missed = {miss.index for miss in self.misses}
        kept = [cost for index, cost in enumerate(self.cost) if index not in missed]
        return float(np.mean(kept)) if kept else float("nan")

    @property
    def unusable_solves(self) -> tuple[str, ...]:
        """Why the case is not `all_usable`: one line per solve (or per task of a solve made
        task by task) that did not reach a usable point; empty when every solve did."""
        lines: list[str] = []
        for solve in self.solves:
            if solve.status.usable:
                continue
            found = [w for w in solve.warnings if w.startswith(UNUSABLE_MARK)]
            if not found and len(solve.tasks) == 1:
                found = [unusable_line(solve.tasks[0].name, solve.status, solve.return_code)]
            lines.extend(found or [f"solver stopped with {solve.status.value}"])
        return tuple(lines)


@dataclass(frozen=True, slots=True, eq=False)
class CaseComparison:
    """Table I (the cases) and Table II (the multi-task design)."""

    cases: tuple[CaseResult, ...]
    validation: ValidationResult | None = None
    """The designs on held-out tasks (`codesign.studies.validation`), when asked for."""

    def case(self, case: Case) -> CaseResult | None:
        """The result of one case, if it was run."""
        return next((result for result in self.cases if result.case is case), None)

    @property
    def codesign_design(self) -> Design | None:
        """Table II: the multi-task co-design."""
        result = self.case(Case.CODESIGN)
        return result.designs[0] if result and result.designs else None


def case_from_result(case: Case, result: SolveResult, design: Design) -> CaseResult:
    """Summarise one solve (cases 1-3)."""
    return CaseResult(
        case=case,
        energy=np.array([task.energy for task in result.tasks]),
        duration=np.array([task.duration for task in result.tasks]),
        cost=np.array([task.cost for task in result.tasks]),
        statuses=(result.status,),
        designs=(result.design or design,),
        iterations=result.iterations,
        wall_time=result.wall_time,
        solves=(result,),
    )


def single_task_codesign(problem: CodesignProblem, task_index: int) -> SolveResult:
    """Co-design for one task of the problem alone, from each of its IK branches, the cheaper
    kept (`codesign.solvers.branches`; a picklable work unit)."""
    task = prepare_tasks(problem.robot, (problem.tasks[task_index],), problem.setup)[0]
    cancel = unit_cancel()
    return cheapest_solve(
        problem.robot,
        task,
        lambda start, report, stop: solve_problem(
            problem, tasks=(start,), on_iteration=report, cancel=stop
        ),
        None,
        cancel,
    )


class StartedCases:
    """Cases 2 and 4 handed to a pool before the comparison runs (`WorkerPool.submit` ahead).

    Neither needs the co-design, so a run's workers can solve them while the run's own process
    solves the co-design; `compare_cases(started=...)` then collects them. End it with
    `compare_cases` or `cancel`.
    """

    def __init__(self, problem: CodesignProblem, cases: tuple[Case, ...], pool: WorkerPool):
        self.pool = pool
        self.baseline: tuple[FixedDesignSolves, Batch[SolveResult]] | None = None
        self.single: Batch[SolveResult] | None = None
        if Case.BASELINE_TO in cases:
            solves = _baseline_solves(problem)
            self.baseline = (solves, solves.submit(pool, ahead=True))
        if Case.SINGLE_TASK in cases:
            self.single = pool.submit(single_task_codesign, _single_units(problem), ahead=True)

    def cancel(self) -> None:
        """Stop whatever of the two cases still runs (nothing to do once compared)."""
        for batch in (self.baseline[1] if self.baseline else None, self.single):
            if batch is not None:
                batch.cancel()


def compare_cases(
    problem: CodesignProblem,
    *,
    codesign_result: SolveResult | None = None,
    cases: tuple[Case, ...] = tuple(Case),
    workers: int | None = None,
    cluster: str | None = None,
    pool: WorkerPool | None = None,
    started: StartedCases | None = None,
    on_iteration: IterationCallback | None = None,
    on_progress: Callable[[str, int, int], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    held_out: HeldOutTasks | None = None,
) -> CaseComparison:
    """Run the requested cases of Table I; reuses `codesign_result` for case 3 when given.

    Case 2's trajectory optimisations (one work unit per task) and case 4's co-designs run on
    `pool` (the run's worker pool) or, without one, on a pool of `workers` processes or the
    Dask `cluster`, opened for the call; `started` holds them when they were handed to the
    pool earlier (its pool wins). With `held_out`, the baseline, multi-task and first
    single-task designs are then validated on those tasks (progress reported as the case
    `validation`).
    """
    if started is not None:
        pool = started.pool
    if pool is None:  # one pool for every case, opened for the call
        with WorkerPool(workers, cluster=cluster) as own:
            return compare_cases(
                problem, codesign_result=codesign_result, cases=cases, pool=own,
                on_iteration=on_iteration, on_progress=on_progress, cancel=cancel,
                held_out=held_out,
            )  # fmt: skip
    results: list[CaseResult] = []
    for case in cases:
        if cancel is not None and cancel():
            break
        if on_progress is not None:
            on_progress(case, 0, len(problem.tasks) if case is Case.SINGLE_TASK else 1)
        if case is Case.SINGLE_TASK:
            batch = started.single if started and started.single else None
            batch = batch or pool.submit(single_task_codesign, _single_units(problem))
            single = _single_task_case(batch, len(problem.tasks), on_progress, cancel)
            if single is not None:
                results.append(single)
            continue
        solved = _solve_case(
            case, problem, codesign_result, pool, started, on_iteration, on_progress, cancel
        )
        if solved is None or solved.status is SolveStatus.CANCELLED:
            break
        summary = case_from_result(case, solved, problem.initial_design)
        if solved is codesign_result:  # reused: its iterations belong to the co-design stage
            summary = dataclasses.replace(summary, iterations=0)
        results.append(summary)
    if started is not None:
        started.cancel()  # a case left out by a cancel
    comparison = CaseComparison(tuple(with_energy_splits(problem, result) for result in results))
    if held_out is None or (cancel is not None and cancel()):
        return comparison
    validation = _validation(
        problem, comparison, codesign_result, held_out, pool, workers, on_progress, cancel
    )
    return dataclasses.replace(comparison, validation=validation)


def _validation(
    problem: CodesignProblem,
    comparison: CaseComparison,
    codesign_result: SolveResult | None,
    held_out: HeldOutTasks,
    pool: WorkerPool | None,
    workers: int | None,
    on_progress: Callable[[str, int, int], None] | None,
    cancel: Callable[[], bool] | None,
) -> ValidationResult | None:
    """The held-out validation of the comparison's designs (solving those it lacks)."""
    multi = comparison.codesign_design
    if multi is None:
        solved = codesign_result or solve_problem(problem, cancel=cancel)
        multi = solved.design if solved.status.usable else None
    single_case = comparison.case(Case.SINGLE_TASK)
    if single_case is not None and single_case.designs:
        single: Design | None = single_case.designs[0]
    else:
        first = single_task_codesign(problem, 0)
        single = first.design if first.status.usable else None
    designs = [("baseline", problem.initial_design)]
    designs += [(label, d) for label, d in (("codesign", multi), ("single_task", single)) if d]

    def progressed(done: int, total: int) -> None:
        if on_progress is not None:
            on_progress(VALIDATION_PROGRESS, done, total)

    return validate_designs(
        problem,
        held_out.tasks,
        designs,
        seed=held_out.seed,
        pool=pool,
        workers=workers,
        on_progress=progressed,
        cancel=cancel,
    )


def with_energy_splits(problem: CodesignProblem, result: CaseResult) -> CaseResult:
    """`result` with each task's energy split (from its solve's trajectories and actuators)."""
    setup = problem.setup
    splits = tuple(
        energy_split(
            problem.robot,
            task,
            solve.actuators,
            payload_mass=setup.payload_mass,
            friction_smoothing=setup.transcription.friction_smoothing,
        )
        for solve in result.solves
        for task in solve.tasks
    )
    return dataclasses.replace(result, energy_splits=splits)


def _case_progress(
    on_progress: Callable[[str, int, int], None] | None, case: Case
) -> Callable[[int, int], None] | None:
    """`on_progress` for the units (tasks) of one case."""
    if on_progress is None:
        return None
    return lambda done, total: on_progress(case, done, total)


def _baseline_solves(problem: CodesignProblem) -> FixedDesignSolves:
    """Case 2: every task at the initial design, one work unit each."""
    initial = problem.initial_design
    baseline = FixedDesign(problem.actuation.for_design(initial), design=initial)
    return FixedDesignSolves(problem.robot, problem.tasks, [baseline], problem.setup)


def _single_units(problem: CodesignProblem) -> list[tuple[CodesignProblem, int]]:
    return [(problem, index) for index in range(len(problem.tasks))]


def _solve_case(
    case: Case,
    problem: CodesignProblem,
    codesign_result: SolveResult | None,
    pool: WorkerPool,
    started: StartedCases | None,
    on_iteration: IterationCallback | None,
    on_progress: Callable[[str, int, int], None] | None,
    cancel: Callable[[], bool] | None,
) -> SolveResult | None:
    """The solve behind case 1, 2 or 3 (None: cancelled before it began)."""
    if case is Case.BASELINE:
        return evaluate_baseline(problem)
    if case is Case.BASELINE_TO:
        solves, batch = started.baseline if started and started.baseline else (None, None)
        if solves is None or batch is None:
            solves = _baseline_solves(problem)
            batch = solves.submit(pool)
        return solves.collect(
            batch,
            on_iteration=on_iteration,
            on_progress=_case_progress(on_progress, case),
            cancel=cancel,
        )[0]
    return codesign_result or solve_problem(problem, on_iteration=on_iteration, cancel=cancel)


def _single_task_case(
    batch: Batch[SolveResult],
    count: int,
    on_progress: Callable[[str, int, int], None] | None,
    cancel: Callable[[], bool] | None,
) -> CaseResult | None:
    """Case 4 from its batch of `count` co-designs, or None when it was cancelled before every
    task finished."""
    finished = [0]

    def progressed(_index: int, _result: SolveResult) -> None:
        finished[0] += 1
        if on_progress is not None:
            on_progress(Case.SINGLE_TASK, finished[0], count)

    solved = batch.collect(on_done=progressed, cancel=cancel)
    if any(result is None or result.status is SolveStatus.CANCELLED for result in solved):
        return None
    done = [result for result in solved if result is not None]
    return CaseResult(
        case=Case.SINGLE_TASK,
        energy=np.array([result.tasks[0].energy for result in done]),
        duration=np.array([result.tasks[0].duration for result in done]),
        cost=np.array([result.tasks[0].cost for result in done]),
        statuses=tuple(result.status for result in done),
        designs=tuple(result.design for result in done if result.design is not None),
        iterations=sum(result.iterations for result in done),
        wall_time=sum(result.wall_time for result in done),
        solves=tuple(done),
    )
