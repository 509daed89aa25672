"""A modal that asks before something that loses work: `y`/Enter on the action, `n`/Escape keeps."""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Label, Static


class ConfirmDialog(ModalScreen[bool]):
    """Asks one question; dismisses with True for the (destructive) action, False to keep.

    `reword` (optional) gives the current (title, message): `refresh_question` re-asks with it,
    for a question whose subject can change while it is open (a run ending behind a quit).
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("y", "answer(True)", "Yes", id="confirm.yes", tooltip="Do it"),
        Binding("n,escape", "answer(False)", "No", id="confirm.no", tooltip="Keep things as is"),
    ]

    def __init__(
        self,
        title: str,
        message: str,
        action: str,
        *,
        reword: Callable[[], tuple[str, str]] | None = None,
    ) -> None:
        super().__init__(classes="dialog-screen")
        self.title_text, self.message, self.action_label = title, message, action
        self.reword = reword

    @classmethod
    def asking(cls, question: Callable[[], tuple[str, str]], action: str) -> ConfirmDialog:
        """A dialog worded by `question` now and on each `refresh_question`."""
        return cls(*question(), action, reword=question)

    def refresh_question(self) -> None:
        """Reword the question from `reword` (nothing without one)."""
        if self.reword is None:
            return
        self.title_text, self.message = self.reword()
        if self.is_mounted:
            self.query_one("#confirm-title", Label).update(self.title_text)
            self.query_one("#confirm-message", Static).update(self.message)

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog error-dialog"):
            yield Label(self.title_text, classes="dialog-title", id="confirm-title")
            yield Static(self.message, id="confirm-message", markup=False)
            with Horizontal(classes="dialog-buttons"):
                yield Button(f"{self.action_label} (y)", variant="error", id="confirm-yes")
                yield Button("Keep (n)", variant="primary", id="confirm-no")

    def on_mount(self) -> None:
        self.query_one("#confirm-no", Button).focus()  # the safe answer is the default

    def on_button_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.dismiss(event.button.id == "confirm-yes")

    def action_answer(self, answer: bool) -> None:
        """Close with `answer`."""
        self.dismiss(answer)
