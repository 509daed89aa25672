"""A task's cold solve from both inverse-kinematics branches it may end on.

A task's end guess is a configuration on its target (for generated joint-space tasks a random
one); the branch nearest its start is another. A solve started without a warm start stays on
the branch its guess names, and on 6-DoF arms the far one costs up to twice as much (arm6,
docs/decomposed.md "Cold starts"). Every cold per-task solve the comparison relies on (the
decomposed co-design's inner solves, the baseline TO, each task's own co-design) therefore
solves from both and keeps the cheaper, so the cases are compared on the same footing.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import TypeVar

import numpy as np

from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, nearest_reaching_configuration
from codesign.ocp.results import IterationReport, SolveResult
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


def cheapest(
    starts: Sequence[TaskSpec],
    solve: Callable[[TaskSpec], Outcome],
    cost: Callable[[Outcome], float],
    cancel: Callable[[], bool] | None = None,
) -> tuple[Outcome, list[Outcome]]:
    """The outcome of lowest `cost` (inf: not usable) over the starts, and all outcomes; the
    first start's outcome when none is usable. Stops after the first start when cancelled."""
    outcomes = [solve(starts[0])]
    for start in starts[1:]:
        if cancel is not None and cancel():
            break
        outcomes.append(solve(start))
    best = min(range(len(outcomes)), key=lambda i: (cost(outcomes[i]), i))
    return outcomes[best], outcomes


def cheapest_solve(
    robot: RobotModel,
    task: TaskSpec,
    solve: Callable[[TaskSpec, IterationCallback | None], SolveResult],
    on_iteration: IterationCallback | None,
    cancel: Callable[[], bool] | None,
) -> SolveResult:
    """`solve(start, on_iteration)` from each branch start of one task: the result of lowest
    objective among the usable ones, carrying the iterations of all (reported numbered on from
    one solve to the next)."""
    done = [0]

    def relayed(report: IterationReport) -> None:
        assert on_iteration is not None
        on_iteration(dataclasses.replace(report, iteration=report.iteration + done[0]))

    def solve_from(start: TaskSpec) -> SolveResult:
        result = solve(start, relayed if on_iteration is not None else None)
        done[0] += result.iterations
        return result

    kept, results = cheapest(branch_starts(robot, task), solve_from, _objective, cancel)
    return dataclasses.replace(kept, iterations=sum(r.iterations for r in results))


def _objective(result: SolveResult) -> float:
    return result.objective if result.status.usable else np.inf
