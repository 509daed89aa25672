"""Which motor families can drive a new robot: each family's strongest pair against gravity.

A session for a robot nobody has set up yet (`sessions.new_session`) names the motor families
the co-design is fitted on and selection draws from. A family is kept when its strongest motor +
gearhead pair (`codesign.selection.reach.strongest_pair`, the static torque selection would
accept) holds every joint's worst gravity torque at the session's tasks, with the payload and
the lightest motors the design bounds allow: the same need the run's reach check compares with
(`sessions.runs.reach_check`). A family too weak for a joint is left out, and says for which.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from catalogues.families import STUDY_GROUPS
from catalogues.records import Catalogue
from codesign.selection.reach import REACH_TOLERANCE, StrongestPair, gravity_needs, strongest_pair
from codesign.selection.settings import SelectionSettings
from sessions.runs.inputs import ProblemInputs


@dataclass(frozen=True, slots=True)
class JointNeed:
    """The worst gravity torque one joint must hold."""

    joint_name: str
    torque: float
    """N m at the joint."""
    where: str
    """The task configuration it occurs at, e.g. "task 3 end"."""


@dataclass(frozen=True, slots=True)
class FamilyStrength:
    """One motor family group against the robot's worst joint."""

    group: str
    pair: StrongestPair | None
    """Its strongest pair (None: no motor of the group has a compatible gearhead)."""
    motor_masses: tuple[float, float]
    """Lightest and heaviest selectable motor of the group, kg."""

    def holds(self, need: JointNeed) -> bool:
        return self.pair is not None and need.torque <= self.pair.torque * (1 + REACH_TOLERANCE)

    def describe(self) -> str:
        if self.pair is None:
            return f"{self.group} (no motor with a compatible gearhead)"
        return f"{self.group} {self.pair.torque:.3g} N·m"


def worst_joint(inputs: ProblemInputs) -> JointNeed:
    """The joint with the largest gravity torque at the tasks (lightest motors, the payload)."""
    robot, bounds = inputs.robot, inputs.bounds
    lightest = bounds.motor_mass[0] + float(inputs.actuation.gearhead_mass)
    need, where = gravity_needs(
        robot, inputs.tasks, [lightest] * robot.nv, inputs.setup.payload_mass
    )
    joint = int(np.argmax(need))
    return JointNeed(robot.joint_names[joint], float(need[joint]), where[joint])


def family_strengths(
    catalogue: Catalogue, groups: Sequence[str] = STUDY_GROUPS
) -> tuple[FamilyStrength, ...]:
    """The strongest pair and motor-mass range of each group whose motors can be selected."""
    pairings = SelectionSettings().extra_pairings
    strengths = []
    for group in groups:
        motors = catalogue.filter_motors([group], bare_only=True, selectable_only=True)
        if not motors:
            continue
        masses = [motor.mass for motor in motors]
        pair = strongest_pair(catalogue, motors, pairings)
        strengths.append(FamilyStrength(group, pair, (min(masses), max(masses))))
    return tuple(strengths)
