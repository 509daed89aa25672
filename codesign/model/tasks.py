"""Tasks (start state + target payload position) and their initial guesses.

A task is lambda = {q_0, qd_0, p*}. Random task sets draw the start configuration uniformly inside
the joint limits and then the target in one of two spaces:

- "joint" (the paper's way): an end configuration uniform inside the joint limits, p* = FK(q_end).
  The targets then crowd where many configurations map to few positions.
- "cartesian": p* uniform over the reachable workspace: drawn uniformly in the workspace's
  bounding box and kept when inverse kinematics reaches it, so the accepted targets are uniform
  over the reachable part of the box. The reaching configuration becomes the end configuration.

Either way the end configuration is kept as the initial guess's goal. An explicit task without an
end configuration gets one by inverse kinematics from its start.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from codesign.errors import TaskError
from codesign.model.robot import RobotModel

# Joint range sampled for continuous joints, which have no limits to sample in.
CONTINUOUS_SAMPLE_RANGE = np.pi
# Positions farther than this from the target after IK count as unreachable, m.
REACH_TOLERANCE = 1e-4
# Configurations whose payload positions bound the workspace box of "cartesian" sampling.
WORKSPACE_SAMPLES = 4000
# Random IK restarts per drawn Cartesian target before it counts as outside the workspace.
TARGET_IK_RESTARTS = 4
# Draws allowed per Cartesian task; a workspace filling less than 1/50 of its box is refused.
TARGET_DRAWS_PER_TASK = 50

TaskSpace = Literal["joint", "cartesian"]
TASK_SPACES: tuple[TaskSpace, ...] = ("joint", "cartesian")


@dataclass(frozen=True, slots=True, eq=False)
class TaskSpec:
    """One task: start state and target payload position."""

    start: npt.NDArray[np.float64]
    """Start configuration q_0, rad, shape (nv,)."""
    target: npt.NDArray[np.float64]
    """Target payload position p*, m, shape (3,)."""
    start_velocity: npt.NDArray[np.float64] | None = None
    """Start joint speeds, rad/s, shape (nv,); None means at rest."""
    end_guess: npt.NDArray[np.float64] | None = None
    """A configuration reaching `target`, rad, shape (nv,): the initial guess's goal."""
    weight: float = 1.0
    name: str = ""

    def initial_velocity(self, nv: int) -> npt.NDArray[np.float64]:
        """Start joint speeds, rad/s, shape (nv,)."""
        if self.start_velocity is None:
            return np.zeros(nv)
        return np.asarray(self.start_velocity, dtype=float)


@dataclass(frozen=True, slots=True, eq=False)
class InitialGuess:
    """A trajectory over `duration` on N_p points, sampled from a trapezoidal velocity profile."""

    duration: float
    """Final time T, s."""
    q: npt.NDArray[np.float64]
    """Joint positions, rad, shape (N_p, nv)."""
    v: npt.NDArray[np.float64]
    """Joint speeds, rad/s, shape (N_p, nv)."""
    a: npt.NDArray[np.float64]
    """Joint accelerations, rad/s^2, shape (N_p - 1, nv)."""


def random_tasks(
    robot: RobotModel,
    count: int,
    seed: int,
    *,
    space: TaskSpace = "joint",
    first_number: int = 1,
) -> tuple[TaskSpec, ...]:
    """Sample `count` tasks: starts inside the joint limits, targets drawn in `space`.

    The one way tasks are generated: the session inputs and the task editor both call it.

    Args:
        robot: The robot the tasks are for.
        count: Number of tasks (>= 1).
        seed: Seed of the draw (same seed and space, same tasks).
        space: "joint": end configurations uniform in the joint limits, p* = FK(q_end);
            "cartesian": p* uniform over the reachable workspace, q_end by inverse kinematics.
        first_number: The tasks are named "task <first_number>", "task <first_number + 1>", ...
            (after listed tasks, the number that follows them).

    Raises:
        TaskError: `count` < 1, an unknown `space`, or a workspace too thin to draw targets in.
    """
    if count < 1:
        raise TaskError(f"task count must be at least 1, got {count}", hint="ask for 1 or more")
    if space not in TASK_SPACES:
        raise TaskError(f"unknown task space {space!r}", hint="use 'joint' or 'cartesian'")
    rng = np.random.default_rng(seed)
    low, high = _sample_range(robot)
    box = workspace_box(robot) if space == "cartesian" else None
    tasks = []
    for index in range(count):
        start = rng.uniform(low, high)
        if box is None:
            end = rng.uniform(low, high)
            target = robot.payload_position(end)
        else:
            target, end = _reachable_target(robot, start, box, rng)
        name = f"task {first_number + index}"
        tasks.append(TaskSpec(start=start, target=target, end_guess=end, name=name))
    return tuple(tasks)


def workspace_box(robot: RobotModel) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Lower and upper corner of the box around the payload's reachable positions, m, (3,) each.

    Bounded by `WORKSPACE_SAMPLES` configurations drawn with a fixed seed, so the box depends on
    the robot only.
    """
    low, high = _sample_range(robot)
    rng = np.random.default_rng(0)
    data = robot.model.createData()
    points = np.array(
        [_point_position(robot, data, rng.uniform(low, high)) for _ in range(WORKSPACE_SAMPLES)]
    )
    return points.min(axis=0), points.max(axis=0)


def _reachable_target(
    robot: RobotModel,
    start: npt.NDArray[np.float64],
    box: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]],
    rng: np.random.Generator,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """A target uniform in `box` that inverse kinematics reaches, and the reaching configuration."""
    for _ in range(TARGET_DRAWS_PER_TASK):
        target = rng.uniform(box[0], box[1])
        probe = TaskSpec(start=start, target=target)
        try:
            end = reaching_configuration(robot, probe, restarts=TARGET_IK_RESTARTS)
        except TaskError:
            continue  # outside the reachable workspace: draw again
        return target, end
    raise TaskError(
        f"no reachable target in {TARGET_DRAWS_PER_TASK} draws in the workspace box of "
        f"{robot.name}",
        hint="use random_tasks.space = 'joint' for this robot",
    )


def _sample_range(robot: RobotModel) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Joint ranges to sample in, rad: the limits, or +-pi for continuous joints."""
    low = np.where(np.isfinite(robot.q_min), robot.q_min, -CONTINUOUS_SAMPLE_RANGE)
    high = np.where(np.isfinite(robot.q_max), robot.q_max, CONTINUOUS_SAMPLE_RANGE)
    return low, high


def validate_tasks(robot: RobotModel, tasks: Sequence[TaskSpec]) -> tuple[TaskSpec, ...]:
    """Check every task against the robot; fill in a reaching end configuration where missing.

    Raises:
        TaskError: naming the task and field, for a start outside the limits, a wrong shape,
            a non-finite or non-positive weight, or an unreachable target.
    """
    if not tasks:
        raise TaskError("no tasks given", hint="add a task or generate some")
    checked = []
    for index, task in enumerate(tasks):
        label = task.name or f"task {index + 1}"
        _check_task_fields(robot, task, label)
        if task.end_guess is None:
            task = replace(task, end_guess=reaching_configuration(robot, task, label))
        checked.append(task)
    return tuple(checked)


def _check_task_fields(robot: RobotModel, task: TaskSpec, label: str) -> None:
    start, target = np.asarray(task.start, dtype=float), np.asarray(task.target, dtype=float)
    if start.shape != (robot.nv,) or not np.all(np.isfinite(start)):
        raise TaskError(f"{label}: start must be {robot.nv} finite joint angles, got {start}")
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise TaskError(f"{label}: target must be a finite [x, y, z] in m, got {target}")
    if not (np.isfinite(task.weight) and task.weight > 0.0):
        raise TaskError(f"{label}: weight must be finite and > 0, got {task.weight}")
    if not robot.within_limits(start):
        outside = [
            robot.joint_names[j]
            for j in range(robot.nv)
            if not robot.q_min[j] <= start[j] <= robot.q_max[j]
        ]
        raise TaskError(
            f"{label}: start is outside the joint limits of {', '.join(outside)}",
            hint="move the start inside the URDF limits",
        )
    velocity = task.initial_velocity(robot.nv)
    if velocity.shape != (robot.nv,) or not np.all(np.isfinite(velocity)):
        raise TaskError(f"{label}: start_velocity must be {robot.nv} finite values in rad/s")


def reaching_configuration(
    robot: RobotModel, task: TaskSpec, label: str = "task", *, restarts: int = 20
) -> npt.NDArray[np.float64]:
    """Joint angles that put the payload on the task's target (damped least squares IK).

    Starts from the task's start configuration, then from seeded random configurations inside
    the limits, because clipping at a joint limit can stall a single descent.

    Raises:
        TaskError: when no configuration inside the limits reaches the target.
    """
    target = np.asarray(task.target, dtype=float)
    rng = np.random.default_rng(0)
    low, high = _sample_range(robot)
    seeds = [np.asarray(task.start, dtype=float)] + [
        rng.uniform(low, high) for _ in range(restarts)
    ]
    closest = np.inf
    for seed in seeds:
        q, distance = _descend(robot, target, seed)
        if distance < REACH_TOLERANCE:
            return q
        closest = min(closest, distance)
    raise TaskError(
        f"{label}: target {np.round(target, 4).tolist()} m is out of reach "
        f"(closest {closest:.3f} m away within the joint limits)",
        hint="move the target inside the workspace",
    )


def nearest_reaching_configuration(
    robot: RobotModel, task: TaskSpec
) -> npt.NDArray[np.float64] | None:
    """Joint angles reaching the task's target by descent from its start (the IK branch nearest
    the start), or None when that descent alone does not reach it."""
    q, distance = _descend(
        robot, np.asarray(task.target, dtype=float), np.asarray(task.start, dtype=float)
    )
    return q if distance < REACH_TOLERANCE else None


def _descend(
    robot: RobotModel,
    target: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
    max_steps: int = 100,
) -> tuple[npt.NDArray[np.float64], float]:
    data, q = robot.model.createData(), q.copy()
    for _ in range(max_steps):
        error = target - _point_position(robot, data, q)
        if np.linalg.norm(error) < REACH_TOLERANCE:
            break
        jacobian = _point_jacobian(robot, data, q)
        step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + 1e-6 * np.eye(3), error)
        q = np.clip(q + step, robot.q_min, robot.q_max)
    return q, float(np.linalg.norm(target - _point_position(robot, data, q)))


def _point_position(robot: RobotModel, data: pin.Data, q: npt.NDArray[np.float64]) -> np.ndarray:
    pin.forwardKinematics(robot.model, data, q)
    return np.asarray(
        data.oMi[robot.payload_anchor.parent_joint].act(robot.payload_anchor.translation)
    )


def _point_jacobian(robot: RobotModel, data: pin.Data, q: npt.NDArray[np.float64]) -> np.ndarray:
    joint = robot.payload_anchor.parent_joint
    jacobian = pin.computeJointJacobian(robot.model, data, q, joint)  # local frame of the joint
    rotation = data.oMi[joint].rotation
    linear, angular = jacobian[:3], jacobian[3:]
    point = robot.payload_anchor.translation
    # velocity of a point fixed on the body: v + w x p, then rotate into the base frame
    return rotation @ (linear - pin.skew(point) @ angular)


def trapezoidal_guess(
    start: npt.NDArray[np.float64],
    end: npt.NDArray[np.float64],
    duration: float,
    points: int,
    *,
    blend_fraction: float = 1.0 / 3.0,
) -> InitialGuess:
    """Joint-space trapezoidal velocity profile from rest at `start` to rest at `end`.

    Accelerates for `blend_fraction` of the time, cruises, then decelerates symmetrically.
    Accelerations are the finite differences of the sampled speeds, so `v` follows the
    semi-implicit Euler rule v_{k+1} = v_k + dt a_k exactly.
    """
    timepts = np.linspace(0.0, duration, points)
    blend = blend_fraction * duration
    cruise_speed = 1.0 / (duration - blend)  # of the unit path s in [0, 1]
    s, s_dot = _trapezoid_unit_path(timepts, duration, blend, cruise_speed)
    delta = np.asarray(end, dtype=float) - np.asarray(start, dtype=float)
    q = np.asarray(start, dtype=float) + np.outer(s, delta)
    v = np.outer(s_dot, delta)
    dt = duration / (points - 1)
    a = np.diff(v, axis=0) / dt
    return InitialGuess(duration=duration, q=q, v=v, a=a)


def _trapezoid_unit_path(
    t: npt.NDArray[np.float64], duration: float, blend: float, speed: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    accel = speed / blend
    rising, falling = t < blend, t > duration - blend
    s = np.where(rising, 0.5 * accel * t**2, speed * (t - 0.5 * blend))
    s = np.where(falling, 1.0 - 0.5 * accel * (duration - t) ** 2, s)
    s_dot = np.where(rising, accel * t, speed)
    s_dot = np.where(falling, accel * (duration - t), s_dot)
    return s, s_dot
