"""Pick the payload frame from the robot's links (leaf links first)."""

from __future__ import annotations

from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Label, OptionList, Static


class FrameDialog(ModalScreen[str | None]):
    """Returns the chosen frame name, or None when cancelled.

    Args:
        frames: Candidate frames in the order to show them
            (`codesign.model.robot.frame_candidates`).
        current: The session's payload frame; the list starts on it (else on the first).
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "Cancel", id="frame.cancel", tooltip="Keep the payload frame"),
    ]

    def __init__(self, frames: tuple[str, ...], current: str) -> None:
        super().__init__(classes="dialog-screen")
        self.frames, self.current = frames, current

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog frame-dialog"):
            yield Label("Payload frame", classes="dialog-title")
            yield Static(
                "The payload mass sits at this link; its position is the task target point. "
                "Leaf links (tool flanges, end effectors) come first.",
                markup=False,
            )
            yield OptionList(*self.frames, id="frame-list")

    def on_mount(self) -> None:
        options = self.query_one("#frame-list", OptionList)
        if self.frames:
            current = self.frames.index(self.current) if self.current in self.frames else 0
            options.highlighted = current
        options.focus()

    @on(OptionList.OptionSelected, "#frame-list")
    def _chosen(self, event: OptionList.OptionSelected) -> None:
        event.stop()
        self.dismiss(self.frames[event.option_index])

    def action_cancel(self) -> None:
        """Keep the current payload frame."""
        self.dismiss(None)
