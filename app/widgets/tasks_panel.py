"""The task list: listed tasks (editable) and generated ones, in one DataTable."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.message import Message
from textual.widgets import DataTable, Static

from app.dialogs.generate_dialog import GenerateDialog
from app.dialogs.task_dialog import TaskDialog
from app.formatting import vector
from codesign.errors import CodesignError
from codesign.model.robot import RobotModel
from codesign.model.tasks import random_tasks
from sessions import GeneratedTasks, ListedTask, TasksSpec


def _listed_from_generated(robot: RobotModel, generate: GeneratedTasks, offset: int) -> tuple:
    """The generated tasks as editable listed ones (same start and target)."""
    generated = random_tasks(
        robot, generate.count, generate.seed, space=generate.space, first_number=offset + 1
    )
    return tuple(
        ListedTask(
            start=tuple(float(x) for x in task.start),
            start_velocity=(0.0,) * robot.nv,
            target=tuple(float(x) for x in task.target),  # type: ignore[arg-type]
            name=task.name,
        )
        for task in generated
    )


class TasksPanel(Vertical):
    """Shows the tasks; edits post `TasksEdited` with the new task set (the screen owns it)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("a", "add", "Add", id="tasks.add", tooltip="Add a task"),
        Binding("e", "edit", "Edit", id="tasks.edit", tooltip="Edit the task under the cursor"),
        Binding("d,delete", "delete", "Delete", id="tasks.delete", tooltip="Delete the task"),
        Binding("c", "duplicate", "Duplicate", id="tasks.duplicate", tooltip="Copy the task"),
        Binding(
            "g", "generate", "Generate", id="tasks.generate", tooltip="Generate N random tasks"
        ),
    ]

    @dataclass
    class TasksEdited(Message):
        """The user changed the task set."""

        tasks: TasksSpec

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.tasks = TasksSpec()
        self.robot: RobotModel | None = None

    def compose(self) -> ComposeResult:
        yield Static("", id="tasks-summary")
        table: DataTable[str] = DataTable(id="tasks-table", cursor_type="row", zebra_stripes=True)
        table.add_columns("#", "Name", "Start q0, rad", "Target x y z, m", "Weight", "Source")
        yield table
        yield Static(
            "a add  e edit  d delete  c duplicate  g generate  (editing a generated task "
            "turns the generated tasks into listed ones)",
            classes="hint",
        )

    def show(self, tasks: TasksSpec, robot: RobotModel | None) -> None:
        """Fill the table from the session's task set."""
        self.tasks, self.robot = tasks, robot
        table = self.query_one("#tasks-table", DataTable)
        row = table.cursor_row
        table.clear()
        for index, task in enumerate(tasks.listed):
            table.add_row(
                str(index + 1),
                task.name or f"task {index + 1}",
                vector(task.start),
                vector(task.target),
                f"{task.weight:g}",
                "listed",
                key=str(index),
            )
        generated = self._generated()
        offset = len(tasks.listed)
        for index, task in enumerate(generated):
            table.add_row(
                str(offset + index + 1),
                task.name or "",
                vector(task.start),
                vector(task.target),
                "1",
                "generated",
                key=str(offset + index),
            )
        if table.row_count:
            table.move_cursor(row=min(row, table.row_count - 1))
        gen = tasks.generate
        self.query_one("#tasks-summary", Static).update(
            f"{tasks.count} tasks: {len(tasks.listed)} listed"
            + (f", {gen.count} generated (seed {gen.seed}, {gen.space} space)" if gen else "")
        )

    def _generated(self) -> tuple[ListedTask, ...]:
        gen = self.tasks.generate
        if self.robot is None or gen is None or gen.count < 1:
            return ()
        return _listed_from_generated(self.robot, gen, len(self.tasks.listed))

    def _cursor(self) -> int | None:
        table = self.query_one("#tasks-table", DataTable)
        return table.cursor_row if table.row_count else None

    def _editable(self) -> tuple[ListedTask, ...]:
        """Every task as a listed one (turning generated tasks into listed tasks)."""
        return (*self.tasks.listed, *self._generated())

    def _post(self, listed: tuple[ListedTask, ...], generate: GeneratedTasks | None) -> None:
        self.post_message(self.TasksEdited(TasksSpec(listed=listed, generate=generate)))

    def _needs_robot(self) -> bool:
        if self.robot is None:
            self.notify("Load a robot first", severity="error")
        return self.robot is None

    def action_add(self) -> None:
        """Open the task dialog with a task in the middle of the joint range."""
        if self._needs_robot():
            return
        robot = self.robot
        assert robot is not None
        start = np.clip(np.zeros(robot.nv), robot.q_min, robot.q_max)
        target = robot.payload_position(np.clip(start + 0.5, robot.q_min, robot.q_max))
        task = ListedTask(
            tuple(start.tolist()),
            (0.0,) * robot.nv,
            tuple(target.tolist()),  # type: ignore[arg-type]
            name=f"task {self.tasks.count + 1}",
        )

        def added(result: ListedTask | None) -> None:
            if result is not None:
                self._post((*self.tasks.listed, result), self.tasks.generate)

        self.app.push_screen(TaskDialog("Add task", robot, task), added)

    def action_edit(self) -> None:
        """Edit the task under the cursor."""
        index = self._cursor()
        if index is None or self._needs_robot():
            return
        tasks = self._editable()
        materialise = index >= len(self.tasks.listed)

        def edited(result: ListedTask | None) -> None:
            if result is not None:
                updated = list(tasks if materialise else self.tasks.listed)
                updated[index] = result
                self._post(tuple(updated), None if materialise else self.tasks.generate)

        assert self.robot is not None
        self.app.push_screen(TaskDialog(f"Edit task {index + 1}", self.robot, tasks[index]), edited)

    def _reshape(self, index: int, change: str) -> None:
        materialise = index >= len(self.tasks.listed)
        tasks = list(self._editable() if materialise else self.tasks.listed)
        if change == "delete":
            del tasks[index]
        else:
            copy = tasks[index]
            tasks.insert(index + 1, dataclasses.replace(copy, name=f"{copy.name or 'task'} copy"))
        generate = None if materialise else self.tasks.generate
        if not tasks and generate is None:
            self.notify("A session needs at least one task", severity="error")
            return
        self._post(tuple(tasks), generate)

    def action_delete(self) -> None:
        """Delete the task under the cursor."""
        index = self._cursor()
        if index is not None and not self._needs_robot():
            self._reshape(index, "delete")

    def action_duplicate(self) -> None:
        """Insert a copy of the task under the cursor after it."""
        index = self._cursor()
        if index is not None and not self._needs_robot():
            self._reshape(index, "duplicate")

    def action_generate(self) -> None:
        """Ask for N and a seed; the generated tasks replace the current generated ones."""

        def generated(result: GeneratedTasks | None) -> None:
            if result is None or self.robot is None:
                return
            try:
                random_tasks(self.robot, result.count, result.seed, space=result.space)
            except CodesignError as error:
                self.notify(error.message, severity="error")
                return
            self._post(self.tasks.listed, result)

        self.app.push_screen(GenerateDialog(self.tasks.generate), generated)

    @on(DataTable.RowSelected, "#tasks-table")
    def _row_chosen(self, event: DataTable.RowSelected) -> None:
        event.stop()
        self.action_edit()
