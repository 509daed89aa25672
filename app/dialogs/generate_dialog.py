"""Ask how many random tasks to generate, and with which seed."""

from __future__ import annotations

from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.validation import Integer
from textual.widgets import Button, Input, Label, Static

from sessions import GeneratedTasks


class GenerateDialog(ModalScreen[GeneratedTasks | None]):
    """Returns the generator settings (count >= 1, seed >= 0), or None when cancelled."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "Cancel", id="generate.cancel", tooltip="Keep the tasks"),
    ]

    def __init__(self, current: GeneratedTasks | None) -> None:
        super().__init__(classes="dialog-screen")
        self.current = current or GeneratedTasks(count=10)

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog generate-dialog"):
            yield Label("Generate random tasks", classes="dialog-title")
            yield Static(
                "Start and end drawn uniformly inside the joint limits; target = FK(end).",
                classes="hint",
            )
            with Horizontal(classes="field"):
                yield Label("Number of tasks", classes="field-label")
                yield Input(
                    str(self.current.count),
                    id="generate-count",
                    classes="field-input",
                    validators=[Integer(minimum=1, maximum=10000)],
                )
            with Horizontal(classes="field"):
                yield Label("Seed", classes="field-label")
                yield Input(
                    str(self.current.seed),
                    id="generate-seed",
                    classes="field-input",
                    validators=[Integer(minimum=0)],
                )
            yield Static("", id="generate-error", classes="field-error")
            with Horizontal(classes="dialog-buttons"):
                yield Button("Generate", variant="primary", id="generate-ok")
                yield Button("Cancel", id="generate-cancel")

    def on_mount(self) -> None:
        self.query_one("#generate-count", Input).focus()

    @on(Input.Submitted)
    @on(Button.Pressed, "#generate-ok")
    def _accept(self) -> None:
        count = self.query_one("#generate-count", Input)
        seed = self.query_one("#generate-seed", Input)
        for field, name in ((count, "Number of tasks"), (seed, "Seed")):
            result = field.validate(field.value)
            if result is not None and not result.is_valid:
                message = "; ".join(result.failure_descriptions)
                self.query_one("#generate-error", Static).update(f"{name}: {message}")
                return
        self.dismiss(
            GeneratedTasks(count=int(count.value), seed=int(seed.value), space=self.current.space)
        )

    @on(Button.Pressed, "#generate-cancel")
    def action_cancel(self) -> None:
        """Keep the current tasks."""
        self.dismiss(None)
