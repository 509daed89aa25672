"""What each motor family and family group of a catalogue holds: rows, windings, GP-compatible
motors and masses, for `codesign-tui catalogue families` and for choosing families."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from catalogues.families import WIDE_GROUPS, group_names, in_group, line_of
from catalogues.fits import distinct_windings
from catalogues.records import Catalogue, MotorRecord


@dataclass(frozen=True, slots=True)
class FamilySummary:
    """One motor family, or one group of families, of a catalogue."""

    name: str
    """Family name, or group name."""
    line: str
    """Product line (`catalogues.families.LINES`); ``""`` for a family of no known line or a
    wide group."""
    kind: str
    """``brushless``, ``brushed``, ``brushless, configurable`` ...; ``""`` when unknown."""
    families: int
    """Families in it (1 for a family)."""
    rows: int
    """Catalogue rows, integrated-electronics motors included."""
    windings: int
    """Distinct windings among the bare rows with a mass (what a regression counts)."""
    with_gearhead: int
    """Motors with at least one compatible gearhead in the catalogue."""
    mass_min: float
    """Lightest motor, kg (NaN when no row has a mass)."""
    mass_max: float
    """Heaviest motor, kg."""
    default: bool
    """Used when a session names no family (`Catalogue.default_families`)."""
    description: str = ""


def _kind(motor_family: str) -> str:
    line = line_of(motor_family)
    if line is None:
        return ""
    kind = "brushless" if line.brushless else "brushed"
    return f"{kind}, configurable" if line.configurable else kind


def _summary(
    catalogue: Catalogue,
    name: str,
    motors: Sequence[MotorRecord],
    *,
    line: str,
    kind: str,
    families: int,
    description: str = "",
) -> FamilySummary:
    masses = [m.mass for m in motors if math.isfinite(m.mass)]
    fitted = distinct_windings(
        m for m in motors if math.isfinite(m.mass) and not m.integrated_electronics
    )
    default = catalogue.default_families
    return FamilySummary(
        name=name,
        line=line,
        kind=kind,
        families=families,
        rows=len(motors),
        windings=len(fitted),
        with_gearhead=sum(
            1 for m in motors if m.part_number and catalogue.gearheads_for(m.part_number)
        ),
        mass_min=min(masses, default=math.nan),
        mass_max=max(masses, default=math.nan),
        default=default is None or all(m.family in default for m in motors),
        description=description,
    )


def family_summaries(catalogue: Catalogue) -> tuple[FamilySummary, ...]:
    """One summary per family, grouped by line (lines in `LINES` order, unknown lines last)."""
    order = {name: index for index, name in enumerate(group_names())}
    families = sorted(
        catalogue.motor_families,
        key=lambda f: (order.get(getattr(line_of(f), "name", ""), len(order)), f),
    )
    return tuple(
        _summary(
            catalogue,
            family,
            catalogue.filter_motors([family], bare_only=False),
            line=getattr(line_of(family), "name", ""),
            kind=_kind(family),
            families=1,
        )
        for family in families
    )


def group_summaries(catalogue: Catalogue) -> tuple[FamilySummary, ...]:
    """One summary per group name that has a family in the catalogue."""
    summaries = []
    for group in group_names():
        members = [f for f in catalogue.motor_families if in_group(f, group)]
        if not members:
            continue
        line = line_of(members[0])
        is_line = group not in WIDE_GROUPS
        summaries.append(
            _summary(
                catalogue,
                group,
                catalogue.filter_motors([group], bare_only=False),
                line=group if is_line else "",
                kind=_kind(members[0]) if is_line else "",
                families=len(members),
                description=line.description if is_line and line else WIDE_GROUPS.get(group, ""),
            )
        )
    return tuple(summaries)
