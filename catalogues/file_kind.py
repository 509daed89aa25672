"""Tell a motor catalogue file from a gearhead file by the columns its header names.

A user's extra file is not declared as one kind or the other; the columns that only one kind
has decide it (`catalogues/FORMAT.md`, "Which kind a file is"). Every error a file then raises
for its header says which kind it was taken for and why, so a file read as the wrong kind is
recognisable as such.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from catalogues.errors import CatalogueError

EXAMPLES = 3
"""Columns a message names per kind before it says "and N more"."""


class FileKind(StrEnum):
    """What a catalogue file lists."""

    MOTOR = "motor"
    GEARHEAD = "gearhead"


@dataclass(frozen=True, slots=True)
class KindDecision:
    """The kind a file is read as, and the reason, for the messages about it."""

    kind: FileKind
    reason: str
    """E.g. ``"it has gearhead column(s) stages, max_efficiency_pct"`` or ``"listed as one"``."""

    @property
    def description(self) -> str:
        """``taken as a gearhead file (it has gearhead column(s) ...)``."""
        return f"taken as a {self.kind} file ({self.reason})"


def declared(kind: FileKind) -> KindDecision:
    """The decision for a file its caller passed as `kind` (e.g. ``motor_files=[...]``)."""
    return KindDecision(kind, "listed as one")


def decide_kind(
    path: Path,
    header: Sequence[str],
    motor_only: Collection[str],
    gearhead_only: Collection[str],
) -> KindDecision:
    """The kind whose own columns the header names more of.

    Args:
        path: The file, for the error message.
        header: Its column names.
        motor_only: Columns only a motor file has (required or optional).
        gearhead_only: Columns only a gearhead file has.

    Raises:
        CatalogueError: The header names none of either kind's columns, or as many of each.
    """
    motor = [name for name in header if name in motor_only]
    gearhead = [name for name in header if name in gearhead_only]
    if len(motor) > len(gearhead):
        return KindDecision(FileKind.MOTOR, f"it has motor column(s) {_some(motor)}")
    if len(gearhead) > len(motor):
        return KindDecision(FileKind.GEARHEAD, f"it has gearhead column(s) {_some(gearhead)}")
    if not motor:
        raise CatalogueError(
            f"{path}: row 1 (header) names no motor column (e.g. {_some(motor_only, more=False)})"
            f" and no gearhead column (e.g. {_some(gearhead_only, more=False)}): neither a motor"
            " nor a gearhead file",
            hint="see catalogues/FORMAT.md for the columns of each kind",
        )
    raise CatalogueError(
        f"{path}: row 1 (header) names as many motor columns ({_some(motor)}) as gearhead "
        f"columns ({_some(gearhead)}): cannot tell whether it is a motor or a gearhead file",
        hint="keep motors and gearheads in separate files (catalogues/FORMAT.md)",
    )


def _some(columns: Collection[str], *, more: bool = True) -> str:
    """The first `EXAMPLES` column names, then how many more there are."""
    shown = list(columns)[:EXAMPLES]
    rest = len(columns) - len(shown)
    return ", ".join(shown) + (f" and {rest} more" if more and rest else "")
