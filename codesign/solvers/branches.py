"""A task's cold solve from both inverse-kinematics branches it may end on.

A task's end guess is a configuration on its target (for generated joint-space tasks a random
one); the branch nearest its start is another. A solve started without a warm start stays on
the branch its guess names, and on 6-DoF arms the far one costs up to twice as much (arm6,
docs/decomposed.md "Cold starts"). Every cold per-task solve the comparison relies on (the
decomposed co-design's inner solves, the baseline TO, each task's own co-design) therefore
solves from both and keeps the cheaper, so the cases are compared on the same footing; the
second solve is bounded (`SECOND_START_BUDGET`), so the two cost at most about three times one.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import TypeVar

import numpy as np

from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, nearest_reaching_configuration
from codesign.ocp.results import IterationReport, SolveResult, SolveStatus
from codesign.ocp.setup import IterationCallback

Outcome = TypeVar("Outcome")

BRANCH_DISTANCE = 0.2
"""rad: a nearest-branch end guess within this of the task's own in every joint is the same
start, not solved twice."""


def branch_starts(robot: RobotModel, task: TaskSpec) -> tuple[TaskSpec, ...]:
    """The task, and the task ending on the branch nearest its start when that is another."""
    if task.end_guess is None:
        return (task,)
    near = nearest_reaching_configuration(robot, task)
    if near is None or np.abs(near - task.end_guess).max() < BRANCH_DISTANCE:
        return (task,)
    return (task, dataclasses.replace(task, end_guess=near))


SECOND_START_BUDGET = (2.0, 50)
"""The other branch's solve may take at most max(2 x the first solve's iterations, 50); past
that it is dropped and the first kept: it bounds what the second start costs (a start on a
poor branch can otherwise run to the solver's iteration limit)."""

Budget = Callable[[], bool]
"""A solve's stop check: True once the solve should end."""


def second_start_limit(first_iterations: int) -> int:
    """The iterations the other branch's solve may take (`SECOND_START_BUDGET`)."""
    factor, floor = SECOND_START_BUDGET
    return max(int(factor * first_iterations), floor)


def cheapest(
    starts: Sequence[TaskSpec],
    solve: Callable[[TaskSpec, int | None], Outcome],
    cost: Callable[[Outcome], float],
    iterations: Callable[[Outcome], int],
    cancel: Callable[[], bool] | None = None,
) -> tuple[Outcome, list[Outcome]]:
    """The outcome of lowest `cost` (inf: not usable) over the starts, and all outcomes; the
    first start's outcome when none is usable. `solve(start, limit)` solves from one start, the
    first without a limit, the others within `second_start_limit` iterations. Stops after the
    first start when cancelled."""
    outcomes = [solve(starts[0], None)]
    limit = second_start_limit(iterations(outcomes[0]))
    for start in starts[1:]:
        if cancel is not None and cancel():
            break
        outcomes.append(solve(start, limit))
    best = min(range(len(outcomes)), key=lambda i: (cost(outcomes[i]), i))
    return outcomes[best], outcomes


def cheapest_solve(
    robot: RobotModel,
    task: TaskSpec,
    solve: Callable[[TaskSpec, IterationCallback, Budget], SolveResult],
    on_iteration: IterationCallback | None,
    cancel: Callable[[], bool] | None,
) -> SolveResult:
    """`solve(start, on_iteration, stop)` from each branch start of one task: the result of
    lowest objective among the usable ones (a start stopped by its budget is not), carrying the
    iterations of all (reported numbered on from one solve to the next)."""
    done = [0]

    def solve_from(start: TaskSpec, limit: int | None) -> SolveResult:
        count = [0]

        def relayed(report: IterationReport) -> None:
            count[0] += 1
            if on_iteration is not None:
                on_iteration(dataclasses.replace(report, iteration=report.iteration + done[0]))

        def stop() -> bool:
            over = limit is not None and count[0] >= limit
            return over or (cancel is not None and cancel())

        result = solve(start, relayed, stop)
        if limit is not None and count[0] >= limit and result.status is SolveStatus.CANCELLED:
            result = dataclasses.replace(result, status=SolveStatus.MAX_ITER)
        done[0] += result.iterations
        return result

    kept, results = cheapest(
        branch_starts(robot, task), solve_from, _objective, lambda r: r.iterations, cancel
    )
    return dataclasses.replace(kept, iterations=sum(r.iterations for r in results))


def _objective(result: SolveResult) -> float:
    return result.objective if result.status.usable else np.inf
