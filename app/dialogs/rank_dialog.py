"""Ask for a rank to jump to in the selection ranking."""

from __future__ import annotations

from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.validation import Integer
from textual.widgets import Input, Label, Static


class RankDialog(ModalScreen[int | None]):
    """Returns a rank in 1..count, or None when cancelled."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "Cancel", id="rank.cancel", tooltip="Stay on this rank"),
    ]

    def __init__(self, count: int) -> None:
        super().__init__(classes="dialog-screen")
        self.count = count

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog rank-dialog"):
            yield Label(f"Jump to rank (1-{self.count})", classes="dialog-title")
            yield Input(id="rank-input", validators=[Integer(minimum=1, maximum=self.count)])
            yield Static("", id="rank-error", classes="field-error")

    @on(Input.Submitted)
    def _accept(self, event: Input.Submitted) -> None:
        if event.validation_result is not None and not event.validation_result.is_valid:
            message = "; ".join(event.validation_result.failure_descriptions)
            self.query_one("#rank-error", Static).update(f"Rank: {message}")
            return
        self.dismiss(int(event.value))

    def action_cancel(self) -> None:
        """Stay on the current rank."""
        self.dismiss(None)
