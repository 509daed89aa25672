"""One ranked catalogue design as text that wraps: per joint its motor and gearhead with part
numbers, ratio, masses and ratings; and the rejected combinations with their whole reasons.

Tables of parts were wider than 80 columns (motor and gearhead names run to 60 characters),
so ranks that differ only in a gearhead looked identical behind a horizontal scroll.
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.console import Group, RenderableType
from rich.table import Table
from rich.text import Text

from app.formatting import number
from app.widgets.stored_run_view import reason_kind
from codesign.selection.candidates import Candidate
from codesign.selection.feasibility import Rejection


def _grid(fixed_columns: int) -> Table:
    """`fixed_columns` short columns, then text that wraps under itself (a hanging indent)."""
    grid = Table.grid(padding=(0, 1), expand=True)
    for _ in range(fixed_columns):
        grid.add_column(no_wrap=True)
    grid.add_column(ratio=1, overflow="fold")
    return grid


def joint_name(joint: int, names: Sequence[str]) -> str:
    """The joint's name (its index when the robot does not name it)."""
    return names[joint] if 0 <= joint < len(names) else str(joint)


def candidate_detail(candidate: Candidate, joint_names: Sequence[str]) -> RenderableType:
    """Per joint: a heading with ratio and mass, then the motor and gearhead lines."""
    blocks: list[RenderableType] = []
    for part in candidate.parts:
        motor, gearhead = part.motor, part.gearhead
        heading = Text(joint_name(part.joint, joint_names), style="bold")
        heading.append(
            f"   ratio {number(gearhead.ratio, 4)}:1   motor + gearhead {part.mass:.3f} kg"
        )
        grid = _grid(2)
        grid.add_row(
            "  motor",
            f"{motor.mass:.3f} kg",
            f"{motor.part_number} {motor.name}; K_m {number(motor.motor_constant, 3)} N·m/√W, "
            f"nominal torque {number(motor.nominal_torque, 3)} N·m",
        )
        grid.add_row(
            "  gearhead", f"{gearhead.mass:.3f} kg", f"{gearhead.part_number} {gearhead.name}"
        )
        blocks.extend((heading, grid))
    for reason in getattr(candidate, REOPTIMISED, ()) or ():
        blocks.append(Text(f"  re-optimised under its ratings: {reason}"))
    return Group(*blocks)


def rejections_detail(rejections: Sequence[Rejection]) -> RenderableType:
    """The rejected motors and pairs grouped by the check that rejected them (most first): a
    heading with the count, then one wrapped line per pair with its whole reason."""
    if not rejections:
        return Text("none", style="dim")
    groups: dict[str, list[Rejection]] = {}
    for rejection in rejections:
        groups.setdefault(reason_kind(rejection.reason), []).append(rejection)
    blocks: list[RenderableType] = []
    for kind, members in sorted(groups.items(), key=lambda item: -len(item[1])):
        blocks.append(Text(f"{kind} ({len(members)})", style="bold"))
        grid = _grid(1)
        for rejection in members:
            parts = rejection.motor_part + (
                f" + {rejection.gearhead_part}" if rejection.gearhead_part else ""
            )
            grid.add_row(f"  • {parts}", rejection.reason)
        blocks.append(grid)
    return Group(*blocks)


REOPTIMISED = "reoptimised_under_ratings"
"""The candidate's field giving, per pair re-optimised under its ratings, the limit it exceeded
("joint: ..." sentences); the column shows only when the selection result carries the field."""
