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
import time

import numpy as np
import pytest

from codesign.model.design import Design
from codesign.model.ratings import DriveRatings
from codesign.model.tasks import random_tasks, validate_tasks
from codesign.ocp.results import SolveStatus
from codesign.ocp.transcription import Transcription
from codesign.solvers.description import describe
from codesign.solvers.fatrop.fixed import StageTrajectories
from codesign.solvers.fatrop.regularity import CHECKED_FUNCTIONS, first_non_finite
from codesign.solvers.fatrop.stage_nlp import StageNlp
from codesign.solvers.solve import ProblemSetup, optimise_trajectories, without_gearhead_law
from sessions import default_session
from sessions.runs.inputs import problem_inputs
from tests.helpers import assert_stage_derivatives_exact, fixed_design_problem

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
            optimise_trajectories(
                fixed_design_problem(inputs.robot, [t], _on(solver)), actuators, ratings=ratings
            )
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
        fixed_design_problem(inputs.robot, tasks, _on("fatrop")), actuators, ratings=RATINGS
    )
    together = optimise_trajectories(
        fixed_design_problem(inputs.robot, tasks, _on("fatrop", decompose_tasks=False)),
        actuators,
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
        fixed_design_problem(inputs.robot, tasks[:1], _on("fatrop")),
        actuators,
        on_iteration=seen.append,
        cancel=lambda: len(seen) >= 3,
    )
    assert stopped.status is SolveStatus.CANCELLED and stopped.iterations == 2
    assert [report.iteration for report in seen] == [0, 1, 2]
    assert not any("IPOPT" in warning for warning in stopped.warnings)  # not retried
    finished = optimise_trajectories(
        fixed_design_problem(inputs.robot, tasks[:1], _on("fatrop")), actuators
    )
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
        fixed_design_problem(inputs.robot, tasks[:2], _on("fatrop")), actuators, ratings=RATINGS
    )
    assert result.converged
    assert result.return_code == "Solve_Succeeded"  # IPOPT's own status string
    notes = [w for w in result.warnings if "fatrop stopped with fatrop: x" in w]
    assert len(notes) >= 1


def _one_task_solve(inputs, problem):
    """A rated one-task chain, its compiled solver and its numeric problem from the trapezoid."""
    tasks, actuators = problem
    chain = StageTrajectories(inputs.robot, tasks[:1], SETUP, actuators, RATINGS)
    compiled = chain.compiled_solver()
    description = describe(inputs.robot, tasks[:1], SETUP, actuators, fixed_actuators=actuators)
    return chain, compiled, chain.numeric_problem(compiled, description)


def test_the_start_check_names_what_the_slow_check_names(inputs, problem) -> None:
    """The check on held buffers (`StartCheck`) against `first_non_finite` on the same
    functions: both pass a finite start, both name the same entry of a broken one."""
    chain, compiled, numeric = _one_task_solve(inputs, problem)
    functions = {name: compiled.solver.get_function(name) for name in CHECKED_FUNCTIONS}

    def slow(x, p):
        return first_non_finite(functions, chain.layout, x, p)

    assert compiled.start_check(numeric.x0, numeric.parameters) is None
    assert slow(numeric.x0, numeric.parameters) is None
    x = numeric.x0.copy()
    x[chain.slots.tasks[0].a[3, 1]] = np.inf
    p = numeric.parameters.copy()
    p[5] = np.nan
    for broken_x, broken_p in ((x, numeric.parameters), (numeric.x0, p)):
        message = compiled.start_check(broken_x, broken_p)
        assert message is not None and message == slow(broken_x, broken_p)
    assert compiled.start_check(numeric.x0, numeric.parameters) is None  # nothing left over


def test_the_probe_reports_the_objective_and_worst_violation(inputs, problem) -> None:
    """A report at x: the objective without the objective scale, and the worst bound or row
    violation, as the NLP's own functions give them."""
    _, compiled, numeric = _one_task_solve(inputs, problem)
    probe, monitor = compiled.probe, compiled.monitor
    monitor.reset(None, None, time.perf_counter())
    probe.arm(numeric.parameters, 0.5, (numeric.lbx, numeric.ubx, compiled.lbg, compiled.ubg))
    rng = np.random.default_rng(2)
    points = [numeric.x0 + 0.05 * rng.normal(size=numeric.x0.size) for _ in range(3)]
    for x in points:
        probe.observe(x)
    f = compiled.solver.get_function("nlp_f")
    g = compiled.solver.get_function("nlp_g")
    for x, report in zip(points, monitor.reports, strict=True):
        rows = np.asarray(g(x, numeric.parameters)).ravel()
        worst = max(
            np.max(numeric.lbx - x),
            np.max(x - numeric.ubx),
            np.max(compiled.lbg - rows),
            np.max(rows - compiled.ubg),
            0.0,
        )
        assert worst > 0.0  # the perturbed points leave some bound
        assert report.objective == pytest.approx(float(f(x, numeric.parameters)) / 0.5, rel=1e-12)
        assert report.primal_infeasibility == pytest.approx(worst, rel=1e-12)
    assert [r.iteration for r in monitor.reports] == [0, 1, 2]
    assert probe.last_x is points[-1]


def test_the_trajectory_is_rebuilt_by_the_euler_steps_node_by_node(inputs, problem) -> None:
    """`task_arrays` fills every stage's inner nodes at once; the node-by-node recursion of
    semi-implicit Euler gives the same numbers bit for bit (3 tasks, stages of 2, 2, 2, 1)."""
    tasks, actuators = problem
    setup = ProblemSetup(transcription=Transcription(points=8))
    chain = StageTrajectories(inputs.robot, tasks, setup, actuators, RATINGS)
    lay = chain.layout
    x = np.random.default_rng(4).normal(size=lay.size)
    for task in range(lay.tasks):
        q, v, a, tau, duration = chain.task_arrays(x, task, actuators)
        q_stage, v_stage = x[lay.q(task)], x[lay.v(task)]
        expected_a = x[lay.a(task)]
        dt = float(x[lay.duration(task)[0]]) / (lay.points - 1)
        expected_q, expected_v = np.zeros_like(q), np.zeros_like(v)
        node = 0
        for index, steps in enumerate(lay.segments):
            expected_q[node], expected_v[node] = q_stage[index], v_stage[index]
            for _ in range(steps):
                expected_v[node + 1] = expected_v[node] + dt * expected_a[node]
                expected_q[node + 1] = expected_q[node] + dt * expected_v[node + 1]
                node += 1
        expected_q[-1], expected_v[-1] = q_stage[-1], v_stage[-1]
        assert np.array_equal(q, expected_q) and np.array_equal(v, expected_v)
        assert np.array_equal(a, expected_a) and duration == float(x[lay.duration(task)[0]])
        assert tau.shape == a.shape
