"""What co-design trajectories ask of each joint: torque and speed at every node, joint side.

With ``n_cd`` the ratio a solve used, the joint torque is ``n_cd tau_m`` and the joint speed
``w_m / n_cd``; a candidate with ratio ``n`` then needs the motor torque ``tau_joint / n`` at the
motor speed ``n qd`` (`codesign.selection.feasibility`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from codesign.ocp.results import TaskTrajectory


@dataclass(frozen=True, slots=True, eq=False)
class JointLoads:
    """What the trajectories of all tasks ask of one joint (joint side, SI units)."""

    joint: int
    joint_name: str
    joint_torque: npt.NDArray[np.float64]
    """Joint torque at every interval node of every task, N·m, shape (K,)."""
    joint_speed: npt.NDArray[np.float64]
    """Joint speed at the same nodes, rad/s, shape (K,)."""
    rms_torque: float
    """RMS joint torque over time of the worst task, N·m."""
    rms_task: str
    """Name of that task."""
    interval_durations: npt.NDArray[np.float64] | None = None
    """How long each node's torque is held, s, shape (K,): the tasks one after the other make
    the duty cycle of the thermal check (`codesign.selection.margins`). None: not known."""
    static_torque: float = 0.0
    """Gravity torque the joint must hold at the worst task configuration, N·m
    (`codesign.selection.static_load`); 0: not checked."""
    static_at: str = ""
    """Where `static_torque` occurs, e.g. ``"task 3 start"``."""

    @property
    def peak_torque(self) -> float:
        """Largest |joint torque|, N·m."""
        return float(np.max(np.abs(self.joint_torque), initial=0.0))

    @property
    def peak_speed(self) -> float:
        """Largest |joint speed|, rad/s."""
        return float(np.max(np.abs(self.joint_speed), initial=0.0))

    @classmethod
    def from_arrays(
        cls,
        joint: int,
        joint_name: str,
        torques: Sequence[npt.ArrayLike],
        speeds: Sequence[npt.ArrayLike],
        task_names: Sequence[str],
        durations: Sequence[npt.ArrayLike] | None = None,
    ) -> JointLoads:
        """Loads from per-task node arrays (uniform time steps within each task).

        Args:
            joint: Joint index.
            joint_name: Joint name, for messages.
            torques: Joint torque per task, N·m, each shape (K_i,).
            speeds: Joint speed per task, rad/s, each shape (K_i,).
            task_names: One name per task.
            durations: How long each node's torque is held per task, s, each shape (K_i,);
                None leaves the thermal check out.
        """
        torque_arrays = [np.asarray(t, dtype=float).ravel() for t in torques]
        rms = [float(np.sqrt(np.mean(t**2))) for t in torque_arrays]
        worst = int(np.argmax(rms))
        return cls(
            joint=joint,
            joint_name=joint_name,
            joint_torque=np.concatenate(torque_arrays),
            joint_speed=np.concatenate([np.asarray(s, dtype=float).ravel() for s in speeds]),
            rms_torque=rms[worst],
            rms_task=task_names[worst] or f"task {worst + 1}",
            interval_durations=None
            if durations is None
            else np.concatenate([np.asarray(d, dtype=float).ravel() for d in durations]),
        )


def trajectory_loads(
    trajectories: Sequence[TaskTrajectory], ratios: Sequence[float], joint_names: Sequence[str]
) -> tuple[JointLoads, ...]:
    """Per-joint loads of solved trajectories: ``tau_joint = n tau_m``, ``qd = w_m / n``.

    Node k's torque is held over interval k (``timepts[k + 1] - timepts[k]``).

    Args:
        trajectories: The tasks' trajectories of one solve.
        ratios: The gear ratio per joint used in that solve, shape (nv,).
        joint_names: One name per joint.
    """
    names = [t.name for t in trajectories]
    return tuple(
        JointLoads.from_arrays(
            j,
            name,
            [ratio * t.tau_m[:, j] for t in trajectories],
            [t.motor_speed[:, j] / ratio for t in trajectories],
            names,
            [np.diff(t.timepts) for t in trajectories],
        )
        for j, (name, ratio) in enumerate(zip(joint_names, ratios, strict=True))
    )
