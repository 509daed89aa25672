"""Which motors of the chosen families can be selected at all: those with a compatible gearhead.

Selection across maxon's lines meets motors that no gearhead of the catalogue fits: the
configurable DCX, DC-max and ECX SPEED motors (maxon combines them only with its configurable
GPX gearheads, which the bundled GP file does not hold), and a few fixed-number motors maxon lists
with no GP gearhead (EC 14 flat, RE 65; EC 90 flat unless paired as in the paper). They are left
out before the neighbours by mass are chosen, so the mass levels around the optimum are levels of
motors that can be built; those that would have been neighbours are reported as rejections, one
per joint, family and mass.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import groupby

from catalogues.families import is_configurable
from catalogues.records import Catalogue, MotorRecord
from codesign.selection.feasibility import Rejection
from codesign.selection.loads import JointLoads
from codesign.selection.options import compatible_gearheads, mass_levels


def unpairable_reason(motor: MotorRecord) -> str:
    """Why `motor` has no gearhead in the catalogue, and what would give it one."""
    if is_configurable(motor.family):
        return (
            f"{motor.family} is a configurable line: maxon pairs it only with configurable GPX "
            "gearheads, which the catalogue's GP file does not hold (add a gearhead file with "
            "the GPX parts and their compatible_ec_flat_motors_in_source, catalogues/FORMAT.md)"
        )
    return (
        f"maxon lists no GP gearhead with full data for {motor.family} (pair a gearhead family "
        "in SelectionSettings.extra_pairings, as the paper paired EC 90 flat with GP 52 C)"
    )


def split_pairable(
    catalogue: Catalogue, motors: Sequence[MotorRecord], pairings: Mapping[str, Sequence[str]]
) -> tuple[tuple[MotorRecord, ...], tuple[MotorRecord, ...]]:
    """(motors with at least one modellable compatible gearhead, the others), in input order."""
    has_gearhead = {
        motor.part_number: bool(compatible_gearheads(catalogue, motor, pairings))
        for motor in motors
    }
    pairable = tuple(m for m in motors if has_gearhead[m.part_number])
    return pairable, tuple(m for m in motors if not has_gearhead[m.part_number])


def unpairable_rejections(
    loads: JointLoads,
    motor_mass: float,
    motors: Sequence[MotorRecord],
    unpairable: Sequence[MotorRecord],
    count: int,
) -> tuple[Rejection, ...]:
    """The unpairable motors at the `count` mass levels each side of `motor_mass` (kg) among all
    `motors`: one rejection per family and mass, naming how many motors it stands for."""
    left_out = {m.part_number for m in unpairable}
    nearby = [m for level in mass_levels(motors, motor_mass, count) for m in level]
    near_unpairable = sorted(
        (m for m in nearby if m.part_number in left_out), key=lambda m: (m.mass, m.family)
    )
    rejections = []
    for (mass, _), group in groupby(near_unpairable, key=lambda m: (m.mass, m.family)):
        members = list(group)
        first = members[0]
        more = f" and {len(members) - 1} more of its family at this mass" if members[1:] else ""
        rejections.append(
            Rejection(
                loads.joint,
                first.part_number,
                "",
                f"{loads.joint_name}: {first.label}{more} ({mass:.3g} kg, a neighbour of the "
                f"optimum {motor_mass:.3g} kg) cannot be selected: {unpairable_reason(first)}",
            )
        )
    return tuple(rejections)
