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
from codesign.model.tasks import TaskSpec
from codesign.ocp.assembly import UNUSABLE_MARK, unusable_line
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.parallel import WorkerPool, run_units, unit_cancel
from codesign.solvers.solve import (
    IterationCallback,
    evaluate_baseline,
    optimise_trajectories,
    solve_problem,
)
from codesign.studies.flags import TaskMiss, task_misses
from codesign.studies.validation import ValidationResult, validate_designs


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
    """Co-design for one task of the problem alone (a picklable work unit)."""
    task = (problem.tasks[task_index],)
    return solve_problem(problem, tasks=task, cancel=unit_cancel())


def compare_cases(
    problem: CodesignProblem,
    *,
    codesign_result: SolveResult | None = None,
    cases: tuple[Case, ...] = tuple(Case),
    workers: int | None = None,
    cluster: str | None = None,
    pool: WorkerPool | None = None,
    on_iteration: IterationCallback | None = None,
    on_progress: Callable[[str, int, int], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    held_out: HeldOutTasks | None = None,
) -> CaseComparison:
    """Run the requested cases of Table I; reuses `codesign_result` for case 3 when given.

    Case 4's co-designs run on `pool` (the run's worker pool) or, without one, on a pool of
    `workers` processes or the Dask `cluster`, opened for the case. With `held_out`, the
    baseline, multi-task and first single-task designs are then validated on those tasks
    (progress reported as the case `validation`).
    """
    robot, tasks, setup = problem.robot, problem.tasks, problem.setup
    initial = problem.initial_design
    baseline_actuators = problem.actuation.for_design(initial)
    results: list[CaseResult] = []
    for case in cases:
        if cancel is not None and cancel():
            break
        if on_progress is not None:
            on_progress(case, 0, len(tasks) if case is Case.SINGLE_TASK else 1)
        if case is Case.BASELINE:
            solved = evaluate_baseline(
                robot, tasks, baseline_actuators, design=initial, setup=setup
            )
        elif case is Case.BASELINE_TO:
            solved = optimise_trajectories(
                robot,
                tasks,
                baseline_actuators,
                design=initial,
                setup=setup,
                on_iteration=on_iteration,
                cancel=cancel,
            )
        elif case is Case.CODESIGN:
            solved = codesign_result or solve_problem(
                problem, on_iteration=on_iteration, cancel=cancel
            )
        else:
            single = _single_task_case(
                problem, on_progress, cancel, workers=workers, cluster=cluster, pool=pool
            )
            if single is not None:
                results.append(single)
            continue
        if solved.status is SolveStatus.CANCELLED:
            break
        summary = case_from_result(case, solved, initial)
        if solved is codesign_result:  # reused: its iterations belong to the co-design stage
            summary = dataclasses.replace(summary, iterations=0)
        results.append(summary)
    comparison = CaseComparison(tuple(results))
    if held_out is None or (cancel is not None and cancel()):
        return comparison
    validation = _validation(
        problem, comparison, codesign_result, held_out, pool, workers, on_progress, cancel
    )
    return dataclasses.replace(comparison, validation=validation)


@dataclass(frozen=True, slots=True, eq=False)
class HeldOutTasks:
    """Tasks drawn apart from the problem's, to validate its designs on."""

    seed: int
    tasks: tuple[TaskSpec, ...]


VALIDATION_PROGRESS = "validation"
"""The name `on_progress` reports the held-out validation under (in place of a Case)."""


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


def _single_task_case(
    problem: CodesignProblem,
    on_progress: Callable[[str, int, int], None] | None,
    cancel: Callable[[], bool] | None,
    *,
    workers: int | None,
    cluster: str | None,
    pool: WorkerPool | None,
) -> CaseResult | None:
    """Case 4, or None when it was cancelled before every task finished."""
    count = len(problem.tasks)
    finished = [0]

    def progressed(_index: int, _result: SolveResult) -> None:
        finished[0] += 1
        if on_progress is not None:
            on_progress(Case.SINGLE_TASK, finished[0], count)

    solved = run_units(
        single_task_codesign,
        [(problem, index) for index in range(count)],
        workers=workers,
        cluster=cluster,
        on_done=progressed,
        cancel=cancel,
        pool=pool,
    )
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
