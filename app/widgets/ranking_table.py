"""The Selection master table: rank, total cost, its difference to rank 1, the pairs
re-optimised under their ratings, and the parts per joint.

The parts take one column per joint ("597974/223081", 13 characters each) while that fits the
view; past it (at 80 columns from 4 joints on) they condense into one column naming only
what differs from rank 1 ("J4 m339287": joint 4's motor; "J2 g223087": its gearhead), so the
table never scrolls sideways and ranks that differ in one part still read apart. The detail
pane below lists every part of the highlighted rank in full.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from app.widgets.candidate_detail import REOPTIMISED, joint_name
from codesign.numbers import fixed
from codesign.selection.candidates import Candidate

CELL_PADDING = 1
"""DataTable's default padding each side of a cell, characters."""
PARTS_VS_BEST = "Parts vs rank 1"


@dataclass(frozen=True, slots=True)
class RankingTable:
    """The master table's column labels and rows, and whether the parts were condensed."""

    columns: list[str]
    rows: list[list[str]]
    condensed: bool


def reoptimised_text(candidate: Candidate) -> str | None:
    """How many of `candidate`'s pairs were re-optimised under their ratings ("-" when none;
    a count keeps the table narrow, the detail pane names them), or None when the selection
    does not record it."""
    if not hasattr(candidate, REOPTIMISED):
        return None
    reasons = getattr(candidate, REOPTIMISED, ()) or ()
    joints = dict.fromkeys(str(reason).split(":", 1)[0] for reason in reasons)
    return str(len(joints)) if joints else "-"


def table_width(columns: Sequence[str], rows: Sequence[Sequence[str]]) -> int:
    """Characters the DataTable needs for `columns` and `rows` (cells and their padding)."""
    return sum(
        max(len(label), *(len(row[i]) for row in rows)) + 2 * CELL_PADDING
        for i, label in enumerate(columns)
    )


def parts_against(candidate: Candidate, best: Candidate, room: int) -> str:
    """What `candidate`'s parts change from `best`'s, per joint, in at most `room` characters:
    "J4 m339287" (motor), "J2 g223087" (gearhead), "J5 339287/203117" (both); ", +2" ends a
    list cut short. "-" for `best` itself."""
    if candidate is best:
        return "-"
    changes = []
    for own, reference in zip(candidate.parts, best.parts, strict=True):
        motor = own.motor.part_number != reference.motor.part_number
        gearhead = own.gearhead.part_number != reference.gearhead.part_number
        label = f"J{own.joint + 1} "
        if motor and gearhead:
            changes.append(f"{label}{own.motor.part_number}/{own.gearhead.part_number}")
        elif motor:
            changes.append(f"{label}m{own.motor.part_number}")
        elif gearhead:
            changes.append(f"{label}g{own.gearhead.part_number}")
    if not changes:
        return "same parts"
    text = ", ".join(changes)
    for shown in range(len(changes) - 1, 0, -1):
        if len(text) <= room:
            break
        text = ", ".join(changes[:shown]) + f", +{len(changes) - shown}"
    return text


def parts_legend(joint_names: Sequence[str], candidate: Candidate) -> str:
    """The line under a condensed table saying how to read its parts column."""
    joints = ", ".join(
        f"J{part.joint + 1} {joint_name(part.joint, joint_names)}" for part in candidate.parts
    )
    return (
        f"{PARTS_VS_BEST}: the joints whose parts differ, m motor / g gearhead part number "
        f"(both: motor/gearhead); {joints}. Every part of the highlighted rank is below."
    )


def ranking_table(
    candidates: Sequence[Candidate], joint_names: Sequence[str], room: int
) -> RankingTable:
    """The table for `candidates` (ranked, best first) in at most `room` characters when the
    parts can be condensed to fit (see the module's docstring)."""
    best = candidates[0]
    heads = []
    for index, candidate in enumerate(candidates):
        rank = candidate.rank if candidate.rank is not None else index + 1
        difference = candidate.total_cost - best.total_cost
        heads.append(
            [
                str(rank),
                fixed(candidate.total_cost, 4),
                "-" if candidate is best else f"+{fixed(difference, 3)}",
            ]
        )
    rated = any(reoptimised_text(candidate) is not None for candidate in candidates)
    tails = [[reoptimised_text(c) or "-"] if rated else [] for c in candidates]
    head_labels = ["Rank", "Cost", "Δ rank 1"]
    tail_labels = ["Rated"] if rated else []  # pairs re-optimised under their own ratings
    joints = [joint_name(part.joint, joint_names) for part in best.parts]
    columns = [*head_labels, *joints, *tail_labels]
    rows = [
        [*head, *(f"{m}/{g}" for m, g in candidate.part_numbers), *tail]
        for head, candidate, tail in zip(heads, candidates, tails, strict=True)
    ]
    if table_width(columns, rows) <= room:
        return RankingTable(columns, rows, condensed=False)
    columns = [*head_labels, *tail_labels]
    rows = [[*head, *tail] for head, tail in zip(heads, tails, strict=True)]
    left = room - table_width(columns, rows) - 2 * CELL_PADDING
    parts = [
        parts_against(candidate, best, max(left, len(PARTS_VS_BEST))) for candidate in candidates
    ]
    return RankingTable(
        [*columns, PARTS_VS_BEST],
        [[*row, cell] for row, cell in zip(rows, parts, strict=True)],
        condensed=True,
    )
