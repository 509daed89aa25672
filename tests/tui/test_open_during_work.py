"""Opening another session while a run or a study goes on: the app asks first, cancels it, and
its outcome (arriving after the open) never shows as the new session's (fake runner that holds
until cancelled: what is tested is the screen and its controller, not the solve)."""

from __future__ import annotations

import asyncio
import dataclasses
from pathlib import Path

from textual.message import Message
from textual.widgets import Static

from app.dialogs.confirm_dialog import ConfirmDialog
from app.main import CodesignApp
from app.messages import RunFinished, StudyFinished
from app.screens.main_screen import MainScreen
from app.widgets.studies_panel import NO_STUDY
from sessions import RunStatus, load_session, save_session
from tests.tui.conftest import of_type, wait_for, write_session
from tests.tui.fake_runner import FakeRunner


def _main(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


def _text(screen: MainScreen, selector: str) -> str:
    return str(screen.query_one(selector, Static).render())


def _notices(app: CodesignApp) -> list[str]:
    return [notification.message for notification in app.notification_log]


def _other_session(tmp_path: Path) -> Path:
    """A one-task session named "other" (the quick session is "arm3-quick")."""
    folder = tmp_path / "other"
    folder.mkdir()
    path = write_session(folder, "other", tasks=1)
    save_session(dataclasses.replace(load_session(path), name="other"), path)
    return path


async def _open_and_confirm(app: CodesignApp, pilot, path: Path) -> str:
    """Open `path`; answer yes when the app asks (returns the question, "" when none)."""
    _main(app).open_path(path)
    await pilot.pause()
    if not isinstance(app.screen, ConfirmDialog):
        return ""
    question = _text(app.screen, "#confirm-message")  # type: ignore[arg-type]
    await pilot.press("y")
    await pilot.pause()
    return question


async def test_a_run_of_the_session_left_does_not_land_in_the_opened_one(
    quick_session: Path, tmp_path: Path
) -> None:
    other = _other_session(tmp_path)
    runner = FakeRunner(hold=True)
    messages: list[Message] = []
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(80, 24), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, runner.started.is_set, what="the run to start")
        question = await _open_and_confirm(app, pilot, other)
        screen = _main(app)
        assert screen.controller.path == other
        await pilot.press("f6")  # (the open cancelled it already; an unfixed app needs it)
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        await app.workers.wait_for_complete()
        await asyncio.sleep(0)
        await pilot.pause()
        outcome = of_type(messages, RunFinished)[-1].outcome
        assert outcome.status is RunStatus.CANCELLED
        assert outcome.inputs.spec.name == "arm3-quick"
        assert screen.controller.spec.name == "other"
        assert screen.outcome is None, "the quick session's run is not the other's"
        assert _text(screen, "#results-status").startswith("No results yet")
        assert not _text(screen, "#selection-status").startswith("Run")
        assert any(
            "The run of session 'arm3-quick' ended cancelled (not stored); not shown here" in notice
            for notice in _notices(app)
        )
        assert not screen.controller.running
        assert screen.query_one("#run-start").disabled is False
        assert question == f"Open {other.name}, leave this session and cancel its run going on?"


async def test_a_study_of_the_session_left_is_cancelled_and_not_shown(
    quick_session: Path, tmp_path: Path
) -> None:
    other = _other_session(tmp_path)
    runner = FakeRunner(hold=True)
    messages: list[Message] = []
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(80, 24), message_hook=messages.append) as pilot:
        await pilot.press("8")
        await pilot.click("#studies-run")
        await wait_for(pilot, runner.started.is_set, what="the study to start")
        question = await _open_and_confirm(app, pilot, other)
        screen = _main(app)
        await pilot.press("c")  # (the open cancelled it already; an unfixed app needs it)
        await wait_for(pilot, lambda: bool(of_type(messages, StudyFinished)), what="study end")
        await app.workers.wait_for_complete()
        await asyncio.sleep(0)
        await pilot.pause()
        assert not screen.controller.studying
        assert _text(screen, "#studies-progress") == NO_STUDY
        assert screen.query_one("#studies-run").disabled is False
        assert any("The study of session 'arm3-quick' ended cancelled" in n for n in _notices(app))
        assert "cancel its study going on" in question


async def test_a_dirty_session_with_nothing_running_asks_about_its_changes_only(
    quick_session: Path, tmp_path: Path
) -> None:
    other = _other_session(tmp_path)
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("2", "c")  # duplicate a task: unsaved changes
        question = await _open_and_confirm(app, pilot, other)
        assert question == f"Open {other.name}, leave this session and drop its unsaved changes?"
        assert _main(app).controller.path == other
