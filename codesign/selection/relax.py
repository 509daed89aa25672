"""What to relax when every catalogue pair of a joint is rejected.

For a joint whose candidate pairs all fail (a rejected set, so no design can be formed), the
margins of the rejected pairs (`codesign.selection.margins`) say which requirement rejects the
most of them and how far each limit would have to move to admit the closest pair: the pair whose
largest needed relaxation is smallest. The other way out is a heavier motor: the lightest motor
above the optimum whose nearest compatible gearheads pass every check, searched over the whole
chosen catalogue, not only the neighbours selection tried.
"""

from __future__ import annotations

import dataclasses
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from codesign.selection.feasibility import Rejection, pair_rejections
from codesign.selection.holding import (
    HeldPair,
    static_refusal,
)
from codesign.selection.loads import JointLoads
from codesign.selection.margins import Check, PairMargins
from codesign.selection.options import compatible_gearheads, motor_preference, neighbours


@dataclass(frozen=True, slots=True)
class HeavierMotor:
    """The lightest heavier motor (with a gearhead) that passes every check."""

    motor: MotorRecord
    gearhead: GearheadRecord
    extra_mass: float
    """Its mass above the co-design's optimal motor mass, kg."""


@dataclass(frozen=True, slots=True)
class Relaxation:
    """How one rejected joint could be admitted."""

    joint: int
    joint_name: str
    pairs_tried: int
    """Motor + gearhead pairs that were checked and rejected."""
    commonest: Check | None
    """The requirement that rejects the most pairs (None: no pair could be checked)."""
    commonest_count: int
    closest: PairMargins | None
    """The rejected pair that needs the least relaxation."""
    closest_labels: tuple[str, str] = ("", "")
    """(motor, gearhead) labels of the closest pair."""
    heavier: HeavierMotor | None = None
    target_mass: float = 0.0
    """The co-design's optimal motor mass at the joint, kg."""
    static: str = ""
    """When no tried pair holds the joint's static load: the sentence saying so
    (`codesign.selection.holding.static_refusal`, as the run's check before the co-design)."""
    tolerance: float = 0.0
    """The allowance over each limit selection used (`SelectionSettings.limit_tolerance`)."""

    @property
    def needed(self) -> tuple[tuple[Check, float], ...]:
        """(check, relaxation) the closest pair needs: 0.12 = allow 12 % more."""
        if self.closest is None:
            return ()
        return tuple((m.check, m.relaxation) for m in self.closest.failing())

    def describe(self) -> str:
        """One line, e.g. "elbow_pitch: ... allow 12 % more motor speed, or a 0.3 kg heavier
        motor (...)"."""
        name = self.joint_name
        if self.static:
            head = self.static
        elif self.commonest is None or self.closest is None:
            head = f"{name}: no motor near the optimum has a compatible gearhead to check"
        else:
            motor, gearhead = self.closest_labels
            runaway = any(math.isinf(share) for _, share in self.needed)
            admit = (
                f"the closest, {motor} with {gearhead}, runs away thermally, so no higher "
                "limit admits it"
                if runaway
                else f"{_allowance(self.needed)} to admit {motor} with {gearhead}"
                f"{self._reoptimise_clause()}"
            )
            head = (
                f"{name}: all {self.pairs_tried} catalogue pairs rejected, most by "
                f"{self.commonest.value} ({self.commonest_count} of {self.pairs_tried}); {admit}"
            )
        if self.heavier is None:
            return f"{head}; no heavier motor of the chosen families passes every check"
        heavier = self.heavier
        return (
            f"{head}, or a {heavier.extra_mass:.2g} kg heavier motor than the optimum "
            f"{self.target_mass:.3g} kg ({heavier.motor.label} with {heavier.gearhead.label} "
            "passes every check)"
        )

    def _reoptimise_clause(self) -> str:
        """How to have that pair re-optimised under its ratings instead (the motion adapts),
        when the co-design's motion is all it fails on (the static load is a separate check)."""
        needs = [share for _, share in self.needed]
        if not needs or max(needs) <= self.tolerance:
            return ""
        admitting = math.ceil(100.0 * max(needs) + 1e-9) / 100.0
        return (
            f" (or have it re-optimised under its ratings, where a slower motion may fit: "
            f"SelectionSettings.limit_tolerance = {admitting:g}, now {self.tolerance:g})"
        )


def _allowance(needed: Sequence[tuple[Check, float]]) -> str:
    """E.g. "allow 12 % more motor speed and 3 % more motor power" (whole %, rounded up)."""
    parts = [f"{max(1, math.ceil(100.0 * share - 1e-9))} % more {c.value}" for c, share in needed]
    return "allow " + " and ".join(parts)


def _closest_key(rejection: Rejection, tolerance: float) -> tuple[float, int, float]:
    """Order rejected pairs by the largest relaxation they need, then by how many checks fail,
    then by the total finite relaxation."""
    if rejection.margins is None:
        return (math.inf, 0, math.inf)
    shares = [m.relaxation for m in rejection.margins.failing(tolerance)]
    finite = sum(share for share in shares if math.isfinite(share))
    return (max(shares, default=0.0), len(shares), finite)


def relaxation(
    loads: JointLoads,
    rejections: Sequence[Rejection],
    target: tuple[float, float],
    motors: Sequence[MotorRecord],
    catalogue: Catalogue,
    *,
    count: int,
    pairings: Mapping[str, Sequence[str]],
    tolerance: float,
    ambient: float,
) -> Relaxation:
    """What would admit a pair at a joint whose every pair was rejected.

    Args:
        loads: What the co-design asks of the joint.
        rejections: The joint's rejections (those with margins are the checked pairs).
        target: The co-design's (motor mass in kg, gear ratio) at the joint.
        motors: The motors selection draws from.
        catalogue: For the gearheads and maxon's compatibility lists.
        count: Gearheads per side of the target ratio, as in selection.
        pairings: Extra motor family -> gearhead family pairings.
        tolerance: Relative allowance over each limit.
        ambient: Ambient temperature of the thermal check, degC.
    """
    checked = list({(r.motor_part, r.gearhead_part): r for r in rejections if r.margins}.values())
    tally: Counter[Check] = Counter()
    for rejection in checked:
        assert rejection.margins is not None
        tally.update(m.check for m in rejection.margins.failing(tolerance))
    commonest, commonest_count = tally.most_common(1)[0] if tally else (None, 0)
    closest = min(checked, key=lambda r: _closest_key(r, tolerance), default=None)
    labels = ("", "")
    if closest is not None:
        labels = (
            catalogue.motor(closest.motor_part).label,
            catalogue.gearhead(closest.gearhead_part).label,
        )
    heavier = _lightest_heavier(
        loads, target, motors, catalogue, count=count, pairings=pairings,
        allowance=(tolerance, ambient),
    )  # fmt: skip
    return Relaxation(
        joint=loads.joint,
        joint_name=loads.joint_name,
        pairs_tried=len(checked),
        commonest=commonest,
        commonest_count=commonest_count,
        closest=closest.margins if closest is not None else None,
        closest_labels=labels,
        heavier=heavier,
        target_mass=target[0],
        tolerance=tolerance,
    )


def _lightest_heavier(
    loads: JointLoads,
    target: tuple[float, float],
    motors: Sequence[MotorRecord],
    catalogue: Catalogue,
    *,
    count: int,
    pairings: Mapping[str, Sequence[str]],
    allowance: tuple[float, float],
) -> HeavierMotor | None:
    """The lightest motor above the target mass with a nearby gearhead that passes every check."""
    mass, ratio = target
    tolerance, ambient = allowance
    heavier = sorted(
        (m for m in motors if m.mass > mass), key=lambda m: (m.mass, *motor_preference(m))
    )
    for motor in heavier:
        compatible = compatible_gearheads(catalogue, motor, pairings)
        nearest = neighbours(compatible, lambda g: g.ratio, ratio, count, lambda g: g.part_number)
        for gearhead in nearest:
            if not pair_rejections(loads, motor, gearhead, tolerance=tolerance, ambient=ambient):
                return HeavierMotor(motor, gearhead, motor.mass - mass)
    return None


def static_sentence(
    found: Relaxation, loads: JointLoads, pair: HeldPair | None, payload_mass: float
) -> Relaxation:
    """The relaxation, with the run's pre-check sentence when no tried pair (strongest: `pair`)
    holds the static load (`holding.static_refusal`): no relaxed motion limit admits one."""
    if pair is not None and pair.holds(loads.static_torque):
        return found
    sentence = static_refusal(
        loads.joint_name, loads.static_torque, loads.static_at, payload_mass, pair,
        "selection tried near the co-design's optimum",
    )  # fmt: skip
    return dataclasses.replace(found, static=sentence)
