"""Can the chosen catalogue drive the robot at all? Gravity at the tasks against the strongest part.

Before anything is built, each joint's need is compared with what the catalogue's strongest
actuator can give at the joint:

- **need**: the largest gravity torque at the tasks' start and end configurations (the generator's
  end configuration; a listed task has only its start), with the payload and, at every joint, the
  lightest motor the design bounds allow plus the nominal gearhead mass. Holding the arm still is
  the least any motion of the task asks, so this is a lower bound on the peak torque.
- **strongest**: over every motor of the selection's families and each of its compatible
  gearheads (maxon's lists plus the extra pairings), the largest static joint torque the pair
  passes every check of selection with: ``min(gearhead max intermittent torque,
  n 3 tau_nom, n K_m sqrt(P_nom), n tau_stall)`` (the NLP's peak-torque, power and voltage
  limits at standstill, paper (14), (15), (21), and the gearhead's rating).
- **model**: the same bound for the co-design's parametric actuator at the design bounds'
  heaviest motor and highest ratio, so a co-design that cannot hold the arm is named too.

A joint whose need exceeds the strongest pair is out of reach: no selection can succeed, however
the co-design ends. `ReachCheck.message` says which joints, by how much, and what to change.
After a solve, `peak_shortfalls` compares the solved peak joint torques (the baseline's, say)
with the same strongest pair.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from catalogues.families import line_of
from catalogues.fits import MotorFits
from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from codesign.model.actuation import PEAK_TORQUE_FACTOR
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.results import SolveResult
from codesign.selection.loads import trajectory_loads
from codesign.selection.options import compatible_gearheads
from codesign.selection.static_load import gravity_needs, pair_static_torque

REACH_TOLERANCE = 1e-9
"""Relative margin below which a need counts as met (rounding only)."""


@dataclass(frozen=True, slots=True)
class StrongestPair:
    """The catalogue pair with the largest static joint torque."""

    motor: MotorRecord
    gearhead: GearheadRecord
    torque: float
    """N m at the joint."""
    limited_by: str
    """Which limit sets `torque`: ``gearhead rating``, ``peak torque``, ``power`` or ``voltage``."""

    @property
    def label(self) -> str:
        return f"{self.motor.label} + {self.gearhead.label}"


@dataclass(frozen=True, slots=True)
class JointReach:
    """What one joint needs and what the catalogue and the model give it, N m at the joint."""

    joint: int
    joint_name: str
    need: float
    """Largest gravity torque over the task configurations, N m."""
    need_at: str
    """Where `need` occurs, e.g. ``"task 3 start"``."""
    need_without_payload: float
    """The same need with no payload, N m."""
    strongest: float
    """Static torque of the strongest catalogue pair, N m (0 when there is none)."""
    model: float
    """Static torque of the parametric actuator at the design bounds, N m."""

    @property
    def in_reach(self) -> bool:
        return self.need <= self.strongest * (1.0 + REACH_TOLERANCE)

    @property
    def model_in_reach(self) -> bool:
        return self.need <= self.model * (1.0 + REACH_TOLERANCE)

    @property
    def shortfall(self) -> float:
        """need / strongest (inf without a pair); above 1 the joint is out of reach."""
        return self.need / self.strongest if self.strongest > 0.0 else math.inf


@dataclass(frozen=True, slots=True)
class ReachCheck:
    """The per-joint comparison, and the words for it."""

    robot: str
    joints: tuple[JointReach, ...]
    strongest: StrongestPair | None
    """``None`` when no motor of the families has a compatible gearhead."""
    overall: StrongestPair | None
    """The strongest pair of every family of the catalogue."""
    families: str
    """The selection's families, as given (for messages)."""
    payload_mass: float
    """kg."""
    wall_time: float
    """s the check took."""

    @property
    def out_of_reach(self) -> tuple[JointReach, ...]:
        """Joints the strongest catalogue pair cannot hold against gravity."""
        return tuple(joint for joint in self.joints if not joint.in_reach)

    @property
    def model_out_of_reach(self) -> tuple[JointReach, ...]:
        """Joints the parametric actuator at the design bounds cannot hold."""
        return tuple(joint for joint in self.joints if not joint.model_in_reach)

    @property
    def ok(self) -> bool:
        return not self.out_of_reach

    def message(self) -> str:
        """One line: which joints are out of reach, by how much (empty when none is)."""
        if self.ok:
            return ""
        pair = self.strongest
        joints = "; ".join(
            f"{j.joint_name} needs {j.need:.3g} N·m at {j.need_at}"
            + (f", {j.shortfall:.2g}x what it gives" if pair is not None else "")
            for j in self.out_of_reach
        )
        offer = (
            f"the strongest pair of {self.families} ({pair.label}) holds at most "
            f"{pair.torque:.3g} N·m, limited by its {pair.limited_by}"
            if pair is not None
            else f"no motor of {self.families} has a compatible gearhead"
        )
        count = len(self.out_of_reach)
        return (
            f"{self.robot}: {count} joint{'s' if count > 1 else ''} out of reach of the "
            f"catalogue: {offer}; holding the arm against gravity alone ({self.payload_mass:g} "
            f"kg payload, lightest motors) {joints}"
        )

    def hint(self) -> str:
        """What to change, with numbers: other families, a user file, a lighter payload."""
        if self.ok:
            return ""
        worst = max(self.out_of_reach, key=lambda j: j.need)
        overall = self.overall
        if overall is not None and worst.need <= overall.torque * (1.0 + REACH_TOLERANCE):
            line = line_of(overall.motor.family)
            name = line.name if line is not None else overall.motor.family
            families = f"set SelectionSettings.motor_families to include '{name}' ({overall.label} "
            families += f"holds {overall.torque:.3g} N·m)"
        else:
            strongest = f"{overall.torque:.3g} N·m, {overall.label}" if overall else "none"
            families = (
                f"no family of the catalogue reaches {worst.need:.3g} N·m (strongest of all: "
                f"{strongest}): add a stronger motor and gearhead in a user catalogue file "
                "(load_catalogue.extra_files, catalogues/FORMAT.md)"
            )
        payload = (
            f"with no payload {worst.joint_name} would still need {worst.need_without_payload:.3g}"
            " N·m, so lighten the links or the motors too"
            if worst.need_without_payload > worst.strongest * (1.0 + REACH_TOLERANCE)
            else f"or lighten ProblemSetup.payload_mass (now {self.payload_mass:g} kg; with none "
            f"{worst.joint_name} needs {worst.need_without_payload:.3g} N·m)"
        )
        return f"{families}; {payload}"

    def model_message(self) -> str:
        """A warning when the co-design's model cannot hold a joint at its bounds (else "")."""
        short = self.model_out_of_reach
        if not short:
            return ""
        joints = ", ".join(
            f"{j.joint_name} {j.need:.3g} N·m (model {j.model:.3g} N·m)" for j in short
        )
        return (
            f"the co-design's actuator model at the heaviest motor and highest ratio of "
            f"design bounds cannot hold {joints} against gravity: expect an infeasible co-design"
        )


def strongest_pair(
    catalogue: Catalogue, motors: Sequence[MotorRecord], pairings: Mapping[str, Sequence[str]]
) -> StrongestPair | None:
    """The pair with the largest `pair_static_torque` (None when no motor has a gearhead)."""
    best: StrongestPair | None = None
    for motor in motors:
        for gearhead in compatible_gearheads(catalogue, motor, pairings):
            torque, limit = pair_static_torque(motor, gearhead)
            if best is None or torque > best.torque:
                best = StrongestPair(motor, gearhead, torque, limit)
    return best


def model_static_torque(fits: MotorFits, motor_mass: float, gear_ratio: float) -> float:
    """Static joint torque, N m, of the parametric actuator at (motor mass in kg, ratio)."""
    per_motor = min(
        PEAK_TORQUE_FACTOR * float(fits.nominal_torque(motor_mass)),
        float(fits.motor_constant(motor_mass))
        * math.sqrt(max(float(fits.nominal_power(motor_mass)), 0.0)),
        float(fits.stall_torque(motor_mass)),
    )
    return max(per_motor, 0.0) * gear_ratio


def check_reach(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    catalogue: Catalogue,
    motors: Sequence[MotorRecord],
    *,
    fits: MotorFits,
    pairings: Mapping[str, Sequence[str]],
    payload_mass: float,
    lightest_actuator: float,
    heaviest_motor: float,
    highest_ratio: float,
    families: str,
) -> ReachCheck:
    """Compare each joint's gravity need with the strongest catalogue pair and the model.

    Args:
        robot: The robot.
        tasks: Its tasks.
        catalogue: Source of gearheads and compatibility.
        motors: The motors selection may choose from.
        fits: The co-design's motor fits.
        pairings: Motor family -> extra gearhead families (as for selection).
        payload_mass: kg.
        lightest_actuator: Motor plus gearhead mass at each joint for the need, kg (the lower
            motor-mass bound plus the nominal gearhead mass).
        heaviest_motor: Upper motor-mass bound, kg, for the model's capability.
        highest_ratio: Upper gear-ratio bound, for the model's capability.
        families: How the families were given, for messages.
    """
    started = time.perf_counter()
    need, where = gravity_needs(robot, tasks, [lightest_actuator] * robot.nv, payload_mass)
    bare, _ = gravity_needs(robot, tasks, [lightest_actuator] * robot.nv, 0.0)
    pair = strongest_pair(catalogue, motors, pairings)
    every = catalogue.filter_motors(["all"], bare_only=True, selectable_only=True)
    overall = strongest_pair(catalogue, every, pairings)
    strongest = pair.torque if pair is not None else 0.0
    model = model_static_torque(fits, heaviest_motor, highest_ratio)
    joints = tuple(
        JointReach(j, name, float(need[j]), where[j], float(bare[j]), strongest, model)
        for j, name in enumerate(robot.joint_names)
    )
    return ReachCheck(
        robot.name, joints, pair, overall, families, payload_mass, time.perf_counter() - started
    )


def peak_shortfalls(
    result: SolveResult, joint_names: Sequence[str], pair: StrongestPair | None
) -> tuple[str, ...]:
    """Joints whose solved peak joint torque exceeds the strongest pair, one sentence each."""
    if pair is None or not result.tasks:
        return ()
    ratios = [float(actuator.gear_ratio) for actuator in result.actuators]
    messages = []
    for loads in trajectory_loads(result.tasks, ratios, joint_names):
        peak = loads.peak_torque
        if peak > pair.torque * (1.0 + REACH_TOLERANCE):
            messages.append(
                f"{loads.joint_name}: peak joint torque {peak:.3g} N·m is "
                f"{peak / pair.torque:.2g}x what the strongest catalogue pair gives "
                f"({pair.label}, {pair.torque:.3g} N·m)"
            )
    return tuple(messages)
