"""Numeric evaluation of trajectories: energy, cost and residuals recomputed with Pinocchio.

This is the independent check of every solve: it never reuses the CasADi graph the solver saw.
Rigid-body torques come from `pin.rnea` on the model with the design's point masses added, the
actuator terms from the numeric actuator parameters.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from codesign.model.actuation import (
    ActuatorParameters,
    electrical_power,
    friction_torque,
    gear_output_drive,
    has_gear_loss,
    stacked_actuators,
)
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.results import TaskTrajectory
from codesign.ocp.setup import CostWeights
from codesign.ocp.transcription import limit_residuals


@dataclass(frozen=True, slots=True)
class Residuals:
    """Worst residuals of a trajectory, recomputed numerically."""

    dynamics: float
    """Worst joint-torque defect, N·m."""
    constraints: float
    """Worst violation of actuator limits, kinematic defects and joint bounds."""


def joint_drive_torques(
    robot: RobotModel,
    actuators: Sequence[ActuatorParameters],
    payload_mass: float,
    q: npt.NDArray[np.float64],
    v: npt.NDArray[np.float64],
    a: npt.NDArray[np.float64],
    friction_smoothing: float,
) -> npt.NDArray[np.float64]:
    """Joint-side torque N tau_m the drive must supply at each node, N·m, shape (K, nv).

    With a load-dependent gear loss the rigid-body torque passes through `gear_output_drive`,
    as in the transcription.
    """
    masses = [float(act.motor_mass + act.gearhead_mass) for act in actuators]
    model = robot.model_with_masses(masses, payload_mass)
    data = model.createData()
    # RNEA node by node, the drive terms on every node and joint at once: the per-joint loop
    # cost 2.2 ms per 34-node task, a quarter of a fixed-design fatrop solve's time outside it.
    rigid = np.array(
        [pin.rnea(model, data, q[k], v[k], a[k]).copy() for k in range(a.shape[0])]
    ).reshape(a.shape)
    drive = stacked_actuators(actuators)
    speed = drive.gear_ratio * v[: a.shape[0]]
    if has_gear_loss(actuators):
        rigid = gear_output_drive(drive, rigid, speed, friction_smoothing)
    friction = friction_torque(drive, speed, friction_smoothing)
    return rigid + drive.gear_ratio**2 * drive.rotor_inertia * a + drive.gear_ratio * friction


def motor_torques_for(
    robot: RobotModel,
    actuators: Sequence[ActuatorParameters],
    payload_mass: float,
    q: npt.NDArray[np.float64],
    v: npt.NDArray[np.float64],
    a: npt.NDArray[np.float64],
    friction_smoothing: float,
) -> npt.NDArray[np.float64]:
    """Motor torques that realise a motion exactly, N·m, shape (K, nv)."""
    ratio = np.array([float(act.gear_ratio) for act in actuators])
    return joint_drive_torques(robot, actuators, payload_mass, q, v, a, friction_smoothing) / ratio


def evaluate_trajectory(
    robot: RobotModel,
    task: TaskSpec,
    actuators: Sequence[ActuatorParameters],
    *,
    payload_mass: float,
    weights: CostWeights,
    q: npt.NDArray[np.float64],
    v: npt.NDArray[np.float64],
    a: npt.NDArray[np.float64],
    tau_m: npt.NDArray[np.float64],
    duration: float,
) -> TaskTrajectory:
    """Energy, cost and motor quantities of one task's trajectory (node arrays as in the NLP)."""
    points = q.shape[0]
    dt = duration / (points - 1)
    ratio = np.array([float(act.gear_ratio) for act in actuators])
    motor_speed = v[1:] * ratio  # the speed each interval moves at (see transcription)
    power = np.column_stack(
        [
            np.asarray(electrical_power(act, motor_speed[:, j], tau_m[:, j]), dtype=float)
            for j, act in enumerate(actuators)
        ]
    )
    energy = float(dt * np.sum(np.maximum(power, 0.0)))
    position_error = float(np.linalg.norm(task.target - robot.payload_position(q[-1])))
    cost = energy + weights.w_t * duration + weights.w_pos * position_error**2
    return TaskTrajectory(
        name=task.name,
        timepts=np.linspace(0.0, duration, points),
        q=q,
        v=v,
        a=a,
        tau_m=tau_m,
        motor_speed=motor_speed,
        power=power,
        duration=float(duration),
        energy=energy,
        position_error=position_error,
        cost=float(cost),
        weight=float(task.weight),
    )


def trajectory_residuals(
    robot: RobotModel,
    trajectory: TaskTrajectory,
    actuators: Sequence[ActuatorParameters],
    *,
    payload_mass: float,
    friction_smoothing: float,
) -> Residuals:
    """Worst dynamics defect and constraint violation of a trajectory."""
    q, v, a = trajectory.q, trajectory.v, trajectory.a
    ratio = np.array([float(act.gear_ratio) for act in actuators])
    drive = joint_drive_torques(
        robot, actuators, payload_mass, q[:-1], v[:-1], a, friction_smoothing
    )
    dynamics = float(np.max(np.abs(ratio * trajectory.tau_m - drive)))
    dt = trajectory.duration / (q.shape[0] - 1)
    kinematic = max(
        float(np.max(np.abs(v[1:] - v[:-1] - dt * a))),
        float(np.max(np.abs(q[1:] - q[:-1] - dt * v[1:]))),
    )
    limits = max(
        float(np.max(limit_residuals(act, trajectory.motor_speed[:, j], trajectory.tau_m[:, j])))
        for j, act in enumerate(actuators)
    )
    bounds = float(max(np.max(q - robot.q_max), np.max(robot.q_min - q), 0.0))
    return Residuals(dynamics=dynamics, constraints=max(kinematic, limits, bounds, 0.0))
