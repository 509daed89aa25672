"""The decomposed co-design against its own derivatives and against the monolithic chain.

- V_i's gradient and Hessian in gamma (envelope theorem, inner KKT sensitivity) against central
  differences of re-solved inner problems, at an interior design and at one where torque and
  speed limits bind;
- the decomposed optimum of the paper session (3 tasks, N_p 12) against the monolithic one
  (objective within 0.1 % or lower, ratios within 3 %, masses within 0.05 kg);
- the full problem's KKT conditions at the decomposed solution, evaluated on the all-task NLP
  (not the per-task sums the method uses): constraint violation, stationarity in the
  trajectories and the projected gradient in gamma;
- the pool and a Dask cluster return what this process does; a cancel keeps the last accepted
  design.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from codesign.model.design import Design
from codesign.ocp.results import SolveStatus
from codesign.parallel import WorkerPool
from codesign.solvers.decomposed.inner import TaskShare
from codesign.solvers.decomposed.sensitivity import TaskSensitivity
from codesign.solvers.methods import Decomposed, Monolithic
from codesign.solvers.solve import prepare_tasks
from codesign.studies.flags import design_flags
from sessions import default_session, with_overrides
from sessions.runs.inputs import problem_inputs

INTERIOR = np.array([0.8, 0.8, 0.8, 15.0, 15.0, 15.0])
BINDING = np.array([0.3, 0.3, 0.2, 5.0, 5.0, 30.0])
"""Light motors at low ratios: every task has torque or speed limits active."""


def _problem(tasks: int, points: int = 12):
    spec = with_overrides(default_session(), tasks=tasks, points=points)
    problem = problem_inputs(spec).problem
    return problem.with_tasks(prepare_tasks(problem.robot, problem.tasks, problem.setup))


@pytest.fixture(scope="module")
def paper3():
    return _problem(3)


@pytest.fixture(scope="module")
def solved(paper3):
    start = Design.uniform(3, 0.8, 15.0)
    decomposed = Decomposed().solve(paper3, start)
    monolithic = Monolithic().solve(paper3, start)
    return decomposed, monolithic


def _task_value(share: TaskShare, gamma: np.ndarray):
    (outcome,) = share.evaluate(gamma)
    assert outcome.value is not None, outcome.status
    return outcome.value


@pytest.mark.parametrize("gamma", [INTERIOR, BINDING], ids=["interior", "limits-binding"])
def test_task_derivatives_match_re_solved_differences(paper3, gamma) -> None:
    share = TaskShare(paper3, [1])
    at = _task_value(share, gamma)
    share.commit()
    if gamma is BINDING:
        assert at.active_rows > 0, "the binding design must have active limits"
    rng = np.random.default_rng(3)
    direction = rng.normal(size=gamma.size) * gamma
    direction /= np.abs(direction / gamma).max()
    step = 1e-4
    plus = _task_value(share, gamma + step * direction)
    minus = _task_value(share, gamma - step * direction)
    slope = (plus.value - minus.value) / (2 * step)
    curvature = (plus.gradient - minus.gradient) / (2 * step)
    assert at.gradient @ direction == pytest.approx(slope, rel=1e-5, abs=1e-7)
    expected = at.hessian @ direction
    assert np.abs(expected - curvature).max() <= 1e-3 * np.abs(curvature).max() + 1e-6
    assert at.stationarity < 1e-5


def test_decomposed_matches_the_monolithic_optimum(solved) -> None:
    decomposed, monolithic = solved
    assert decomposed.status is SolveStatus.CONVERGED, decomposed.return_code
    assert monolithic.converged
    assert decomposed.objective <= monolithic.objective * (1 + 1e-3)
    mine, theirs = decomposed.design, monolithic.design
    assert mine is not None and theirs is not None
    np.testing.assert_allclose(mine.gear_ratio, theirs.gear_ratio, rtol=0.03)
    np.testing.assert_allclose(mine.motor_mass, theirs.motor_mass, atol=0.05)
    assert 2 <= decomposed.iterations <= 25
    outer = decomposed.iteration_log
    assert [report.iteration for report in outer] == list(range(len(outer)))
    assert outer[-1].objective == pytest.approx(decomposed.objective)


def test_full_problem_kkt_holds_at_the_decomposed_solution(paper3, solved) -> None:
    decomposed, _ = solved
    gamma = decomposed.design.vector
    full = TaskSensitivity(
        paper3.robot,
        paper3.tasks,
        paper3.setup,
        paper3.actuation,
        paper3.bounds,
        decomposed.design,
    )
    x = full.point(decomposed.tasks, gamma)
    objective, violation = full.objective_and_violation(x)
    assert objective == pytest.approx(decomposed.objective, rel=1e-6)
    assert violation < 1e-6
    check = full.evaluate(x)
    assert check.stationarity < 1e-4
    lower, upper = paper3.bounds.lower(3), paper3.bounds.upper(3)
    scale = np.abs(gamma)
    projected = np.clip(gamma / scale - check.gradient * scale, lower / scale, upper / scale)
    assert np.abs(projected - gamma / scale).max() < 1e-4 * (1 + abs(objective))


def _rounds(calls: list[tuple[int, int]]) -> list[list[int]]:
    """The (done, total) calls of `on_tasks` split into the outer iterations' rounds."""
    rounds: list[list[int]] = []
    for done, total in calls:
        assert total == 3
        if done == 0:
            rounds.append([])
        rounds[-1].append(done)
    return rounds


def _check_rounds(calls: list[tuple[int, int]], iterations: int, step: int) -> None:
    """Every round counts from 0 up to all 3 tasks in steps of at most `step`, and there is
    one per evaluated design (the start and each trial)."""
    rounds = _rounds(calls)
    assert len(rounds) >= iterations + 1
    for counts in rounds:
        assert counts[0] == 0 and counts[-1] == 3
        steps = np.diff(counts)
        assert (steps > 0).all() and (steps <= step).all()


def test_pool_and_inline_agree(paper3) -> None:
    method = Decomposed(dataclasses.replace(Decomposed().settings, max_iterations=3))
    start = Design.uniform(3, 0.8, 15.0)
    inline_calls: list[tuple[int, int]] = []
    pooled_calls: list[tuple[int, int]] = []
    inline = method.solve(paper3, start, on_tasks=lambda *c: inline_calls.append(c))
    with WorkerPool(2) as pool:
        pooled = method.solve(paper3, start, pool=pool, on_tasks=lambda *c: pooled_calls.append(c))
    assert pooled.iterations == inline.iterations == 3
    _check_rounds(inline_calls, 3, step=1)  # one by one in this process
    _check_rounds(pooled_calls, 3, step=2)  # a share at a time
    assert pooled.objective == pytest.approx(inline.objective, rel=1e-12)
    np.testing.assert_allclose(pooled.design.vector, inline.design.vector, rtol=1e-12)


def test_a_share_answers_the_same_whichever_iteration_it_first_meets(paper3) -> None:
    # A pool worker is handed any share from one queue, so it may first meet a share at a late
    # outer iteration; what it returns must not depend on that (it once did: the sensitivity
    # took its scales from the design of its first use, and runs on the pool differed).
    seasoned, fresh = TaskShare(paper3, [0]), TaskShare(paper3, [0])
    seasoned.evaluate(INTERIOR)
    seasoned.commit()
    fresh.warm = dict(seasoned.warm)
    first, second = _task_value(seasoned, BINDING), _task_value(fresh, BINDING)
    assert first.value == second.value
    np.testing.assert_array_equal(first.gradient, second.gradient)
    np.testing.assert_array_equal(first.hessian, second.hessian)


def test_dask_actors_agree_with_inline(paper3) -> None:
    distributed = pytest.importorskip("dask.distributed")
    method = Decomposed(dataclasses.replace(Decomposed().settings, max_iterations=2))
    start = Design.uniform(3, 0.8, 15.0)
    inline = method.solve(paper3, start)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        pool = WorkerPool(1, cluster=cluster.scheduler_address)
        calls: list[tuple[int, int]] = []
        try:
            clustered = method.solve(paper3, start, pool=pool, on_tasks=lambda *c: calls.append(c))
        finally:
            pool.close()
    _check_rounds(calls, 2, step=2)
    assert clustered.objective == pytest.approx(inline.objective, rel=1e-10)
    np.testing.assert_allclose(clustered.design.vector, inline.design.vector, rtol=1e-10)


def test_cancel_keeps_the_last_accepted_design(paper3) -> None:
    reports = []

    def cancel() -> bool:
        return len(reports) >= 2

    result = Decomposed().solve(
        paper3, Design.uniform(3, 0.8, 15.0), on_iteration=reports.append, cancel=cancel
    )
    assert result.status is SolveStatus.CANCELLED
    assert {report.solver for report in reports} == {"decomposed"}  # outer iterations
    accepted = reports[-1]
    assert result.objective == pytest.approx(accepted.objective)
    assert result.design is not None and len(result.tasks) == 3
    assert sum(task.energy for task in result.tasks) > 0


def test_the_fit_range_warning_is_left_to_the_design_flags(paper3, solved) -> None:
    """Said once, naming the joint: the result's warnings do not repeat it without one."""
    decomposed, _ = solved
    flags = design_flags(
        decomposed.design, paper3.bounds, paper3.actuation, paper3.robot.joint_names
    )
    outside = [flag.message for flag in flags if "outside the fitted range" in flag.message]
    assert outside, "the design must leave the fitted range for this test to mean anything"
    assert all(message.split(":")[0] in paper3.robot.joint_names for message in outside)
    assert not [warning for warning in decomposed.warnings if "fitted range" in warning]


def test_a_start_too_weak_for_the_tasks_moves_to_a_stronger_one(paper3) -> None:
    weak = Design.uniform(3, 0.1, 1.0)  # every task infeasible here (torque limits)
    result = Decomposed().solve(paper3, weak)
    assert result.status is SolveStatus.CONVERGED, result.return_code
    assert any("started from a stronger one" in warning for warning in result.warnings)
    assert result.max_constraint_violation < 1e-6


def test_only_usable_solutions_become_warm_starts(paper3) -> None:
    # Before a stronger start the weak pass's solutions are committed, so the tasks it solved
    # start warm there; one it could not solve must start cold again, not from its failure.
    share = TaskShare(paper3, [0, 1, 2])
    outcomes = share.evaluate(Design.uniform(3, 0.1, 1.0).vector)  # infeasible for every task
    assert outcomes and not any(outcome.usable for outcome in outcomes)
    share.commit()
    assert share.warm == {}
    share.evaluate(INTERIOR)
    share.commit()
    assert sorted(share.warm) == [0, 1, 2]


def test_a_warm_solve_past_its_budget_is_solved_cold(paper3, monkeypatch) -> None:
    # A warm start that runs out of its budget would reject the whole trial (the step
    # shrinks): the task is solved cold instead, and the trial stays usable.
    import codesign.solvers.decomposed.inner as inner

    share = TaskShare(paper3, [0])
    share.evaluate(INTERIOR)
    share.commit()
    monkeypatch.setattr(inner, "WARM_ITERATION_BUDGET", 1)
    (outcome,) = share.evaluate(BINDING)
    assert outcome.usable, outcome.status
    assert outcome.iterations > 1, "the cold solve's iterations are counted with the warm one's"
    fresh = TaskShare(paper3, [0])
    assert outcome.value.value == pytest.approx(_task_value(fresh, BINDING).value, rel=1e-9)


def test_a_run_stalled_by_failing_trials_is_not_called_converged(paper3) -> None:
    from codesign.solvers.decomposed.outer import OuterSettings, OuterStep
    from codesign.solvers.decomposed.shares import InlineShares

    step = OuterStep(paper3, InlineShares(paper3), OuterSettings(), None, None)
    point, _ = step._evaluate(INTERIOR)
    assert point is not None
    status, reason = step._stalled(None, "trust region below its minimum")
    assert status is SolveStatus.MAX_ITER and "not shown to be an optimum" in reason
    assert step._stalled(point, "trust region below its minimum")[0] is SolveStatus.CONVERGED
