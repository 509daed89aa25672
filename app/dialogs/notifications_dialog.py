"""Every notification of this app session, newest first (toasts show at most two at a time and
none over a dialog; the rest are read here)."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Label, Static


@dataclass(frozen=True, slots=True)
class LoggedNotification:
    """One notification as it was raised."""

    at: datetime
    severity: str
    message: str
    shown: bool
    """Whether it was shown as a toast (not while a dialog was open)."""


MARKS = {"information": " ", "warning": "!", "error": "✗"}


def notifications_text(log: list[LoggedNotification]) -> str:
    """The log as lines, newest first: time, a severity mark, the message."""
    if not log:
        return "No notifications yet."
    return "\n".join(
        f"{item.at:%H:%M:%S} {MARKS.get(item.severity, ' ')} {item.message}"
        + ("" if item.shown else "  (during a dialog)")
        for item in reversed(log)
    )


class NotificationsDialog(ModalScreen[None]):
    """Lists the app's notifications; Escape or Enter closes it."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding(
            "escape,enter", "close", "Close", id="notifications.close", tooltip="Close the log"
        ),
    ]

    def __init__(self, log: list[LoggedNotification]) -> None:
        super().__init__(classes="dialog-screen")
        self.log = list(log)

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog notifications-dialog"):
            yield Label(f"Notifications ({len(self.log)}), newest first", classes="dialog-title")
            with VerticalScroll(id="notifications-body"):
                yield Static(notifications_text(self.log), id="notifications-text", markup=False)

    def action_close(self) -> None:
        """Close the log."""
        self.dismiss(None)
