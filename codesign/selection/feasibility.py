"""The checks that prune catalogue pairs before any solve, and the limits a solve rides on.

Component selection (paper Sec. III-C) checks each (motor, gearhead) pair of a joint against the
loads the co-design trajectories put on that joint (`codesign.selection.loads`). Every check that
fails becomes one `Rejection` with a sentence naming the joint, the parts and the numbers. A limit
the catalogue does not give (NaN) is not checked. The motor's torque, power and voltage come from
the actuation model's own formulas (`codesign.model.actuation`), the ones the NLP constrains.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from catalogues.records import GearheadRecord, MotorRecord
from codesign.model.actuation import (
    PEAK_TORQUE_FACTOR,
    ActuatorParameters,
    back_emf_torque,
    electrical_power,
    peak_motor_torque,
)
from codesign.ocp.results import TaskTrajectory
from codesign.selection.loads import JointLoads

ACTIVE_TOLERANCE = 1e-3
"""Relative distance to a limit within which a node counts as on the limit."""


@dataclass(frozen=True, slots=True)
class Rejection:
    """Why a catalogue motor (or a motor + gearhead pair) was left out at one joint."""

    joint: int
    """Joint index (0-based, in `RobotModel.joint_names` order)."""
    motor_part: str
    gearhead_part: str
    """``""`` when the motor was rejected before any gearhead was considered."""
    reason: str
    """One sentence naming the joint, the parts and the numbers."""


def _exceeds(value: float, limit: float, tolerance: float) -> bool:
    return math.isfinite(limit) and value > limit * (1.0 + tolerance)


def pair_rejections(
    loads: JointLoads,
    motor: MotorRecord,
    gearhead: GearheadRecord,
    *,
    tolerance: float = 0.0,
) -> tuple[Rejection, ...]:
    """Every catalogue limit of the pair that the joint loads exceed (empty: feasible).

    Args:
        loads: What the trajectories ask of the joint.
        motor: Candidate motor.
        gearhead: Candidate gearhead; its exact `ratio` is used.
        tolerance: Relative allowance over each limit before it counts as exceeded.
    """
    reasons = [*_gearhead_reasons(loads, gearhead, tolerance)]
    reasons += _motor_reasons(loads, motor, gearhead, tolerance)
    return tuple(
        Rejection(loads.joint, motor.part_number, gearhead.part_number, reason)
        for reason in reasons
    )


def _gearhead_reasons(loads: JointLoads, gearhead: GearheadRecord, tolerance: float) -> list[str]:
    joint, label, ratio = loads.joint_name, gearhead.label, gearhead.ratio
    input_speed = ratio * loads.peak_speed
    reasons = []
    if _exceeds(loads.peak_torque, gearhead.intermittent_torque, tolerance):
        reasons.append(
            f"{joint}: peak joint torque {loads.peak_torque:.3g} N·m exceeds {label} max "
            f"intermittent torque {gearhead.intermittent_torque:.3g} N·m"
        )
    if _exceeds(loads.rms_torque, gearhead.continuous_torque, tolerance):
        reasons.append(
            f"{joint}: RMS joint torque {loads.rms_torque:.3g} N·m ({loads.rms_task}) exceeds "
            f"{label} max continuous torque {gearhead.continuous_torque:.3g} N·m"
        )
    if _exceeds(input_speed, gearhead.max_input_speed_intermittent, tolerance):
        reasons.append(
            f"{joint}: peak motor speed {input_speed:.4g} rad/s at {ratio:.4g}:1 exceeds {label} "
            f"max intermittent input speed {gearhead.max_input_speed_intermittent:.4g} rad/s"
        )
    return reasons


def _motor_reasons(
    loads: JointLoads, motor: MotorRecord, gearhead: GearheadRecord, tolerance: float
) -> list[str]:
    joint, label, ratio = loads.joint_name, motor.label, gearhead.ratio
    at = f"at {ratio:.4g}:1 ({gearhead.part_number})"
    motor_torque = loads.joint_torque / ratio
    motor_speed = loads.joint_speed * ratio
    peak_speed = ratio * loads.peak_speed
    required_torque = loads.peak_torque / ratio
    torque_limit = peak_motor_torque(motor)
    power = electrical_power(motor, motor_speed, motor_torque)
    peak_power = float(np.max(power, initial=-math.inf))
    back_emf = np.abs(back_emf_torque(motor, motor_speed, motor_torque))
    peak_back_emf = float(np.max(back_emf, initial=0.0))
    reasons = []
    if _exceeds(peak_speed, motor.max_speed, tolerance):
        reasons.append(
            f"{joint}: peak motor speed {peak_speed:.4g} rad/s {at} exceeds {label} max speed "
            f"{motor.max_speed:.4g} rad/s"
        )
    if _exceeds(required_torque, torque_limit, tolerance):
        reasons.append(
            f"{joint}: required motor torque {required_torque:.3g} N·m {at} exceeds "
            f"{PEAK_TORQUE_FACTOR:g} x nominal torque of {label} ({torque_limit:.3g} N·m)"
        )
    if _exceeds(peak_power, motor.nominal_power, tolerance):
        reasons.append(
            f"{joint}: peak electrical power {peak_power:.4g} W {at} exceeds {label} nominal "
            f"power {motor.nominal_power:.4g} W"
        )
    if _exceeds(peak_back_emf, motor.stall_torque, tolerance):
        reasons.append(
            f"{joint}: voltage limit |tau_m + K_m^2 w_m| reaches {peak_back_emf:.3g} N·m {at}, "
            f"above the stall torque of {label} ({motor.stall_torque:.3g} N·m)"
        )
    return reasons


@dataclass(frozen=True, slots=True)
class ActiveConstraint:
    """An actuator limit the re-optimised trajectories ride on."""

    joint: int
    joint_name: str
    limit: str
    """``"torque"``, ``"power"`` or ``"voltage"`` (the NLP's limits (14), (15), (21))."""
    fraction: float
    """Share of all interval nodes of all tasks that lie on the limit, 0-1."""

    def describe(self) -> str:
        """E.g. ``"elbow_pitch: torque limit active on 12% of nodes"``."""
        return f"{self.joint_name}: {self.limit} limit active on {self.fraction:.0%} of nodes"


def active_constraints(
    trajectories: Sequence[TaskTrajectory],
    actuators: Sequence[ActuatorParameters],
    joint_names: Sequence[str],
    *,
    tolerance: float = ACTIVE_TOLERANCE,
) -> tuple[ActiveConstraint, ...]:
    """Which actuator limits are active, and on what share of the nodes, joint by joint.

    Args:
        trajectories: Solved trajectories of every task.
        actuators: The numeric actuators of that solve.
        joint_names: One name per joint.
        tolerance: Relative distance to a limit that still counts as on it.
    """
    found = []
    for j, (name, act) in enumerate(zip(joint_names, actuators, strict=True)):
        tau = np.concatenate([t.tau_m[:, j] for t in trajectories])
        speed = np.concatenate([t.motor_speed[:, j] for t in trajectories])
        usage = {
            "torque": np.abs(tau) / peak_motor_torque(act),
            "power": electrical_power(act, speed, tau) / float(act.nominal_power),
            "voltage": np.abs(back_emf_torque(act, speed, tau)) / float(act.stall_torque),
        }
        for limit, ratio in usage.items():
            fraction = float(np.mean(ratio >= 1.0 - tolerance)) if ratio.size else 0.0
            if fraction > 0.0:
                found.append(ActiveConstraint(j, name, limit, fraction))
    return tuple(found)
