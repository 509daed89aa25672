"""The Add/Edit task dialog: the name it proposes is the name the task gets, and its inline
check runs once typing pauses, off the UI thread, showing the verdict on the final text."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest
from textual.widgets import Input, Static

from app.dialogs import task_dialog
from app.dialogs.task_dialog import TaskDialog
from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from sessions.controller import expanded_tasks
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner


def main_screen(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


async def test_the_added_task_has_the_proposed_name(quick_session: Path) -> None:
    """Two generated tasks: "task 3" was proposed, then renamed "task 1" on adding."""
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        for added in range(2):
            await pilot.press("2", "a")
            dialog = app.screen
            assert isinstance(dialog, TaskDialog)
            proposed = dialog.query_one("#task-name", Input).value
            await pilot.press("enter")
            await pilot.pause()
            controller = main_screen(app).controller
            assert controller.spec.tasks.listed[-1].name == proposed, f"add {added + 1}"
            names = [t.name for t in expanded_tasks(controller.spec.tasks, controller.robot)]
            assert len(set(names)) == len(names), names


async def test_the_reach_check_waits_for_a_pause_and_runs_off_the_ui_thread(
    quick_session: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: list[tuple[str, bool]] = []
    real = task_dialog.validate_tasks

    def recorded(robot, tasks):  # the real check, counted
        calls.append((tasks[0].target.tolist(), threading.current_thread() is main_thread))
        return real(robot, tasks)

    main_thread = threading.main_thread()
    monkeypatch.setattr(task_dialog, "validate_tasks", recorded)
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("2", "a")
        dialog = app.screen
        assert isinstance(dialog, TaskDialog)
        target = dialog.query_one("#task-target", Input)
        target.focus()
        target.value = ""
        keys = ("2", "comma", "space", "2", "comma", "space", "2")
        await pilot.press(*keys)  # seven keys: out of reach only once the text is complete
        error = dialog.query_one("#task-error", Static)
        await wait_for(pilot, lambda: "out of reach" in str(error.render()), what="the check")
        assert calls, "the check ran"
        assert len(calls) < 7, f"checked on every key: {calls}"
        assert not any(on_ui for _, on_ui in calls), "a check ran on the UI thread"
        assert calls[-1][0] == [2.0, 2.0, 2.0], "the last check is of the final text"
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is dialog, "an unreachable target is refused on Enter too"
