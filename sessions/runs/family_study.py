"""The family study: one co-design per motor family group, so a user sees which line suits a robot.

Point ``i`` co-designs the session with the actuation model fitted on group `FAMILY_GROUPS[i]`
and its selection drawing from the same group. A linear fit holds only over the masses it was
fitted on, and some lines' fits turn non-positive at small masses, so the point's motor-mass
bounds are the session's clipped to the group's fitted mass range and kept above the mass where
a fit crosses zero (`group_bounds`); the initial motor mass is clipped into them. The table says
which bounds each point used.
"""

from __future__ import annotations

import dataclasses
import math

from catalogues.families import STUDY_GROUPS
from catalogues.fits import MotorFits
from codesign.errors import TaskError
from sessions.runs.session_catalogue import session_catalogue
from sessions.spec import SessionSpec

FAMILY_GROUPS: tuple[str, ...] = (*STUDY_GROUPS, "brushless GP", "brushed GP")
"""The groups the study co-designs, in table order: every line that can be selected (its motors
pair with GP gearheads), then all brushless and all brushed such lines together."""

ZERO_MARGIN = 1.05
"""Lower motor-mass bound at least this factor above the mass where a fit crosses zero."""


def group_bounds(fits: MotorFits, bounds: tuple[float, float]) -> tuple[float, float]:
    """The session's motor-mass bounds (kg) within the group's fitted range, above its zeros.

    Raises:
        TaskError: The group's fitted masses do not overlap the session's bounds.
    """
    low, high = fits.mass_range
    zeros = [
        fit.zero_mass
        for fit in fits.fits
        if fit.slope > 0.0 and math.isfinite(fit.zero_mass) and fit.zero_mass > 0.0
    ]
    floor = max(zeros, default=0.0) * ZERO_MARGIN
    chosen = (max(bounds[0], low, floor), min(bounds[1], high))
    if chosen[0] >= chosen[1]:
        raise TaskError(
            f"the fitted motor masses {low:.3g}-{high:.3g} kg (positive above {floor:.3g} kg) "
            f"do not overlap design.motor_mass_bounds {list(bounds)}",
            hint="widen design.motor_mass_bounds, or leave this group out",
        )
    return chosen


def family_study_spec(spec: SessionSpec, index: int) -> SessionSpec:
    """The session point `index` of the family study solves (see the module doc).

    Raises:
        TaskError: The index names no group, or the group's masses miss the session's bounds.
        CatalogueError: The group has no family in the session's catalogue.
    """
    if not 0 <= index < len(FAMILY_GROUPS):
        raise TaskError(
            f"family study: no group number {index}",
            hint=f"groups 0-{len(FAMILY_GROUPS) - 1}: {', '.join(FAMILY_GROUPS)}",
        )
    group = FAMILY_GROUPS[index]
    catalogue_spec = dataclasses.replace(
        spec.catalogue, motor_families=(group,), selection_families=()
    )
    grouped = dataclasses.replace(spec, catalogue=catalogue_spec)
    _, actuation = session_catalogue(grouped)
    low, high = group_bounds(actuation.fits, tuple(spec.design.motor_mass_bounds))
    masses = spec.design.initial_motor_mass
    clipped = (
        tuple(min(max(m, low), high) for m in masses)
        if isinstance(masses, tuple)
        else min(max(masses, low), high)
    )
    design = dataclasses.replace(
        spec.design, motor_mass_bounds=(low, high), initial_motor_mass=clipped
    )
    return dataclasses.replace(grouped, design=design)
