"""Undo and redo of session edits, as whole-session snapshots.

A `SessionSpec` is a small frozen value, so each step keeps the session (and its loaded robot,
which a robot edit replaces) as it was before the edit, with a few words saying what the edit
was. Consecutive edits of one settings field (typing "25" is two edits, "2" then "25") merge
into one step, as editors merge a run of typing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from codesign.model.robot import RobotModel
from sessions.spec import SessionSpec

UNDO_LIMIT = 200
"""Steps kept; the oldest go first."""


@dataclass(frozen=True, slots=True, eq=False)
class Snapshot:
    """The session as it was at one step, and the edit that left it."""

    spec: SessionSpec
    robot: RobotModel | None
    edit: str
    """What the edit did, for the user (e.g. "delete task 3", "w_t")."""


@dataclass(slots=True)
class EditHistory:
    """The undo and redo stacks of one open session."""

    undo_steps: list[Snapshot] = field(default_factory=list)
    redo_steps: list[Snapshot] = field(default_factory=list)
    merging: str | None = None
    """The edit the next one of the same kind merges into (None: a new step)."""

    def record(self, before: Snapshot, *, merge: bool = False) -> None:
        """An edit is about to leave `before`; `merge`: a run of typing into one field."""
        self.redo_steps.clear()
        if merge and self.merging == before.edit and self.undo_steps:
            return  # the step before the run of typing stays the one to go back to
        self.undo_steps.append(before)
        del self.undo_steps[:-UNDO_LIMIT]
        self.merging = before.edit if merge else None

    def undo(self, current: Snapshot) -> Snapshot | None:
        """The step to go back to (None: nothing to undo); `current` becomes redoable."""
        self.merging = None
        if not self.undo_steps:
            return None
        step = self.undo_steps.pop()
        self.redo_steps.append(Snapshot(current.spec, current.robot, step.edit))
        return step

    def redo(self, current: Snapshot) -> Snapshot | None:
        """The step undone last (None: nothing to redo); `current` becomes undoable."""
        self.merging = None
        if not self.redo_steps:
            return None
        step = self.redo_steps.pop()
        self.undo_steps.append(Snapshot(current.spec, current.robot, step.edit))
        return step

    def clear(self) -> None:
        """Another session was opened: its edits start afresh."""
        self.undo_steps.clear()
        self.redo_steps.clear()
        self.merging = None
