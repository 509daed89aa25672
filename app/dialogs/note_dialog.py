"""Ask for a stored run's name or note (History's Note column)."""

from __future__ import annotations

from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label, Static

NOTE_LIMIT = 200
"""Characters a note keeps (the History table shows its start)."""


class NoteDialog(ModalScreen[str | None]):
    """Returns the new note ("" clears it), or None when cancelled."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "Cancel", id="note.cancel", tooltip="Keep the note as is"),
    ]

    def __init__(self, run_id: int, note: str) -> None:
        super().__init__(classes="dialog-screen")
        self.run_id, self.note = run_id, note

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog note-dialog"):
            yield Label(f"Name or note for run {self.run_id}", classes="dialog-title")
            yield Input(self.note, id="note-input", placeholder="e.g. heavier payload")
            yield Static(
                "Enter keeps it (empty: no note), Escape cancels", id="note-help", markup=False
            )
            yield Static("", id="note-error", classes="field-error", markup=False)

    @on(Input.Submitted)
    def _accept(self, event: Input.Submitted) -> None:
        text = " ".join(event.value.split())
        if len(text) > NOTE_LIMIT:
            self.query_one("#note-error", Static).update(
                f"Note: {len(text)} characters, at most {NOTE_LIMIT}"
            )
            return
        self.dismiss(text)

    def action_cancel(self) -> None:
        """Close without changing the note."""
        self.dismiss(None)
