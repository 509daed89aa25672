"""Asked when a URDF is opened: write a new session for the robot beside it (as
`codesign-tui new` does), or put the robot into the current session."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Label, Static


class UrdfChoice(StrEnum):
    """What to do with an opened URDF."""

    NEW_SESSION = "new"
    INTO_SESSION = "into"


class UrdfChoiceDialog(ModalScreen[UrdfChoice | None]):
    """Returns the choice, or None (Escape) to do neither."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("s", "choose('new')", "New session", id="urdf.new", tooltip="New session"),
        Binding(
            "r", "choose('into')", "Into this session", id="urdf.into", tooltip="Swap the robot"
        ),
        Binding("escape", "choose('')", "Cancel", id="urdf.cancel", tooltip="Do neither"),
    ]

    def __init__(self, urdf: Path) -> None:
        super().__init__(classes="dialog-screen")
        self.urdf = urdf

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(f"Open the robot {self.urdf.name}", classes="dialog-title")
            yield Static(
                "New session: write a session for this robot beside its URDF, with a payload "
                "frame, the motor families that hold its joints against gravity, bounds to "
                "match and generated tasks (as `codesign-tui new`), and open it.\n"
                "Into this session: keep this session's settings with the new robot (its "
                "tasks are dropped).",
                id="urdf-choice-message",
                markup=False,
            )
            with Horizontal(classes="dialog-buttons"):
                yield Button("New session (s)", variant="primary", id="urdf-new")
                yield Button("Into this session (r)", id="urdf-into")
                yield Button("Cancel", id="urdf-cancel")

    def on_mount(self) -> None:
        self.query_one("#urdf-new", Button).focus()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        choice = {"urdf-new": "new", "urdf-into": "into"}.get(event.button.id or "", "")
        self.action_choose(choice)

    def action_choose(self, choice: str) -> None:
        """Close with `choice` ("": cancelled)."""
        self.dismiss(UrdfChoice(choice) if choice else None)
