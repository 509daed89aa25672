"""A cheap estimate of a catalogue design's cost: the co-design's motion with the real parts.

Selection re-optimises every task for a design, which costs a solve per (design, task); with 4
options per joint a 7-DoF arm has 4^7 designs. Each is first estimated: the co-design's
trajectories (q, v, a, T per task) are kept and re-evaluated with the design's actuators, as
`codesign.ocp.evaluation.evaluate_trajectory` does (the motor torque that realises the motion
with the parts' rotor inertia, friction, gear loss and masses, then energy + w_t T + w_pos e^2).
Where the motion is within the parts' limits it is a feasible point of the design's
trajectory optimisation, so the estimate bounds the exact cost from above; the re-optimisation
gains only the second-order remainder around the co-design's optimum. The rigid-body torque is
linear in the point masses the design adds (`RobotModel.model_with_masses`), so it is computed
once per task for a unit mass at each anchor and combined per design: an estimate costs a few
array operations, not a solve.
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
from codesign.ocp.results import SolveResult
from codesign.ocp.setup import ProblemSetup


@dataclass(frozen=True, slots=True)
class MotionCost:
    """The co-design's motion evaluated with one design's actuators."""

    cost: float
    """Weighted sum of task costs, as `SolveResult.total_cost`."""
    mean_energy: float
    """J."""
    mean_duration: float
    """s (the co-design's durations)."""


class CodesignMotion:
    """The co-design's trajectories, stacked over tasks, ready to be costed for many designs.

    Args:
        robot: The robot.
        result: The co-design (one trajectory per task).
        setup: Payload, weights and friction smoothing of the co-design.
    """

    def __init__(self, robot: RobotModel, result: SolveResult, setup: ProblemSetup) -> None:
        tasks = result.tasks
        self.smoothing = setup.transcription.friction_smoothing
        self.v_now = np.concatenate([t.v[: t.a.shape[0]] for t in tasks])
        self.v_next = np.concatenate([t.v[1 : t.a.shape[0] + 1] for t in tasks])
        self.a = np.concatenate([t.a for t in tasks])
        # weight x dt of every node: the weighted energy is one dot product per design
        self.node_weight = np.concatenate(
            [np.full(t.a.shape[0], t.weight * t.duration / (t.q.shape[0] - 1)) for t in tasks]
        )
        self.node_task = np.concatenate([np.full(t.a.shape[0], i) for i, t in enumerate(tasks)])
        self.node_dt = np.concatenate(
            [np.full(t.a.shape[0], t.duration / (t.q.shape[0] - 1)) for t in tasks]
        )
        weights = setup.weights
        self.fixed_cost = float(
            sum(
                t.weight * (weights.w_t * t.duration + weights.w_pos * t.position_error**2)
                for t in tasks
            )
        )
        self.count = len(tasks)
        self.mean_duration = float(np.mean([t.duration for t in tasks]))
        q = np.concatenate([t.q[: t.a.shape[0]] for t in tasks])
        self.rigid, self.per_mass = _rigid_basis(robot, setup.payload_mass, q, self.v_now, self.a)

    def rigid_torque(self, masses: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Rigid-body joint torque with `masses` (kg per anchor) added, N m, shape (K, nv)."""
        return self.rigid + np.einsum("kij,j->ki", self.per_mass, np.asarray(masses, float))

    def evaluate(self, actuators: Sequence[ActuatorParameters]) -> MotionCost:
        """The motion's cost with these (numeric) actuators."""
        masses = [float(act.motor_mass + act.gearhead_mass) for act in actuators]
        rigid = self.rigid_torque(masses)
        drive = stacked_actuators(actuators)
        speed = drive.gear_ratio * self.v_now
        if has_gear_loss(actuators):
            rigid = gear_output_drive(drive, rigid, speed, self.smoothing)
        friction = friction_torque(drive, speed, self.smoothing)
        joint = rigid + drive.gear_ratio**2 * drive.rotor_inertia * self.a
        tau_m = joint / drive.gear_ratio + friction
        power = np.maximum(electrical_power(drive, self.v_next * drive.gear_ratio, tau_m), 0.0)
        per_node = np.sum(power, axis=1)
        energy = float(per_node @ self.node_weight)
        mean_energy = float(per_node @ self.node_dt) / self.count
        return MotionCost(energy + self.fixed_cost, mean_energy, self.mean_duration)


def _rigid_basis(
    robot: RobotModel,
    payload_mass: float,
    q: npt.NDArray[np.float64],
    v: npt.NDArray[np.float64],
    a: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """RNEA at every node without actuator masses, shape (K, nv), and its change per kg at each
    anchor, shape (K, nv, nv) (column j: a unit mass at joint j's anchor)."""

    def rnea(masses: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        model = robot.model_with_masses(masses, payload_mass)
        data = model.createData()
        return np.array([pin.rnea(model, data, q[k], v[k], a[k]) for k in range(a.shape[0])])

    nv = robot.nv
    bare = rnea(np.zeros(nv)).reshape(a.shape)
    columns = [rnea(np.eye(nv)[j]).reshape(a.shape) - bare for j in range(nv)]
    return bare, np.stack(columns, axis=2)
