"""The task list: listed tasks (editable) and generated ones, in one DataTable."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.message import Message
from textual.widgets import DataTable, Static

from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.generate_dialog import GenerateDialog
from app.dialogs.task_dialog import TaskDialog
from app.formatting import vector
from codesign.model.robot import RobotModel
from sessions import GeneratedTasks, ListedTask, TasksSpec
from sessions.controller import expanded_tasks, generated_tasks, new_task

PER_LINE = 3
"""Joint values per line of a start cell: six joints stack on two lines, so the table fits 80
columns (a one-line start of six joints was 45 columns wide)."""


def stacked(values: Sequence[float]) -> str:
    """`values` as `vector` text, `PER_LINE` to a line."""
    return "\n".join(
        vector(values[i : i + PER_LINE]) for i in range(0, max(len(values), 1), PER_LINE)
    )


def _rows(first: int, count: int) -> str:
    return f"row {first}" if count == 1 else f"rows {first}-{first + count - 1}"


def task_summary(tasks: TasksSpec) -> str:
    """How many tasks, which rows are listed and which generated (the table has no column
    for it: a Source column made it wider than 80 columns)."""
    listed, gen = len(tasks.listed), tasks.generate
    parts = [f"{listed} listed ({_rows(1, listed)})" if listed else "0 listed"]
    if gen is not None and gen.count:
        parts.append(
            f"{gen.count} generated ({_rows(listed + 1, gen.count)}; seed {gen.seed}, "
            f"{gen.space} space)"
        )
    return f"{tasks.count} tasks: " + ", ".join(parts)


class TasksPanel(Vertical):
    """Shows the tasks; each edit posts what the user did (the screen's controller does it)."""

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
    class TaskAdded(Message):
        """The user added `task` (listed after the listed tasks)."""

        task: ListedTask

    @dataclass
    class TaskReplaced(Message):
        """The user edited task `index` (0-based, listed then generated) into `task`."""

        index: int
        task: ListedTask

    @dataclass
    class TaskDeleted(Message):
        """The user deleted task `index`."""

        index: int

    @dataclass
    class TaskDuplicated(Message):
        """The user copied task `index`."""

        index: int

    @dataclass
    class TasksGenerated(Message):
        """The user asked for other generated tasks."""

        generate: GeneratedTasks

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.tasks = TasksSpec()
        self.robot: RobotModel | None = None

    def compose(self) -> ComposeResult:
        yield Static("", id="tasks-summary")
        table: DataTable[str] = DataTable(id="tasks-table", cursor_type="row", zebra_stripes=True)
        table.add_columns("#", "Name", "Start q0, rad", "Target x y z, m", "Weight")
        table.fixed_columns = 2  # number and name stay in view should the table scroll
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
                stacked(task.start),
                vector(task.target),
                f"{task.weight:g}",
                key=str(index),
                height=None,  # as many lines as the start has
            )
        generated = generated_tasks(tasks, self.robot)
        offset = len(tasks.listed)
        for index, task in enumerate(generated):
            table.add_row(
                str(offset + index + 1),
                task.name or "",
                stacked(task.start),
                vector(task.target),
                "1",
                key=str(offset + index),
                height=None,  # as many lines as the start has
            )
        if table.row_count:
            table.move_cursor(row=min(row, table.row_count - 1))
        self.query_one("#tasks-summary", Static).update(task_summary(tasks))

    def _cursor(self) -> int | None:
        table = self.query_one("#tasks-table", DataTable)
        return table.cursor_row if table.row_count else None

    def _needs_robot(self) -> bool:
        if self.robot is None:
            self.notify("Load a robot first", severity="error")
        return self.robot is None

    def action_add(self) -> None:
        """Open the task dialog with a task in the middle of the joint range."""
        if self._needs_robot():
            return
        assert self.robot is not None
        task = new_task(self.robot, self.tasks)

        def added(result: ListedTask | None) -> None:
            if result is not None:
                self.post_message(self.TaskAdded(result))

        self.app.push_screen(TaskDialog("Add task", self.robot, task), added)

    def action_edit(self) -> None:
        """Edit the task under the cursor."""
        index = self._cursor()
        if index is None or self._needs_robot():
            return
        assert self.robot is not None
        task = expanded_tasks(self.tasks, self.robot)[index]

        def edited(result: ListedTask | None) -> None:
            if result is not None:
                self.post_message(self.TaskReplaced(index, result))

        self.app.push_screen(TaskDialog(f"Edit task {index + 1}", self.robot, task), edited)

    def action_delete(self) -> None:
        """Delete the task under the cursor."""
        index = self._cursor()
        if index is None or self._needs_robot():
            return

        def answered(delete: bool | None) -> None:
            if delete:
                self.post_message(self.TaskDeleted(index))

        self.app.push_screen(
            ConfirmDialog("Delete task", f"Delete task {index + 1} from the session?", "Delete"),
            answered,
        )

    def action_duplicate(self) -> None:
        """Insert a copy of the task under the cursor after it."""
        index = self._cursor()
        if index is not None and not self._needs_robot():
            self.post_message(self.TaskDuplicated(index))

    def action_generate(self) -> None:
        """Ask for N and a seed; the generated tasks replace the current generated ones."""

        def generated(result: GeneratedTasks | None) -> None:
            if result is not None and self.robot is not None:
                self.post_message(self.TasksGenerated(result))

        self.app.push_screen(GenerateDialog(self.tasks.generate), generated)

    @on(DataTable.RowSelected, "#tasks-table")
    def _row_chosen(self, event: DataTable.RowSelected) -> None:
        event.stop()
        self.action_edit()
