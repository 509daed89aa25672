"""Can the chosen catalogue drive the robot at all? Gravity at the tasks against the strongest part.

Before anything is built, each joint's need is compared with what the catalogue's strongest
actuator can give at the joint:

- **need**: the largest gravity torque at the tasks' start and end configurations (the generator's
  end configuration; a listed task has only its start), with the payload and, beyond each joint,
  the lightest catalogue parts that hold those joints (`codesign.selection.holding`, the same
  computation selection's static-load check makes with the pairs it tries). Holding the arm still
  is the least any motion of the task asks, so this is a lower bound on the peak torque.
- **strongest**: over every pair selection could try for an optimum inside the design bounds
  (the selection's families and voltages, each motor's compatible gearheads, maxon's lists plus
  the extra pairings, the neighbours per side beyond each bound:
  `codesign.selection.holding.reachable_pairs`), the largest static joint torque the pair passes
  every check of selection with: ``min(gearhead max intermittent torque, n 3 tau_nom,
  n K_m sqrt(P_nom), n tau_stall)`` (the NLP's peak-torque, power and voltage limits at
  standstill, paper (14), (15), (21), and the gearhead's rating).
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
from catalogues.records import Catalogue, MotorRecord
from codesign.model.actuation import PEAK_TORQUE_FACTOR
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.results import SolveResult
from codesign.selection.holding import (
    REACH_TOLERANCE,
    HeldPair,
    holding_needs,
    reachable_pairs,
    static_refusal,
    strongest,
)
from codesign.selection.loads import trajectory_loads
from codesign.selection.options import compatible_gearheads
from codesign.selection.static_load import gravity_needs, pair_static_torque

StrongestPair = HeldPair
"""The catalogue pair with the largest static joint torque (a `HeldPair`)."""

__all__ = [
    "REACH_TOLERANCE",
    "JointReach",
    "ReachCheck",
    "StrongestPair",
    "check_reach",
    "gravity_needs",
    "peak_shortfalls",
    "strongest_pair",
]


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
    mass: float = 0.0
    """Motor + gearhead mass assumed at the joint for the needs, kg (`holding_needs`)."""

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
    unbounded: StrongestPair | None
    """The strongest pair of the selection's families at any mass and ratio (for the hint)."""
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
        """One line: which joints are out of reach, by how much (empty when none is).

        Each joint's clause is `holding.static_refusal`, the sentence selection's static-load
        check uses too."""
        if self.ok:
            return ""
        joints = "; ".join(
            static_refusal(
                j.joint_name, j.need, j.need_at, self.payload_mass, self.strongest,
                f"of {self.families} selection may pick inside the design bounds",
            )
            for j in self.out_of_reach
        )  # fmt: skip
        count = len(self.out_of_reach)
        return (
            f"{self.robot}: {count} joint{'s' if count > 1 else ''} out of reach of the "
            f"catalogue: {joints}"
        )

    def hint(self) -> str:
        """What to change, with numbers: other families, a user file, a lighter payload."""
        if self.ok:
            return ""
        worst = max(self.out_of_reach, key=lambda j: j.need)
        overall, unbounded = self.overall, self.unbounded
        if (
            unbounded is not None
            and unbounded.holds(worst.need)
            and (overall is None or not overall.holds(worst.need))
        ):
            families = (
                f"widen DesignBounds.gear_ratio or DesignBounds.motor_mass: {unbounded.label} "
                f"holds {unbounded.torque:.3g} N·m, but selection never tries it inside the "
                "bounds"
            )
        elif overall is not None and overall.holds(worst.need):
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
    mass_bounds: tuple[float, float],
    ratio_bounds: tuple[float, float],
    count: int,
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
        mass_bounds: The design's motor-mass bounds, kg (the pairs selection can reach; the
            upper one is the model's heaviest motor).
        ratio_bounds: The design's gear-ratio bounds (likewise; the upper one for the model).
        count: Neighbours per side, as in selection.
        families: How the families were given, for messages.
    """
    started = time.perf_counter()
    bounded = {"mass_bounds": mass_bounds, "ratio_bounds": ratio_bounds, "count": count}
    pairs = reachable_pairs(motors, catalogue, pairings=pairings, **bounded)
    needs = holding_needs(robot, tasks, [pairs] * robot.nv, payload_mass)
    bare = holding_needs(robot, tasks, [pairs] * robot.nv, 0.0)
    every = catalogue.filter_motors(["all"], bare_only=True, selectable_only=True)
    overall = strongest(reachable_pairs(every, catalogue, pairings=pairings, **bounded))
    pair = strongest(pairs)
    model = model_static_torque(fits, mass_bounds[1], ratio_bounds[1])
    joints = tuple(
        JointReach(
            j, name, needs.torque[j], needs.at[j], bare.torque[j],
            pair.torque if pair is not None else 0.0, model, needs.masses[j],
        )
        for j, name in enumerate(robot.joint_names)
    )  # fmt: skip
    return ReachCheck(
        robot.name, joints, pair, overall, families, strongest_pair(catalogue, motors, pairings),
        payload_mass, time.perf_counter() - started,
    )  # fmt: skip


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
