"""Add or edit one task (start configuration, start velocity, target, weight), checked inline."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, Static

from app.formatting import parse_vector, vector
from codesign.errors import CodesignError
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, validate_tasks
from sessions import ListedTask


class TaskDialog(ModalScreen[ListedTask | None]):
    """Returns the edited task, or None when cancelled; refuses a task the engine rejects."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "Cancel", id="task.cancel", tooltip="Discard this edit"),
    ]

    def __init__(self, title: str, robot: RobotModel, task: ListedTask) -> None:
        super().__init__(classes="dialog-screen")
        self.title_text, self.robot_model, self.initial_task = title, robot, task

    def compose(self) -> ComposeResult:
        limits = ", ".join(
            f"{name} [{lo:.2f}, {hi:.2f}]"
            for name, lo, hi in zip(
                self.robot_model.joint_names,
                self.robot_model.q_min,
                self.robot_model.q_max,
                strict=True,
            )
        )
        with Vertical(classes="dialog task-dialog"):
            yield Label(self.title_text, classes="dialog-title")
            yield Static(f"Joint limits, rad: {limits}", classes="hint", markup=False)
            yield from self._field("Name", "task-name", self.initial_task.name or "")
            yield from self._field(
                "Start q0, rad", "task-start", vector(self.initial_task.start, 6)
            )
            yield from self._field(
                "Start speed, rad/s", "task-velocity", vector(self.initial_task.start_velocity, 6)
            )
            yield from self._field(
                "Target x y z, m", "task-target", vector(self.initial_task.target, 6)
            )
            yield from self._field("Weight", "task-weight", f"{self.initial_task.weight:g}")
            yield Static("", id="task-error", classes="field-error", markup=False)
            with Horizontal(classes="dialog-buttons"):
                yield Button("OK", variant="primary", id="task-ok")
                yield Button("Cancel", id="task-cancel")

    @staticmethod
    def _field(label: str, field_id: str, value: str) -> ComposeResult:
        with Horizontal(classes="field"):
            yield Label(label, classes="field-label")
            yield Input(value, id=field_id, classes="field-input")

    def on_mount(self) -> None:
        self.query_one("#task-start", Input).focus()

    def _value(self, field_id: str) -> str:
        return self.query_one(f"#{field_id}", Input).value

    def build_task(self) -> ListedTask:
        """The task in the fields, checked by the engine.

        Raises:
            ValueError: A field does not parse.
            CodesignError: The engine rejects the task (limits, unreachable target, weight).
        """
        nv = self.robot_model.nv
        start = parse_vector(self._value("task-start"), nv)
        velocity_text = self._value("task-velocity").strip()
        velocity = parse_vector(velocity_text, nv) if velocity_text else (0.0,) * nv
        target = parse_vector(self._value("task-target"), 3)
        weight = float(self._value("task-weight"))
        name = self._value("task-name").strip() or None
        validate_tasks(
            self.robot_model,
            [
                TaskSpec(
                    start=np.array(start),
                    start_velocity=np.array(velocity),
                    target=np.array(target),
                    weight=weight,
                    name=name or "this task",
                )
            ],
        )
        return ListedTask(start, velocity, (target[0], target[1], target[2]), weight, name)

    def check(self) -> ListedTask | None:
        """Validate the fields; show the problem inline and return None if there is one."""
        error_label = self.query_one("#task-error", Static)
        try:
            task = self.build_task()
        except CodesignError as error:
            error_label.update(f"{error.message}" + (f" ({error.hint})" if error.hint else ""))
            return None
        except ValueError as error:
            error_label.update(f"Not a valid number list: {error}")
            return None
        error_label.update("")
        return task

    @on(Input.Changed)
    def _changed(self) -> None:
        self.check()

    @on(Input.Submitted)
    @on(Button.Pressed, "#task-ok")
    def _accept(self) -> None:
        task = self.check()
        if task is not None:
            self.dismiss(task)

    @on(Button.Pressed, "#task-cancel")
    def action_cancel(self) -> None:
        """Discard the edit."""
        self.dismiss(None)
