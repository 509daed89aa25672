"""Undo and redo of session edits in the controller (headless)."""

from __future__ import annotations

from pathlib import Path

import pytest

from sessions import load_session, save_session, with_overrides
from sessions.controller import SessionController, new_task
from sessions.toml_io import DEFAULTS_DIR
from tests.tui.fake_runner import FakeRunner
from tests.unit.test_session_controller import TWO_JOINT_URDF


@pytest.fixture
def controller(tmp_path: Path) -> SessionController:
    path = tmp_path / "quick.toml"
    save_session(with_overrides(load_session(DEFAULTS_DIR / "quick.toml"), tasks=2), path)
    return SessionController(load_session(path), path, runner=FakeRunner())


def test_task_edits_undo_and_redo_in_order(controller: SessionController) -> None:
    opened = controller.spec
    assert controller.undo() is None and not controller.can_undo
    controller.add_task(new_task(controller.robot, controller.spec.tasks))
    added = controller.spec
    controller.delete_task(0)
    assert controller.spec.tasks.count == 2
    assert controller.undo() == "delete task 1"
    assert controller.spec == added and controller.dirty
    assert controller.undo() == "add a task"
    assert controller.spec == opened
    assert not controller.dirty, "back to the file's state"
    assert controller.redo() == "add a task" and controller.spec == added
    controller.duplicate_task(0)
    assert not controller.can_redo, "a new edit drops what was undone"


def test_typing_into_one_field_undoes_as_one_step(controller: SessionController) -> None:
    opened = controller.spec
    for w_t in (2.0, 25.0, 250.0):
        controller.edit_settings(with_overrides(opened, w_t=w_t), "w_t")
    controller.edit_settings(with_overrides(controller.spec, points=14), "N_p")
    assert controller.undo() == "N_p"
    assert controller.spec.weights.w_t == 250.0 and controller.spec.transcription.points == 12
    assert controller.undo() == "w_t"
    assert controller.spec == opened
    assert controller.undo() is None


def test_a_robot_swap_undoes_with_its_robot(controller: SessionController) -> None:
    opened, robot = controller.spec, controller.robot
    controller.swap_robot(TWO_JOINT_URDF)
    assert controller.robot is not None and controller.robot.nv == 2
    assert controller.undo() == f"robot {TWO_JOINT_URDF.name}"
    assert controller.spec == opened and controller.robot is robot
    controller.redo()
    assert controller.robot.nv == 2


def test_opening_a_session_starts_its_history_afresh(controller: SessionController) -> None:
    controller.delete_task(0)
    path = controller.path
    assert path is not None
    controller.open(path)
    assert not controller.can_undo
