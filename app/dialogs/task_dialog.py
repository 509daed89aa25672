"""Add or edit one task (start configuration, start velocity, target, weight), checked inline."""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar, TypeVar

import numpy as np
from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.timer import Timer
from textual.widgets import Button, Input, Label, Static

from app.formatting import parse_vector, vector
from codesign.errors import CodesignError
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, validate_tasks
from sessions import ListedTask

FIELD_IDS = ("task-name", "task-start", "task-velocity", "task-target", "task-weight")
CHECK_DELAY_S = 0.25
"""How long typing pauses before the fields are checked, s."""


def task_from_fields(robot: RobotModel, fields: dict[str, str]) -> ListedTask:
    """The task the fields' texts describe, checked by the engine.

    Raises:
        ValueError: A field does not parse.
        CodesignError: The engine rejects the task (limits, unreachable target, weight).
    """
    nv = robot.nv
    start = _parsed("Start q0", lambda: parse_vector(fields["task-start"], nv))
    velocity_text = fields["task-velocity"].strip()
    velocity = (
        _parsed("Start speed", lambda: parse_vector(velocity_text, nv))
        if velocity_text
        else (0.0,) * nv
    )
    target = _parsed("Target", lambda: parse_vector(fields["task-target"], 3))
    weight = _parsed("Weight", lambda: float(fields["task-weight"]))
    name = fields["task-name"].strip() or None
    validate_tasks(
        robot,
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


Parsed = TypeVar("Parsed")


def _parsed(field: str, parse: Callable[[], Parsed]) -> Parsed:
    """`parse()`, its ValueError naming `field`."""
    try:
        return parse()
    except ValueError as error:
        raise ValueError(f"{field}: {error}") from None


def checked_task(robot: RobotModel, fields: dict[str, str]) -> tuple[ListedTask | None, str]:
    """The task of the fields and "", or None and what is wrong with them (one line)."""
    try:
        return task_from_fields(robot, fields), ""
    except CodesignError as error:
        return None, error.message + (f" ({error.hint})" if error.hint else "")
    except ValueError as error:
        return None, str(error)


class TaskDialog(ModalScreen[ListedTask | None]):
    """Returns the edited task, or None when cancelled; refuses a task the engine rejects."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "Cancel", id="task.cancel", tooltip="Discard this edit"),
    ]

    def __init__(self, title: str, robot: RobotModel, task: ListedTask) -> None:
        super().__init__(classes="dialog-screen")
        self.title_text, self.robot_model, self.initial_task = title, robot, task
        self._edits = 0
        """How many edits the fields had: a check's answer shows only for the latest text."""
        self._pending: Timer | None = None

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

    def _fields(self) -> dict[str, str]:
        """The text of every field (read on the UI thread; the checks run on a copy)."""
        return {field: self.query_one(f"#{field}", Input).value for field in FIELD_IDS}

    def build_task(self) -> ListedTask:
        """The task in the fields, checked by the engine (`task_from_fields`)."""
        return task_from_fields(self.robot_model, self._fields())

    def check(self) -> ListedTask | None:
        """Validate the fields now; show the problem inline and return None if there is one."""
        task, problem = checked_task(self.robot_model, self._fields())
        self._show_problem(self._edits, problem)
        return task

    def _show_problem(self, edit: int, problem: str) -> None:
        """Show the check of the text after `edit` edits, unless the text changed since."""
        if edit == self._edits and self.is_attached:  # not closed meanwhile
            self.query_one("#task-error", Static).update(problem)

    @on(Input.Changed)
    def _changed(self) -> None:
        """Check the text once typing pauses, off the UI thread: the reach check solves an
        inverse kinematics problem, too slow to run on every key."""
        self._edits += 1
        if self._pending is not None:
            self._pending.stop()
        edit, fields = self._edits, self._fields()
        self._pending = self.set_timer(CHECK_DELAY_S, lambda: self._check_off_thread(edit, fields))

    @work(thread=True, exclusive=True, group="task-check", exit_on_error=False)
    def _check_off_thread(self, edit: int, fields: dict[str, str]) -> None:
        _, problem = checked_task(self.robot_model, fields)
        self.app.call_from_thread(self._show_problem, edit, problem)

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
