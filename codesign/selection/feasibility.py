"""Catalogue neighbours of a continuous design and the checks that prune them before any solve.

Component selection (paper Sec. III-C) looks at the catalogue parts nearest to the optimal motor
mass and gear ratio of each joint. Before re-optimising anything, each (motor, gearhead) pair of a
joint is checked against the loads the co-design trajectories put on that joint. With ``n_cd`` the
co-design ratio, the joint torque is ``n_cd tau_m`` and the joint speed ``w_m / n_cd``; a candidate
with ratio ``n`` then needs the motor torque ``tau_joint / n`` at the motor speed ``n qd``. Every
check that fails becomes one `Rejection` with a sentence naming the joint, the parts and the
numbers. A limit the catalogue does not give (NaN) is not checked.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from catalogues.friction import FrictionModel
from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from codesign.errors import CatalogueError
from codesign.model.actuation import (
    PEAK_TORQUE_FACTOR,
    ActuatorParameters,
    discrete_actuator,
    electrical_power,
)
from codesign.ocp.results import TaskTrajectory

_T = TypeVar("_T")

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
    ) -> JointLoads:
        """Loads from per-task node arrays (uniform time steps within each task).

        Args:
            joint: Joint index.
            joint_name: Joint name, for messages.
            torques: Joint torque per task, N·m, each shape (K_i,).
            speeds: Joint speed per task, rad/s, each shape (K_i,).
            task_names: One name per task.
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
        )


def trajectory_loads(
    trajectories: Sequence[TaskTrajectory], ratios: Sequence[float], joint_names: Sequence[str]
) -> tuple[JointLoads, ...]:
    """Per-joint loads of solved trajectories: ``tau_joint = n tau_m``, ``qd = w_m / n``.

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
        )
        for j, (name, ratio) in enumerate(zip(joint_names, ratios, strict=True))
    )


def neighbours(
    items: Sequence[_T],
    value: Callable[[_T], float],
    target: float,
    count: int,
    preference: Callable[[_T], Any],
) -> tuple[_T, ...]:
    """The `count` items just at or below `target` and the `count` just above it.

    Near a catalogue edge one side has fewer (or no) items; the other side is not widened.

    Args:
        items: Parts to choose from.
        value: The quantity compared with `target` (motor mass in kg, gear ratio).
        target: The continuous optimum.
        count: k, items per side.
        preference: Sort key among items of equal value (smaller first).

    Returns:
        The chosen items, by increasing value.
    """
    below = sorted(
        (item for item in items if value(item) <= target),
        key=lambda item: (-value(item), preference(item)),
    )[:count]
    above = sorted(
        (item for item in items if value(item) > target),
        key=lambda item: (value(item), preference(item)),
    )[:count]
    return (*reversed(below), *above)


def motor_preference(motor: MotorRecord) -> tuple[float, float, str]:
    """Among motors of equal mass prefer the higher power rating, then the higher K_m."""
    return (-motor.nominal_power, -motor.motor_constant, motor.part_number)


def gearhead_preference(gearhead: GearheadRecord) -> tuple[float, float, str]:
    """Among gearheads of equal ratio prefer the stronger, then the lighter one."""
    torque = gearhead.continuous_torque if math.isfinite(gearhead.continuous_torque) else 0.0
    return (-torque, gearhead.mass, gearhead.part_number)


def modellable(gearhead: GearheadRecord) -> bool:
    """Whether the gearhead has the values the actuator and friction models need."""
    values = (gearhead.ratio, gearhead.mass, gearhead.inertia, gearhead.max_efficiency)
    return all(math.isfinite(v) for v in values)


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
    peak_motor_torque = loads.peak_torque / ratio
    torque_limit = PEAK_TORQUE_FACTOR * motor.nominal_torque
    power = motor_speed * motor_torque + motor_torque**2 / motor.motor_constant**2
    peak_power = float(np.max(power, initial=-math.inf))
    back_emf = np.abs(motor_torque + motor.motor_constant**2 * motor_speed)
    peak_back_emf = float(np.max(back_emf, initial=0.0))
    reasons = []
    if _exceeds(peak_speed, motor.max_speed, tolerance):
        reasons.append(
            f"{joint}: peak motor speed {peak_speed:.4g} rad/s {at} exceeds {label} max speed "
            f"{motor.max_speed:.4g} rad/s"
        )
    if _exceeds(peak_motor_torque, torque_limit, tolerance):
        reasons.append(
            f"{joint}: required motor torque {peak_motor_torque:.3g} N·m {at} exceeds "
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
            "torque": np.abs(tau) / (PEAK_TORQUE_FACTOR * float(act.nominal_torque)),
            "power": electrical_power(act, speed, tau) / float(act.nominal_power),
            "voltage": np.abs(tau + float(act.motor_constant) ** 2 * speed)
            / float(act.stall_torque),
        }
        for limit, ratio in usage.items():
            fraction = float(np.mean(ratio >= 1.0 - tolerance)) if ratio.size else 0.0
            if fraction > 0.0:
                found.append(ActiveConstraint(j, name, limit, fraction))
    return tuple(found)


@dataclass(frozen=True, slots=True)
class JointParts:
    """The catalogue motor and gearhead chosen for one joint."""

    joint: int
    """Joint index (0-based, in `RobotModel.joint_names` order)."""
    motor: MotorRecord
    gearhead: GearheadRecord

    @property
    def mass(self) -> float:
        """Motor plus gearhead mass, kg."""
        return self.motor.mass + self.gearhead.mass


def compatible_gearheads(
    catalogue: Catalogue, motor: MotorRecord, pairings: Mapping[str, Sequence[str]]
) -> tuple[GearheadRecord, ...]:
    """maxon's listed gearheads for the motor plus every gearhead of a paired family.

    Only gearheads with the data the models need are returned (`modellable`).
    """
    families = {k.casefold(): v for k, v in pairings.items()}.get(motor.family.casefold())
    paired = catalogue.gearheads_in_families(families or ())
    listed = catalogue.gearheads_for(motor.part_number)
    return tuple(g for g in dict.fromkeys((*listed, *paired)) if modellable(g))


def _no_gearhead_reason(loads: JointLoads, motor: MotorRecord) -> str:
    return (
        f"{loads.joint_name}: {motor.label} has no candidates: the catalogue lists no "
        f"compatible gearhead with full data and no extra pairing covers family "
        f"'{motor.family}' (add one to selection.extra_pairings; the paper paired EC 90 flat "
        "with GP 52 C)"
    )


def joint_options(
    loads: JointLoads,
    target: tuple[float, float],
    motors: Sequence[MotorRecord],
    catalogue: Catalogue,
    friction: FrictionModel,
    *,
    count: int,
    pairings: Mapping[str, Sequence[str]],
    tolerance: float = 0.0,
) -> tuple[list[tuple[JointParts, ActuatorParameters]], list[Rejection]]:
    """Feasible (parts, actuator) options of one joint, and every rejected motor or pair.

    Motors come from the `count` mass levels on each side of the target (`mass_levels`); at each
    level the first motor with a feasible gearhead is kept. Gearheads are the `count` compatible
    ones on each side of the target ratio (`neighbours`).

    Args:
        loads: What the co-design trajectories ask of the joint.
        target: The continuous optimum (motor mass in kg, gear ratio).
        motors: Motors to choose from.
        catalogue: Source of the gearheads and of maxon's compatibility lists.
        friction: Friction model for the discrete actuators.
        count: k, neighbours per side for motors and for gearheads.
        pairings: Motor family -> extra gearhead families.
        tolerance: Relative allowance over each catalogue limit (`pair_rejections`).
    """
    motor_mass, gear_ratio = target
    options: list[tuple[JointParts, ActuatorParameters]] = []
    rejections: list[Rejection] = []
    for level in mass_levels(motors, motor_mass, count):
        for motor in level:
            found, dropped = _motor_options(
                loads, motor, gear_ratio, catalogue, friction, count, pairings, tolerance
            )
            rejections += dropped
            if found:
                options += found
                break
    return options, rejections


def mass_levels(
    motors: Sequence[MotorRecord], target: float, count: int
) -> list[list[MotorRecord]]:
    """The `count` distinct motor masses at or below `target` and the `count` above it.

    Each level lists its motors by `motor_preference`; `joint_options` uses the first one that
    has a feasible gearhead, so a tie in mass never hides a feasible winding.
    """
    masses = sorted({motor.mass for motor in motors})
    chosen = [m for m in masses if m <= target][-count:] + [m for m in masses if m > target][:count]
    return [sorted((m for m in motors if m.mass == mass), key=motor_preference) for mass in chosen]


def _motor_options(
    loads: JointLoads,
    motor: MotorRecord,
    gear_ratio: float,
    catalogue: Catalogue,
    friction: FrictionModel,
    count: int,
    pairings: Mapping[str, Sequence[str]],
    tolerance: float,
) -> tuple[list[tuple[JointParts, ActuatorParameters]], list[Rejection]]:
    """Feasible pairs of one motor with its gearheads nearest to `gear_ratio`."""
    compatible = compatible_gearheads(catalogue, motor, pairings)
    if not compatible:
        return [], [
            Rejection(loads.joint, motor.part_number, "", _no_gearhead_reason(loads, motor))
        ]
    options, rejections = [], []
    for gearhead in neighbours(
        compatible, lambda g: g.ratio, gear_ratio, count, gearhead_preference
    ):
        option, dropped = _pair_option(loads, motor, gearhead, friction, tolerance)
        rejections += dropped
        options += [option] if option is not None else []
    return options, rejections


def _pair_option(
    loads: JointLoads,
    motor: MotorRecord,
    gearhead: GearheadRecord,
    friction: FrictionModel,
    tolerance: float,
) -> tuple[tuple[JointParts, ActuatorParameters] | None, tuple[Rejection, ...]]:
    """The pair as an option, or the reasons it is not one."""
    dropped = pair_rejections(loads, motor, gearhead, tolerance=tolerance)
    if dropped:
        return None, dropped
    try:
        actuator = discrete_actuator(motor, gearhead, friction)
    except CatalogueError as error:
        reason = f"{loads.joint_name}: {error.message}"
        return None, (Rejection(loads.joint, motor.part_number, gearhead.part_number, reason),)
    return (JointParts(loads.joint, motor, gearhead), actuator), ()
