"""Assembling a `SolveResult`: numeric actuators, recomputed residuals, initial trajectories."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from codesign.model.actuation import ActuatorParameters
from codesign.model.design import Design
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, trapezoidal_guess
from codesign.ocp.evaluation import evaluate_trajectory, motor_torques_for, trajectory_residuals
from codesign.ocp.results import IterationReport, SolveResult, SolveStatus, TaskTrajectory
from codesign.ocp.setup import ProblemSetup
from codesign.ocp.transcription import ACTUATOR_FIELDS


def initial_trajectory(
    robot: RobotModel,
    task: TaskSpec,
    actuators: Sequence[ActuatorParameters],
    setup: ProblemSetup,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Trapezoidal guess of one task with the motor torques that realise it exactly."""
    transcription = setup.transcription
    assert task.end_guess is not None  # validate_tasks fills it in
    guess = trapezoidal_guess(
        task.start,
        task.end_guess,
        transcription.initial_duration,
        transcription.points,
        blend_fraction=transcription.baseline_accel_fraction,
    )
    tau = motor_torques_for(
        robot,
        actuators,
        setup.payload_mass,
        guess.q[:-1],
        guess.v[:-1],
        guess.a,
        transcription.friction_smoothing,
    )
    return guess.q, guess.v, guess.a, tau


TaskArrays = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]
"""One task's (q, v, a, tau_m, T), node-major arrays."""


def task_guesses(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    actuators: Sequence[ActuatorParameters],
    setup: ProblemSetup,
    warm_start: SolveResult | None,
) -> list[TaskArrays]:
    """Each task's starting trajectory: the warm start's (resampled to N_p) or trapezoidal."""
    points = setup.transcription.points
    guesses: list[TaskArrays] = []
    for i, task in enumerate(tasks):
        if warm_start is not None and len(warm_start.tasks) == len(tasks):
            old = warm_start.tasks[i]
            q, v, a, tau = old.q, old.v, old.a, old.tau_m
            if q.shape[0] != points:
                q, v, a, tau = resample(old, points)
            guesses.append((q, v, a, tau, old.duration))
        else:
            q, v, a, tau = initial_trajectory(robot, task, actuators, setup)
            guesses.append((q, v, a, tau, setup.transcription.initial_duration))
    return guesses


@dataclass(frozen=True, slots=True, eq=False)
class SolveRecord:
    """How one solve (or evaluation) went, as its solver reported it; stamped on the result."""

    status: SolveStatus
    return_code: str
    """The solver's return status (see `SolveResult.return_code`)."""
    iterations: int
    wall_time: float
    """Whole solve including NLP construction, s."""
    solver_time: float
    """Time inside the solver excluding function evaluations, s."""
    evaluation_time: float
    """Time in NLP function/derivative evaluations, s."""
    objective: float
    log: tuple[IterationReport, ...] = ()


def optimised_result(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    setup: ProblemSetup,
    solution: Sequence[TaskArrays],
    *,
    actuators: Sequence[ActuatorParameters],
    design: Design | None,
    record: SolveRecord,
) -> SolveResult:
    """The result of an optimisation (or evaluation): each task re-evaluated from its arrays."""
    trajectories = [
        evaluate_trajectory(
            robot,
            task,
            actuators,
            payload_mass=setup.payload_mass,
            weights=setup.weights,
            q=q,
            v=v,
            a=a,
            tau_m=tau,
            duration=duration,
        )
        for task, (q, v, a, tau, duration) in zip(tasks, solution, strict=True)
    ]
    return finish_result(
        robot, trajectories, setup, actuators=actuators, design=design, record=record
    )


def finish_result(
    robot: RobotModel,
    trajectories: list[TaskTrajectory],
    setup: ProblemSetup,
    *,
    actuators: Sequence[ActuatorParameters],
    design: Design | None,
    record: SolveRecord,
) -> SolveResult:
    """The result of a solve or an evaluation, with residuals recomputed by Pinocchio."""
    smoothing = setup.transcription.friction_smoothing
    residuals = [
        trajectory_residuals(
            robot,
            trajectory,
            actuators,
            payload_mass=setup.payload_mass,
            friction_smoothing=smoothing,
        )
        for trajectory in trajectories
    ]
    return SolveResult(
        status=record.status,
        return_code=record.return_code,
        iterations=record.iterations,
        wall_time=record.wall_time,
        solver_time=record.solver_time,
        evaluation_time=record.evaluation_time,
        design=design,
        actuators=tuple(numeric_actuator(act) for act in actuators),
        tasks=tuple(trajectories),
        objective=record.objective,
        max_dynamics_residual=max(r.dynamics for r in residuals),
        max_constraint_violation=max(r.constraints for r in residuals),
        power_smoothing=setup.transcription.power_smoothing,
        iteration_log=record.log,
    )


def numeric_actuator(actuator: ActuatorParameters) -> ActuatorParameters:
    """The same actuator with every field a plain float."""
    values = {name: float(getattr(actuator, name)) for name in ACTUATOR_FIELDS}
    return ActuatorParameters(**values)


def resample(old: TaskTrajectory, points: int) -> tuple[np.ndarray, ...]:
    """Interpolate a trajectory onto another grid (warm start across N_p)."""
    old_t = np.linspace(0.0, 1.0, old.q.shape[0])
    new_t = np.linspace(0.0, 1.0, points)
    q = np.column_stack([np.interp(new_t, old_t, old.q[:, j]) for j in range(old.q.shape[1])])
    v = np.column_stack([np.interp(new_t, old_t, old.v[:, j]) for j in range(old.v.shape[1])])
    dt = old.duration / (points - 1)
    a = np.diff(v, axis=0) / dt
    mid_old, mid_new = old_t[:-1], new_t[:-1]
    tau = np.column_stack(
        [np.interp(mid_new, mid_old, old.tau_m[:, j]) for j in range(old.tau_m.shape[1])]
    )
    return q, v, a, tau


# Worst first: the combined status of independent solves is the worst of theirs.
STATUS_SEVERITY = (
    SolveStatus.CANCELLED,
    SolveStatus.FAILED,
    SolveStatus.INFEASIBLE,
    SolveStatus.RESTORATION_FAILED,
    SolveStatus.MAX_ITER,
    SolveStatus.ACCEPTABLE,
    SolveStatus.CONVERGED,
    SolveStatus.EVALUATED,
)


UNUSABLE_MARK = "not usable: "
"""Start of the warning that names a task whose solve did not reach a usable point."""


def unusable_line(task: str, status: SolveStatus, return_code: str) -> str:
    """The warning for a task whose solve ended at `status` (not usable)."""
    return f"{UNUSABLE_MARK}{task}: the solver stopped with {status.value} ({return_code})"


def combine_task_results(
    parts: Sequence[SolveResult], tasks: Sequence[TaskSpec], wall_time: float
) -> SolveResult:
    """One result from per-task solves of the same fixed design, in task order.

    Tasks not reached (a cancelled run) are missing from `tasks`; the status then says so.
    """
    worst = min((part.status for part in parts), key=STATUS_SEVERITY.index)
    if len(parts) < len(tasks):
        worst = SolveStatus.CANCELLED
    first = parts[0]
    return_codes = sorted({part.return_code for part in parts})
    return SolveResult(
        status=worst,
        return_code=",".join(return_codes),
        iterations=sum(part.iterations for part in parts),
        wall_time=wall_time,
        solver_time=sum(part.solver_time for part in parts),
        evaluation_time=sum(part.evaluation_time for part in parts),
        design=first.design,
        actuators=first.actuators,
        tasks=tuple(part.tasks[0] for part in parts),
        objective=float(sum(part.objective for part in parts)),
        max_dynamics_residual=max(part.max_dynamics_residual for part in parts),
        max_constraint_violation=max(part.max_constraint_violation for part in parts),
        power_smoothing=first.power_smoothing,
        iteration_log=tuple(report for part in parts for report in part.iteration_log),
        warnings=(
            *dict.fromkeys(warning for part in parts for warning in part.warnings),
            *(
                unusable_line(part.tasks[0].name, part.status, part.return_code)
                for part in parts
                if not part.status.usable and part.tasks
            ),
        ),
    )
