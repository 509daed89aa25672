"""A warm-started inner solve of the decomposed co-design stops at its iteration budget, and the
task is then solved cold (the trial stays usable); a cancel stays a cancel."""

from __future__ import annotations

import numpy as np
import pytest

from codesign.ocp.results import SolveStatus
from codesign.solvers.decomposed import inner
from codesign.solvers.decomposed.inner import TaskShare
from codesign.solvers.solve import prepare_tasks
from sessions import default_session, with_overrides
from sessions.runs.inputs import problem_inputs

pytestmark = pytest.mark.numerical


def test_a_warm_solve_over_its_budget_is_solved_cold_and_a_cancel_stays_a_cancel(
    monkeypatch,
) -> None:
    spec = with_overrides(default_session(), tasks=2, points=12)
    problem = problem_inputs(spec).problem
    problem = problem.with_tasks(prepare_tasks(problem.robot, problem.tasks, problem.setup))
    share = TaskShare(problem, [0, 1])
    start = np.array([0.8, 0.8, 0.8, 15.0, 15.0, 15.0])
    cold = share.evaluate(start)  # no budget without a warm start
    assert all(o.status is SolveStatus.CONVERGED and o.value is not None for o in cold)
    share.commit()

    monkeypatch.setattr(inner, "WARM_ITERATION_BUDGET", 2)
    trial = start * np.array([1.3, 0.7, 1.2, 1.5, 0.6, 1.4])
    retried = share.evaluate(trial)
    assert [o.status for o in retried] == [SolveStatus.CONVERGED] * 2
    assert all(o.usable and o.iterations > 2 for o in retried), "budget spent, then cold"

    monkeypatch.setattr(inner, "WARM_ITERATION_BUDGET", 10_000)
    assert all(o.usable for o in share.evaluate(trial))
    calls = iter(range(1_000_000))
    # False when the share looks before the first task, True once the solve looks.
    cancelled = share.evaluate(trial * 1.01, cancel=lambda: next(calls) > 0)
    assert [o.status for o in cancelled] == [SolveStatus.CANCELLED]
