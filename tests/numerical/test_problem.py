"""The co-design NLP: convergence, independent residual checks, modes, callbacks, bad input.

Small problems only (2 tasks, 12 points, about a second each); long solves live in bench/.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import PAPER_PAIRINGS, fit_friction
from catalogues.loading import load_catalogue
from codesign.errors import TaskError
from codesign.model.design import Design, DesignBounds, ParametricActuation
from codesign.model.tasks import random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveStatus
from codesign.ocp.setup import CostWeights
from codesign.ocp.transcription import Transcription
from codesign.solvers.solve import (
    ProblemSetup,
    SolverOptions,
    evaluate_baseline,
    optimise_trajectories,
    solve_problem,
)
from tests.helpers import fixed_design_problem

# N·m: IPOPT tol 1e-6 holds on rows scaled by the peak joint torque (a few N·m)
RESIDUAL_TOLERANCE = 1e-5


@pytest.fixture(scope="module")
def actuation() -> ParametricActuation:
    catalogue = load_catalogue()
    friction = fit_friction(catalogue, extra_pairings=PAPER_PAIRINGS, kind="conservative")
    return ParametricActuation(fit_motors(catalogue), friction, nominal_gearhead_mass(catalogue))


@pytest.fixture(scope="module")
def small(arm3):
    tasks = random_tasks(arm3, 2, seed=11)
    setup = ProblemSetup(transcription=Transcription(points=12))
    return tasks, setup


@pytest.fixture(scope="module")
def baseline_to(arm3, actuation, small):
    tasks, setup = small
    design = Design.uniform(3, 0.8, 15.0)
    return optimise_trajectories(
        fixed_design_problem(arm3, tasks, setup), actuation.for_design(design), design=design
    )


@pytest.fixture(scope="module")
def codesign(arm3, actuation, small):
    tasks, setup = small
    return solve_problem(
        CodesignProblem(arm3, tuple(tasks), actuation, Design.uniform(3, 0.8, 15.0), setup=setup)
    )


def test_trajectory_optimisation_converges_with_small_residuals(baseline_to) -> None:
    assert baseline_to.status is SolveStatus.CONVERGED
    assert baseline_to.max_dynamics_residual < RESIDUAL_TOLERANCE
    assert baseline_to.max_constraint_violation < RESIDUAL_TOLERANCE
    for task in baseline_to.tasks:
        assert task.position_error < 2e-3  # soft terminal constraint at w_pos = 1e6
        np.testing.assert_allclose(task.v[-1], 0.0, atol=1e-9)


def test_codesign_beats_the_baseline_design(baseline_to, codesign, actuation) -> None:
    """The initial design is feasible for the co-design, so its optimum costs no more."""
    assert codesign.converged
    assert codesign.max_dynamics_residual < RESIDUAL_TOLERANCE
    assert codesign.total_cost <= baseline_to.total_cost + 1e-3
    bounds = DesignBounds()
    assert codesign.design is not None
    assert np.all(codesign.design.motor_mass >= bounds.motor_mass[0] - 1e-6)
    assert np.all(codesign.design.gear_ratio <= bounds.gear_ratio[1] + 1e-6)
    expected = actuation.for_design(codesign.design)
    assert codesign.actuators[2].rotor_inertia == pytest.approx(expected[2].rotor_inertia)


def test_reported_energy_is_the_exact_positive_part(codesign) -> None:
    for task in codesign.tasks:
        dt = task.duration / (task.q.shape[0] - 1)
        power = (
            task.motor_speed * task.tau_m
            + task.tau_m**2 / np.array([act.motor_constant for act in codesign.actuators]) ** 2
        )
        np.testing.assert_allclose(task.power, power, rtol=1e-12)
        assert task.energy == pytest.approx(dt * np.maximum(power, 0.0).sum(), rel=1e-12)
        weights = CostWeights()
        expected_cost = task.energy + weights.w_t * task.duration
        expected_cost += weights.w_pos * task.position_error**2
        assert task.cost == pytest.approx(expected_cost, rel=1e-12)


def test_lifted_and_plain_layouts_share_their_optima(arm3, actuation, small) -> None:
    """Per-interval copies of T and gamma are a reformulation, not a different problem.

    The landscape is non-convex, so cold starts may land in different local optima; the check
    is that the lifted optimum, handed to the plain layout, is already optimal there.
    """
    tasks, setup = small
    design = Design.uniform(3, 0.8, 15.0)
    actuators = actuation.for_design(design)

    def solve(lifted: bool, warm_start=None):
        options = dataclasses.replace(setup.solver, lift_shared=lifted)
        return optimise_trajectories(
            fixed_design_problem(arm3, tasks, dataclasses.replace(setup, solver=options)),
            actuators,
            design=design,
            warm_start=warm_start,
        )

    lifted = solve(True)
    plain = solve(False, warm_start=lifted)
    assert lifted.converged and plain.converged
    assert plain.total_cost == pytest.approx(lifted.total_cost, rel=1e-5)


def test_task_by_task_and_monolithic_trajectory_optimisation_agree(
    arm3, actuation, small, baseline_to
) -> None:
    """With the design fixed the tasks are independent: solving them one by one is exact.

    The monolithic solve, warm-started at the task-by-task optimum, stays there.
    """
    tasks, setup = small
    design = Design.uniform(3, 0.8, 15.0)
    options = dataclasses.replace(setup.solver, decompose_tasks=False)
    monolithic = optimise_trajectories(
        fixed_design_problem(arm3, tasks, dataclasses.replace(setup, solver=options)),
        actuation.for_design(design),
        design=design,
        warm_start=baseline_to,
    )
    assert monolithic.converged
    assert monolithic.total_cost == pytest.approx(baseline_to.total_cost, rel=1e-5)
    assert baseline_to.iterations == sum(1 for _ in baseline_to.iteration_log) - len(tasks)


def test_baseline_evaluation_costs_energy_plus_duration(arm3, actuation, small) -> None:
    tasks, setup = small
    design = Design.uniform(3, 0.8, 15.0)
    result = evaluate_baseline(
        fixed_design_problem(arm3, tasks, setup), actuators=actuation.for_design(design)
    )
    assert result.status is SolveStatus.EVALUATED
    assert result.max_dynamics_residual < 1e-9  # torques are the exact inverse dynamics
    for task in result.tasks:
        assert task.duration == pytest.approx(0.5)
        assert task.cost == pytest.approx(task.energy + 10.0 * 0.5, abs=1e-3)


def test_iterations_are_reported_and_a_solve_can_be_cancelled(arm3, actuation, small) -> None:
    tasks, setup = small
    seen = []
    result = solve_problem(
        CodesignProblem(arm3, tuple(tasks), actuation, Design.uniform(3, 0.8, 15.0), setup=setup),
        on_iteration=seen.append,
        cancel=lambda: len(seen) >= 5,
    )
    assert result.status is SolveStatus.CANCELLED
    assert [report.iteration for report in seen] == list(range(5))
    assert {report.solver for report in seen} == {setup.solver.codesign_solver}
    assert all(np.isfinite(report.objective) for report in seen)
    assert len(result.tasks) == 2  # the best point so far is still returned


def test_iteration_limit_is_a_status_not_an_exception(arm3, actuation, small) -> None:
    tasks, setup = small
    short = dataclasses.replace(setup, solver=SolverOptions(max_iter=3))
    result = solve_problem(
        CodesignProblem(arm3, tuple(tasks), actuation, Design.uniform(3, 0.8, 15.0), setup=short)
    )
    assert result.status is SolveStatus.MAX_ITER
    assert result.iterations == 3
    assert not result.status.usable


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        (ProblemSetup(transcription=Transcription(points=2)), "points must be >= 3"),
        (ProblemSetup(weights=CostWeights(w_t=float("nan"))), "CostWeights.w_t"),
        (ProblemSetup(weights=CostWeights(w_pos=-1.0)), "CostWeights.w_pos"),
        (ProblemSetup(transcription=Transcription(duration_bounds=(1.0, 0.5))), "duration_bounds"),
        (
            ProblemSetup(transcription=Transcription(baseline_accel_fraction=0.7)),
            "baseline_accel_fraction must lie in",
        ),
    ],
)
def test_bad_settings_fail_before_any_solve(arm3, actuation, small, setup, message) -> None:
    tasks, _ = small
    with pytest.raises(TaskError, match=message):
        solve_problem(
            CodesignProblem(
                arm3, tuple(tasks), actuation, Design.uniform(3, 0.8, 15.0), setup=setup
            )
        )


def test_inverted_design_bounds_are_refused(arm3, actuation, small) -> None:
    tasks, setup = small
    with pytest.raises(TaskError, match=r"^DesignBounds\.motor_mass \["):
        solve_problem(
            CodesignProblem(
                arm3,
                tuple(tasks),
                actuation,
                Design.uniform(3, 0.8, 15.0),
                bounds=DesignBounds(motor_mass=(1.0, 0.2)),
                setup=setup,
            )
        )
