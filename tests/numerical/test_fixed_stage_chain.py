"""Fixed-design trajectory optimisation as a fatrop stage chain, checked against IPOPT.

The chain (`codesign.solvers.fatrop.fixed`) and IPOPT's sparse NLP (`NlpBuilder` with
`fixed_actuators=`) are independent transcriptions of one problem: the chain eliminates the
torques and carries a rated solve's RMS rows as running sums, IPOPT has the torques as
variables and the RMS rows as rows. The ratings used here bind (unrated, the shoulder's peak
joint torque is 13.7 N m, its RMS 6.4 N m and its motor speed 63 rad/s), so a missing or wrong
rating row changes the optimum.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from codesign.model.design import Design
from codesign.model.ratings import DriveRatings
from codesign.model.tasks import random_tasks, validate_tasks
from codesign.ocp.results import SolveStatus
from codesign.ocp.transcription import Transcription
from codesign.solvers.description import describe
from codesign.solvers.fatrop.fixed import StageTrajectories
from codesign.solvers.fatrop.stage_nlp import StageNlp
from codesign.solvers.solve import ProblemSetup, optimise_trajectories, without_gearhead_law
from sessions import default_session
from sessions.runs.inputs import problem_inputs
from tests.helpers import assert_stage_derivatives_exact

SETUP = ProblemSetup(transcription=Transcription(points=12))
RATINGS = (DriveRatings(10.0, 5.0, 50.0),) * 3
"""Peak output torque 10 N m, continuous 5 N m, max motor speed 50 rad/s on every joint."""


def _on(solver: str, setup: ProblemSetup = SETUP, **options) -> ProblemSetup:
    chosen = dataclasses.replace(setup.solver, fixed_design_solver=solver, **options)
    return dataclasses.replace(setup, solver=chosen)


@pytest.fixture(scope="module")
def inputs():
    return problem_inputs(default_session("quick"))


@pytest.fixture(scope="module")
def problem(inputs):
    tasks = validate_tasks(inputs.robot, random_tasks(inputs.robot, 3, seed=5))
    actuators = without_gearhead_law(inputs.actuation.for_design(Design.uniform(3, 0.8, 15.0)))
    return tasks, actuators


def test_fixed_chain_derivatives_are_exact(inputs, problem) -> None:
    """Rated, 3 tasks on 8 points: interval stages of 2 and 1 intervals, two boundaries."""
    tasks, actuators = problem
    setup = ProblemSetup(transcription=Transcription(points=8))
    builder = StageTrajectories(inputs.robot, tasks, setup, actuators, RATINGS)
    nlp = StageNlp(builder.layout, builder.stage_kinds())
    description = describe(inputs.robot, tasks, setup, actuators, fixed_actuators=actuators)
    x0, scale = builder.start_point(description)
    p = builder.parameters(nlp, description, scale)
    assert_stage_derivatives_exact(nlp, x0 / scale, p)


def _rating_use(result, actuators) -> tuple[float, float, float]:
    """Worst use (1 = at the limit) of the peak torque, RMS torque and motor speed ratings."""
    ratios = np.array([float(a.gear_ratio) for a in actuators])
    peak = rms = speed = 0.0
    for task in result.tasks:
        peak = max(peak, float(np.abs(task.tau_m * ratios).max()) / 10.0)
        rms = max(rms, float((np.sqrt((task.tau_m**2).mean(axis=0)) * ratios).max()) / 5.0)
        speed = max(speed, float(np.abs(task.v[1:] * ratios).max()) / 50.0)
    return peak, rms, speed


@pytest.mark.parametrize("ratings", [None, RATINGS], ids=["unrated", "rated"])
def test_fatrop_and_ipopt_reach_the_same_trajectories(inputs, problem, ratings) -> None:
    tasks, actuators = problem
    per_task = {
        solver: [
            optimise_trajectories(inputs.robot, [t], actuators, setup=_on(solver), ratings=ratings)
            for t in tasks
        ]
        for solver in ("fatrop", "ipopt")
    }
    for fatrop, ipopt in zip(per_task["fatrop"], per_task["ipopt"], strict=True):
        assert fatrop.status is SolveStatus.CONVERGED and ipopt.converged
        assert fatrop.return_code == "fatrop: Solve_Succeeded"
        assert fatrop.max_constraint_violation < 1e-6
        assert fatrop.max_dynamics_residual < 1e-9  # torques are the exact inverse dynamics
        # measured: within 2e-9 on these tasks, rated or not
        assert fatrop.objective == pytest.approx(ipopt.objective, rel=1e-6)
        np.testing.assert_allclose(fatrop.tasks[0].tau_m, ipopt.tasks[0].tau_m, atol=1e-4)
    if ratings is not None:
        for fatrop in per_task["fatrop"]:
            assert max(_rating_use(fatrop, actuators)) <= 1.0 + 1e-6
        uses = np.array([_rating_use(r, actuators) for r in per_task["fatrop"]])
        assert uses.max(axis=0) == pytest.approx(1.0, abs=1e-4)  # each rating binds somewhere


def test_one_chain_for_all_tasks_resets_the_rms_sums_at_each_task(inputs, problem) -> None:
    """Three tasks in one chain (boundary stages reset the RMS sums) give the task-by-task
    optimum; a sum carried on into the next task would tighten its RMS row."""
    tasks, actuators = problem
    one_by_one = optimise_trajectories(
        inputs.robot, tasks, actuators, setup=_on("fatrop"), ratings=RATINGS
    )
    together = optimise_trajectories(
        inputs.robot,
        tasks,
        actuators,
        setup=_on("fatrop", decompose_tasks=False),
        ratings=RATINGS,
        warm_start=one_by_one,
    )
    assert together.status is SolveStatus.CONVERGED and len(together.tasks) == 3
    assert together.total_cost == pytest.approx(one_by_one.total_cost, rel=1e-6)
    assert max(_rating_use(together, actuators)) <= 1.0 + 1e-6


def test_one_compiled_solver_serves_every_design(inputs, problem) -> None:
    tasks, actuators = problem
    other = without_gearhead_law(inputs.actuation.for_design(Design.uniform(3, 0.5, 30.0)))
    first = StageTrajectories(inputs.robot, tasks[:1], SETUP, actuators, RATINGS)
    second = StageTrajectories(inputs.robot, tasks[:1], SETUP, other, (DriveRatings(8, 4, 90),) * 3)
    assert first.compiled_solver() is second.compiled_solver()
    result = second.solve(list(other), None, None, None, None)
    assert result.status is SolveStatus.CONVERGED


def test_a_cancelled_fixed_solve_stops_and_leaves_its_solver_usable(inputs, problem) -> None:
    tasks, actuators = problem
    seen: list = []
    stopped = optimise_trajectories(
        inputs.robot,
        tasks[:1],
        actuators,
        setup=_on("fatrop"),
        on_iteration=seen.append,
        cancel=lambda: len(seen) >= 3,
    )
    assert stopped.status is SolveStatus.CANCELLED and stopped.iterations == 2
    assert [report.iteration for report in seen] == [0, 1, 2]
    assert not any("IPOPT" in warning for warning in stopped.warnings)  # not retried
    finished = optimise_trajectories(inputs.robot, tasks[:1], actuators, setup=_on("fatrop"))
    assert finished.status is SolveStatus.CONVERGED


def test_a_fatrop_failure_is_solved_again_with_ipopt(inputs, problem, monkeypatch) -> None:
    """fatrop does not fail on these tasks, so its (real) result is marked failed here."""
    real_solve = StageTrajectories.solve

    def failing_solve(self, *args, **kwargs):
        result = real_solve(self, *args, **kwargs)
        return dataclasses.replace(result, status=SolveStatus.FAILED, return_code="fatrop: x")

    monkeypatch.setattr(StageTrajectories, "solve", failing_solve)
    tasks, actuators = problem
    result = optimise_trajectories(
        inputs.robot, tasks[:2], actuators, setup=_on("fatrop"), ratings=RATINGS
    )
    assert result.converged
    assert result.return_code == "Solve_Succeeded"  # IPOPT's own status string
    notes = [w for w in result.warnings if "fatrop stopped with fatrop: x" in w]
    assert len(notes) >= 1
