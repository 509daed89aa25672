"""Cold starts from both IK branches: the rule that picks the cheaper and bounds the other's work
(`codesign.solvers.branches`), and on a real arm3 task that the two starts never cost more."""

from __future__ import annotations

import numpy as np
import pytest

from codesign.solvers.branches import branch_starts, cheapest, second_start_limit
from codesign.solvers.solve import (
    _fixed_design,
    fixed_design_trajectories,
    prepare_tasks,
    without_gearhead_law,
)
from sessions import default_session, with_overrides
from sessions.runs.inputs import problem_inputs


def test_the_cheaper_start_is_kept_and_the_other_runs_within_its_budget() -> None:
    limits: list[int | None] = []

    def solve(start: str, limit: int | None) -> tuple[str, float, int]:
        limits.append(limit)
        return (start, {"own": 5.0, "near": 3.0}[start], 40)

    kept, outcomes = cheapest(["own", "near"], solve, lambda o: o[1], lambda o: o[2])  # type: ignore[arg-type]
    assert kept[0] == "near" and len(outcomes) == 2
    assert limits == [None, second_start_limit(40)] == [None, 80]
    assert second_start_limit(3) == 50  # a floor for quick first solves


def test_a_cancel_after_the_first_start_keeps_it() -> None:
    kept, outcomes = cheapest(
        ["own", "near"], lambda s, _: (s, 1.0), lambda o: o[1], lambda o: 10, lambda: True
    )  # type: ignore[arg-type]
    assert kept[0] == "own" and len(outcomes) == 1


def test_an_unusable_start_never_wins() -> None:
    kept, _ = cheapest(
        ["own", "near"],
        lambda s, _: (s, np.inf if s == "near" else 7.0),
        lambda o: o[1],
        lambda o: 10,
    )  # type: ignore[arg-type]
    assert kept[0] == "own"


@pytest.mark.numerical
def test_two_starts_never_cost_more_than_the_task_s_own_on_a_real_task() -> None:
    spec = with_overrides(default_session(), tasks=30, points=12)
    problem = problem_inputs(spec).problem
    tasks = prepare_tasks(problem.robot, problem.tasks, problem.setup)
    two = [task for task in tasks if len(branch_starts(problem.robot, task)) == 2][:2]
    assert two, "the paper session's tasks have tasks with a second IK branch"
    actuators = problem.actuation.for_design(problem.initial_design)
    for task in two:
        both = fixed_design_trajectories(problem.robot, (task,), actuators, setup=problem.setup)
        own = _fixed_design(
            problem.robot, (task,), problem.setup, without_gearhead_law(actuators), None, None,
            None, None, None,
            branches=False,
        )  # fmt: skip
        assert both.status.usable and own.status.usable
        assert both.objective <= own.objective + 1e-9 * abs(own.objective)
        assert both.iterations >= own.iterations  # the work of both starts is counted
