"""Pairs re-optimised under their ratings: which limits the co-design's motion exceeds on
them, and what fitting those limits cost.

A pair over a catalogue limit on the co-design's own trajectories by at most
`SelectionSettings.limit_tolerance` is not rejected (`codesign.selection.feasibility.screen_pair`):
its designs are re-optimised with the ratings as hard constraints and the motion adapts (slower,
or gentler). The result names each such pair with the limits it exceeded, and the energy and
duration its best ranked design gave up against the co-design's motion on the same parts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from codesign.model.actuation import ActuatorParameters
from codesign.selection.candidates import Candidate, RatedPair
from codesign.selection.feasibility import Rejection, pair_rejections
from codesign.selection.loads import JointLoads
from codesign.selection.options import JointParts

PairKey = tuple[int, str, str]
"""(joint, motor part number, gearhead part number)."""


def over_on_codesign(
    loads: Sequence[JointLoads],
    options: Sequence[Sequence[tuple[JointParts, ActuatorParameters]]],
    ambient: float,
) -> dict[PairKey, tuple[str, ...]]:
    """Every limit each kept pair exceeds on the co-design's motion (kept: within the margin)."""
    over: dict[PairKey, tuple[str, ...]] = {}
    for found in options:
        for parts, _ in found:
            exceeded: tuple[Rejection, ...] = pair_rejections(
                loads[parts.joint], parts.motor, parts.gearhead, ambient=ambient
            )
            if exceeded:
                key = (parts.joint, parts.motor.part_number, parts.gearhead.part_number)
                over[key] = tuple(r.reason for r in exceeded)
    return over


def design_reasons(
    design: Sequence[tuple[JointParts, ActuatorParameters]],
    over: dict[PairKey, tuple[str, ...]],
) -> tuple[str, ...]:
    """The limits the design's parts exceed on the co-design's motion."""
    keys = ((p.joint, p.motor.part_number, p.gearhead.part_number) for p, _ in design)
    return tuple(reason for key in keys for reason in over.get(key, ()))


def rated_pairs(
    over: dict[PairKey, tuple[str, ...]], ranked: Sequence[Candidate]
) -> tuple[RatedPair, ...]:
    """Each pair of `over` with the cost of its ratings in its best ranked design."""
    pairs = []
    for key, reasons in over.items():
        joint, motor, gearhead = key
        best = next((c for c in ranked if (motor, gearhead) == c.part_numbers[joint]), None)
        energy, duration = best.cost_of_ratings if best is not None else (math.nan, math.nan)
        rank = best.rank if best is not None else None
        pairs.append(RatedPair(joint, motor, gearhead, reasons, rank, energy, duration))
    return tuple(pairs)
