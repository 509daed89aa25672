"""The static load a pair must hold before any motion is tried: gravity at the tasks' poses.

Component selection re-optimises a pair that the co-design's own motion overloads (a slower or
gentler motion may fit its ratings), but no motion avoids holding the arm still: a pair whose
static joint torque is below the gravity torque at a task configuration (the start, or the
configuration the task's guess ends at) is rejected unsolved. The need is taken with the payload
and, beyond each joint, the lightest pairs selection tries there that hold those joints
(`codesign.selection.holding`, which the run's check before the co-design shares), so it is a
lower bound on any holding catalogue design's need. The pair's static torque is the smallest of
its gearhead's max intermittent torque and the NLP's motor limits at standstill
(`pair_static_torque`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from catalogues.records import GearheadRecord, MotorRecord
from codesign.model.actuation import PEAK_TORQUE_FACTOR
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec


def pair_static_torque(motor: MotorRecord, gearhead: GearheadRecord) -> tuple[float, str]:
    """(joint torque in N m the pair holds at standstill, the limit that sets it)."""
    n = gearhead.ratio
    limits = {
        "gearhead rating": gearhead.intermittent_torque,
        "peak torque": n * PEAK_TORQUE_FACTOR * motor.nominal_torque,
        "power": n * motor.motor_constant * math.sqrt(motor.nominal_power),
        "voltage": n * motor.stall_torque,
    }
    finite = {name: value for name, value in limits.items() if math.isfinite(value)}
    if not finite:
        return 0.0, ""
    name = min(finite, key=lambda key: finite[key])
    return float(finite[name]), name


def gravity_needs(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    actuator_masses: Sequence[float],
    payload_mass: float,
) -> tuple[npt.NDArray[np.float64], tuple[str, ...]]:
    """Largest |gravity torque| per joint over the tasks' start and end configurations.

    Returns:
        (need in N m, shape (nv,); where each occurs, e.g. "task 3 start").
    """
    labels, configurations = [], []
    for index, task in enumerate(tasks):
        name = task.name or f"task {index + 1}"
        for label, q in (("start", task.start), ("end", task.end_guess)):
            if q is not None:
                labels.append(f"{name} {label}")
                configurations.append(np.asarray(q, dtype=float))
    if not configurations:
        return np.zeros(robot.nv), ("",) * robot.nv
    torques = np.abs(robot.gravity_torques(configurations, actuator_masses, payload_mass))
    worst = np.argmax(torques, axis=0)
    need = torques[worst, np.arange(robot.nv)]
    return need, tuple(labels[k] for k in worst)
