"""The checks that prune catalogue pairs before any solve, and the limits a solve rides on.

Component selection (paper Sec. III-C) checks each (motor, gearhead) pair of a joint against the
loads the co-design trajectories put on that joint (`codesign.selection.loads`), through the
margins of `codesign.selection.margins` (torques, speeds, power, voltage and the winding
temperature of the tasks repeated as a duty cycle). Every check that fails becomes one
`Rejection` with a sentence naming the joint, the parts and the numbers, and carries all the
pair's margins. A limit the catalogue does not give (NaN) is not checked. The motor's torque,
power and voltage come from the actuation model's own formulas (`codesign.model.actuation`), the
ones the NLP constrains.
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
from codesign.selection.margins import (
    DEFAULT_AMBIENT_TEMPERATURE,
    Check,
    CheckMargin,
    PairMargins,
    pair_margins,
)
from codesign.selection.static_load import pair_static_torque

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
    margins: PairMargins | None = None
    """Every check of the pair (None when no gearhead could be tried)."""


def pair_rejections(
    loads: JointLoads,
    motor: MotorRecord,
    gearhead: GearheadRecord,
    *,
    tolerance: float = 0.0,
    ambient: float = DEFAULT_AMBIENT_TEMPERATURE,
) -> tuple[Rejection, ...]:
    """Every catalogue limit of the pair that the joint loads exceed (empty: feasible).

    Args:
        loads: What the trajectories ask of the joint.
        motor: Candidate motor.
        gearhead: Candidate gearhead; its exact `ratio` is used.
        tolerance: Relative allowance over each limit before it counts as exceeded.
        ambient: Ambient temperature of the thermal check, degC.
    """
    margins = pair_margins(loads, motor, gearhead, ambient=ambient)
    return rejections_of(margins, loads, motor, gearhead, tolerance=tolerance)


def screen_pair(
    loads: JointLoads,
    motor: MotorRecord,
    gearhead: GearheadRecord,
    *,
    tolerance: float,
    ambient: float = DEFAULT_AMBIENT_TEMPERATURE,
) -> tuple[tuple[Rejection, ...], PairMargins]:
    """Why selection drops the pair before any solve (empty: keep it), and its margins.

    A limit the co-design's motion exceeds by at most `tolerance` is kept: the re-optimisation
    holds the pair's ratings as constraints and the motion adapts. A pair that cannot hold the
    static load (`Check.STATIC_LOAD`) is dropped whatever the tolerance, with every limit it
    exceeds, since no motion avoids holding the arm (`PairMargins.failing`).
    """
    margins = pair_margins(loads, motor, gearhead, ambient=ambient)
    return rejections_of(margins, loads, motor, gearhead, tolerance=tolerance), margins


def rejections_of(
    margins: PairMargins,
    loads: JointLoads,
    motor: MotorRecord,
    gearhead: GearheadRecord,
    *,
    tolerance: float = 0.0,
) -> tuple[Rejection, ...]:
    """One `Rejection` per check of `margins` exceeded by more than `tolerance`."""
    return tuple(
        Rejection(
            loads.joint,
            motor.part_number,
            gearhead.part_number,
            _reason(margin, margins, loads, motor, gearhead),
            margins,
        )
        for margin in margins.failing(tolerance)
    )


def _reason(
    margin: CheckMargin,
    margins: PairMargins,
    loads: JointLoads,
    motor: MotorRecord,
    gearhead: GearheadRecord,
) -> str:
    """The sentence for one exceeded check (joint, parts and numbers)."""
    joint, ratio, value, limit = loads.joint_name, gearhead.ratio, margin.value, margin.limit
    at = f"at {ratio:.4g}:1 ({gearhead.part_number})"
    text = {
        Check.GEARHEAD_PEAK_TORQUE: lambda: (
            f"peak joint torque {value:.3g} N·m exceeds {gearhead.label} max intermittent "
            f"torque {limit:.3g} N·m"
        ),
        Check.GEARHEAD_RMS_TORQUE: lambda: (
            f"RMS joint torque {value:.3g} N·m ({loads.rms_task}) exceeds {gearhead.label} max "
            f"continuous torque {limit:.3g} N·m"
        ),
        Check.GEARHEAD_INPUT_SPEED: lambda: (
            f"peak motor speed {value:.4g} rad/s at {ratio:.4g}:1 exceeds {gearhead.label} max "
            f"intermittent input speed {limit:.4g} rad/s"
        ),
        Check.MOTOR_SPEED: lambda: (
            f"peak motor speed {value:.4g} rad/s {at} exceeds {motor.label} max speed "
            f"{limit:.4g} rad/s"
        ),
        Check.MOTOR_PEAK_TORQUE: lambda: (
            f"required motor torque {value:.3g} N·m {at} exceeds {PEAK_TORQUE_FACTOR:g} x "
            f"nominal torque of {motor.label} ({limit:.3g} N·m)"
        ),
        Check.MOTOR_POWER: lambda: (
            f"peak electrical power {value:.4g} W {at} exceeds {motor.label} nominal power "
            f"{limit:.4g} W"
        ),
        Check.MOTOR_VOLTAGE: lambda: (
            f"motor voltage reaches {value:.3g} V {at}, above the {limit:.3g} V at which "
            f"{motor.label} gives its stall torque"
        ),
        Check.WINDING_TEMPERATURE: lambda: _temperature_reason(margin, margins, motor, at),
        Check.STATIC_LOAD: lambda: (
            f"gravity torque {value:.3g} N·m at {loads.static_at} (payload and the lightest "
            f"actuators) exceeds the {limit:.3g} N·m {motor.label} with {gearhead.label} holds "
            f"at standstill ({pair_static_torque(motor, gearhead)[1]}): no motion can avoid it"
        ),
    }[margin.check]()
    return f"{joint}: {text}"


def _temperature_reason(
    margin: CheckMargin, margins: PairMargins, motor: MotorRecord, at: str
) -> str:
    temperature = margins.temperature
    ambient = f"{margin.reference:g} °C ambient"
    if temperature is None or not math.isfinite(temperature.peak):
        return (
            f"thermal runaway ({ambient}): the copper loss {at} heats {motor.label} without "
            f"bound, past its max winding temperature {margin.limit:g} °C"
        )
    return (
        f"peak winding temperature {temperature.peak:.4g} °C (steady {temperature.steady:.4g} "
        f"°C, {ambient}, the tasks repeated) {at} exceeds {motor.label} max winding "
        f"temperature {margin.limit:g} °C (margin {margin.margin:+.0%})"
    )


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
