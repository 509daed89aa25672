"""The gravity each joint must hold, the lightest catalogue parts holding the joints beyond it.

One computation for both places that refuse a robot for its static load: the run's check before
the co-design (`codesign.selection.reach`, with every pair selection could ever try inside the
design bounds, `reachable_pairs`) and selection's static-load check of each pair
(`codesign.selection.ranking`, with the pairs it tries near the co-design's optimum,
`tried_pairs`). `holding_needs` works from the last joint to the first (Pinocchio numbers a
joint's children after it): each joint's need is the largest gravity torque at the tasks'
configurations (`static_load.gravity_needs`) with the payload, the parts already chosen beyond
it and the lightest part of its own set at itself and before it; its part is then the lightest
of its set whose static torque (`static_load.pair_static_torque`) holds that need, or the
lightest of the set when none does (the joint is out of reach; the joints before it are still
given a lower bound). Any design of the set's parts that holds every joint is at least as heavy
at every joint, so each need is a lower bound on what a holding design must hold, provided more
mass beyond a joint never lowers its worst gravity torque (true of the arms here; a counterweight
would break it). A superset of pairs holds the joints beyond a joint with parts no heavier and
has a strongest pair no weaker, so when the run's check refuses a joint, selection, whatever the
co-design ends at, refuses that joint or one beyond it (one its tried pairs do not hold, whose
lighter part then lowers the joint's need).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.selection.options import (
    compatible_gearheads,
    gearhead_preference,
    mass_levels,
    neighbours,
)
from codesign.selection.static_load import gravity_needs, pair_static_torque

REACH_TOLERANCE = 1e-9
"""Relative margin below which a need counts as met (rounding only)."""


@dataclass(frozen=True, slots=True)
class HeldPair:
    """A catalogue motor + gearhead with what it holds at standstill."""

    motor: MotorRecord
    gearhead: GearheadRecord
    torque: float
    """Static joint torque, N m (`pair_static_torque`)."""
    limited_by: str
    """What sets `torque`: ``gearhead rating``, ``peak torque``, ``power`` or ``voltage``."""

    @property
    def mass(self) -> float:
        """Motor plus gearhead, kg."""
        return self.motor.mass + self.gearhead.mass

    @property
    def label(self) -> str:
        return f"{self.motor.label} + {self.gearhead.label}"

    def holds(self, need: float) -> bool:
        return need <= self.torque * (1.0 + REACH_TOLERANCE)


def held_pairs(pairs: Sequence[tuple[MotorRecord, GearheadRecord]]) -> tuple[HeldPair, ...]:
    """The pairs with their static torques, lightest first (then strongest, then part numbers)."""
    held = [HeldPair(m, g, *pair_static_torque(m, g)) for m, g in dict.fromkeys(pairs)]
    return tuple(
        sorted(held, key=lambda p: (p.mass, -p.torque, p.motor.part_number, p.gearhead.part_number))
    )


def strongest(pairs: Sequence[HeldPair]) -> HeldPair | None:
    """The pair holding the most (the lightest of equals); None for no pair."""
    return min(pairs, key=lambda p: (-p.torque, p.mass), default=None)


@dataclass(frozen=True, slots=True)
class HoldingNeeds:
    """Per joint: the gravity to hold, where, the parts assumed, and the strongest of its set."""

    torque: tuple[float, ...]
    """N m per joint."""
    at: tuple[str, ...]
    """Where each occurs, e.g. ``"task 3 start"``."""
    masses: tuple[float, ...]
    """Motor + gearhead mass mounted at each joint for the needs, kg."""
    chosen: tuple[HeldPair | None, ...]
    """The lightest pair of the joint's set that holds it (None: none does)."""
    strongest: tuple[HeldPair | None, ...]
    """The strongest pair of the joint's set (None: an empty set)."""

    def out_of_reach(self) -> tuple[int, ...]:
        """Joints no pair of their set holds."""
        return tuple(j for j, pair in enumerate(self.chosen) if pair is None)


def holding_needs(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    pairs_per_joint: Sequence[Sequence[HeldPair]],
    payload_mass: float,
) -> HoldingNeeds:
    """Each joint's gravity need with the lightest parts that hold the joints beyond it.

    Args:
        robot: The robot.
        tasks: Its tasks (their start and end-guess configurations are the poses held).
        pairs_per_joint: The pairs each joint may get (`held_pairs`, lightest first).
        payload_mass: kg.
    """
    nv = robot.nv
    masses = [pairs[0].mass if pairs else 0.0 for pairs in pairs_per_joint]
    chosen: list[HeldPair | None] = [None] * nv
    for j in reversed(range(nv)):
        need, _ = gravity_needs(robot, tasks, masses, payload_mass)
        chosen[j] = next((p for p in pairs_per_joint[j] if p.holds(float(need[j]))), None)
        if chosen[j] is not None:
            masses[j] = chosen[j].mass
    need, at = gravity_needs(robot, tasks, masses, payload_mass)
    return HoldingNeeds(
        tuple(float(value) for value in need),
        at,
        tuple(masses),
        tuple(chosen),
        tuple(strongest(pairs) for pairs in pairs_per_joint),
    )


def tried_pairs(
    target: tuple[float, float],
    motors: Sequence[MotorRecord],
    catalogue: Catalogue,
    *,
    count: int,
    pairings: Mapping[str, Sequence[str]],
) -> tuple[HeldPair, ...]:
    """The pairs selection tries at a joint whose optimum is (motor mass kg, ratio).

    Every motor of the `count` mass levels each side (`options.mass_levels`), each with its
    `count` compatible gearheads each side of the ratio (`options.neighbours`).
    """
    mass, ratio = target
    pairs = []
    for level in mass_levels(motors, mass, count):
        for motor in level:
            compatible = compatible_gearheads(catalogue, motor, pairings)
            near = neighbours(compatible, lambda g: g.ratio, ratio, count, gearhead_preference)
            pairs += [(motor, gearhead) for gearhead in near]
    return held_pairs(pairs)


def _within(values: Sequence[float], bounds: tuple[float, float], count: int) -> set[float]:
    """The distinct values a neighbour search of `count` per side reaches for targets in bounds:
    every value inside, and the `count` nearest at or below the lower and above the upper bound."""
    distinct = sorted(set(values))
    low, high = bounds
    below = [v for v in distinct if v <= low][-count:]
    inside = [v for v in distinct if low < v <= high]
    above = [v for v in distinct if v > high][:count]
    return {*below, *inside, *above}


def reachable_pairs(
    motors: Sequence[MotorRecord],
    catalogue: Catalogue,
    *,
    mass_bounds: tuple[float, float],
    ratio_bounds: tuple[float, float],
    count: int,
    pairings: Mapping[str, Sequence[str]],
) -> tuple[HeldPair, ...]:
    """Every pair selection could try for some optimum inside the design bounds.

    A superset of `tried_pairs` at any target within the bounds (by distinct masses and ratios,
    so a tie in ratio only adds pairs).
    """
    masses = _within([m.mass for m in motors], mass_bounds, count)
    pairs = []
    for motor in (m for m in motors if m.mass in masses):
        compatible = compatible_gearheads(catalogue, motor, pairings)
        ratios = _within([g.ratio for g in compatible], ratio_bounds, count)
        pairs += [(motor, g) for g in compatible if g.ratio in ratios]
    return held_pairs(pairs)


def static_refusal(
    joint_name: str, need: float, at: str, payload_mass: float, pair: HeldPair | None, scope: str
) -> str:
    """The sentence for a joint no pair of `scope` holds, e.g. "arm_2_joint needs 64.6 N·m ...".

    Args:
        joint_name: The joint.
        need: Its gravity need, N m (`holding_needs`).
        at: Where it occurs.
        payload_mass: kg.
        pair: The strongest pair of the scope (None: there is none).
        scope: Which pairs were looked at, e.g. "selection may pick".
    """
    held = (
        f"the strongest pair {scope} ({pair.label}) holds {pair.torque:.3g} N·m, limited by its "
        f"{pair.limited_by}" + (f" ({need / pair.torque:.2g}x short)" if pair.torque > 0.0 else "")
        if pair is not None
        else f"no pair {scope} exists"
    )
    return (
        f"{joint_name} needs {need:.3g} N·m against gravity at {at} ({payload_mass:g} kg "
        f"payload, the lightest parts that hold the joints beyond it); {held}"
    )


__all__ = [
    "REACH_TOLERANCE",
    "HeldPair",
    "HoldingNeeds",
    "held_pairs",
    "holding_needs",
    "reachable_pairs",
    "static_refusal",
    "strongest",
    "tried_pairs",
]


def holding_design(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    reachable: Sequence[HeldPair],
    payload_mass: float,
) -> tuple[HeldPair | None, ...]:
    """Per joint the pair of a catalogue design inside the design bounds that holds every joint
    (`holding_needs` on `reachable_pairs`: the lightest holding parts, last joint first); None
    at a joint no reachable pair holds."""
    return holding_needs(robot, tasks, [reachable] * robot.nv, payload_mass).chosen
