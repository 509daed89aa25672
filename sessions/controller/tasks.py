"""Edits of a session's task set: add, replace, delete, duplicate, generate.

Generated tasks are drawn by the engine from the robot; editing, deleting or copying one of them
turns every generated task into a listed one (same start and target), so the other tasks stay
where they were. Each edit returns a new `TasksSpec`; an edit no session can hold raises.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from codesign.model.robot import RobotModel
from codesign.model.tasks import random_tasks
from sessions.engine_names import in_session_terms
from sessions.errors import SessionError
from sessions.spec import GeneratedTasks, ListedTask, TasksSpec


def generated_as_listed(
    robot: RobotModel, generate: GeneratedTasks, offset: int
) -> tuple[ListedTask, ...]:
    """The generated tasks as listed ones (same start and target), named after their rank.

    Args:
        robot: The session's robot (the generator draws in its joint limits).
        generate: The session's generator settings.
        offset: How many listed tasks come before the generated ones.
    """
    with in_session_terms():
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


def generated_tasks(tasks: TasksSpec, robot: RobotModel | None) -> tuple[ListedTask, ...]:
    """The task set's generated tasks as listed ones (none without a robot to draw them on)."""
    generate = tasks.generate
    if robot is None or generate is None or generate.count < 1:
        return ()
    return generated_as_listed(robot, generate, len(tasks.listed))


def expanded_tasks(tasks: TasksSpec, robot: RobotModel | None) -> tuple[ListedTask, ...]:
    """Every task of the set as a listed one: the listed tasks, then the generated ones."""
    return (*tasks.listed, *generated_tasks(tasks, robot))


def new_task(robot: RobotModel, tasks: TasksSpec) -> ListedTask:
    """A task to add to `tasks`, to start editing from: at rest at q = 0 (clipped into the
    limits), reaching where the payload is at q + 0.5 rad on every joint, named with the name
    `add_task` keeps (`free_task_name`)."""
    start = np.clip(np.zeros(robot.nv), robot.q_min, robot.q_max)
    target = robot.payload_position(np.clip(start + 0.5, robot.q_min, robot.q_max))
    return ListedTask(
        tuple(start.tolist()),
        (0.0,) * robot.nv,
        tuple(target.tolist()),  # type: ignore[arg-type]
        name=free_task_name(tasks),
    )


def _names_after_add(tasks: TasksSpec) -> set[str]:
    """The names the task set's rows have once one more task is listed.

    Generated tasks are named after their place ("task <listed + i>"), so one more listed task
    renames them.
    """
    generate = tasks.generate
    count = generate.count if generate is not None else 0
    offset = len(tasks.listed) + 1
    listed = {t.name or f"task {i + 1}" for i, t in enumerate(tasks.listed)}  # as the table
    return listed | {f"task {offset + i + 1}" for i in range(count)}


def free_task_name(tasks: TasksSpec) -> str:
    """The first "task <k>" no row has once one more task is listed (the name to propose)."""
    taken = _names_after_add(tasks)
    return next(f"task {k}" for k in range(1, len(taken) + 2) if f"task {k}" not in taken)


def add_task(tasks: TasksSpec, task: ListedTask) -> TasksSpec:
    """`task` listed after the listed tasks (the generated ones stay generated).

    A new task whose name a listed or (renamed) generated task then has gets the first free
    "task <k>" instead (`free_task_name`), so no two rows share a name.
    """
    if task.name in _names_after_add(tasks):
        task = dataclasses.replace(task, name=free_task_name(tasks))
    return TasksSpec(listed=(*tasks.listed, task), generate=tasks.generate)


def _editable(
    tasks: TasksSpec, robot: RobotModel | None, index: int
) -> tuple[list[ListedTask], GeneratedTasks | None]:
    """The tasks an edit of task `index` works on, and the generator left after it."""
    if not 0 <= index < tasks.count:
        raise SessionError(f"task {index + 1}: no such task (the session has {tasks.count})")
    if index < len(tasks.listed):
        return list(tasks.listed), tasks.generate
    if robot is None:
        raise SessionError("Load a robot first", hint="generated tasks are drawn on the robot")
    return list(expanded_tasks(tasks, robot)), None


def replace_task(
    tasks: TasksSpec, robot: RobotModel | None, index: int, task: ListedTask
) -> TasksSpec:
    """Task `index` (0-based, listed then generated) replaced by `task`."""
    listed, generate = _editable(tasks, robot, index)
    listed[index] = task
    return TasksSpec(listed=tuple(listed), generate=generate)


def delete_task(tasks: TasksSpec, robot: RobotModel | None, index: int) -> TasksSpec:
    """Task `index` removed.

    Raises:
        SessionError: It was the only task.
    """
    listed, generate = _editable(tasks, robot, index)
    del listed[index]
    if not listed and generate is None:
        raise SessionError("A session needs at least one task", hint="add a task first")
    return TasksSpec(listed=tuple(listed), generate=generate)


def duplicate_task(tasks: TasksSpec, robot: RobotModel | None, index: int) -> TasksSpec:
    """A copy of task `index` inserted after it (named "<name> copy")."""
    listed, generate = _editable(tasks, robot, index)
    copy = listed[index]
    listed.insert(index + 1, dataclasses.replace(copy, name=f"{copy.name or 'task'} copy"))
    return TasksSpec(listed=tuple(listed), generate=generate)


def generate_tasks(tasks: TasksSpec, robot: RobotModel, generate: GeneratedTasks) -> TasksSpec:
    """The generated tasks replaced by `generate`'s (the listed ones stay).

    Raises:
        CodesignError: The engine cannot draw those tasks on `robot` (e.g. an unreachable
            Cartesian workspace).
    """
    with in_session_terms():
        random_tasks(robot, generate.count, generate.seed, space=generate.space)
    return TasksSpec(listed=tasks.listed, generate=generate)
