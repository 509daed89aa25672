"""Catalogue neighbours of a continuous design: the parts selection tries at each joint.

Component selection (paper Sec. III-C) looks at the catalogue parts nearest to the optimal motor
mass and gear ratio of each joint: motors at the k masses just below and above the optimum, each
with its k compatible gearheads just below and above the optimal ratio. Pairs the co-design
trajectories overload by more than the margin, or that cannot hold the static load, are dropped
(`codesign.selection.feasibility`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

from catalogues.friction import FrictionModel
from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from codesign.errors import CatalogueError
from codesign.model.actuation import ActuatorParameters, discrete_actuator
from codesign.selection.feasibility import Rejection, screen_pair
from codesign.selection.loads import JointLoads
from codesign.selection.margins import DEFAULT_AMBIENT_TEMPERATURE

_T = TypeVar("_T")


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
    paired = catalogue.gearheads_in_families(families) if families else ()
    listed = catalogue.gearheads_for(motor.part_number)
    return tuple(g for g in dict.fromkeys((*listed, *paired)) if modellable(g))


def _no_gearhead_reason(loads: JointLoads, motor: MotorRecord) -> str:
    return (
        f"{loads.joint_name}: {motor.label} has no candidates: the catalogue lists no "
        f"compatible gearhead with full data and no extra pairing covers family "
        f"'{motor.family}' (add one to SelectionSettings.extra_pairings; the paper paired "
        "EC 90 flat with GP 52 C)"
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
    ambient: float = DEFAULT_AMBIENT_TEMPERATURE,
    extra: Sequence[tuple[MotorRecord, GearheadRecord]] = (),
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
        ambient: Ambient temperature of the thermal check, degC.
        extra: Pairs screened beside the neighbours (a design that holds the static load when
            none near the optimum does, `codesign.selection.holding.holding_design`).
    """
    motor_mass, gear_ratio = target
    options: list[tuple[JointParts, ActuatorParameters]] = []
    rejections: list[Rejection] = []
    for level in mass_levels(motors, motor_mass, count):
        for motor in level:
            found, dropped = _motor_options(
                loads, motor, gear_ratio, catalogue, friction, count, pairings,
                (tolerance, ambient),
            )  # fmt: skip
            rejections += dropped
            if found:
                options += found
                break
    near = {(parts.motor.part_number, parts.gearhead.part_number) for parts, _ in options}
    for motor, gearhead in extra:
        if (motor.part_number, gearhead.part_number) in near:
            continue
        option, dropped = _pair_option(loads, motor, gearhead, friction, (tolerance, ambient))
        rejections += dropped
        options += [option] if option is not None else []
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
    allowance: tuple[float, float],
) -> tuple[list[tuple[JointParts, ActuatorParameters]], list[Rejection]]:
    """Feasible pairs of one motor with its gearheads nearest to `gear_ratio`.

    `allowance` is (relative tolerance over each limit, ambient temperature in degC).
    """
    compatible = compatible_gearheads(catalogue, motor, pairings)
    if not compatible:
        return [], [
            Rejection(loads.joint, motor.part_number, "", _no_gearhead_reason(loads, motor))
        ]
    options, rejections = [], []
    for gearhead in neighbours(
        compatible, lambda g: g.ratio, gear_ratio, count, gearhead_preference
    ):
        option, dropped = _pair_option(loads, motor, gearhead, friction, allowance)
        rejections += dropped
        options += [option] if option is not None else []
    return options, rejections


def _pair_option(
    loads: JointLoads,
    motor: MotorRecord,
    gearhead: GearheadRecord,
    friction: FrictionModel,
    allowance: tuple[float, float],
) -> tuple[tuple[JointParts, ActuatorParameters] | None, tuple[Rejection, ...]]:
    """The pair as an option, or the reasons it is not one."""
    tolerance, ambient = allowance
    dropped, _ = screen_pair(loads, motor, gearhead, tolerance=tolerance, ambient=ambient)
    if dropped:
        return None, dropped
    try:
        actuator = discrete_actuator(motor, gearhead, friction)
    except CatalogueError as error:
        reason = f"{loads.joint_name}: {error.message}"
        return None, (Rejection(loads.joint, motor.part_number, gearhead.part_number, reason),)
    return (JointParts(loads.joint, motor, gearhead), actuator), ()
